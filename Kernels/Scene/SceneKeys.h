// TwisterForge engine: one descriptor per scene key (Documentation/developing.md, "Adding a
// scene key").
//
// Each key of the scene file ("core.circulation") is declared once, in the table of
// SceneKeys.cpp: its path, type, allowed range or choices, unit, one-line help, its ParaView
// property (name, label, panel) and where it lives in tf::Scene. Its default is the
// initializer of that member (Core/CoreSettings.h, ...), read through the descriptor.
// The table drives
//   - the scene reader (which keys a section allows, their types), the validator (every
//     range and choice) and the writer (Scene/Scene.cpp);
//   - the ParaView properties: the plug-in's XML is generated from it at build time
//     (Tools/SceneKeysTool.cpp), and vtkTornadoSource sets a key through its path;
//   - the key tables of Documentation/scene-file.md (checked by a test).
// Rules that tie several keys together (frame_interval a multiple of dt, the core's
// stability, the house's planks) stay in Scene.cpp's validateScene().
#pragma once

#include "Format.h"
#include "Scene/Scene.h"

#include <cstdint>
#include <string>
#include <vector>

namespace tf {

enum class KeyType {
  Number,   ///< a double
  Integer,  ///< an integer (int or uint64 in the Scene)
  Boolean,  ///< true / false
  String,   ///< text (a file path: relative to the scene file's folder)
  Choice,   ///< one of `choices`, stored as the enum whose values are 0, 1, ... in that order
  Vector3,  ///< [x, y, z], each component in `range`
  Points,   ///< core.points: a list of [x, y, z]
  Keyframes ///< funnel.keyframes: a list of {time, profile: [[z, r], ...]}
};

/// An interval of reals (integers for KeyType::Integer), open or closed at each end,
/// optionally without 0.
struct KeyRange {
  double lo = -1e300, hi = 1e300;
  bool loOpen = false, hiOpen = false;
  bool nonzero = false;
  bool integer = false; ///< whole numbers only: the bounds are written as integers

  bool contains(double v) const {
    return (loOpen ? v > lo : v >= lo) && (hiOpen ? v < hi : v <= hi) && !(nonzero && v == 0.0);
  }
  /// "[-1e8, 1e8], not 0", "(0, 1]", "[1, 1000000]".
  std::string text() const;
};

/// When a key belongs to its section (it is read, written and validated only then).
enum class KeyApplies {
  Always,
  PlaneTerrain,       ///< terrain.type "plane"
  HeightfieldTerrain, ///< terrain.type "heightfield"
  SolidsFile,         ///< solids.source "file"
  Present,            ///< only when given (debris.emit_center: absent = under the core)
  SeaTerrain          ///< terrain.type "sea"
};

/// The Properties panel's slider of a one-value Number or Integer key: where realistic values
/// lie. A value outside it can still be typed; validation keeps the key's `range`. Not given
/// (lo > hi): the slider spans `range`.
struct KeySlider {
  double lo = 1.0, hi = 0.0;
  bool given() const { return lo <= hi; }
};

/// When the Properties panel shows a key's property (the plug-in's XML gets a visibility
/// decorator from it): always (`key` null), or while the choice or integer `key` has one of
/// `values` (`unless`: has none of them).
struct KeyShownWhen {
  const char *key = nullptr;
  std::vector<std::int64_t> values;
  bool unless = false;
};

/// A key's value, for the generic accessors (Choice: the index into `choices`).
struct KeyValue {
  double number = 0.0;
  std::int64_t integer = 0; ///< Integer, Boolean (0/1), Choice (index)
  std::string text;         ///< String
  Vec3 vector{0.0};         ///< Vector3
  bool present = true;      ///< KeyApplies::Present: whether the key is given
};

struct SceneKey {
  const char *path;     ///< "core.circulation"
  KeyType type;
  /// ParaView property, "CoreCirculation" (nullptr: none, version). Its label is the same
  /// words spaced, "Core Circulation": pvpython names a property by its label (the panel
  /// shows the unit after it, "Core Circulation (m²/s)", from `unit`).
  const char *property;
  const char *unit;     ///< SI unit, "m²/s" ("" for none)
  const char *help;     ///< one line
  KeyRange range;       ///< Number, Integer, Vector3 (each component)
  std::vector<const char *> choices; ///< Choice
  KeyApplies applies = KeyApplies::Always;
  bool advanced = false; ///< the property is on the panel's advanced view
  KeyValue (*get)(const Scene &) = nullptr;
  void (*set)(Scene &, const KeyValue &) = nullptr;
  KeySlider slider{};    ///< the panel's slider (Number, Integer)

  /// "core" of "core.circulation"; "" for a top-level key.
  std::string section() const;
  /// The property's label: "Core Circulation" for "CoreCirculation".
  std::string label() const;
  /// "circulation" of "core.circulation".
  std::string name() const;
  /// The default: the value of a default-constructed tf::Scene.
  KeyValue defaultValue() const;
  /// Whether the key is a file path (read relative to the scene file's folder; a file chooser
  /// in ParaView).
  bool isPath() const;
  /// Whether the key belongs to `scene` (KeyApplies).
  bool appliesTo(const Scene &scene) const;
  /// When the panel shows its property: where it applies (KeyApplies: the plane's keys with
  /// a plane terrain, ...), and the debris keys while debris.count > 0, the solids keys while
  /// solids.source is not "none" (the house's while it is "house").
  KeyShownWhen shownWhen() const;
  /// The value as the messages and the documentation write it: 0.001, "local", (8, 3, 0).
  std::string format(const KeyValue &value) const;
};

/// Every key, in the order of the scene file (sections in order; within one, the keys').
const std::vector<SceneKey> &sceneKeys();
/// The descriptor of `path` ("core.circulation"), or nullptr.
const SceneKey *findSceneKey(const std::string &path);
/// The descriptor of the key that `errorKey` is about: "core.points[3]" and
/// "funnel.keyframes[1].profile[0].z" belong to core.points and funnel.keyframes.
const SceneKey *sceneKeyOfError(const std::string &errorKey);

/// The sections of the scene file, in order ("time", "core", ...).
const std::vector<std::string> &sceneSections();

/// The key table as JSON (the consistency test and the XML generator read it).
std::string sceneKeysJson();

} // namespace tf
