"""Save: the scene in effect written back to a scene file, in pvpython.

1. Load → save → load: Tornado(SceneFile=A), Save Scene to B, Tornado(SceneFile=B) gives the
   same tornado: at a later frame the Core's points and every point array, and the particles'
   positions and ids, are equal bit for bit (scenes: the default, and one with several profile
   keyframes). Saving B again gives the same text (the writer is a fixed point).
2. Properties → save → load: a Tornado built from properties (changed circulation, wind,
   segments, two profile keyframes, a free top, the other swirl and emit modes) saved and read
   back as a Scene File gives the same frame bit for bit, and the saved file carries the
   properties' values under the scene keys.
3. Scene file -> properties (Data/examples/twisterforge_scene.apply_scene on a Tornado made
   from properties, and on a parsed scene): a Tornado whose properties are loaded from a scene
   gives the frame of a Tornado created with that Scene File, bit for bit, and saves to the
   same keys.
4. Errors: saving with no file, into a folder that does not exist, or with an invalid property
   (CoreCirculation = 0) reports an error naming SaveSceneFile / the property and leaves an existing
   file as it was; setting SaveSceneFile does not modify the source (no recomputation).
"""
import json
import glob
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
from paraview.simple import *  # noqa: E402,F401,F403

import tftest  # noqa: E402
from tftest import check  # noqa: E402

tftest.load_plugin(globals())
os.makedirs(tftest.OUTPUT_DIR, exist_ok=True)
FRAME = 3


def save(t, path):
    t.SaveSceneFile = path
    t.InvokeCommand("SaveScene")


def frame_data(t, frame):
    """The Core (points and point arrays) and the particles (points, ids) at `frame`."""
    time = t.TimestepValues[frame]
    t.UpdatePipeline(time)
    core = servermanager.Fetch(t, idx=0)
    particles = servermanager.Fetch(t, idx=1)
    out = {"core points": tftest.points_of(core), "particle points": tftest.points_of(particles)}
    for name in tftest.CORE_POINT_ARRAYS:
        out["core " + name] = tftest.array_of(core.GetPointData(), name)
    out["particle ids"] = tftest.array_of(particles.GetPointData(), "ParticleId")
    return out


def same(a, b, label):
    check(a.keys() == b.keys(), "%s: different outputs" % label)
    for key in a:
        x, y = a[key], b[key]
        ok = x is not None and y is not None and x.shape == y.shape and np.array_equal(x, y)
        check(ok, "%s: %s differ%s" % (label, key, "" if x is None or y is None or x.shape != y.shape
                                        else " (largest difference %g)" % np.abs(x - y).max()))
    check(len(a["core points"]) > 0, "%s: an empty Core" % label)


def round_trip(scene_path):
    label = os.path.basename(scene_path)
    a = Tornado(SceneFile=scene_path)
    errors = tftest.ErrorCapture(a)
    saved = os.path.join(tftest.OUTPUT_DIR, "saved_" + label)
    if os.path.exists(saved):
        os.remove(saved)
    save(a, saved)
    check(os.path.isfile(saved), "%s: Save Scene wrote no file" % label)
    expected = frame_data(a, FRAME)
    b = Tornado(SceneFile=saved)
    errors_b = tftest.ErrorCapture(b)
    same(frame_data(b, FRAME), expected, label + ": load -> save -> load")
    # The original's keys and values survive (the saved file only adds the defaults).
    original, written = tftest.load_scene(scene_path), tftest.load_scene(saved)
    for section, values in original.items():
        if isinstance(values, dict):
            for key, value in values.items():
                check(written[section][key] == value, "%s: %s.%s saved as %r, was %r"
                      % (label, section, key, written[section][key], value))
        else:
            check(written[section] == values, "%s: %s saved as %r" % (label, section, written[section]))
    again = os.path.join(tftest.OUTPUT_DIR, "saved_again_" + label)
    save(b, again)
    check(open(again).read() == open(saved).read(), "%s: saving the saved scene changes it" % label)
    check(not errors.errors and not errors_b.errors, "%s: errors:\n%s\n%s"
          % (label, errors.text(), errors_b.text()))
    Delete(b)
    Delete(a)


