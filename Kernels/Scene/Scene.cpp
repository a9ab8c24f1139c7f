// TwisterForge engine: the scene file (SPEC §7, version 1).
//
// Organization:
//   1. messages and number formatting,
//   2. the rules: ranges and enum tables, shared by the reader and the validator,
//   3. validateScene(): every range rule, applied to a Scene struct,
//   4. the reader: JSON -> Scene, checking only keys and types (a Section checks the keys
//      of one object, the to*() converters check types), then validateScene() on the result,
//   5. the writer: Scene -> JSON.
// parseScene() = read (keys, types) + validateScene() (ranges), so a scene built in code (the
// ParaView properties) and a scene file go through one set of rules.
#include "Scene/Scene.h"

#include "Core/CurveResampling.h"
#include "Error.h"
#include "Funnel/ProfileSpline.h"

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

[[noreturn]] void fail(const std::string &message) { throw Error("scene: " + message); }

/// "core.circulation" with its quotes, as every message writes a key.
std::string quoted(const std::string &key) { return "\"" + key + "\""; }

std::string indexed(const std::string &key, std::size_t i) {
  return key + "[" + std::to_string(i) + "]";
}

std::string member(const std::string &path, const std::string &name) {
  return path.empty() ? name : path + "." + name;
}

/// Shortest text that reads back to the same double ("0.001", "3600", "1e8", "44.99999999999999"),
/// independent of the C locale.
std::string formatNumber(double v) {
  if (std::isnan(v))
    return "nan";
  if (std::isinf(v))
    return v > 0 ? "inf" : "-inf";
  char buf[64];
  char *end = buf;
  for (int precision = 6; precision <= 17; ++precision) {
    end = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, precision).ptr;
    double back = 0.0;
    std::from_chars(buf, end, back);
    if (back == v)
      break;
  }
  // Tidy the exponent: "1e+08" -> "1e8", "1e-05" -> "1e-5".
  std::string text(buf, end);
  const std::size_t e = text.find('e');
  if (e != std::string::npos) {
    std::string mantissa = text.substr(0, e), exponent = text.substr(e + 1);
    std::string sign;
    if (exponent[0] == '+' || exponent[0] == '-') {
      sign = exponent[0] == '-' ? "-" : "";
      exponent.erase(0, 1);
    }
    exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
    text = mantissa + "e" + sign + exponent;
  }
  return text;
}

std::string formatVector(const Vec3 &v) {
  return "(" + formatNumber(v.x) + ", " + formatNumber(v.y) + ", " + formatNumber(v.z) + ")";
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
  fail(quoted(key) + " must be " + expected + ", got " + describe(j));
}

// ---------------------------------------------------------------------------------------------
// 2. The rules
// ---------------------------------------------------------------------------------------------

/// An interval of reals, open or closed at each end, optionally without 0.
struct Range {
  double lo, hi;
  bool loOpen, hiOpen;
  bool nonzero = false;

  bool contains(double v) const {
    return (loOpen ? v > lo : v >= lo) && (hiOpen ? v < hi : v <= hi) && !(nonzero && v == 0.0);
  }
  std::string text() const {
    return std::string(loOpen ? "(" : "[") + formatNumber(lo) + ", " + formatNumber(hi) +
           (hiOpen ? ")" : "]") + (nonzero ? " excluding 0" : "");
  }
};

/// A closed interval of integers.
struct IntRange {
  std::int64_t lo, hi;
  const char *note = nullptr; ///< why this range applies, e.g. "for a closed core"

  std::string text() const {
    return "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]" +
           (note ? std::string(" (") + note + ")" : std::string());
  }
};

constexpr double kInf = std::numeric_limits<double>::infinity();

const IntRange kVersion{1, 1, "the only version"};
const Range kDt{0.0, 1.0, true, false};
const Range kFrameInterval{0.0, 3600.0, true, false};
const IntRange kFrames{1, 1000000};
const IntRange kSegmentsOpen{2, 100000};
const IntRange kSegmentsClosed{3, 100000, "for a closed core"};
const Range kCirculation{-1e8, 1e8, false, false, true};
const Range kCoreRadiusFraction{0.0, 0.05, true, false};
// Largest a / l allowed: the segments must stay several core radii long (SPEC §2, l >> a).
constexpr double kMaxRadiusPerSegment = 0.25;
const Range kWindComponent{-1000.0, 1000.0, false, false};
const Range kAlpha{0.0, 1e7, true, false};
const Range kProfileRadius{0.0, kInf, true, true};
const IntRange kPerStep{0, 10000000};
const IntRange kMaxParticles{0, 100000000};
const Range kLifetime{0.0, 1e6, true, false};
const IntRange kSeed{0, std::int64_t(1) << 53};
const Range kEmitRadiusFactor{0.0, 100.0, true, false};
const Range kSimplifyError{0.0, 1e4, false, false};
// "debris" and "solids" (issue 9).
const IntRange kDebrisCount{0, 10000000};
const Range kDebrisMass{0.0, 1e6, true, false};
const Range kDebrisSize{0.0, 100.0, true, false};
const Range kDragCoefficient{0.0, 100.0, false, false};
const Range kAirDensity{0.0, 100.0, true, false};
const Range kGravity{0.0, 1000.0, false, false};
const Range kLiftoffSpeed{0.0, 1e4, false, false};
const Range kRestitution{0.0, 1.0, false, false};
const Range kFriction{0.0, 100.0, false, false};
const Range kEmitRadius{0.0, 1e6, true, false};
const Range kCoordinate{-1e9, 1e9, false, false};
const Range kHouseSize{0.0, 1000.0, true, false};
const Range kPlankThickness{0.0, 100.0, true, false};
const Range kPlankHeight{0.0, 100.0, true, false};
const Range kDensity{0.0, 1e5, true, false};
const Range kJointBreakingForce{0.0, 1e12, true, false};

