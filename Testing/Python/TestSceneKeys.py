"""The Tornado source's properties, the plug-in's XML and the scene-file reference follow the
engine's table of scene keys (Kernels/Scene/SceneKeys.cpp), as twisterforge-keys reports it:

1. every key but `version` has its property on the Tornado, and every property of the Tornado
   is a key's or one of the few that are not scene keys (the file names, the preset, inputs);
2. each property's default, range domain (the key's slider where it has one, else its range),
   choices and help are the key's; the help starts with the unit ("In m²/s.");
   a slider holds the default and every shipped scene's value, lies within the key's range
   (validation keeps the hard limits) and is no wider than 1000 × the largest value in use;
5. the calm panel: the properties a first user needs (core points, circulation, profile preset
   and keyframes, particles per step, frames; the scene file and Save Scene) are on the default
   view, every other is advanced; a key that only applies sometimes is hidden otherwise by a
   visibility decorator (the plane's keys with a plane terrain, the height field's with a
   height field, the debris settings while Debris Count > 0, the solids settings unless Solids
   Source is none, the house's with a house, Solids File with a file); the keyframe table's
   columns are labelled time, z, r;
3. the menu's Tornado (default properties) is Data/scenes/default.json, value for value (the
   scene in effect is in the Core's field data "Scene");
4. Documentation/scene-file.md holds the table as twisterforge-keys writes it now.
"""
import glob
import json
import math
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
table = json.loads(subprocess.run([KEYS, "json"], check=True, capture_output=True,
                                  text=True).stdout)
keys = table["keys"]

# Properties that are no scene key: where the scene comes from and goes to, the preset that
# replaces the keyframes, the inputs, the frame times, the responsive editing's controls and
# state (ParticleState); and the list form of core.wind (its keyframes table beside the
# CoreWind vector).
NOT_KEYS = {"SceneFile", "SceneFileJson", "SaveSceneFile", "SaveScene", "FunnelProfilePreset",
            "FunnelPresetHeight", "FunnelPresetBaseRadius", "Terrain", "Solids", "DebrisSeeds",
            "TimestepValues", "CoreWindKeyframes", "ParticleTimeBudget", "ParticleParts", "ResumeParticles",
            "ParticleState"}
INT_MAX = 2 ** 31 - 1

tftest.load_plugin(globals())
t = Tornado()  # noqa: F405
names = set(t.ListProperties())


def sm(name):
    return t.GetProperty(name).SMProperty


def elements(prop):
    return [prop.GetElement(i) for i in range(prop.GetNumberOfElements())]


def flat(value):
    if isinstance(value, list):
        return [x for v in value for x in flat(v)]
    return [value]


# 1. Keys and properties, both ways.
expected = set()
for k in keys:
    if k["property"] is None:
        check(k["key"] == "version", "%s has no property" % k["key"])
        continue
    expected.add(k["property"])
    if k["applies"] == "present":
        expected.add(k["property"] + "Given")
    check(k["property"] in names, "%s: the Tornado has no property %s" % (k["key"], k["property"]))
for name in sorted(names - expected - NOT_KEYS):
    check(False, "property %s is neither a scene key's nor a known non-key property" % name)

