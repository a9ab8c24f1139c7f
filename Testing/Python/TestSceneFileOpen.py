"""Scene files open like data (pvpython; the GUI's File > Open goes through the same
server-manager initialization as OpenDataFile):

1. ParaView's reader factory offers the Tornado for a scene .json;
2. for every Data/scenes/*.json, OpenDataFile(path) and Tornado(SceneFile=path) create a Tornado
   whose properties hold the file's values (a key the file leaves out: its default, from the key
   table), and Save Scene writes a file equal to the original, value for value (both parsed, the
   defaults filled in, relative file paths resolved against the scene's folder);
3. a property given at creation (Tornado(SceneFile=f, CoreCirculation=...)) keeps its value;
   a Scene File chosen later is loaded into the properties; edits after loading are the
   tornado's (no property is silently ignored: the Core's Scene field data is the properties');
4. a file that cannot be loaded leaves the properties as they were and is an error naming the
   file, with empty outputs, until another file is chosen.
"""
import copy
import glob
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tftest  # noqa: E402
from tftest import check  # noqa: E402

from paraview.simple import *  # noqa: E402,F401,F403
from paraview import servermanager  # noqa: E402

KEYS = os.environ.get("TWISTERFORGE_KEYS",
                      os.path.join(tftest.BUILD_DIR, "bin", "twisterforge-keys"))
TABLE = json.loads(subprocess.run([KEYS, "json"], check=True, capture_output=True,
                                  text=True).stdout)["keys"]
SCENES = sorted(glob.glob(os.path.join(tftest.SOURCE_DIR, "Data", "scenes", "*.json")))
PATH_KEYS = ("terrain.file", "solids.file")

tftest.load_plugin(globals())
os.makedirs(tftest.OUTPUT_DIR, exist_ok=True)


def keyframe_rows(keyframes):
    return [[float(k.get("time", 0.0)), float(z), float(r)] for k in keyframes
            for z, r in k["profile"]]


def normalized(doc, folder):
    """key -> value of a parsed scene document with every default filled in: lists as flat rows,
    paths absolute, the keys that do not apply to it (a plane's point with a heightfield, an
    optional key not given) left out. Written independently of the engine's reader."""
    values = {}
    for k in TABLE:
        key = k["key"]
        section, _, name = key.rpartition(".")
        given = (doc.get(section, {}) if section else doc)
        present = isinstance(given, dict) and name in given
        value = given[name] if present else copy.deepcopy(k["default"])
        if k["type"] == "choice" and isinstance(value, int):
            value = k["choices"][value]
        if k["type"] == "points":
            value = [[float(c) for c in p] for p in value]
        elif k["type"] == "keyframes":
            value = keyframe_rows(value) if present else [[float(c) for c in row] for row in value]
        elif k["type"] == "number":
            value = float(value)
        elif k["type"] == "vector3":
            value = [float(c) for c in value]
        elif k["type"] == "boolean":
            value = bool(value)
        if key in PATH_KEYS and value and not os.path.isabs(value):
            value = os.path.normpath(os.path.join(folder, value))
        if k["applies"] == "present" and not present:
            continue
        values[key] = value
    terrain, solids = values["terrain.type"], values["solids.source"]
    for k in TABLE:
        if ((k["applies"] == "plane_terrain" and terrain != "plane")
                or (k["applies"] == "heightfield_terrain" and terrain != "heightfield")
                or (k["applies"] == "sea_terrain" and terrain != "sea")
                or (k["applies"] == "solids_file" and solids != "file")):
            values.pop(k["key"], None)
    return values


def property_values(proxy):
    """key -> value of the Tornado's properties, in the form of normalized()."""
    values = {}
    for k in TABLE:
        if k["property"] is None:
            values[k["key"]] = 1  # version
            continue
        p = proxy.GetProperty(k["property"]).SMProperty
        elements = [p.GetElement(i) for i in range(p.GetNumberOfElements())]
        if k["type"] in ("points", "keyframes"):
            value = [[float(c) for c in elements[i:i + 3]] for i in range(0, len(elements), 3)]
        elif k["type"] == "vector3":
            value = [float(c) for c in elements]
        elif k["type"] == "choice":
            value = k["choices"][elements[0]]
        elif k["type"] == "boolean":
            value = bool(elements[0])
        elif k["type"] == "number":
            value = float(elements[0])
        else:
            value = elements[0]
        if k["applies"] == "present":
            given = proxy.GetProperty(k["property"] + "Given").SMProperty.GetElement(0)
            if not given:
                continue
        values[k["key"]] = value
    terrain, solids = values["terrain.type"], values["solids.source"]
    for k in TABLE:
        if ((k["applies"] == "plane_terrain" and terrain != "plane")
                or (k["applies"] == "heightfield_terrain" and terrain != "heightfield")
                or (k["applies"] == "sea_terrain" and terrain != "sea")
                or (k["applies"] == "solids_file" and solids != "file")):
            values.pop(k["key"], None)
    return values


def differences(a, b):
    return ["%s: %r, expected %r" % (key, a.get(key, "(absent)"), b.get(key, "(absent)"))
            for key in sorted(set(a) | set(b)) if a.get(key, "(absent)") != b.get(key, "(absent)")]


def save(proxy, path):
    if os.path.exists(path):
        os.remove(path)
    proxy.SaveSceneFile = path
    proxy.InvokeCommand("SaveScene")
    return tftest.load_scene(path) if os.path.isfile(path) else None


