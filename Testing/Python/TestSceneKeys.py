"""The Tornado source's properties, the plug-in's XML and the scene-file reference follow the
engine's table of scene keys (Kernels/Scene/SceneKeys.cpp), as twisterforge-keys reports it:

1. every key but `version` has its property on the Tornado, and every property of the Tornado
   is a key's or one of the few that are not scene keys (the file names, the preset, inputs);
2. each property's default, range domain, choices and help are the key's;
3. the menu's Tornado (default properties) is Data/scenes/default.json, value for value (the
   scene in effect is in the Core's field data "Scene");
4. Documentation/scene-file.md holds the table as twisterforge-keys writes it now.
"""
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
# replaces the keyframes, the inputs, the frame times; and the list form of core.wind (its
# keyframes table beside the CoreWind vector).
NOT_KEYS = {"SceneFile", "SaveSceneFile", "SaveScene", "FunnelProfilePreset",
            "FunnelPresetHeight", "FunnelPresetBaseRadius", "Terrain", "Solids", "DebrisSeeds",
            "TimestepValues", "CoreWindKeyframes"}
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
        r = k["range"]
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
    check(sm(name).GetXMLLabel() == k["label"],
          "%s: label %r, the key's is %r" % (label, sm(name).GetXMLLabel(), k["label"]))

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