# 2. Defaults, ranges, choices, help.
for k in keys:
    name = k["property"]
    if name is None or name not in names:
        continue
    p = sm(name)
    label = "%s (%s)" % (name, k["key"])
    got = elements(p)
    want = flat(k["default"])
    if k["type"] == "string":
        check(got == [k["default"]], "%s: default %r, the key's is %r" % (label, got, k["default"]))
    else:
        check(len(got) == len(want) and all(float(a) == float(b) for a, b in zip(got, want)),
              "%s: default %r, the key's is %r" % (label, got, want))
    if k["type"] in ("number", "integer", "vector3"):
        domain = p.GetDomain("range")
        r = dict(k["range"])
        if "slider" in k:  # the slider's realistic range is the domain; the hard one validates
            r["lo"], r["hi"] = k["slider"]["lo"], k["slider"]["hi"]
        clip = (lambda b: max(-INT_MAX - 1, min(INT_MAX, b))) if k["type"] == "integer" else (lambda b: b)
        for i in range(len(want)):
            for side, bound in (("min", r["lo"]), ("max", r["hi"])):
                has = domain is not None and (domain.GetMinimumExists(i) if side == "min"
                                              else domain.GetMaximumExists(i))
                check(has == (bound is not None),
                      "%s: %s bound of component %d %s, the key's is %r" %
                      (label, side, i, "present" if has else "absent", bound))
                if has and bound is not None:
                    value = domain.GetMinimum(i) if side == "min" else domain.GetMaximum(i)
                    check(float(value) == float(clip(bound)),
                          "%s: %s %r, the key's is %r" % (label, side, value, clip(bound)))
    if k["type"] == "choice":
        domain = p.GetDomain("enum")
        entries = [(domain.GetEntryValue(i), domain.GetEntryText(i))
                   for i in range(domain.GetNumberOfEntries())] if domain else []
        check(entries == list(enumerate(k["choices"])),
              "%s: choices %r, the key's are %r" % (label, entries, k["choices"]))
    if k["type"] == "boolean":
        check(p.GetDomain("bool") is not None, "%s: not a check box" % label)
    doc = p.GetDocumentation()
    text = " ".join(doc.GetDescription().split()) if doc else ""
    check(k["help"] in text and k["key"] in text,
          "%s: its help does not say %r (and its key): %r" % (label, k["help"], text))
    unit = ("In s (time) and m (z, r)." if k["type"] == "keyframes"
            else "In %s." % k["unit"] if k["unit"] else None)
    check(unit is None or text.startswith(unit),
          "%s: its help does not start with its unit %r: %r" % (label, unit, text[:60]))
    if k["type"] in ("number", "integer", "vector3"):
        bounded = k["range"]["lo"] is not None or k["range"]["hi"] is not None
        hard = k["range"]["text"] if bounded else "any finite value"
        check(hard in text, "%s: its help does not give the hard range %s" % (label, hard))
    check(sm(name).GetXMLLabel() == k["label"],
          "%s: label %r, the key's is %r" % (label, sm(name).GetXMLLabel(), k["label"]))
    # The unit the Properties panel shows after the label (the PanelLabelUnit hint): the key's.
    hints = sm(name).GetHints()
    hint = hints.FindNestedElementByName("PanelLabelUnit") if hints else None
    shown_unit = hint.GetAttribute("text") if hint else ""
    if k["type"] not in ("points", "keyframes"):
        check(shown_unit == k["unit"],
              "%s: the panel's unit %r, the key's is %r" % (label, shown_unit, k["unit"]))

# 2b. Sliders: realistic, within the hard range, holding every value in use.
scene_docs = [tftest.load_scene(f) for f in
              sorted(glob.glob(os.path.join(tftest.SOURCE_DIR, "Data", "scenes", "*.json")))]


def values_in_use(k):
    section, _, name = k["key"].rpartition(".")
    used = [k["default"]]
    for doc in scene_docs:
        value = doc.get(section, {}).get(name) if section else None
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            used.append(value)
    return used


for k in keys:
    if k["type"] not in ("number", "integer") or k["property"] is None:
        continue
    label = "%s (%s)" % (k["property"], k["key"])
    domain = sm(k["property"]).GetDomain("range")
    if domain is None or not (domain.GetMinimumExists(0) and domain.GetMaximumExists(0)):
        continue
    lo, hi = float(domain.GetMinimum(0)), float(domain.GetMaximum(0))
    used = values_in_use(k)
    check(all(lo <= v <= hi for v in used), "%s: the slider [%g, %g] misses a value in use: %r"
          % (label, lo, hi, used))
    largest = max([abs(v) for v in used if v] or [1.0])
    check(hi - lo <= 1000 * largest, "%s: the slider [%g, %g] is over 1000 times the largest "
          "value in use (%g): pinned at one end" % (label, lo, hi, largest))
    r = k["range"]
    inside = ((r["lo"] is None or (lo > r["lo"] if r["lo_open"] else lo >= r["lo"]))
              and (r["hi"] is None or (hi < r["hi"] if r["hi_open"] else hi <= r["hi"])))
    check(inside, "%s: the slider [%g, %g] leaves the key's range %s" % (label, lo, hi, r["text"]))

# 5. The calm panel: advanced flags, visibility decorators, the keyframe table's columns.
VISIBLE = {"CorePoints", "CoreCirculation", "FunnelKeyframes", "FunnelProfilePreset",
           "FunnelPresetHeight", "FunnelPresetBaseRadius", "ParticlesPerStep", "TimeFrames",
           "SceneFile", "SaveSceneFile", "SaveScene"}
for name in sorted(names):
    p = sm(name)
    if p.GetInformationOnly() or name in ("Terrain", "Solids", "DebrisSeeds"):
        continue
    visibility = p.GetPanelVisibility() or "default"
    want = "default" if name in VISIBLE else "advanced"
    check(visibility == want, "%s: panel visibility %r, expected %r" % (name, visibility, want))


def decorators(name):
    hints = sm(name).GetHints()
    found = []
    for i in range(hints.GetNumberOfNestedElements() if hints else 0):
        e = hints.GetNestedElement(i)
        if e.GetName() == "PropertyWidgetDecorator":
            found.append((e.GetAttribute("type"), e.GetAttribute("mode"), e.GetAttribute("property"),
                          (e.GetAttribute("value") or e.GetAttribute("values") or "").split(),
                          e.GetAttribute("inverse") == "1"))
    return found


