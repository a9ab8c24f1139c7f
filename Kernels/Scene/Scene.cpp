// TwisterForge engine: the scene file (Documentation/scene-file.md, version 1).
//
// Every key is described once, in the table of SceneKeys.cpp (type, range or choices,
// where it applies); this file applies that table:
//   1. messages,
//   2. the limits no single key carries (file size, counts, the memory cap),
//   3. validateScene(): every key's range or choice from the table, then the rules that tie
//      keys together (frame interval a multiple of dt, the core's stability, the planks),
//   4. the reader: JSON -> Scene, checking keys and types by the table (a Section checks the
//      keys of one object), then validateScene() on the result,
//   5. the writer: Scene -> JSON, key by key in the table's order.
// parseScene() = read (keys, types) + validateScene() (ranges), so a scene built in code (the
// ParaView properties) and a scene file go through one set of rules.
#include "Scene/Scene.h"

#include "Scene/SceneKeys.h"

#include "Core/CurveResampling.h"
#include "Error.h"
#include "Format.h"
#include "Funnel/ProfileSpline.h"
#include "Particles/ParticleDensity.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <type_traits>
#include <vector>

namespace tf {

namespace {

using Json = nlohmann::json;

// ---------------------------------------------------------------------------------------------
// 1. Messages
// ---------------------------------------------------------------------------------------------

[[noreturn]] void fail(const std::string &message, const std::string &key = "",
                       const std::string &value = "") {
  throw Error(message, key, value);
}

/// "core.circulation" with its quotes, as every message writes a key.
std::string quoted(const std::string &key) { return "\"" + key + "\""; }

std::string indexed(const std::string &key, std::size_t i) {
  return key + "[" + std::to_string(i) + "]";
}

std::string member(const std::string &path, const std::string &name) {
  return path.empty() ? name : path + "." + name;
}

/// How a JSON value is named in a type error: "string", "array of 2", "number 64.5".
std::string describe(const Json &j) {
  if (j.is_number())
    return "number " + j.dump();
  if (j.is_array())
    return "array of " + std::to_string(j.size());
  return j.type_name();
}

[[noreturn]] void typeError(const std::string &key, const std::string &expected, const Json &j) {
  fail(quoted(key) + " must be " + expected + ", got " + describe(j), key);
}

// ---------------------------------------------------------------------------------------------
// 2. Limits no single key carries
// ---------------------------------------------------------------------------------------------

/// The largest scene file read (a scene is a few kB; this leaves room for long point lists).
constexpr std::uintmax_t kMaxSceneFileBytes = 64u << 20;
/// Most core control points (each costs a 256-sample span of the arc-length table).
constexpr std::size_t kMaxCorePoints = 100000;
/// Fewest segments of a closed core (core.segments' own range is for an open one).
constexpr int kMinSegmentsClosed = 3;
/// Largest a / l allowed: the segments must stay several core radii long (l >> a).
constexpr double kMaxRadiusPerSegment = 0.25;
/// Most core substeps in one output frame (frame_interval / dt): keeps the substep counters in
/// range and a frame's work bounded.
constexpr double kMaxSubstepsPerFrame = 1e6;
/// ParticleId = step · per_step + i must stay exact in a double (ParaView shows ids as doubles).
constexpr double kMaxParticleId = 9007199254740992.0; // 2^53
/// The memory cap of the particles (Documentation/reliability.md): particles.max times the bytes
/// a particle costs — its simulation state (ParticleSystem reserves 48 bytes a particle to the
/// cap) plus the per-frame output arrays a full cap produces in the VTK layer (position,
/// Velocity, Speed, StreamFunction, ParticleId, Age, RadialDistance, ArcLength and the vertex
/// cell: 128 bytes) — must not exceed 8 GiB. TornadoSimulation also checks it against the
/// machine's physical memory.
constexpr double kParticleStateBytes = 48.0; // ParticleSystem::stateBytesPerParticle()
/// With a heightfield terrain: 40 bytes without the hint, plus 24 of positions before the step.
constexpr double kParticleStateBytesHeightfield = 64.0;
constexpr double kParticleOutputBytes = 128.0;
/// With a fire (theory.md §4.7): θ₀ and F₀ of state (ParticleSystem::fireStateBytesPerParticle),
/// Temperature and Flame of output.
constexpr double kFireStateBytes = 8.0;
constexpr double kFireOutputBytes = 16.0;
constexpr double kParticleMemoryCap = kParticleMemoryCapBytes;
/// A profile spline is sampled this many times per interval between its points to check that
/// it stays at r > 0 (a natural cubic spline can overshoot below zero between points).
constexpr int kProfileSamplesPerInterval = 16;
/// Relative tolerance of "frame_interval is a whole multiple of dt".
constexpr double kMultipleTolerance = 1e-9;
// core.smoothing x time.dt at most (the smoothing's RK4 accuracy a step, theory.md §2.6).
constexpr double kMaxSmoothingPerStep = 0.5;
/// Consecutive core points closer than this fraction of the bounding-box diagonal coincide.
constexpr double kCoincidentFraction = 1e-9;
/// A plane normal within this of unit length is stored as is (keeps round trips exact).
constexpr double kUnitTolerance = 4 * std::numeric_limits<double>::epsilon();

const SceneKey &keyOf(const char *path) {
  const SceneKey *k = findSceneKey(path);
  if (!k)
    throw Error(std::string("internal: no descriptor for the scene key \"") + path + "\"");
  return *k;
}

/// The choice names of a key, quoted and joined: "\"a\", \"b\"".
std::string choiceList(const SceneKey &k) {
  std::string list;
  for (const char *c : k.choices)
    list += std::string(list.empty() ? "" : ", ") + quoted(c);
  return list;
}

// ---------------------------------------------------------------------------------------------
// 3. Validation
// ---------------------------------------------------------------------------------------------

void checkRange(const std::string &key, double v, const KeyRange &range) {
  if (!range.contains(v))
    fail(quoted(key) + " = " + formatNumber(v) + " is out of range " + range.text(), key,
         formatNumber(v));
}

void checkIntegerRange(const std::string &key, std::int64_t v, const KeyRange &range) {
  // Exactly: the bounds are whole numbers (2^53 for the seeds), v need not be below 2^53.
  if (v < static_cast<std::int64_t>(range.lo) || v > static_cast<std::int64_t>(range.hi))
    fail(quoted(key) + " = " + std::to_string(v) + " is out of range " + range.text(), key,
         std::to_string(v));
}

void checkFinite(const std::string &key, double v) {
  if (!std::isfinite(v))
    fail(quoted(key) + " = " + formatNumber(v) + " must be finite", key, formatNumber(v));
}

void checkFinite(const std::string &key, const Vec3 &v) {
  if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
    fail(quoted(key) + " = " + formatVector(v) + " must be finite", key, formatVector(v));
}

void checkMinCount(const std::string &key, std::size_t count, std::size_t minimum,
                   const std::string &noun, const std::string &note = "") {
  if (count < minimum)
    fail(quoted(key) + " has " + std::to_string(count) + " " + noun + (count == 1 ? "" : "s") +
             ", needs at least " + std::to_string(minimum) + note,
         key);
}

/// `v` (at `key`) must be greater than `previous` (at `previousKey`).
void checkIncreasing(const std::string &key, double v, const std::string &previousKey,
                     double previous, const char *what) {
  if (!(v > previous))
    fail(quoted(key) + " = " + formatNumber(v) + " must be greater than " + quoted(previousKey) +
             " = " + formatNumber(previous) + " (" + what + " strictly increasing)",
         key, formatNumber(v));
}

/// One key's range or choice, from its descriptor (Points and Keyframes: below).
void validateKey(const SceneKey &k, const Scene &scene) {
  if (!k.get)
    return;
  const KeyValue v = k.get(scene);
  switch (k.type) {
  case KeyType::Number: checkRange(k.path, v.number, k.range); break;
  case KeyType::Integer: checkIntegerRange(k.path, v.integer, k.range); break;
  case KeyType::Choice:
    if (v.integer < 0 || v.integer >= std::int64_t(k.choices.size()))
      fail(quoted(k.path) + " has an invalid value " + std::to_string(v.integer) +
               ": it must be one of " + choiceList(k),
           k.path, std::to_string(v.integer));
    break;
  case KeyType::Vector3:
    if (!std::isfinite(k.range.lo) && !std::isfinite(k.range.hi))
      checkFinite(k.path, v.vector);
    else
      for (int c = 0; c < 3; ++c)
        checkRange(indexed(k.path, std::size_t(c)), v.vector[c], k.range);
    break;
  case KeyType::Boolean:
  case KeyType::String:
  case KeyType::Points:
  case KeyType::Keyframes: break;
  }
}

void validateCorePoints(const CoreSettings &c) {
  const std::vector<Vec3> &p = c.points;
  checkMinCount("core.points", p.size(), c.closed ? 3 : 2, "point",
                c.closed ? " for a closed core" : "");
  if (p.size() > kMaxCorePoints)
    fail(quoted("core.points") + " has " + std::to_string(p.size()) +
             " points, more than the allowed " + std::to_string(kMaxCorePoints),
         "core.points");
  Vec3 lo = p[0], hi = p[0];
  for (std::size_t i = 0; i < p.size(); ++i) {
    checkFinite(indexed("core.points", i), p[i]);
    lo = glm::min(lo, p[i]);
    hi = glm::max(hi, p[i]);
  }
  const double tolerance = kCoincidentFraction * glm::length(hi - lo);
  // Consecutive pairs (i-1, i); a closed core also joins the last point to the first.
  const std::size_t pairs = c.closed ? p.size() : p.size() - 1;
  for (std::size_t k = 1; k <= pairs; ++k) {
    const std::size_t i = k % p.size(), prev = k - 1;
    const double distance = glm::length(p[i] - p[prev]);
    if (p[i] == p[prev] || distance <= tolerance)
      fail(quoted(indexed("core.points", i)) + " coincides with " +
               quoted(indexed("core.points", prev)) + " (distance " + formatNumber(distance) +
               " <= " + formatNumber(kCoincidentFraction) + " x the bounding-box diagonal" +
               (i == 0 ? ", closing segment of a closed core)" : ")"),
           indexed("core.points", i), formatVector(p[i]));
  }
}

void validateProfile(const std::string &key, const std::vector<Vec2> &profile) {
  const KeyRange &radius = keyOf("funnel.keyframes").range;
  checkMinCount(key, profile.size(), 2, "pair");
  for (std::size_t j = 0; j < profile.size(); ++j) {
    const std::string pair = indexed(key, j);
    checkFinite(pair + ".z", profile[j].x);
    if (j > 0)
      checkIncreasing(pair + ".z", profile[j].x, indexed(key, j - 1) + ".z", profile[j - 1].x,
                      "z");
    // Two finite z can be farther apart than a double holds (-1e308 to 1e308): the spline
    // through them overflows between them.
    if (j > 0 && !std::isfinite(profile[j].x - profile[j - 1].x))
      fail(quoted(pair + ".z") + " = " + formatNumber(profile[j].x) + " is too far from " +
               quoted(indexed(key, j - 1) + ".z") + " = " + formatNumber(profile[j - 1].x) +
               ": their difference must be finite",
           pair + ".z", formatNumber(profile[j].x));
    checkRange(pair + ".r", profile[j].y, radius);
  }
  // Every r_m > 0 does not keep the natural cubic spline through them above 0: sample it,
  // the points themselves included (with r and z near the limits of a double the spline's
  // value at a point can round to <= 0 or overflow: found by the fuzzer).
  const ProfileSpline spline(profile, key);
  for (std::size_t j = 0; j + 1 < profile.size(); ++j)
    for (int k = 0; k <= kProfileSamplesPerInterval; ++k) {
      const double w = double(k) / kProfileSamplesPerInterval;
      const double z = k == kProfileSamplesPerInterval
                           ? profile[j + 1].x
                           : profile[j].x + w * (profile[j + 1].x - profile[j].x);
      const double r = spline.radius(z);
      if (!(r > 0.0) || !std::isfinite(r))
        fail(quoted(key) + ": the spline through the points dips to r = " + formatNumber(r) +
                 " at z = " + formatNumber(z) + " between " + quoted(indexed(key, j)) + " and " +
                 quoted(indexed(key, j + 1)) +
                 "; r = f(z) must stay in (0, inf): add points there or smooth the profile",
             key, formatNumber(r));
    }
}

void validateKeyframes(const FunnelSettings &f) {
  checkMinCount("funnel.keyframes", f.keyframes.size(), 1, "keyframe");
  for (std::size_t i = 0; i < f.keyframes.size(); ++i) {
    const std::string key = indexed("funnel.keyframes", i);
    checkFinite(key + ".time", f.keyframes[i].time);
    if (i > 0)
      checkIncreasing(key + ".time", f.keyframes[i].time,
                      indexed("funnel.keyframes", i - 1) + ".time", f.keyframes[i - 1].time,
                      "keyframe times");
    validateProfile(key + ".profile", f.keyframes[i].profile);
  }
}

// The rules that tie the keys of a section together, checked after the section's own keys.

void validateTimeRules(const TimeSettings &t) {
  const double ratio = t.frameInterval / t.dt;
  const double whole = std::round(ratio);
  if (whole < 1.0 || std::abs(ratio - whole) > kMultipleTolerance * ratio)
    fail("\"time.frame_interval\" = " + formatNumber(t.frameInterval) +
             " must be a whole multiple of \"time.dt\" = " + formatNumber(t.dt) + " (the ratio " +
             formatNumber(ratio) + " is not an integer to within " +
             formatNumber(kMultipleTolerance) + " relative)",
         "time.frame_interval", formatNumber(t.frameInterval));
  if (!(ratio <= kMaxSubstepsPerFrame))
    fail("\"time.frame_interval\" / \"time.dt\" = " + formatNumber(t.frameInterval) + " / " +
             formatNumber(t.dt) + " = " + formatNumber(ratio) +
             " substeps per frame is out of range [1, " + formatNumber(kMaxSubstepsPerFrame) +
             "]: raise time.dt or lower time.frame_interval",
         "time.frame_interval", formatNumber(t.frameInterval));
}

/// "core.wind" in its list form: at least one keyframe when given, times finite and strictly
/// increasing, every component in core.wind's range.
void validateWindKeyframes(const CoreSettings &c) {
  const KeyRange &range = keyOf("core.wind").range;
  for (std::size_t i = 0; i < c.windKeyframes.size(); ++i) {
    const std::string key = indexed("core.wind", i);
    checkFinite(key + ".time", c.windKeyframes[i].time);
    if (i > 0)
      checkIncreasing(key + ".time", c.windKeyframes[i].time, indexed("core.wind", i - 1) + ".time",
                      c.windKeyframes[i - 1].time, "wind keyframe times");
    for (int k = 0; k < 3; ++k)
      checkRange(indexed(key + ".wind", std::size_t(k)), c.windKeyframes[i].wind[k], range);
  }
}

void validateCoreRules(const CoreSettings &c) {
  validateWindKeyframes(c);
  if (c.closed && c.suctionVortices > 0)
    fail("\"core.suction_vortices\" = " + std::to_string(c.suctionVortices) +
             " is out of range [0, 0] for a closed core (a ring has no core of maximum wind to "
             "orbit in)",
         "core.suction_vortices", std::to_string(c.suctionVortices));
  if (c.closed && c.segments < kMinSegmentsClosed)
    fail("\"core.segments\" = " + std::to_string(c.segments) + " is out of range [" +
             std::to_string(kMinSegmentsClosed) + ", " +
             formatNumber(keyOf("core.segments").range.hi) + "] for a closed core",
         "core.segments", std::to_string(c.segments));
  // The segments must stay several core radii long (l >> a): a / l < 0.25, with
  // a = core_radius_fraction x L and l ~ L / segments.
  const double fractionPerSegment = c.coreRadiusFraction * c.segments;
  if (!(fractionPerSegment < kMaxRadiusPerSegment))
    fail("\"core.core_radius_fraction\" x \"core.segments\" must be below " +
             formatNumber(kMaxRadiusPerSegment) + " (segments at least 4 core radii long); got " +
             formatNumber(c.coreRadiusFraction) + " x " + std::to_string(c.segments) + " = " +
             formatNumber(fractionPerSegment) +
             ": lower core.segments or core.core_radius_fraction",
         "core.core_radius_fraction", formatNumber(c.coreRadiusFraction));
}

void validateParticleRules(const ParticleSettings &p, TerrainType terrain) {
  // A fire's scalars and a heightfield's positions before the step would pass the 64 bytes of
  // state a particle (theory.md §8.1).
  if (fireEnabled(p) && terrain == TerrainType::Heightfield)
    fail("\"particles.flame_per_step\" = " + std::to_string(p.flamePerStep) +
             " (and smoke_per_step = " + std::to_string(p.smokePerStep) +
             "): a fire does not combine with a heightfield terrain (64 bytes of state a "
             "particle, theory.md §8.1): allowed range [0, 0] with terrain.type \"heightfield\"",
         "particles.flame_per_step", std::to_string(p.flamePerStep));
  const bool fire = fireEnabled(p);
  const double stateBytes = (terrain == TerrainType::Heightfield ? kParticleStateBytesHeightfield
                                                                 : kParticleStateBytes) +
                            (fire ? kFireStateBytes : 0.0);
  const double outputBytes = kParticleOutputBytes + (fire ? kFireOutputBytes : 0.0);
  const double bytesPerParticle = stateBytes + outputBytes;
  if (particleMemoryBytes(p, terrain) > kParticleMemoryCap) {
    std::ostringstream msg;
    msg.precision(3);
    msg << quoted("particles.max") << " = " << p.max << " (with condensation_max = "
        << p.condensationMax;
    if (fire)
      msg << ", flame_max = " << p.flameMax << ", smoke_max = " << p.smokeMax;
    msg << ") needs about " << particleMemoryBytes(p, terrain) / (1024.0 * 1024 * 1024)
        << " GiB ("
        << bytesPerParticle << " bytes a particle: " << stateBytes << " of state"
        << (terrain == TerrainType::Heightfield ? " with a heightfield terrain" : "") << ", "
        << outputBytes << " of output arrays), above the memory cap of 8 GiB: allowed "
           "range [0, "
        << std::int64_t(kParticleMemoryCap / bytesPerParticle)
        << (fire ? "] for the four together" : "] for the two together");
    fail(msg.str(), "particles.max", std::to_string(p.max));
  }
  // The density grid needs its two empty layers on each side and a point between (theory.md
  // §4.5): 0 (none) or at least kMinDensityResolution points an axis.
  if (p.densityResolution != 0 && p.densityResolution < kMinDensityResolution)
    fail("\"particles.density_resolution\" = " + std::to_string(p.densityResolution) +
             " must be 0 (no Density output) or in [" + std::to_string(kMinDensityResolution) +
             ", 512]",
         "particles.density_resolution", std::to_string(p.densityResolution));
}

void validateTerrainRules(const TerrainSettings &t) {
  if (t.type == TerrainType::Plane) {
    if (t.normal == Vec3(0.0))
      fail("\"terrain.normal\" = " + formatVector(t.normal) + " must be nonzero",
           "terrain.normal", formatVector(t.normal));
  } else if (t.type == TerrainType::Sea) {
    // A sinusoidal wave steeper than H/λ = 1/7 breaks (Stokes' and Michell's limit, theory.md
    // §5.10): the amplitude a = H/2 stays within λ/14.
    for (std::size_t i = 0; i < t.waves.size(); ++i) {
      const SeaWave &w = t.waves[i];
      const double limit = w.wavelength / 14.0;
      if (w.amplitude > limit) {
        const std::string key = "terrain.wave" + std::to_string(i + 1) + "_amplitude";
        fail("\"" + key + "\" = " + formatNumber(w.amplitude) + " m is steeper than a wave can be "
             "before it breaks (H/λ <= 1/7): allowed range [0, " + formatNumber(limit) +
             "] for a wavelength of " + formatNumber(w.wavelength) + " m",
             key, formatNumber(w.amplitude));
      }
    }
  } else {
    if (t.source == TerrainSource::File && t.file.empty())
      fail("\"terrain.file\" is required for a heightfield terrain (a non-empty path), or "
           "connect a Terrain input",
           "terrain.file");
    if (t.array.empty())
      fail("\"terrain.array\" must be a non-empty string", "terrain.array", "\"\"");
  }
}

void validateSolidsRules(const SolidsSettings &g) {
  if (g.source == SolidsSource::File && g.file.empty())
    fail("\"solids.file\" is required for solids.source \"file\" (a non-empty path to a .vtp)",
         "solids.file");
  if (g.source == SolidsSource::House) {
    const double smallest = std::min(g.houseSize.x, g.houseSize.y);
    if (!(2.0 * g.plankThickness < smallest))
      fail("\"solids.plank_thickness\" = " + formatNumber(g.plankThickness) +
               " must be below half the house's width and depth: allowed range (0, " +
               formatNumber(0.5 * smallest) + ")",
           "solids.plank_thickness", formatNumber(g.plankThickness));
    if (!(g.plankHeight <= g.houseSize.z))
      fail("\"solids.plank_height\" = " + formatNumber(g.plankHeight) +
               " must not exceed the wall height solids.house_size[2]: allowed range (0, " +
               formatNumber(g.houseSize.z) + "]",
           "solids.plank_height", formatNumber(g.plankHeight));
    const double planks = std::ceil(g.houseSize.z / g.plankHeight);
    if (planks > 1000.0)
      fail("\"solids.plank_height\" = " + formatNumber(g.plankHeight) +
               " gives more than 1000 planks per wall: allowed range [" +
               formatNumber(g.houseSize.z / 1000.0) + ", " + formatNumber(g.houseSize.z) + "]",
           "solids.plank_height", formatNumber(g.plankHeight));
  }
}

/// The keys of `section` that apply to `scene`, in order, then the section's rules.
void validateSection(const std::string &section, const Scene &scene) {
  for (const SceneKey &k : sceneKeys()) {
    // A choice outside its list is never valid, whether the key applies or not.
    const bool invalidChoice = k.type == KeyType::Choice && k.section() == section;
    if (k.section() != section || (!k.appliesTo(scene) && !invalidChoice))
      continue;
    if (k.type == KeyType::Points)
      validateCorePoints(scene.core);
    else if (k.type == KeyType::Keyframes)
      validateKeyframes(scene.funnel);
    else
      validateKey(k, scene);
  }
  if (section == "time")
    validateTimeRules(scene.time);
  else if (section == "core")
    validateCoreRules(scene.core);
  else if (section == "particles")
    validateParticleRules(scene.particles, scene.terrain.type);
  else if (section == "terrain")
    validateTerrainRules(scene.terrain);
  else if (section == "solids")
    validateSolidsRules(scene.solids);
}

// ---------------------------------------------------------------------------------------------
// 4. Reading (keys and types)
// ---------------------------------------------------------------------------------------------

/// Parses JSON text; a duplicate key in an object is an error too (nlohmann keeps the last).
Json parseJson(const std::string &text) {
  struct Level {
    bool object;
    std::string path;
    std::set<std::string> keys;
    std::string lastKey;
    std::size_t index = 0;
  };
  std::vector<Level> levels;
  const auto childPath = [&levels]() -> std::string {
    if (levels.empty())
      return "";
    const Level &parent = levels.back();
    return parent.object ? member(parent.path, parent.lastKey) : indexed(parent.path, parent.index);
  };
  const auto valueDone = [&levels] {
    if (!levels.empty() && !levels.back().object)
      ++levels.back().index;
  };
  const Json::parser_callback_t callback = [&](int, Json::parse_event_t event, Json &parsed) {
    switch (event) {
    case Json::parse_event_t::object_start:
    case Json::parse_event_t::array_start:
      levels.push_back({event == Json::parse_event_t::object_start, childPath(), {}, {}, 0});
      break;
    case Json::parse_event_t::key:
      levels.back().lastKey = parsed.get<std::string>();
      if (!levels.back().keys.insert(levels.back().lastKey).second)
        fail("duplicate key " + quoted(childPath()));
      break;
    case Json::parse_event_t::object_end:
    case Json::parse_event_t::array_end:
      levels.pop_back();
      valueDone();
      break;
    case Json::parse_event_t::value:
      valueDone();
      break;
    }
    return true;
  };
  // Where the parser stopped, e.g. at "core.circulation" for {"core": {"circulation": NaN}}.
  const auto where = [&]() -> std::string {
    const std::string path = childPath();
    return path.empty() ? "" : " at " + quoted(path);
  };
  try {
    return Json::parse(text, callback);
  } catch (const Json::parse_error &e) {
    fail(std::string("not valid JSON: ") + e.what() + " (byte " + std::to_string(e.byte) + ")" +
         where());
  } catch (const Json::exception &e) {
    fail(std::string("not valid JSON: ") + e.what() + where());
  }
}

void requireObject(const Json &j, const std::string &path) {
  if (!j.is_object()) {
    if (path.empty())
      fail("the document must be a JSON object, got " + describe(j));
    typeError(path, "an object", j);
  }
}

double toNumber(const Json &j, const std::string &key) {
  if (!j.is_number())
    typeError(key, "a number", j);
  const double v = j.get<double>();
  checkFinite(key, v); // cannot come from JSON text, checked anyway
  return v;
}

/// A JSON integer (64.5 and 64.0 are not), range-checked here already because it is narrowed
/// (the same range validateScene() checks), exactly: the range's bounds are whole numbers.
std::int64_t toInteger(const Json &j, const std::string &key, const KeyRange &range) {
  if (!j.is_number_integer())
    typeError(key, "an integer", j);
  const auto lo = static_cast<std::int64_t>(range.lo), hi = static_cast<std::int64_t>(range.hi);
  if (j.is_number_unsigned()) {
    const auto v = j.get<std::uint64_t>();
    if (hi < 0 || v > static_cast<std::uint64_t>(hi) || (lo > 0 && v < std::uint64_t(lo)))
      fail(quoted(key) + " = " + std::to_string(v) + " is out of range " + range.text(), key,
           std::to_string(v));
    return static_cast<std::int64_t>(v);
  }
  const auto v = j.get<std::int64_t>();
  if (v < lo || v > hi)
    fail(quoted(key) + " = " + std::to_string(v) + " is out of range " + range.text(), key,
         std::to_string(v));
  return v;
}

bool toBool(const Json &j, const std::string &key) {
  if (!j.is_boolean())
    typeError(key, "a boolean", j);
  return j.get<bool>();
}

std::string toString(const Json &j, const std::string &key) {
  if (!j.is_string())
    typeError(key, "a string", j);
  return j.get<std::string>();
}

template <glm::length_t N>
glm::vec<N, double> toVector(const Json &j, const std::string &key, const char *expected) {
  if (!j.is_array() || j.size() != N)
    typeError(key, expected, j);
  glm::vec<N, double> v;
  for (glm::length_t k = 0; k < N; ++k)
    v[k] = toNumber(j[k], indexed(key, k));
  return v;
}

/// The index of a choice's name; any other name is an error listing the choices.
std::int64_t toChoice(const Json &j, const SceneKey &k, const std::string &key) {
  const std::string name = toString(j, key);
  for (std::size_t i = 0; i < k.choices.size(); ++i)
    if (name == k.choices[i])
      return std::int64_t(i);
  fail(quoted(key) + " = " + quoted(name) + " must be one of " + choiceList(k), key,
       quoted(name));
}

/// Calls f(item, "key[i]") for every item of a JSON array.
template <class F>
void forEachItem(const Json &j, const std::string &key, const char *expected, F &&f) {
  if (!j.is_array())
    typeError(key, expected, j);
  for (std::size_t i = 0; i < j.size(); ++i)
    f(j[i], indexed(key, i));
}

/// Rejects a member of the object `j` (at `path`) that is not in `allowed`.
void checkKeys(const Json &j, const std::string &path, const std::vector<std::string> &allowed,
               const std::string &context = "") {
  requireObject(j, path);
  for (const auto &item : j.items()) {
    if (std::find(allowed.begin(), allowed.end(), item.key()) != allowed.end())
      continue;
    std::string list;
    for (const auto &name : allowed)
      list += (list.empty() ? "" : ", ") + name;
    fail("unknown key " + quoted(member(path, item.key())) +
             (context.empty() ? "" : " " + context) + " (allowed: " + list + ")",
         member(path, item.key()));
  }
}

const Json *findMember(const Json &j, const std::string &name) {
  const auto it = j.find(name);
  return it == j.end() ? nullptr : &*it;
}

std::vector<Vec3> readPoints(const Json &j, const std::string &key) {
  std::vector<Vec3> points;
  forEachItem(j, key, "an array of [x, y, z] points",
              [&points](const Json &item, const std::string &itemKey) {
                points.push_back(toVector<3>(item, itemKey, "an [x, y, z] array of 3 numbers"));
              });
  return points;
}

ProfileKeyframe readKeyframe(const Json &j, const std::string &path) {
  checkKeys(j, path, {"time", "profile"});
  ProfileKeyframe keyframe;
  if (const Json *time = findMember(j, "time"))
    keyframe.time = toNumber(*time, member(path, "time"));
  const Json *profile = findMember(j, "profile");
  if (!profile)
    fail(quoted(member(path, "profile")) + " is required", member(path, "profile"));
  forEachItem(*profile, member(path, "profile"), "an array of [z, r] pairs",
              [&keyframe](const Json &item, const std::string &key) {
                keyframe.profile.push_back(toVector<2>(item, key, "a [z, r] pair of numbers"));
              });
  return keyframe;
}

std::string resolvePath(const std::string &file, const std::string &baseDir) {
  namespace fs = std::filesystem;
  if (file.empty() || baseDir.empty() || fs::path(file).is_absolute())
    return file;
  return (fs::path(baseDir) / file).string();
}

/// Reads the member `k` of the section object `j` into `scene` (it is present).
void readKey(const SceneKey &k, const Json &j, const std::string &baseDir, Scene &scene) {
  const std::string key = k.path;
  if (k.type == KeyType::Points) {
    scene.core.points = readPoints(j, key);
    return;
  }
  if (key == "core.wind" && j.is_array() && !j.empty() && j[0].is_object()) {
    // The list form: keyframes {"time": t, "wind": [x, y, z]} (theory.md §3.3).
    scene.core.windKeyframes.clear();
    forEachItem(j, key, "an array of wind keyframes",
                [&scene](const Json &item, const std::string &itemKey) {
                  checkKeys(item, itemKey, {"time", "wind"});
                  WindKeyframe w;
                  if (const Json *time = findMember(item, "time"))
                    w.time = toNumber(*time, member(itemKey, "time"));
                  const Json *wind = findMember(item, "wind");
                  if (!wind)
                    fail(quoted(member(itemKey, "wind")) + " is required", member(itemKey, "wind"));
                  w.wind = toVector<3>(*wind, member(itemKey, "wind"), "an array of 3 numbers");
                  scene.core.windKeyframes.push_back(w);
                });
    return;
  }
  if (k.type == KeyType::Keyframes) {
    scene.funnel.keyframes.clear();
    forEachItem(j, key, "an array of keyframe objects",
                [&scene](const Json &item, const std::string &itemKey) {
                  scene.funnel.keyframes.push_back(readKeyframe(item, itemKey));
                });
    return;
  }
  KeyValue v = k.get(scene);
  switch (k.type) {
  case KeyType::Number: v.number = toNumber(j, key); break;
  case KeyType::Integer: v.integer = toInteger(j, key, k.range); break;
  case KeyType::Boolean: v.integer = toBool(j, key) ? 1 : 0; break;
  case KeyType::String:
    v.text = toString(j, key);
    if (k.isPath())
      v.text = resolvePath(v.text, baseDir); // relative to the scene file's folder
    break;
  case KeyType::Choice: v.integer = toChoice(j, k, key); break;
  case KeyType::Vector3:
    v.vector = toVector<3>(j, key,
                           key == "core.wind"
                               ? "an array of 3 numbers or a list of {\"time\", \"wind\"} keyframes"
                               : "an array of 3 numbers");
    if (key == "core.wind")
      scene.core.windKeyframes.clear(); // the vector form: a constant wind
    break;
  case KeyType::Points:
  case KeyType::Keyframes: break;
  }
  v.present = true;
  k.set(scene, v);
}

/// Reads one section object (or the document itself for section ""): first the keys whose
/// presence does not depend on others (terrain.type, solids.source among them), then the
/// allowed-key check with what those decided, then the rest.
void readSection(const std::string &section, const Json &j, const std::string &baseDir,
                 Scene &scene) {
  requireObject(j, section);
  std::vector<const SceneKey *> keys;
  for (const SceneKey &k : sceneKeys())
    if (k.section() == section)
      keys.push_back(&k);
  // Only the terrain's keys depend on another key for being allowed at all (its type).
  if (section == "terrain") {
    if (const Json *type = findMember(j, "type"))
      readKey(keyOf("terrain.type"), *type, baseDir, scene);
  }
  std::vector<std::string> allowed;
  for (const SceneKey *k : keys) {
    const bool conditional = k->applies == KeyApplies::PlaneTerrain ||
                             k->applies == KeyApplies::HeightfieldTerrain ||
                             k->applies == KeyApplies::SeaTerrain;
    if (!conditional || k->appliesTo(scene))
      allowed.push_back(k->name());
  }
  if (section.empty())
    allowed.insert(allowed.end(), sceneSections().begin(), sceneSections().end());
  const std::string context =
      section != "terrain" ? ""
      : scene.terrain.type == TerrainType::Plane ? "for a plane terrain"
      : scene.terrain.type == TerrainType::Sea   ? "for a sea terrain"
                                                   : "for a heightfield terrain";
  checkKeys(j, section, allowed, context);
  for (const SceneKey *k : keys)
    if (const Json *v = findMember(j, k->name()))
      readKey(*k, *v, baseDir, scene);
}

void readScene(const Json &doc, const std::string &baseDir, Scene &scene) {
  readSection("", doc, baseDir, scene);
  for (const std::string &section : sceneSections())
    if (const Json *v = findMember(doc, section))
      readSection(section, *v, baseDir, scene);
}

/// A unit vector along `n` (finite, nonzero); a vector already of unit length is kept as is.
Vec3 unitVector(Vec3 n) {
  if (std::abs(glm::length(n) - 1.0) <= kUnitTolerance)
    return n;
  const double scale = std::max({std::abs(n.x), std::abs(n.y), std::abs(n.z)});
  n /= scale; // no overflow or underflow in the length
  return n / glm::length(n);
}

// ---------------------------------------------------------------------------------------------
// 5. Writing
// ---------------------------------------------------------------------------------------------

using OrderedJson = nlohmann::ordered_json;

OrderedJson toJson(const Vec3 &v) { return OrderedJson::array({v.x, v.y, v.z}); }

/// Puts every array of plain values (no array, object or string inside) of pretty JSON text on
/// one line, so points read "[60.0, 0.0, 300.0]" instead of one number per line.
std::string compactFlatArrays(const std::string &text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    if (text[i] == '"') { // copy a string literal as is
      const std::size_t start = i++;
      while (i < text.size() && text[i] != '"')
        i += text[i] == '\\' ? 2 : 1;
      out.append(text, start, ++i - start);
      continue;
    }
    if (text[i] == '[') {
      const std::size_t close = text.find_first_of("[]{}\"", i + 1);
      if (close != std::string::npos && text[close] == ']') { // a flat array: join its items
        out += '[';
        for (std::size_t k = i + 1; k < close; ++k) {
          if (std::isspace(static_cast<unsigned char>(text[k])))
            continue;
          out += text[k];
          if (text[k] == ',')
            out += ' ';
        }
        out += ']';
        i = close + 1;
        continue;
      }
    }
    out += text[i++];
  }
  return out;
}

/// One key's value as JSON (the key applies to the scene).
OrderedJson keyToJson(const SceneKey &k, const Scene &scene) {
  if (k.type == KeyType::Points) {
    OrderedJson points = OrderedJson::array();
    for (const Vec3 &q : scene.core.points)
      points.push_back(toJson(q));
    return points;
  }
  if (std::string(k.path) == "core.wind" && !scene.core.windKeyframes.empty()) {
    OrderedJson keyframes = OrderedJson::array();
    for (const WindKeyframe &w : scene.core.windKeyframes)
      keyframes.push_back({{"time", w.time}, {"wind", toJson(w.wind)}});
    return keyframes;
  }
  if (k.type == KeyType::Keyframes) {
    OrderedJson keyframes = OrderedJson::array();
    for (const ProfileKeyframe &f : scene.funnel.keyframes) {
      OrderedJson profile = OrderedJson::array();
      for (const Vec2 &zr : f.profile)
        profile.push_back(OrderedJson::array({zr.x, zr.y}));
      keyframes.push_back({{"time", f.time}, {"profile", profile}});
    }
    return keyframes;
  }
  const KeyValue v = k.get(scene);
  switch (k.type) {
  case KeyType::Number: return v.number;
  case KeyType::Integer:
    return v.integer >= 0 ? OrderedJson(static_cast<std::uint64_t>(v.integer))
                          : OrderedJson(v.integer);
  case KeyType::Boolean: return v.integer != 0;
  case KeyType::String: return v.text;
  case KeyType::Choice:
    if (v.integer < 0 || v.integer >= std::int64_t(k.choices.size()))
      fail(quoted(k.path) + " has an invalid value " + std::to_string(v.integer) +
               ": it must be one of " + choiceList(k),
           k.path, std::to_string(v.integer));
    return k.choices[std::size_t(v.integer)];
  case KeyType::Vector3: return toJson(v.vector);
  case KeyType::Points:
  case KeyType::Keyframes: break;
  }
  return nullptr;
}

} // namespace