/// The largest scene file read (a scene is a few kB; this leaves room for long point lists).
constexpr std::uintmax_t kMaxSceneFileBytes = 64u << 20;
/// Most core control points (each costs a 256-sample span of the arc-length table).
constexpr std::size_t kMaxCorePoints = 100000;
/// Most core substeps in one output frame (frame_interval / dt): keeps the substep counters in
/// range and a frame's work bounded.
constexpr double kMaxSubstepsPerFrame = 1e6;
/// ParticleId = step · per_step + i must stay exact in a double (ParaView shows ids as doubles).
constexpr double kMaxParticleId = 9007199254740992.0; // 2^53
/// The memory cap of the particles (Documentation/reliability.md): particles.max times the bytes
/// a particle costs — its simulation state (ParticleSystem reserves 48 bytes a particle to the
/// cap) plus the per-frame output arrays a full cap produces in the VTK layer (position,
/// Velocity, Speed, StreamFunction, ParticleId, Age, RadialDistance, ArcLength and the vertex cell: 128
/// bytes) — must not exceed 8 GiB. TornadoSimulation also checks it against the machine's
/// physical memory.
constexpr double kParticleStateBytes = 48.0; // ParticleSystem::stateBytesPerParticle()
/// With a heightfield terrain: 40 bytes without the hint, plus 24 of positions before the step.
constexpr double kParticleStateBytesHeightfield = 64.0;
constexpr double kParticleOutputBytes = 128.0;
constexpr double kParticleMemoryCap = kParticleMemoryCapBytes;
/// A profile spline is sampled this many times per interval between its points to check that
/// it stays at r > 0 (a natural cubic spline can overshoot below zero between points).
constexpr int kProfileSamplesPerInterval = 16;
/// Relative tolerance of "frame_interval is a whole multiple of dt".
constexpr double kMultipleTolerance = 1e-9;
/// Consecutive core points closer than this fraction of the bounding-box diagonal coincide.
constexpr double kCoincidentFraction = 1e-9;
/// A plane normal within this of unit length is stored as is (keeps round trips exact).
constexpr double kUnitTolerance = 4 * std::numeric_limits<double>::epsilon();

template <class E> struct EnumName {
  E value;
  const char *name;
};

const EnumName<CurveInterpolation> kInterpolationNames[] = {
    {CurveInterpolation::Spline, "spline"}, {CurveInterpolation::Polyline, "polyline"}};
const EnumName<TopMode> kTopNames[] = {{TopMode::Tethered, "tethered"}, {TopMode::Free, "free"}};
const EnumName<SwirlMode> kSwirlNames[] = {{SwirlMode::BiotSavart, "biot_savart"},
                                           {SwirlMode::Local, "local"}};
const EnumName<EmitMode> kEmitNames[] = {{EmitMode::Base, "base"}, {EmitMode::Core, "core"}};
const EnumName<DeviceMode> kDeviceNames[] = {
    {DeviceMode::Auto, "auto"}, {DeviceMode::Cpu, "cpu"}, {DeviceMode::Gpu, "gpu"}};
const EnumName<SolidsSource> kSolidsSourceNames[] = {
    {SolidsSource::None, "none"}, {SolidsSource::House, "house"}, {SolidsSource::File, "file"}};
const EnumName<TerrainType> kTerrainNames[] = {{TerrainType::Plane, "plane"},
                                               {TerrainType::Heightfield, "heightfield"}};
const EnumName<TerrainCollision> kCollisionNames[] = {{TerrainCollision::Remove, "remove"},
                                                      {TerrainCollision::Slide, "slide"}};

/// The name of an enum value; a value outside the table (a bad cast in code) is an error.
template <class E, std::size_t N>
const char *enumName(const std::string &key, E value, const EnumName<E> (&table)[N]) {
  for (const auto &entry : table)
    if (entry.value == value)
      return entry.name;
  fail(quoted(key) + " has an invalid value " +
       std::to_string(static_cast<long long>(static_cast<std::underlying_type_t<E>>(value))));
}

