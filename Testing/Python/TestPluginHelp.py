"""The plug-in's help is complete: in the plug-in's XML every proxy has a
Documentation with short_help, long_help and a body, and every property (information-only
ones aside) has a non-empty Documentation; every property of the Tornado is in a property
group, and a property whose help names a scene key ("core.circulation: ...") names one the
scene-file reference documents."""
import os
import re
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
tftest.finish()