void validateFunnelKeyframes(const FunnelSettings &funnel) { validateKeyframes(funnel); }

// RK4 stability of the core (Documentation/reliability.md; kStabilityConstant in Scene.h). The shortest waves a polyline of
// segment length ℓ carries (wavelength 2ℓ) oscillate at about ω = Γ/(4π) (π/ℓ)² ln(ℓ/a);
// classical RK4 is stable on the imaginary axis while ω·dt < 2√2 ≈ 2.83. Measured (zig-zag
// perturbations of 1e-4 ℓ, 600 RK4 steps, bisection on dt): on vertical lines standing on the
// ground (anchored base, tethered top, 32–128 segments, ℓ/a = 4–1000, Γ = 1e3–2.5e4) the
// largest stable step is ω·dt = 8.4–9.4; on closed rings 15 or more. The estimate overrates the
// zig-zag mode's frequency about 3×. Full runs of the default scene agree: smooth at
// ω·dt = 6, the first roughness at ω·dt ≈ 9.7 (64 and 128 segments). The check allows
// ω·dt <= 4, about half the measured limit, with ℓ the target segment length L/N (the
// remeshing keeps segments in [0.5, 1.5] ℓ; a run whose segments all shrank to 0.5 ℓ could
// still blow up near the limit, which the filament's finiteness check then reports).
StabilityLimit stabilityLimit(const Scene &scene) {
  const CoreSettings &c = scene.core;
  StabilityLimit s;
  std::vector<Vec3> points;
  try {
    points = resampleCurve(c.points, c.interpolation, c.closed, c.segments);
  } catch (const Error &e) {
    fail(e.what(), e.key().empty() ? "core.points" : e.key(), e.value());
  }
  const double length = polylineLength(points, c.closed);
  s.segmentLength = length / c.segments;
  s.coreRadius = c.coreRadiusFraction * length;
  const double k = kPi / s.segmentLength;
  s.omega = std::abs(c.circulation) / (4.0 * kPi) * k * k *
            std::max(std::log(s.segmentLength / s.coreRadius), 1.0);
  s.dtMax = c.selfAdvection && s.omega > 0.0 ? kStabilityConstant / s.omega
                                             : std::numeric_limits<double>::infinity();
  return s;
}