// ---------------------------------------------------------------------------------------------
// 3. Validation (ranges)
// ---------------------------------------------------------------------------------------------

void checkRange(const std::string &key, double v, const Range &range) {
  if (!range.contains(v))
    fail(quoted(key) + " = " + formatNumber(v) + " is out of range " + range.text());
}

template <class T> void checkRange(const std::string &key, T v, const IntRange &range) {
  static_assert(std::is_integral_v<T>);
  bool inside;
  if constexpr (std::is_signed_v<T>)
    inside = v >= range.lo && v <= range.hi;
  else
    inside = (range.lo <= 0 || v >= static_cast<std::uint64_t>(range.lo)) && range.hi >= 0 &&
             v <= static_cast<std::uint64_t>(range.hi);
  if (!inside)
    fail(quoted(key) + " = " + std::to_string(v) + " is out of range " + range.text());
}

void checkFinite(const std::string &key, double v) {
  if (!std::isfinite(v))
    fail(quoted(key) + " = " + formatNumber(v) + " must be finite");
}

void checkFinite(const std::string &key, const Vec3 &v) {
  if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
    fail(quoted(key) + " = " + formatVector(v) + " must be finite");
}

void checkMinCount(const std::string &key, std::size_t count, std::size_t minimum,
                   const std::string &noun, const std::string &note = "") {
  if (count < minimum)
    fail(quoted(key) + " has " + std::to_string(count) + " " + noun + (count == 1 ? "" : "s") +
         ", needs at least " + std::to_string(minimum) + note);
}

/// `v` (at `key`) must be greater than `previous` (at `previousKey`).
void checkIncreasing(const std::string &key, double v, const std::string &previousKey,
                     double previous, const char *what) {
  if (!(v > previous))
    fail(quoted(key) + " = " + formatNumber(v) + " must be greater than " + quoted(previousKey) +
         " = " + formatNumber(previous) + " (" + what + " strictly increasing)");
}

void validateTime(const TimeSettings &t) {
  checkRange("time.dt", t.dt, kDt);
  checkRange("time.frame_interval", t.frameInterval, kFrameInterval);
  checkRange("time.frames", t.frames, kFrames);
  const double ratio = t.frameInterval / t.dt;
  const double whole = std::round(ratio);
  if (whole < 1.0 || std::abs(ratio - whole) > kMultipleTolerance * ratio)
    fail("\"time.frame_interval\" = " + formatNumber(t.frameInterval) +
         " must be a whole multiple of \"time.dt\" = " + formatNumber(t.dt) + " (the ratio " +
         formatNumber(ratio) + " is not an integer to within " + formatNumber(kMultipleTolerance) +
         " relative)");
  if (!(ratio <= kMaxSubstepsPerFrame))
    fail("\"time.frame_interval\" / \"time.dt\" = " + formatNumber(t.frameInterval) + " / " +
         formatNumber(t.dt) + " = " + formatNumber(ratio) +
         " substeps per frame is out of range [1, " + formatNumber(kMaxSubstepsPerFrame) +
         "]: raise time.dt or lower time.frame_interval");
}

void validateCorePoints(const CoreSettings &c) {
  const std::vector<Vec3> &p = c.points;
  checkMinCount("core.points", p.size(), c.closed ? 3 : 2, "point",
                c.closed ? " for a closed core" : "");
  if (p.size() > kMaxCorePoints)
    fail(quoted("core.points") + " has " + std::to_string(p.size()) +
         " points, more than the allowed " + std::to_string(kMaxCorePoints));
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
           (i == 0 ? ", closing segment of a closed core)" : ")"));
  }
}

void validateCore(const CoreSettings &c) {
  validateCorePoints(c);
  enumName("core.interpolation", c.interpolation, kInterpolationNames);
  checkRange("core.segments", c.segments, c.closed ? kSegmentsClosed : kSegmentsOpen);
  checkRange("core.circulation", c.circulation, kCirculation);
  checkRange("core.core_radius_fraction", c.coreRadiusFraction, kCoreRadiusFraction);
  // The segments must stay several core radii long (SPEC §2, l >> a): a / l < 0.25, with
  // a = core_radius_fraction x L and l ~ L / segments.
  const double fractionPerSegment = c.coreRadiusFraction * c.segments;
  if (!(fractionPerSegment < kMaxRadiusPerSegment))
    fail("\"core.core_radius_fraction\" x \"core.segments\" must be below " +
         formatNumber(kMaxRadiusPerSegment) + " (segments at least 4 core radii long); got " +
         formatNumber(c.coreRadiusFraction) + " x " + std::to_string(c.segments) + " = " +
         formatNumber(fractionPerSegment) + ": lower core.segments or core.core_radius_fraction");
  for (int k = 0; k < 3; ++k)
    checkRange(indexed("core.wind", k), c.wind[k], kWindComponent);
  enumName("core.top", c.top, kTopNames);
}

