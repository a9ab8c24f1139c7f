"""The plug-in's help is complete: in the plug-in's XML every proxy has a
Documentation with short_help, long_help and a body, and every property (information-only
ones aside) has a non-empty Documentation; every property of the Tornado is in a property
group, and a property whose help names a scene key ("core.circulation: ...") names one the
scene-file reference documents.

The calm panel and scene files, in the XML: each scene key's property is advanced exactly when
the key table says so, a key shown only sometimes (the table's shown_when) has its visibility
decorator on the gating key's property, every decorator names a property of its proxy, the
keyframe table's columns are labelled time, z, r, and the Tornado opens scene files (a reader
factory for .json, Scene File as its file name, the initialization helper that loads it)."""
import os
import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tftest  # noqa: E402
from tftest import check  # noqa: E402

# The plug-in's XML as built (generated from Plugin/TwisterForge.xml.in and the key table).
XML = os.environ.get("TWISTERFORGE_XML",
                     os.path.join(tftest.BUILD_DIR, "Plugin", "TwisterForge.xml"))
root = ET.parse(XML).getroot()
reference = open(os.path.join(tftest.SOURCE_DIR, "Documentation", "scene-file.md")).read()
PROPERTY_TAGS = ("IntVectorProperty", "DoubleVectorProperty", "StringVectorProperty",
                 "InputProperty", "Property")
proxies = root.findall("./ProxyGroup/SourceProxy")
check(len(proxies) >= 2, "expected the Tornado and Tornado Velocity proxies")
for proxy in proxies:
    name = proxy.get("name")
    doc = proxy.find("Documentation")
    check(doc is not None and doc.get("short_help") and doc.get("long_help")
          and (doc.text or "").strip(), "%s: incomplete proxy Documentation" % name)
    grouped = {p.get("name") for g in proxy.findall("PropertyGroup") for p in g.findall("Property")}
    # One group a property: in two, the panel shows it with the last one's widget (Core
    # Points would lose its spline widget to the Core group's plain table).
    listed = [p.get("name") for g in proxy.findall("PropertyGroup") for p in g.findall("Property")]
    check(len(listed) == len(grouped), "%s: in more than one property group: %s"
          % (name, sorted({n for n in listed if listed.count(n) > 1})))
    for element in proxy:
        if element.tag not in PROPERTY_TAGS or element.get("information_only") == "1":
            continue
        pname = element.get("name")
        pdoc = element.find("Documentation")
        text = " ".join((pdoc.text or "").split()) if pdoc is not None else ""
        check(len(text) > 20, "%s.%s: no help text" % (name, pname))
        if name == "Tornado":
            check(pname in grouped, "Tornado.%s: in no property group" % pname)
        key = re.match(r"((time|core|funnel|particles|terrain)\.[a-z_]+)", text)
        if key:
            check("`%s`" % key.group(1) in reference,
                  "%s.%s: its help names %s, which scene-file.md does not document"
                  % (name, pname, key.group(1)))

# The calm panel and scene files.
KEYS = os.environ.get("TWISTERFORGE_KEYS",
                      os.path.join(tftest.BUILD_DIR, "bin", "twisterforge-keys"))
table = json.loads(subprocess.run([KEYS, "json"], check=True, capture_output=True,
                                  text=True).stdout)["keys"]
tornado = [p for p in proxies if p.get("name") == "Tornado"][0]
elements = {e.get("name"): e for e in tornado if e.tag in PROPERTY_TAGS}
by_key = {k["key"]: k for k in table}
for k in table:
    if k["property"] is None or k["property"] not in elements:
        continue
    e = elements[k["property"]]
    advanced = e.get("panel_visibility") == "advanced"
    check(advanced == k["advanced"], "Tornado.%s: advanced %s, the key table says %s"
          % (k["property"], advanced, k["advanced"]))
    decorators = [(d.get("type"), d.get("mode"), d.get("property"),
                   (d.get("value") or d.get("values") or "").split(), d.get("inverse") == "1")
                  for d in e.findall("./Hints/PropertyWidgetDecorator")]
    shown = k.get("shown_when")
    want = [] if not shown else [("GenericDecorator", "visibility",
                                  by_key[shown["key"]]["property"],
                                  [str(v) for v in shown["values"]], shown["unless"])]
    check(decorators == want, "Tornado.%s (%s): decorators %r, expected %r"
          % (k["property"], k["key"], decorators, want))
for gate in ("terrain.type", "debris.count", "solids.source"):
    check(any(k.get("shown_when", {}).get("key") == gate for k in table),
          "no key is shown depending on %s" % gate)
for proxy in proxies:
    names = {e.get("name") for e in proxy if e.tag in PROPERTY_TAGS}
    for d in proxy.iter("PropertyWidgetDecorator"):
        if d.get("property"):
            check(d.get("property") in names, "%s: a decorator names %s, no property of it"
                  % (proxy.get("name"), d.get("property")))
labels = {c.get("component"): c.get("label") for c in
          elements["FunnelKeyframes"].findall("./Hints/ShowComponentLabels/ComponentLabel")}
check(labels == {"0": "time (s)", "1": "z (m)", "2": "r (m)"},
      "FunnelKeyframes: column labels %r" % labels)
# File > Open: the TornadoScene proxy, a Tornado (inherited properties) with the reader
# factory; the Tornado itself has none (ParaView leaves a proxy with one out of Sources).
check(tornado.find("./Hints/ReaderFactory") is None,
      "Tornado: a reader factory hint takes it out of the Sources menu")
scene_readers = [p for p in proxies if p.get("name") == "TornadoScene"]
check(len(scene_readers) == 1, "no TornadoScene proxy (File > Open on a scene .json)")
scene_reader = scene_readers[0] if scene_readers else tornado
check(scene_reader.get("base_proxyname") == "Tornado" and scene_reader.get("class") == tornado.get("class"),
      "TornadoScene: not a Tornado (base_proxyname, class)")
reader = scene_reader.find("./Hints/ReaderFactory")
check(reader is not None and "json" in (reader.get("extensions") or "").split(),
      "TornadoScene: no reader factory for .json")
default_file = scene_reader.find("./Hints/DefaultFileNameProperty")
check(default_file is not None and default_file.get("name") == "SceneFile",
      "TornadoScene: the file name of File > Open is not Scene File")
check(scene_reader.find("./Hints/InitializationHelper") is not None,
      "TornadoScene: no initialization helper to load the scene file into the properties")
helper = tornado.find("./Hints/InitializationHelper")
check(helper is not None and helper.get("class") == "vtkSMTornadoSceneHelper",
      "Tornado: no initialization helper to load the scene file into the properties")
tftest.finish()