def properties_round_trip():
    t = Tornado()
    errors = tftest.ErrorCapture(t)
    t.CoreCirculation = 15000.0
    t.CoreWind = [4.0, -2.0, 0.5]
    t.CoreSegments = 40
    t.CoreTop = "free"
    t.FunnelSwirl = "local"
    t.FunnelAlpha = 300.0
    t.ParticlesPerStep = 3
    t.ParticlesEmit = "core"
    t.ParticlesSeed = 42
    t.TimeFrames = 20
    t.FunnelKeyframes = [0, 0, 30, 0, 500, 50, 0, 1000, 120,
                   0.08, 0, 60, 0.08, 400, 80, 0.08, 1000, 200]
    saved = os.path.join(tftest.OUTPUT_DIR, "saved_properties.json")
    save(t, saved)
    doc = tftest.load_scene(saved)
    check(doc["core"]["circulation"] == 15000.0 and doc["core"]["wind"] == [4.0, -2.0, 0.5]
          and doc["core"]["segments"] == 40 and doc["core"]["top"] == "free"
          and doc["funnel"]["swirl"] == "local" and doc["particles"]["emit"] == "core"
          and doc["particles"]["seed"] == 42 and doc["time"]["frames"] == 20,
          "properties: the saved scene does not carry the properties:\n" + json.dumps(doc)[:800])
    check([k["time"] for k in doc["funnel"]["keyframes"]] == [0, 0.08]
          and doc["funnel"]["keyframes"][1]["profile"] == [[0, 60], [400, 80], [1000, 200]],
          "properties: the keyframes are not saved as two keyframes: %r" % doc["funnel"]["keyframes"])
    expected = frame_data(t, FRAME)
    u = Tornado(SceneFile=saved)
    errors_u = tftest.ErrorCapture(u)
    same(frame_data(u, FRAME), expected, "properties -> save -> load")
    check(not errors.errors and not errors_u.errors, "properties: errors:\n%s\n%s"
          % (errors.text(), errors_u.text()))

    # Keyframed wind (the Core Wind Keyframes table): saved as core.wind's list form, loaded
    # back to the same frame, and saved again to the same list.
    t.CoreWindKeyframes = [0.0, 4.0, -2.0, 0.5, 0.2, 10.0, 1.0, 0.0, 0.5, -3.0, 6.0, 0.0]
    saved_wind = os.path.join(tftest.OUTPUT_DIR, "saved_wind_keyframes.json")
    save(t, saved_wind)
    wind_doc = tftest.load_scene(saved_wind)
    check(wind_doc["core"]["wind"] == [{"time": 0, "wind": [4.0, -2.0, 0.5]},
                                       {"time": 0.2, "wind": [10.0, 1.0, 0.0]},
                                       {"time": 0.5, "wind": [-3.0, 6.0, 0.0]}],
          "properties: the wind keyframes are not saved as core.wind's list: %r"
          % (wind_doc["core"]["wind"],))
    expected_wind = frame_data(t, FRAME)
    w = Tornado(SceneFile=saved_wind)
    errors_w = tftest.ErrorCapture(w)
    same(frame_data(w, FRAME), expected_wind, "wind keyframes -> save -> load")
    resaved = os.path.join(tftest.OUTPUT_DIR, "saved_wind_keyframes_again.json")
    save(w, resaved)
    check(tftest.load_scene(resaved)["core"]["wind"] == wind_doc["core"]["wind"],
          "wind keyframes: saving the loaded scene again changes core.wind")
    check(not errors_w.errors, "wind keyframes: errors:\n%s" % errors_w.text())
    Delete(w)
    t.CoreWindKeyframes = []

    # Errors. No file:
    t.SaveSceneFile = ""
    errors.clear()
    t.InvokeCommand("SaveScene")
    check(any("SaveSceneFile" in e for e in errors.errors),
          "no file: the error does not name SaveSceneFile: %r" % errors.errors)
    # A folder that does not exist:
    errors.clear()
    save(t, os.path.join(tftest.OUTPUT_DIR, "no_such_folder", "x.json"))
    check(any("SaveSceneFile" in e and "no_such_folder" in e for e in errors.errors),
          "missing folder: the error does not name SaveSceneFile and the path: %r" % errors.errors)
    # An invalid property: nothing written, the existing file is left as it was.
    before = open(saved).read()
    t.CoreCirculation = 0.0
    errors.clear()
    save(t, saved)
    check(any("core.circulation" in e and "CoreCirculation" in e for e in errors.errors),
          "invalid scene: the error does not name core.circulation / Circulation: %r" % errors.errors)
    check(open(saved).read() == before, "invalid scene: the existing file was changed")
    t.CoreCirculation = 15000.0
    t.UpdatePipelineInformation()
    # Setting the file name does not modify the source.
    t.UpdatePipeline(t.TimestepValues[FRAME])
    algorithm = t.GetClientSideObject()
    mtime = algorithm.GetMTime()
    t.SaveSceneFile = os.path.join(tftest.OUTPUT_DIR, "elsewhere.json")
    check(algorithm.GetMTime() == mtime, "setting SaveSceneFile modified the source")
    Delete(u)
    Delete(t)