# 1. The reader factory.
factory = servermanager.vtkSMProxyManager.GetProxyManager().GetReaderFactory()
session = servermanager.ActiveConnection.Session
readers = factory.GetReaders(tftest.DEFAULT_SCENE, session)
names = [readers.GetString(i) for i in range(1, readers.GetNumberOfStrings(), 3)] if readers else []
check("TornadoScene" in names, "the reader factory does not offer the TornadoScene for a .json: %r" % names)
if names == ["TornadoScene"]:  # this ParaView has no other .json reader: File > Open goes straight to it
    check(factory.CanReadFile(tftest.DEFAULT_SCENE, session) and factory.GetReaderName() == "TornadoScene",
          "the reader factory picks %r for a scene file" % factory.GetReaderName())
else:  # another reader claims .json too: the GUI asks which one (user guide, Scene files)
    print("note: other readers of .json: %r" % names)

# 2. Every shipped scene, both ways of opening it, saved back.
for path in SCENES:
    label = os.path.basename(path)
    folder = os.path.dirname(path)
    expected = normalized(tftest.load_scene(path), folder)
    for how in ("OpenDataFile", "Tornado(SceneFile=...)"):
        SetActiveSource(None)  # no Terrain input: a heightfield scene reads its terrain.file
        proxy = OpenDataFile(path) if how == "OpenDataFile" else Tornado(SceneFile=path)
        errors = tftest.ErrorCapture(proxy)
        made = "TornadoScene" if how == "OpenDataFile" else "Tornado"
        check(proxy.GetXMLName() == made, "%s: %s made a %s" % (label, how, proxy.GetXMLName()))
        check(len(proxy.TimestepValues) == expected["time.frames"],
              "%s, %s: %d time steps at once, the file has %d frames"
              % (label, how, len(proxy.TimestepValues), expected["time.frames"]))
        diff = differences(property_values(proxy), expected)
        check(not diff, "%s, %s: the properties are not the file's:\n  %s" % (label, how,
                                                                             "\n  ".join(diff)))
        saved = save(proxy, os.path.join(tftest.OUTPUT_DIR, "open_" + label))
        check(saved is not None, "%s, %s: Save Scene wrote nothing: %s" % (label, how, errors.text()))
        if saved is not None:
            diff = differences(normalized(saved, tftest.OUTPUT_DIR), expected)
            check(not diff, "%s, %s: the saved scene is not the file:\n  %s"
                  % (label, how, "\n  ".join(diff)))
        check(not errors.errors, "%s, %s: errors:\n%s" % (label, how, errors.text()))
        Delete(proxy)

# 3. Explicit values at creation win; a file chosen later is loaded; edits are the tornado's.
SetActiveSource(None)
wedge = os.path.join(tftest.SOURCE_DIR, "Data", "scenes", "wedge.json")
hourglass = os.path.join(tftest.SOURCE_DIR, "Data", "scenes", "hourglass.json")
t = Tornado(SceneFile=wedge, CoreCirculation=12345.0, TimeFrames=7)
errors = tftest.ErrorCapture(t)
values = property_values(t)
want = normalized(tftest.load_scene(wedge), os.path.dirname(wedge))
check(values["core.circulation"] == 12345.0 and values["time.frames"] == 7,
      "explicit values at creation were overwritten by the file: %r, %r"
      % (values["core.circulation"], values["time.frames"]))
check(values["core.points"] == want["core.points"] and values["core.wind"] == want["core.wind"],
      "the other properties are not the file's: %r" % values["core.points"])
check(len(t.TimestepValues) == 7, "TimeFrames=7 at creation: %d time steps"
      % len(t.TimestepValues))
t.SceneFile = hourglass
check(len(t.TimestepValues) == 150,
      "a Scene File chosen later: %d time steps at once, hourglass.json has 150"
      % len(t.TimestepValues))
diff = differences(property_values(t), normalized(tftest.load_scene(hourglass),
                                                  os.path.dirname(hourglass)))
check(not diff, "a Scene File chosen later is not loaded into the properties:\n  "
      + "\n  ".join(diff))
t.CoreCirculation = 33333.0
t.FunnelSwirl = "biot_savart"
t.UpdatePipeline(0.0)
core = servermanager.Fetch(t, idx=0)
effect = json.loads(core.GetFieldData().GetAbstractArray("Scene").GetValue(0))
check(effect["core"]["circulation"] == 33333.0 and effect["funnel"]["swirl"] == "biot_savart",
      "an edit after loading a Scene File is not the tornado's: %r" % effect["core"])
check(len(t.TimestepValues) == 150, "the frames are not the edited scene's: %d"
      % len(t.TimestepValues))

# 4. A file that cannot be loaded: the properties stay, the error names it, the outputs empty.
before = property_values(t)
bad = os.path.join(tftest.BAD_SCENES, "bad_truncated.json")
errors.clear()
t.SceneFile = bad
check(property_values(t) == before, "a bad Scene File changed the properties")
t.UpdatePipeline(0.0)
check(any("bad_truncated.json" in e for e in errors.errors),
      "a bad Scene File is not reported naming it: %r" % errors.errors)
check(servermanager.Fetch(t, idx=0).GetNumberOfPoints() == 0,
      "a bad Scene File still gives a Core")
errors.clear()
t.SceneFile = ""
t.UpdatePipeline(0.0)
check(not errors.errors and servermanager.Fetch(t, idx=0).GetNumberOfPoints() > 0,
      "clearing a bad Scene File does not bring the tornado back: %r" % errors.errors)
check(property_values(t) == before, "clearing the Scene File changed the properties")
Delete(t)
tftest.finish()