double particleMemoryBytes(const ParticleSettings &particles, TerrainType terrain) {
  const bool fire = fireEnabled(particles);
  const double state = (terrain == TerrainType::Heightfield ? kParticleStateBytesHeightfield
                                                            : kParticleStateBytes) +
                       (fire ? kFireStateBytes : 0.0);
  const double output = kParticleOutputBytes + (fire ? kFireOutputBytes : 0.0);
  return (double(std::max(particles.max, 0)) + double(std::max(particles.condensationMax, 0)) +
          double(std::max(flameCap(particles), 0)) + double(std::max(smokeCap(particles), 0))) *
         (state + output);
}

// The defaults of every key are the members' initializers (the settings structs), but for the
// two lists, whose defaults are here: Data/scenes/default.json is this scene.
namespace {
// `scene` without its emission of every particle kind, debris or solids.
Scene withoutEmission(Scene scene) {
  scene.particles.perStep = 0;
  scene.particles.condensationPerStep = 0;
  scene.particles.flamePerStep = 0;
  scene.particles.smokePerStep = 0;
  scene.debris.count = 0;
  scene.solids.source = SolidsSource::None;
  return scene;
}
} // namespace

Scene coreOnlyScene(const Scene &scene) {
  Scene core = withoutEmission(scene);
  core.particles.max = 0;
  core.particles.condensationMax = 0;
  return core;
}

