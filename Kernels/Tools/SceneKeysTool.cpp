// twisterforge-keys: the engine's table of scene keys (Scene/SceneKeys.h) as the other layers
// need it. VTK-free; run at build time by Plugin/CMakeLists.txt.
//   twisterforge-keys xml TEMPLATE OUT   the plug-in's XML: TEMPLATE with its markers filled
//   twisterforge-keys json               the table as JSON (the consistency tests read it)
//   twisterforge-keys markdown           the key tables of Documentation/scene-file.md
// Markers of the XML template:
//   <!-- @SCENE_PROPERTIES@ -->   one property for every key that has one, but the lists
//                                 (core.points, funnel.keyframes), written by hand with
//   @PROPERTY(key)@ @LABEL(key)@ @DEFAULT(key)@ @COUNT(key)@ @HELP(key)@
//   @PANEL_LABEL(key)@ (the label with its unit, for a group's header: "Core Points (m)")
//   <!-- @SCENE_GROUP(section)@ --> the section's properties, for its PropertyGroup.
#include "Scene/SceneKeys.h"

#include <climits>
#include <cmath>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>
#include <string>

namespace {

using tf::KeyType;
using tf::SceneKey;

std::string escape(const std::string &text) {
  std::string out;
  for (char c : text) {
    switch (c) {
    case '&': out += "&amp;"; break;
    case '<': out += "&lt;"; break;
    case '>': out += "&gt;"; break;
    case '"': out += "&quot;"; break;
    default: out += c;
    }
  }
  return out;
}

std::string number(double v) { return tf::formatNumber(v); }

/// "Core Circulation": pvpython names a property by its label without the spaces, so the
/// label is the property's words; the Properties panel shows the unit after it (unitHint).
std::string label(const SceneKey &k) { return k.label(); }

/// The documentation of a key's property: its unit first ("In m²/s."; the panel shows this
/// text as the property's tooltip, and the unit after the label), its help, its key, its range (the hard limits, which validation keeps; the slider
/// spans the realistic part of it) or choices.
std::string documentation(const SceneKey &k) {
  std::string text = k.type == KeyType::Keyframes ? std::string("In s (time) and m (z, r). ")
                     : k.unit[0]                  ? std::string("In ") + k.unit + ". "
                                                  : std::string();
  text += std::string(k.help) + " Scene key: " + k.path + ".";
  if (k.type == KeyType::Number || k.type == KeyType::Integer || k.type == KeyType::Vector3) {
    if (std::isfinite(k.range.lo) || std::isfinite(k.range.hi))
      text += " Allowed: " + k.range.text() + (k.type == KeyType::Vector3 ? " each" : "") + ".";
    else
      text += " Allowed: any finite value.";
    if (k.slider.given())
      text += " Slider: " + number(k.slider.lo) + " to " + number(k.slider.hi) + ".";
  }
  return text;
}

/// The unit the Properties panel appends to the property's label, "Core Circulation (m²/s)"
/// (Plugin/Behaviors/pqTwisterForgePanelUnits: the XML label itself cannot carry it, pvpython
/// names the property by it), as a hint element; "" for a key without a unit.
std::string unitHint(const SceneKey &k) {
  if (!k.unit[0])
    return "";
  return std::string("<PanelLabelUnit text=\"") + escape(k.unit) + "\" />";
}

/// The property's Hints: the unit of its label (unitHint) and its visibility decorator
/// (SceneKey::shownWhen); "" when it has neither.
std::string decoratorHints(const SceneKey &k, bool withUnit = true) {
  std::string elements;
  if (withUnit && !unitHint(k).empty())
    elements += "          " + unitHint(k) + "\n";
  const tf::KeyShownWhen shown = k.shownWhen();
  const SceneKey *gate = shown.key ? tf::findSceneKey(shown.key) : nullptr;
  if (gate && gate->property) {
    std::string values;
    for (std::int64_t v : shown.values)
      values += (values.empty() ? "" : " ") + std::to_string(v);
    elements += std::string("          <PropertyWidgetDecorator type=\"GenericDecorator\" "
                            "mode=\"visibility\" property=\"") +
                gate->property + "\" " + (shown.values.size() == 1 ? "value" : "values") + "=\"" +
                values + "\"" + (shown.unless ? " inverse=\"1\"" : "") + " />\n";
  }
  if (elements.empty())
    return "";
  return "        <Hints>\n" + elements + "        </Hints>\n";
}

/// Default values of the list keys, as the property's flat element list.
std::string listDefault(const SceneKey &k, std::size_t &count) {
  const tf::Scene defaults = tf::defaultScene();
  std::ostringstream out;
  count = 0;
  const auto put = [&](double v) {
    out << (count++ ? " " : "") << number(v);
  };
  if (k.type == KeyType::Points)
    for (const tf::Vec3 &p : defaults.core.points) {
      put(p.x);
      put(p.y);
      put(p.z);
    }
  else
    for (const tf::ProfileKeyframe &f : defaults.funnel.keyframes)
      for (const tf::Vec2 &zr : f.profile) {
        put(f.time);
        put(zr.x);
        put(zr.y);
      }
  return out.str();
}

/// The range domain of a number, integer or vector property (finite bounds only; an integer
/// property's bounds within int, ParaView's IntVectorProperty).
std::string rangeDomain(const SceneKey &k, const char *domain, int components) {
  const bool integer = k.type == KeyType::Integer;
  auto bound = [&](double b) -> std::string {
    if (integer)
      return std::to_string(static_cast<long long>(std::min(std::max(b, double(INT_MIN)), double(INT_MAX))));
    return number(b);
  };
  auto repeat = [&](double b) {
    std::string s;
    for (int c = 0; c < components; ++c)
      s += (c ? " " : "") + bound(b);
    return s;
  };
  // The slider's realistic range when the key gives one (a soft range: the panel lets any
  // value be typed, validation keeps the key's range), else the key's range.
  const bool slider = k.slider.given() && components == 1;
  const double lo = slider ? k.slider.lo : k.range.lo, hi = slider ? k.slider.hi : k.range.hi;
  std::string attrs;
  if (std::isfinite(lo))
    attrs += " min=\"" + repeat(lo) + "\"";
  if (std::isfinite(hi))
    attrs += " max=\"" + repeat(hi) + "\"";
  if (attrs.empty())
    return "";
  return std::string("        <") + domain + " name=\"range\"" + attrs + " />\n";
}

std::string property(const SceneKey &k) {
  const tf::KeyValue v = k.defaultValue();
  const std::string advanced = k.advanced ? " panel_visibility=\"advanced\"" : "";
  const std::string head = " name=\"" + std::string(k.property) + "\" label=\"" +
                           escape(label(k)) + "\"";
  const std::string doc = decoratorHints(k) +
      "        <Documentation>" + escape(documentation(k)) + "</Documentation>\n";
  std::ostringstream x;
  switch (k.type) {
  case KeyType::Number:
    x << "      <DoubleVectorProperty" << head << " command=\"SetSceneNumber\" initial_string=\""
      << k.path << "\" number_of_elements=\"1\" default_values=\"" << number(v.number) << "\""
      << advanced << ">\n"
      << rangeDomain(k, "DoubleRangeDomain", 1) << doc << "      </DoubleVectorProperty>\n";
    break;
  case KeyType::Integer:
    x << "      <IntVectorProperty" << head << " command=\"SetSceneInteger\" initial_string=\""
      << k.path << "\" number_of_elements=\"1\" default_values=\"" << v.integer << "\""
      << advanced << ">\n"
      << rangeDomain(k, "IntRangeDomain", 1) << doc << "      </IntVectorProperty>\n";
    break;
  case KeyType::Boolean:
    x << "      <IntVectorProperty" << head << " command=\"SetSceneInteger\" initial_string=\""
      << k.path << "\" number_of_elements=\"1\" default_values=\"" << v.integer << "\""
      << advanced << ">\n        <BooleanDomain name=\"bool\" />\n"
      << doc << "      </IntVectorProperty>\n";
    break;
  case KeyType::Choice:
    x << "      <IntVectorProperty" << head << " command=\"SetSceneInteger\" initial_string=\""
      << k.path << "\" number_of_elements=\"1\" default_values=\"" << v.integer << "\""
      << advanced << ">\n        <EnumerationDomain name=\"enum\">\n";
    for (std::size_t i = 0; i < k.choices.size(); ++i)
      x << "          <Entry value=\"" << i << "\" text=\"" << k.choices[i] << "\" />\n";
    x << "        </EnumerationDomain>\n" << doc << "      </IntVectorProperty>\n";
    break;
  case KeyType::String: {
    const bool file = k.isPath();
    x << "      <StringVectorProperty" << head << " command=\"SetSceneString\" initial_string=\""
      << k.path << "\" number_of_elements=\"1\" default_values=\"" << escape(v.text) << "\""
      << advanced << ">\n";
    if (file)
      x << "        <FileListDomain name=\"files\" />\n";
    x << doc << "      </StringVectorProperty>\n";
    break;
  }
  case KeyType::Vector3:
    x << "      <DoubleVectorProperty" << head << " command=\"SetSceneVector\" initial_string=\""
      << k.path << "\" number_of_elements=\"3\" default_values=\"" << number(v.vector.x) << " "
      << number(v.vector.y) << " " << number(v.vector.z) << "\"" << advanced << ">\n"
      << rangeDomain(k, "DoubleRangeDomain", 3) << doc << "      </DoubleVectorProperty>\n";
    if (k.applies == tf::KeyApplies::Present)
      x << "      <IntVectorProperty name=\"" << k.property << "Given\" label=\""
        << escape(k.label()) << " Given\" command=\"SetSceneKeyGiven\" initial_string=\""
        << k.path << "\" number_of_elements=\"1\" default_values=\"" << (v.present ? 1 : 0)
        << "\"" << advanced << ">\n        <BooleanDomain name=\"bool\" />\n"
        << decoratorHints(k, false) << "        <Documentation>Whether " << k.path << " is given (off: "
        << escape("the default, see " + std::string(k.property)) << ").</Documentation>\n"
        << "      </IntVectorProperty>\n";
    break;
  case KeyType::Points:
  case KeyType::Keyframes: break;
  }
  return x.str();
}

bool isList(const SceneKey &k) { return k.type == KeyType::Points || k.type == KeyType::Keyframes; }

int fail(const std::string &message) {
  std::cerr << "twisterforge-keys: " << message << "\n";
  return 1;
}

int writeXml(const std::string &templatePath, const std::string &outPath) {
  std::ifstream in(templatePath);
  if (!in)
    return fail("cannot read " + templatePath);
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();

  std::string properties;
  for (const SceneKey &k : tf::sceneKeys())
    if (k.property && !isList(k))
      properties += property(k);
  const std::string marker = "      <!-- @SCENE_PROPERTIES@ -->\n";
  const std::size_t at = text.find(marker);
  if (at == std::string::npos)
    return fail(templatePath + " has no @SCENE_PROPERTIES@ marker");
  text.replace(at, marker.size(), properties);

  // @SCENE_GROUP(section)@ and @X(key)@ placeholders.
  std::string out;
  const std::regex placeholder(R"((<!-- )?@([A-Z_]+)\(([a-z_.]*)\)@( -->)?)");
  std::sregex_iterator it(text.begin(), text.end(), placeholder), end;
  std::size_t last = 0;
  for (; it != end; ++it) {
    const std::smatch &m = *it;
    out.append(text, last, std::size_t(m.position()) - last);
    last = std::size_t(m.position() + m.length());
    const std::string what = m[2], arg = m[3];
    if (what == "SCENE_GROUP") {
      std::string group;
      // (Not core.points: its property is the template's Core Points group, the spline
      // widget; a property in two groups takes the last one's widget.)
      for (const SceneKey &k : tf::sceneKeys())
        if (k.property && k.section() == arg && k.type != KeyType::Points) {
          group += std::string(group.empty() ? "" : "\n        ") + "<Property name=\"" +
                   k.property + "\" />";
          if (k.applies == tf::KeyApplies::Present)
            group += std::string("\n        <Property name=\"") + k.property + "Given\" />";
        }
      out += group;
      continue;
    }
    const SceneKey *k = tf::findSceneKey(arg);
    if (!k || !k->property)
      return fail("unknown key \"" + arg + "\" in " + m.str());
    std::size_t count = 0;
    if (what == "PROPERTY")
      out += k->property;
    else if (what == "LABEL")
      out += escape(label(*k));
    else if (what == "PANEL_LABEL")
      out += escape(label(*k) + (k->unit[0] ? std::string(" (") + k->unit + ")" : ""));
    else if (what == "HELP")
      out += escape(documentation(*k));
    else if (what == "DEFAULT")
      out += listDefault(*k, count);
    else if (what == "COUNT") {
      listDefault(*k, count);
      out += std::to_string(count);
    } else
      return fail("unknown placeholder " + m.str());
  }
  out.append(text, last, std::string::npos);
  std::ofstream file(outPath);
  file << out;
  if (!file)
    return fail("cannot write " + outPath);
  return 0;
}

std::string markdownValue(const SceneKey &k) {
  const tf::KeyValue v = k.defaultValue();
  if (k.applies == tf::KeyApplies::Present && !v.present)
    return "not given";
  return k.format(v);
}

int writeMarkdown() {
  std::cout << "<!-- Generated by `twisterforge-keys markdown` from Kernels/Scene/SceneKeys.cpp: "
               "do not edit by hand (scripts/update-scene-keys.sh) -->\n";
  std::string section = "(none)";
  for (const SceneKey &k : tf::sceneKeys()) {
    if (k.section() != section) {
      section = k.section();
      std::cout << "\n#### " << (section.empty() ? "top level" : "\"" + section + "\"") << "\n\n"
                << "| key | type | default | allowed | unit | property | what |\n"
                << "|---|---|---|---|---|---|---|\n";
    }
    const char *types[] = {"number", "integer", "boolean", "string", "choice", "[x, y, z]",
                           "list of [x, y, z]", "list of keyframes"};
    std::string allowed;
    if (k.type == KeyType::Choice) {
      for (const char *c : k.choices)
        allowed += std::string(allowed.empty() ? "" : ", ") + "`\"" + c + "\"`";
    } else if (k.type == KeyType::Number || k.type == KeyType::Integer ||
               k.type == KeyType::Vector3) {
      allowed = std::isfinite(k.range.lo) || std::isfinite(k.range.hi) ? k.range.text()
                                                                        : "finite";
    } else if (k.type == KeyType::Keyframes) {
      allowed = "r in " + k.range.text();
    }
    std::string when;
    switch (k.applies) {
    case tf::KeyApplies::PlaneTerrain: when = " (plane terrain only)"; break;
    case tf::KeyApplies::HeightfieldTerrain: when = " (heightfield terrain only)"; break;
    case tf::KeyApplies::SeaTerrain: when = " (sea terrain only)"; break;
    case tf::KeyApplies::SolidsFile: when = " (solids.source \"file\")"; break;
    case tf::KeyApplies::Present: when = " (optional)"; break;
    case tf::KeyApplies::Always: break;
    }
    std::cout << "| `" << k.path << "` | " << types[int(k.type)] << " | "
              << (isList(k) ? "see below" : "`" + markdownValue(k) + "`") << " | " << allowed
              << " | " << k.unit << " | " << (k.property ? std::string("`") + k.property + "`" : "—")
              << " | " << k.help << when << " |\n";
  }
  return 0;
}

} // namespace

int main(int argc, char **argv) {
  const std::string usage = "usage: twisterforge-keys xml TEMPLATE OUT | json | markdown";
  if (argc >= 2 && std::string(argv[1]) == "--help") {
    std::cout << usage << "\n";
    return 0;
  }
  if (argc == 4 && std::string(argv[1]) == "xml")
    return writeXml(argv[2], argv[3]);
  if (argc == 2 && std::string(argv[1]) == "json") {
    std::cout << tf::sceneKeysJson();
    return 0;
  }
  if (argc == 2 && std::string(argv[1]) == "markdown")
    return writeMarkdown();
  std::cerr << usage << "\n";
  return 2;
}