void validateProfile(const std::string &key, const std::vector<Vec2> &profile) {
  checkMinCount(key, profile.size(), 2, "pair");
  for (std::size_t j = 0; j < profile.size(); ++j) {
    const std::string pair = indexed(key, j);
    checkFinite(pair + ".z", profile[j].x);
    if (j > 0)
      checkIncreasing(pair + ".z", profile[j].x, indexed(key, j - 1) + ".z", profile[j - 1].x,
                      "z");
    checkRange(pair + ".r", profile[j].y, kProfileRadius);
  }
  // Every r_m > 0 does not keep the natural cubic spline through them above 0: sample it.
  const ProfileSpline spline(profile, key);
  for (std::size_t j = 0; j + 1 < profile.size(); ++j)
    for (int k = 1; k < kProfileSamplesPerInterval; ++k) {
      const double w = double(k) / kProfileSamplesPerInterval;
      const double z = profile[j].x + w * (profile[j + 1].x - profile[j].x);
      const double r = spline.radius(z);
      if (!(r > 0.0) || !std::isfinite(r))
        fail(quoted(key) + ": the spline through the points dips to r = " + formatNumber(r) +
             " at z = " + formatNumber(z) + " between " + quoted(indexed(key, j)) + " and " +
             quoted(indexed(key, j + 1)) +
             "; r = f(z) must stay in (0, inf): add points there or smooth the profile");
    }
}