Scene particleReferenceScene(const Scene &scene) {
  Scene ref = withoutEmission(scene);
  // 1/8 ms: no smaller than the smallest time.dt the rules allow (1e-4 s).
  constexpr double coreStep = 1.25e-4, substep = 6.25e-5;
  const int m = std::max(1, int(std::floor(scene.time.dt / coreStep * (1.0 + 1e-12))));
  ref.time.dt = scene.time.dt / double(m);
  ref.particles.stepInterval = ref.time.dt;
  ref.particles.fixedSubsteps = std::max(1, int(std::lround(ref.time.dt / substep)));
  return ref;
}

Scene defaultScene() {
  Scene scene;
  scene.core.points = {{0.0, 0.0, 0.0},      {0.0, 0.0, 120.0},     {40.0, 10.0, 250.0},
                       {150.0, 60.0, 520.0}, {210.0, 140.0, 800.0}, {200.0, 220.0, 1000.0}};
  scene.funnel.keyframes = {
      ProfileKeyframe{0.0, {{0.0, 35.0}, {150.0, 28.0}, {500.0, 40.0}, {1000.0, 90.0}}}};
  return scene;
}

void validateScene(const Scene &scene) {
  for (const SceneKey &k : sceneKeys())
    if (k.section().empty())
      validateKey(k, scene);
  for (const std::string &section : sceneSections())
    validateSection(section, scene);
  // The solids' ground is a static collider (a plane or a triangle mesh): not the moving sea.
  if (scene.terrain.type == TerrainType::Sea && scene.solids.source != SolidsSource::None)
    fail(quoted("solids.source") + " must be \"none\" with a sea terrain (terrain.type \"sea\"): "
         "the solids need a ground that does not move; debris floats on the sea",
         "solids.source",
         scene.solids.source == SolidsSource::House ? "\"house\"" : "\"file\"");
  // The core's RK4 stability (after the core and time checks: it resamples the core).
  const StabilityLimit limit = stabilityLimit(scene);
  if (!(scene.time.dt <= limit.dtMax)) {
    std::ostringstream msg;
    msg.precision(4);
    msg << quoted("time.dt") << " = " << formatNumber(scene.time.dt)
        << " is too large for the core's stability: allowed range (0, " << limit.dtMax
        << "] s. The shortest waves on the core (segment length l = " << limit.segmentLength
        << " m, core radius a = " << limit.coreRadius << " m, circulation |G| = "
        << std::abs(scene.core.circulation)
        << " m^2/s) oscillate at w = |G|/(4 pi) (pi/l)^2 ln(l/a) = " << limit.omega
        << " rad/s, and RK4 needs w dt <= " << kStabilityConstant
        << "; lower time.dt (keeping time.frame_interval a multiple of it), lower core.segments "
           "or core.circulation, or raise core.core_radius_fraction";
    fail(msg.str(), "time.dt", formatNumber(scene.time.dt));
  }
  // The core's smoothing is integrated by its RK4 (theory.md §2.6): σ dt <= 0.5 keeps RK4's
  // damping factor a step within 4e-4 of e^{-σ dt} (relative).
  if (!(scene.core.smoothing * scene.time.dt <= kMaxSmoothingPerStep))
    fail(quoted("core.smoothing") + " = " + formatNumber(scene.core.smoothing) + " 1/s times " +
             quoted("time.dt") + " = " + formatNumber(scene.time.dt) + " s must be at most " +
             formatNumber(kMaxSmoothingPerStep) + ": allowed range [0, " +
             formatNumber(kMaxSmoothingPerStep / scene.time.dt) +
             "] 1/s here; lower core.smoothing or time.dt",
         "core.smoothing", formatNumber(scene.core.smoothing));
  // The particle ids of the last step of the run: step · per_step + i < 2^53.
  const double steps = double(scene.time.frames) * std::round(scene.time.frameInterval / scene.time.dt);
  if (steps * double(particlesPerStep(scene.particles)) > kMaxParticleId)
    fail("\"particles.per_step\" = " + std::to_string(scene.particles.perStep) +
             " (and condensation_per_step = " +
             std::to_string(scene.particles.condensationPerStep) + ", flame_per_step = " +
             std::to_string(scene.particles.flamePerStep) + ", smoke_per_step = " +
             std::to_string(scene.particles.smokePerStep) + ") over " +
         formatNumber(steps) + " substeps (time.frames x time.frame_interval / time.dt) gives " +
             "particle ids above 2^53: (per_step + condensation_per_step + flame_per_step + "
             "smoke_per_step) x substeps must be in "
             "[0, 2^53]",
         "particles.per_step", std::to_string(scene.particles.perStep));
}