by_key = {k["key"]: k for k in keys}


def choice(key, text):
    return str(by_key[key]["choices"].index(text))


HOUSE = {"solids.position", "solids.house_size", "solids.plank_thickness", "solids.plank_height"}
for k in keys:
    if k["property"] is None:
        continue
    key = k["key"]
    if k["applies"] == "plane_terrain":
        want = [("TerrainType", [choice("terrain.type", "plane")], False)]
    elif k["applies"] == "heightfield_terrain":
        want = [("TerrainType", [choice("terrain.type", "heightfield")], False)]
    elif k["applies"] == "sea_terrain":
        want = [("TerrainType", [choice("terrain.type", "sea")], False)]
    elif k["applies"] == "solids_file":
        want = [("SolidsSource", [choice("solids.source", "file")], False)]
    elif key.startswith("debris.") and key != "debris.count":
        want = [("DebrisCount", ["0"], True)]
    elif key in HOUSE:
        want = [("SolidsSource", [choice("solids.source", "house")], False)]
    elif key.startswith("solids.") and key != "solids.source":
        want = [("SolidsSource", [choice("solids.source", "none")], True)]
    else:
        want = []
    props = [k["property"]] + ([k["property"] + "Given"] if k["applies"] == "present" else [])
    for name in props:
        got = [(prop, values, inverse) for kind, mode, prop, values, inverse in decorators(name)
               if kind == "GenericDecorator" and mode == "visibility"]
        check(got == want, "%s (%s): visibility decorators %r, expected %r" % (name, key, got, want))

labels = {}
hints = sm("FunnelKeyframes").GetHints()
show = hints.FindNestedElementByName("ShowComponentLabels") if hints else None
for i in range(show.GetNumberOfNestedElements() if show else 0):
    e = show.GetNestedElement(i)
    labels[int(e.GetAttribute("component"))] = e.GetAttribute("label")
check(labels == {0: "time (s)", 1: "z (m)", 2: "r (m)"}, "FunnelKeyframes: column labels %r" % labels)
check(sm("FunnelKeyframes").GetRepeatable() and
      sm("FunnelKeyframes").GetNumberOfElementsPerCommand() == 3,
      "FunnelKeyframes: not a table of 3 columns")

# 3. The menu's Tornado is Data/scenes/default.json.
t.UpdatePipeline(0.0)
core = servermanager.Fetch(t, idx=0)
scene_array = core.GetFieldData().GetAbstractArray("Scene")
check(scene_array is not None, "the Core has no Scene field data")
if scene_array is not None:
    effect = json.loads(scene_array.GetValue(0))
    default = tftest.load_scene(tftest.DEFAULT_SCENE)
    for meta in ("name", "description"):
        effect.pop(meta, None)
        default.pop(meta, None)

    def compare(a, b, path):
        if isinstance(b, dict):
            for key, value in b.items():
                check(isinstance(a, dict) and key in a, "default.json's %s%s is not in the "
                      "menu's Tornado" % (path, key))
                if isinstance(a, dict) and key in a:
                    compare(a[key], value, path + key + ".")
        elif isinstance(b, list):
            check(isinstance(a, list) and len(a) == len(b),
                  "%s: %r in the menu's Tornado, %r in default.json" % (path[:-1], a, b))
            if isinstance(a, list) and len(a) == len(b):
                for i, (x, y) in enumerate(zip(a, b)):
                    compare(x, y, "%s[%d]." % (path[:-1], i))
        else:
            same = a == b if isinstance(b, (str, bool)) else (
                isinstance(a, (int, float)) and math.isclose(a, b, rel_tol=0, abs_tol=0))
            check(same, "%s: %r in the menu's Tornado, %r in default.json" % (path[:-1], a, b))

    compare(effect, default, "")

# 4. The scene-file reference is the table's.
markdown = subprocess.run([KEYS, "markdown"], check=True, capture_output=True, text=True).stdout
doc = open(os.path.join(tftest.SOURCE_DIR, "Documentation", "scene-file.md"), encoding="utf-8").read()
begin, end = "<!-- BEGIN SCENE KEYS -->\n", "<!-- END SCENE KEYS -->"
check(begin in doc and end in doc, "scene-file.md has no generated key block")
if begin in doc and end in doc:
    block = doc[doc.index(begin) + len(begin):doc.index(end)]
    check(block == markdown, "Documentation/scene-file.md is out of date with the key table: "
          "run scripts/update-scene-keys.sh")
    for k in keys:
        check("`%s`" % k["key"] in block, "scene-file.md misses the key %s" % k["key"])

tftest.finish()