void validateFunnel(const FunnelSettings &f) {
  checkRange("funnel.alpha", f.alpha, kAlpha);
  enumName("funnel.swirl", f.swirl, kSwirlNames);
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

void validateParticles(const ParticleSettings &p, TerrainType terrain) {
  checkRange("particles.per_step", p.perStep, kPerStep);
  checkRange("particles.max", p.max, kMaxParticles);
  const double stateBytes = terrain == TerrainType::Heightfield ? kParticleStateBytesHeightfield
                                                                : kParticleStateBytes;
  const double bytesPerParticle = stateBytes + kParticleOutputBytes;
  if (particleMemoryBytes(p, terrain) > kParticleMemoryCap) {
    std::ostringstream msg;
    msg.precision(3);
    msg << quoted("particles.max") << " = " << p.max << " needs about "
        << double(p.max) * bytesPerParticle / (1024.0 * 1024 * 1024) << " GiB ("
        << bytesPerParticle << " bytes a particle: " << stateBytes << " of state"
        << (terrain == TerrainType::Heightfield ? " with a heightfield terrain" : "") << ", "
        << kParticleOutputBytes << " of output arrays), above the memory cap of 8 GiB: allowed "
           "range [0, "
        << std::int64_t(kParticleMemoryCap / bytesPerParticle) << "]";
    fail(msg.str());
  }
  checkRange("particles.lifetime", p.lifetime, kLifetime);
  checkRange("particles.seed", p.seed, kSeed);
  enumName("particles.emit", p.emit, kEmitNames);
  checkRange("particles.emit_radius_factor", p.emitRadiusFactor, kEmitRadiusFactor);
  enumName("particles.device", p.device, kDeviceNames);
}

void validateTerrain(const TerrainSettings &t) {
  enumName("terrain.type", t.type, kTerrainNames);
  if (t.type == TerrainType::Plane) {
    checkFinite("terrain.point", t.point);
    checkFinite("terrain.normal", t.normal);
    if (t.normal == Vec3(0.0))
      fail("\"terrain.normal\" = " + formatVector(t.normal) + " must be nonzero");
  } else {
    if (t.file.empty())
      fail("\"terrain.file\" is required for a heightfield terrain (a non-empty path)");
    if (t.array.empty())
      fail("\"terrain.array\" must be a non-empty string");
    checkRange("terrain.simplify_error", t.simplifyError, kSimplifyError);
    enumName("terrain.collision", t.collision, kCollisionNames);
  }
}

void checkVector(const std::string &key, const Vec3 &v, const Range &range) {
  checkRange(key + "[0]", v.x, range);
  checkRange(key + "[1]", v.y, range);
  checkRange(key + "[2]", v.z, range);
}

void validateDebris(const DebrisSettings &d) {
  checkRange("debris.count", d.count, kDebrisCount);
  checkRange("debris.mass", d.mass, kDebrisMass);
  checkRange("debris.size", d.size, kDebrisSize);
  checkRange("debris.drag_coefficient", d.dragCoefficient, kDragCoefficient);
  checkRange("debris.air_density", d.airDensity, kAirDensity);
  checkRange("debris.gravity", d.gravity, kGravity);
  checkRange("debris.liftoff_speed", d.liftoffSpeed, kLiftoffSpeed);
  checkRange("debris.restitution", d.restitution, kRestitution);
  checkRange("debris.friction", d.friction, kFriction);
  if (!d.emitAtCore)
    checkVector("debris.emit_center", d.emitCenter, kCoordinate);
  checkRange("debris.emit_radius", d.emitRadius, kEmitRadius);
  checkRange("debris.seed", d.seed, kSeed);
}

void validateSolids(const SolidsSettings &g) {
  enumName("solids.source", g.source, kSolidsSourceNames);
  if (g.source == SolidsSource::File && g.file.empty())
    fail("\"solids.file\" is required for solids.source \"file\" (a non-empty path to a .vtp)");
  checkVector("solids.position", g.position, kCoordinate);
  checkVector("solids.house_size", g.houseSize, kHouseSize);
  checkRange("solids.plank_thickness", g.plankThickness, kPlankThickness);
  checkRange("solids.plank_height", g.plankHeight, kPlankHeight);
  if (g.source == SolidsSource::House) {
    const double smallest = std::min(g.houseSize.x, g.houseSize.y);
    if (!(2.0 * g.plankThickness < smallest))
      fail("\"solids.plank_thickness\" = " + formatNumber(g.plankThickness) +
           " must be below half the house's width and depth: allowed range (0, " +
           formatNumber(0.5 * smallest) + ")");
    if (!(g.plankHeight <= g.houseSize.z))
      fail("\"solids.plank_height\" = " + formatNumber(g.plankHeight) +
           " must not exceed the wall height solids.house_size[2]: allowed range (0, " +
           formatNumber(g.houseSize.z) + "]");
    const double planks = std::ceil(g.houseSize.z / g.plankHeight);
    if (planks > 1000.0)
      fail("\"solids.plank_height\" = " + formatNumber(g.plankHeight) +
           " gives more than 1000 planks per wall: allowed range [" +
           formatNumber(g.houseSize.z / 1000.0) + ", " + formatNumber(g.houseSize.z) + "]");
  }
  checkRange("solids.density", g.density, kDensity);
  checkRange("solids.drag_coefficient", g.dragCoefficient, kDragCoefficient);
  checkRange("solids.air_density", g.airDensity, kAirDensity);
  checkRange("solids.gravity", g.gravity, kGravity);
  checkRange("solids.joint_breaking_force", g.jointBreakingForce, kJointBreakingForce);
  checkRange("solids.friction", g.friction, kFriction);
  checkRange("solids.restitution", g.restitution, kRestitution);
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
/// to T (the same range validateScene() checks).
template <class T> T toInteger(const Json &j, const std::string &key, const IntRange &range) {
  if (!j.is_number_integer())
    typeError(key, "an integer", j);
  if (j.is_number_unsigned()) {
    const auto v = j.get<std::uint64_t>();
    checkRange(key, v, range);
    return static_cast<T>(v);
  }
  const auto v = j.get<std::int64_t>();
  checkRange(key, v, range);
  return static_cast<T>(v);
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

template <class E, std::size_t N>
E toEnum(const Json &j, const std::string &key, const EnumName<E> (&table)[N]) {
  const std::string name = toString(j, key);
  std::string allowed;
  for (const auto &entry : table) {
    if (name == entry.name)
      return entry.value;
    allowed += std::string(allowed.empty() ? "" : ", ") + quoted(entry.name);
  }
  fail(quoted(key) + " = " + quoted(name) + " is not one of " + allowed);
}

/// Calls f(item, "key[i]") for every item of a JSON array.
template <class F>
void forEachItem(const Json &j, const std::string &key, const char *expected, F &&f) {
  if (!j.is_array())
    typeError(key, expected, j);
  for (std::size_t i = 0; i < j.size(); ++i)
    f(j[i], indexed(key, i));
}

/// One JSON object of the scene: checks that it is an object with only allowed keys, then reads
/// its members; a missing member leaves the target at its default.
class Section {
public:
  Section(const Json &j, std::string path, std::vector<std::string> allowed,
          const std::string &context = "")
      : j_(j), path_(std::move(path)) {
    requireObject(j_, path_);
    for (const auto &item : j_.items()) {
      if (std::find(allowed.begin(), allowed.end(), item.key()) != allowed.end())
        continue;
      std::string list;
      for (const auto &name : allowed)
        list += (list.empty() ? "" : ", ") + name;
      fail("unknown key " + quoted(key(item.key())) + (context.empty() ? "" : " " + context) +
           " (allowed: " + list + ")");
    }
  }

  const Json *find(const std::string &name) const {
    const auto it = j_.find(name);
    return it == j_.end() ? nullptr : &*it;
  }
  std::string key(const std::string &name) const { return member(path_, name); }

  void number(const char *name, double &out) const { read(name, out, toNumber); }
  void boolean(const char *name, bool &out) const { read(name, out, toBool); }
  void string(const char *name, std::string &out) const { read(name, out, toString); }
  void vec3(const char *name, Vec3 &out) const {
    read(name, out, [](const Json &j, const std::string &k) {
      return toVector<3>(j, k, "an array of 3 numbers");
    });
  }
  template <class T> void integer(const char *name, T &out, const IntRange &range) const {
    read(name, out,
         [&range](const Json &j, const std::string &k) { return toInteger<T>(j, k, range); });
  }
  template <class E, std::size_t N>
  void enumeration(const char *name, E &out, const EnumName<E> (&table)[N]) const {
    read(name, out, [&table](const Json &j, const std::string &k) { return toEnum(j, k, table); });
  }

private:
  template <class T, class Convert>
  void read(const char *name, T &out, Convert &&convert) const {
    if (const Json *v = find(name))
      out = convert(*v, key(name));
  }

  const Json &j_;
  std::string path_;
};

void readTime(const Json &j, TimeSettings &t) {
  const Section s(j, "time", {"dt", "frame_interval", "frames"});
  s.number("dt", t.dt);
  s.number("frame_interval", t.frameInterval);
  s.integer("frames", t.frames, kFrames);
}

void readCore(const Json &j, CoreSettings &c) {
  const Section s(j, "core",
                  {"points", "interpolation", "closed", "segments", "circulation",
                   "core_radius_fraction", "self_advection", "wind", "top"});
  if (const Json *points = s.find("points")) {
    c.points.clear();
    forEachItem(*points, s.key("points"), "an array of [x, y, z] points",
                [&c](const Json &item, const std::string &key) {
                  c.points.push_back(toVector<3>(item, key, "an [x, y, z] array of 3 numbers"));
                });
  }
  s.enumeration("interpolation", c.interpolation, kInterpolationNames);
  s.boolean("closed", c.closed);
  s.integer("segments", c.segments, kSegmentsOpen);
  s.number("circulation", c.circulation);
  s.number("core_radius_fraction", c.coreRadiusFraction);
  s.boolean("self_advection", c.selfAdvection);
  s.vec3("wind", c.wind);
  s.enumeration("top", c.top, kTopNames);
}

ProfileKeyframe readKeyframe(const Json &j, const std::string &path) {
  const Section s(j, path, {"time", "profile"});
  ProfileKeyframe keyframe;
  s.number("time", keyframe.time);
  const Json *profile = s.find("profile");
  if (!profile)
    fail(quoted(s.key("profile")) + " is required");
  forEachItem(*profile, s.key("profile"), "an array of [z, r] pairs",
              [&keyframe](const Json &item, const std::string &key) {
                keyframe.profile.push_back(toVector<2>(item, key, "a [z, r] pair of numbers"));
              });
  return keyframe;
}

void readFunnel(const Json &j, FunnelSettings &f) {
  const Section s(j, "funnel", {"alpha", "swirl", "keyframes"});
  s.number("alpha", f.alpha);
  s.enumeration("swirl", f.swirl, kSwirlNames);
  if (const Json *keyframes = s.find("keyframes")) {
    f.keyframes.clear();
    forEachItem(*keyframes, s.key("keyframes"), "an array of keyframe objects",
                [&f](const Json &item, const std::string &key) {
                  f.keyframes.push_back(readKeyframe(item, key));
                });
  }
}

void readParticles(const Json &j, ParticleSettings &p) {
  const Section s(j, "particles",
                  {"per_step", "max", "lifetime", "seed", "emit", "emit_radius_factor", "device"});
  s.integer("per_step", p.perStep, kPerStep);
  s.integer("max", p.max, kMaxParticles);
  s.number("lifetime", p.lifetime);
  s.integer("seed", p.seed, kSeed);
  s.enumeration("emit", p.emit, kEmitNames);
  s.number("emit_radius_factor", p.emitRadiusFactor);
  s.enumeration("device", p.device, kDeviceNames);
}

std::string resolvePath(const std::string &file, const std::string &baseDir) {
  namespace fs = std::filesystem;
  if (file.empty() || baseDir.empty() || fs::path(file).is_absolute())
    return file;
  return (fs::path(baseDir) / file).string();
}

void readTerrain(const Json &j, const std::string &baseDir, TerrainSettings &t) {
  // The type decides which other keys exist, so it is read first.
  requireObject(j, "terrain");
  if (const auto type = j.find("type"); type != j.end())
    t.type = toEnum(*type, "terrain.type", kTerrainNames);
  if (t.type == TerrainType::Plane) {
    const Section s(j, "terrain", {"type", "point", "normal"}, "for a plane terrain");
    s.vec3("point", t.point);
    s.vec3("normal", t.normal);
  } else {
    const Section s(j, "terrain", {"type", "file", "array", "simplify_error", "collision"},
                    "for a heightfield terrain");
    s.string("file", t.file);
    s.string("array", t.array);
    s.number("simplify_error", t.simplifyError);
    s.enumeration("collision", t.collision, kCollisionNames);
    t.file = resolvePath(t.file, baseDir);
  }
}

void readDebris(const Json &j, DebrisSettings &d) {
  const Section s(j, "debris",
                  {"count", "mass", "size", "drag_coefficient", "air_density", "gravity",
                   "liftoff_speed", "restitution", "friction", "emit_center", "emit_radius",
                   "seed"});
  s.integer("count", d.count, kDebrisCount);
  s.number("mass", d.mass);
  s.number("size", d.size);
  s.number("drag_coefficient", d.dragCoefficient);
  s.number("air_density", d.airDensity);
  s.number("gravity", d.gravity);
  s.number("liftoff_speed", d.liftoffSpeed);
  s.number("restitution", d.restitution);
  s.number("friction", d.friction);
  if (s.find("emit_center")) {
    s.vec3("emit_center", d.emitCenter);
    d.emitAtCore = false;
  }
  s.number("emit_radius", d.emitRadius);
  s.integer("seed", d.seed, kSeed);
}

void readSolids(const Json &j, const std::string &baseDir, SolidsSettings &g) {
  const Section s(j, "solids",
                  {"source", "file", "position", "house_size", "plank_thickness", "plank_height",
                   "density", "drag_coefficient", "air_density", "gravity",
                   "joint_breaking_force", "anchor_to_ground", "friction", "restitution"});
  s.enumeration("source", g.source, kSolidsSourceNames);
  s.string("file", g.file);
  g.file = resolvePath(g.file, baseDir);
  s.vec3("position", g.position);
  s.vec3("house_size", g.houseSize);
  s.number("plank_thickness", g.plankThickness);
  s.number("plank_height", g.plankHeight);
  s.number("density", g.density);
  s.number("drag_coefficient", g.dragCoefficient);
  s.number("air_density", g.airDensity);
  s.number("gravity", g.gravity);
  s.number("joint_breaking_force", g.jointBreakingForce);
  s.boolean("anchor_to_ground", g.anchorToGround);
  s.number("friction", g.friction);
  s.number("restitution", g.restitution);
}

void readScene(const Json &doc, const std::string &baseDir, Scene &scene) {
  const Section s(doc, "",
                  {"version", "name", "description", "time", "core", "funnel", "particles",
                   "terrain", "debris", "solids"});
  s.integer("version", scene.version, kVersion);
  s.string("name", scene.name);
  s.string("description", scene.description);
  if (const Json *v = s.find("time"))
    readTime(*v, scene.time);
  if (const Json *v = s.find("core"))
    readCore(*v, scene.core);
  if (const Json *v = s.find("funnel"))
    readFunnel(*v, scene.funnel);
  if (const Json *v = s.find("particles"))
    readParticles(*v, scene.particles);
  if (const Json *v = s.find("terrain"))
    readTerrain(*v, baseDir, scene.terrain);
  if (const Json *v = s.find("debris"))
    readDebris(*v, scene.debris);
  if (const Json *v = s.find("solids"))
    readSolids(*v, baseDir, scene.solids);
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

} // namespace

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
    fail(e.what());
  }
  const double length = polylineLength(points, c.closed);
  s.segmentLength = length / c.segments;
  s.coreRadius = c.coreRadiusFraction * length;
  const double kPiValue = 3.14159265358979323846;
  const double k = kPiValue / s.segmentLength;
  s.omega = std::abs(c.circulation) / (4.0 * kPiValue) * k * k *
            std::max(std::log(s.segmentLength / s.coreRadius), 1.0);
  s.dtMax = c.selfAdvection && s.omega > 0.0 ? kStabilityConstant / s.omega
                                             : std::numeric_limits<double>::infinity();
  return s;
}

double particleMemoryBytes(const ParticleSettings &particles, TerrainType terrain) {
  const double state = terrain == TerrainType::Heightfield ? kParticleStateBytesHeightfield
                                                           : kParticleStateBytes;
  return double(std::max(particles.max, 0)) * (state + kParticleOutputBytes);
}

Scene defaultScene() {
  Scene scene;
  scene.core.points = {{0.0, 0.0, 0.0}, {60.0, 0.0, 300.0}, {200.0, 40.0, 650.0},
                       {260.0, 80.0, 1000.0}};
  scene.funnel.keyframes = {
      ProfileKeyframe{0.0, {{0.0, 40.0}, {250.0, 60.0}, {600.0, 110.0}, {1000.0, 180.0}}}};
  return scene;
}

void validateScene(const Scene &scene) {
  checkRange("version", scene.version, kVersion);
  validateTime(scene.time);
  validateCore(scene.core);
  validateFunnel(scene.funnel);
  validateParticles(scene.particles, scene.terrain.type);
  validateTerrain(scene.terrain);
  validateDebris(scene.debris);
  validateSolids(scene.solids);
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
    fail(msg.str());
  }
  // The particle ids of the last step of the run: step · per_step + i < 2^53.
  const double steps = double(scene.time.frames) * std::round(scene.time.frameInterval / scene.time.dt);
  if (steps * double(scene.particles.perStep) > kMaxParticleId)
    fail("\"particles.per_step\" = " + std::to_string(scene.particles.perStep) + " over " +
         formatNumber(steps) + " substeps (time.frames x time.frame_interval / time.dt) gives " +
         "particle ids above 2^53: per_step x substeps must be in [0, 2^53]");
}