Scene parseScene(const std::string &jsonText, const std::string &baseDir) {
  const Json doc = parseJson(jsonText);
  Scene scene = defaultScene();
  readScene(doc, baseDir, scene);
  validateScene(scene);
  if (scene.terrain.type == TerrainType::Plane)
    scene.terrain.normal = unitVector(scene.terrain.normal);
  return scene;
}

Scene loadSceneFile(const std::string &path) {
  const std::string prefix = "scene file " + quoted(path) + ": ";
  // Only a regular file: a FIFO would block the open, /dev/zero would never end.
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (fs::is_directory(status))
    throw Error(prefix + "cannot be read");
  if (fs::exists(status) && !fs::is_regular_file(status))
    throw Error(prefix + "cannot be read (not a regular file)");
  if (fs::is_regular_file(status)) {
    const std::uintmax_t size = fs::file_size(path, ec);
    if (!ec && size > kMaxSceneFileBytes)
      throw Error(prefix + "cannot be read: " + std::to_string(size) +
                  " bytes, above the limit of " + std::to_string(kMaxSceneFileBytes) +
                  " bytes for a scene file");
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  if (in)
    text << in.rdbuf();
  if (!in.is_open() || in.bad() || text.str().empty())
    throw Error(prefix + "cannot be read");
  try {
    return parseScene(text.str(), std::filesystem::path(path).parent_path().string());
  } catch (const Error &e) {
    throw e.withPrefix(prefix);
  }
}

std::string sceneToJson(const Scene &scene) {
  OrderedJson doc = OrderedJson::object();
  for (const SceneKey &k : sceneKeys())
    if (k.section().empty())
      doc[k.name()] = keyToJson(k, scene);
  for (const std::string &section : sceneSections()) {
    OrderedJson object = OrderedJson::object();
    for (const SceneKey &k : sceneKeys())
      if (k.section() == section && k.appliesTo(scene))
        object[k.name()] = keyToJson(k, scene);
    doc[section] = object;
  }
  try {
    return compactFlatArrays(doc.dump(2)) + "\n";
  } catch (const OrderedJson::exception &e) { // a string member that is not valid UTF-8
    fail(std::string("cannot be written as JSON: ") + e.what());
  }
}

} // namespace tf