def scene_into_properties(scene_path):
    sys.path.insert(0, os.path.join(tftest.SOURCE_DIR, "Data", "examples"))
    import twisterforge_scene as tfs
    label = os.path.basename(scene_path) + " into the properties"
    a = Tornado(SceneFile=scene_path)
    # pvpython's Tornado() connects the active source to its Terrain input: none here, so that
    # a heightfield scene reads its terrain.file, as the scene file's Tornado does.
    SetActiveSource(None)
    b = tfs.apply_scene(Tornado(), scene_path)
    errors = tftest.ErrorCapture(b)
    check(os.path.abspath(b.SceneFile) == os.path.abspath(scene_path),
          "%s: Scene File is %r, not the scene loaded" % (label, b.SceneFile))
    same(frame_data(b, FRAME), frame_data(a, FRAME), label)
    saved_a = os.path.join(tftest.OUTPUT_DIR, "from_file_" + os.path.basename(scene_path))
    saved_b = os.path.join(tftest.OUTPUT_DIR, "from_properties_" + os.path.basename(scene_path))
    save(a, saved_a)
    save(b, saved_b)
    doc_a, doc_b = tftest.load_scene(saved_a), tftest.load_scene(saved_b)
    for doc in (doc_a, doc_b):
        doc.pop("name", None)
        doc.pop("description", None)
    check(doc_a == doc_b, "%s: saves other keys than the scene file" % label)
    check(not errors.errors, "%s: errors:\n%s" % (label, errors.text()))
    Delete(b)
    Delete(a)


def parsed_scene_into_properties():
    """apply_scene on a parsed scene (a dict): the properties and the frame of the file's."""
    sys.path.insert(0, os.path.join(tftest.SOURCE_DIR, "Data", "examples"))
    import twisterforge_scene as tfs
    path = os.path.join(tftest.SOURCE_DIR, "Data", "scenes", "curved_dynamic.json")
    SetActiveSource(None)
    a = Tornado(SceneFile=path)
    b = tfs.apply_scene(Tornado(CoreCirculation=1234.0), tftest.load_scene(path))
    errors = tftest.ErrorCapture(b)
    check(b.SceneFile in ("", None), "a parsed scene: Scene File left set to %r" % b.SceneFile)
    check(b.CoreCirculation == a.CoreCirculation,
          "a parsed scene: circulation %r, the file's %r" % (b.CoreCirculation, a.CoreCirculation))
    same(frame_data(b, FRAME), frame_data(a, FRAME), "a parsed scene into the properties")
    check(not errors.errors, "a parsed scene: errors:\n%s" % errors.text())
    try:
        tfs.apply_scene(b, {"core": {"no_such_key": 1}})
        check(False, "a scene with an unknown key was applied without an error")
    except ValueError:
        pass
    Delete(b)
    Delete(a)


round_trip(tftest.DEFAULT_SCENE)
parsed_scene_into_properties()
# Every shipped scene goes into the properties (the key -> property mapping read from the
# Tornado's generated properties) and gives the same frame and the same saved scene.
for path in sorted(glob.glob(os.path.join(tftest.SOURCE_DIR, "Data", "scenes", "*.json"))):
    scene_into_properties(path)
round_trip(os.path.join(tftest.SOURCE_DIR, "Data", "scenes", "expanding_funnel.json"))
properties_round_trip()
tftest.finish()