void validateDebrisSettings(const DebrisSettings &debris) { validateDebris(debris); }
void validateSolidsSettings(const SolidsSettings &solids) { validateSolids(solids); }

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
    const std::string message = e.what();
    const std::string own = "scene: ";
    throw Error(prefix + (message.compare(0, own.size(), own) == 0 ? message.substr(own.size())
                                                                    : message));
  }
}

std::string sceneToJson(const Scene &scene) {
  const TimeSettings &t = scene.time;
  const CoreSettings &c = scene.core;
  const FunnelSettings &f = scene.funnel;
  const ParticleSettings &p = scene.particles;
  const TerrainSettings &g = scene.terrain;

  OrderedJson points = OrderedJson::array();
  for (const Vec3 &q : c.points)
    points.push_back(toJson(q));
  OrderedJson keyframes = OrderedJson::array();
  for (const ProfileKeyframe &k : f.keyframes) {
    OrderedJson profile = OrderedJson::array();
    for (const Vec2 &zr : k.profile)
      profile.push_back(OrderedJson::array({zr.x, zr.y}));
    keyframes.push_back({{"time", k.time}, {"profile", profile}});
  }
  OrderedJson terrain = {{"type", enumName("terrain.type", g.type, kTerrainNames)}};
  if (g.type == TerrainType::Plane) {
    terrain["point"] = toJson(g.point);
    terrain["normal"] = toJson(g.normal);
  } else {
    terrain["file"] = g.file;
    terrain["array"] = g.array;
    terrain["simplify_error"] = g.simplifyError;
    terrain["collision"] = enumName("terrain.collision", g.collision, kCollisionNames);
  }

  const DebrisSettings &d = scene.debris;
  OrderedJson debris = {{"count", d.count},
                        {"mass", d.mass},
                        {"size", d.size},
                        {"drag_coefficient", d.dragCoefficient},
                        {"air_density", d.airDensity},
                        {"gravity", d.gravity},
                        {"liftoff_speed", d.liftoffSpeed},
                        {"restitution", d.restitution},
                        {"friction", d.friction}};
  if (!d.emitAtCore)
    debris["emit_center"] = toJson(d.emitCenter);
  debris["emit_radius"] = d.emitRadius;
  debris["seed"] = d.seed;
  const SolidsSettings &b = scene.solids;
  OrderedJson solids = {{"source", enumName("solids.source", b.source, kSolidsSourceNames)}};
  if (b.source == SolidsSource::File)
    solids["file"] = b.file;
  solids["position"] = toJson(b.position);
  solids["house_size"] = toJson(b.houseSize);
  solids["plank_thickness"] = b.plankThickness;
  solids["plank_height"] = b.plankHeight;
  solids["density"] = b.density;
  solids["drag_coefficient"] = b.dragCoefficient;
  solids["air_density"] = b.airDensity;
  solids["gravity"] = b.gravity;
  solids["joint_breaking_force"] = b.jointBreakingForce;
  solids["anchor_to_ground"] = b.anchorToGround;
  solids["friction"] = b.friction;
  solids["restitution"] = b.restitution;

  const OrderedJson doc = {
      {"version", scene.version},
      {"name", scene.name},
      {"description", scene.description},
      {"time", {{"dt", t.dt}, {"frame_interval", t.frameInterval}, {"frames", t.frames}}},
      {"core",
       {{"points", points},
        {"interpolation", enumName("core.interpolation", c.interpolation, kInterpolationNames)},
        {"closed", c.closed},
        {"segments", c.segments},
        {"circulation", c.circulation},
        {"core_radius_fraction", c.coreRadiusFraction},
        {"self_advection", c.selfAdvection},
        {"wind", toJson(c.wind)},
        {"top", enumName("core.top", c.top, kTopNames)}}},
      {"funnel",
       {{"alpha", f.alpha},
        {"swirl", enumName("funnel.swirl", f.swirl, kSwirlNames)},
        {"keyframes", keyframes}}},
      {"particles",
       {{"per_step", p.perStep},
        {"max", p.max},
        {"lifetime", p.lifetime},
        {"seed", p.seed},
        {"emit", enumName("particles.emit", p.emit, kEmitNames)},
        {"emit_radius_factor", p.emitRadiusFactor},
        {"device", enumName("particles.device", p.device, kDeviceNames)}}},
      {"terrain", terrain},
      {"debris", debris},
      {"solids", solids}};
  try {
    return compactFlatArrays(doc.dump(2)) + "\n";
  } catch (const OrderedJson::exception &e) { // a string member that is not valid UTF-8
    fail(std::string("cannot be written as JSON: ") + e.what());
  }
}

} // namespace tf
