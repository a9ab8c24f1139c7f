// Bad input of every class (Documentation/reliability.md): each one is rejected with a
// tf::Error that names the parameter and its allowed range, and nothing crashes, hangs or
// produces NaN. The command-line and pvpython sides of the same classes are in
// Testing/Python/TestTornadoCLI.py and TestTornadoErrors.py.
#include "Error.h"
#include "Format.h"
#include "Core/CurveResampling.h"
#include "Core/Filament.h"
#include "Funnel/ProfilePresets.h"
#include "Scene/Scene.h"
#include "TornadoSimulation.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

namespace {

using namespace tf;
namespace fs = std::filesystem;

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

std::string errorOf(const std::function<void()> &f) {
  try {
    f();
  } catch (const Error &e) {
    return e.what();
  }
  return "(no error)";
}

void expectMessage(const std::string &message, const std::vector<std::string> &parts) {
  for (const std::string &part : parts)
    EXPECT_NE(message.find(part), std::string::npos)
        << "message: " << message << "\nexpected to contain: " << part;
}

std::string validateError(const Scene &s) {
  return errorOf([&] { validateScene(s); });
}

std::string simulationError(const Scene &s) {
  return errorOf([&] { TornadoSimulation sim(s); });
}

class TempDir {
public:
  TempDir() {
    const auto *info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("TestReliability_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  std::string write(const std::string &name, const std::string &text) const {
    const fs::path file = path_ / name;
    std::ofstream(file, std::ios::binary) << text;
    return file.string();
  }
  const fs::path &path() const { return path_; }

private:
  fs::path path_;
};

// --- NaN and inf anywhere ----------------------------------------------------------------------

struct NumberField {
  const char *key;                       // what the message must name
  std::function<void(Scene &, double)> set;
};

const std::vector<NumberField> &numberFields() {
  static const std::vector<NumberField> fields = {
      {"\"time.dt\"", [](Scene &s, double v) { s.time.dt = v; }},
      {"\"time.frame_interval\"", [](Scene &s, double v) { s.time.frameInterval = v; }},
      {"\"core.points[0]\"", [](Scene &s, double v) { s.core.points[0].x = v; }},
      {"\"core.points[2]\"", [](Scene &s, double v) { s.core.points[2].z = v; }},
      {"\"core.circulation\"", [](Scene &s, double v) { s.core.circulation = v; }},
      {"\"core.core_radius_fraction\"", [](Scene &s, double v) { s.core.coreRadiusFraction = v; }},
      {"\"core.wind[1]\"", [](Scene &s, double v) { s.core.wind.y = v; }},
      {"\"funnel.alpha\"", [](Scene &s, double v) { s.funnel.alpha = v; }},
      {"\"funnel.keyframes[0].time\"", [](Scene &s, double v) { s.funnel.keyframes[0].time = v; }},
      {"\"funnel.keyframes[0].profile[1].z\"",
       [](Scene &s, double v) { s.funnel.keyframes[0].profile[1].x = v; }},
      {"\"funnel.keyframes[0].profile[2].r\"",
       [](Scene &s, double v) { s.funnel.keyframes[0].profile[2].y = v; }},
      {"\"particles.lifetime\"", [](Scene &s, double v) { s.particles.lifetime = v; }},
      {"\"particles.emit_radius_factor\"",
       [](Scene &s, double v) { s.particles.emitRadiusFactor = v; }},
      {"\"terrain.point\"", [](Scene &s, double v) { s.terrain.point.z = v; }},
      {"\"terrain.normal\"", [](Scene &s, double v) { s.terrain.normal.x = v; }},
  };
  return fields;
}

TEST(BadInput, NonFiniteNumberAnywhereNamesTheKey) {
  for (const NumberField &field : numberFields())
    for (double v : {kNaN, kInf, -kInf}) {
      SCOPED_TRACE(std::string(field.key) + " = " + std::to_string(v));
      Scene s = defaultScene();
      field.set(s, v);
      const std::string message = validateError(s);
      expectMessage(message, {field.key});
      // Either "must be finite" or a range that the value is not in.
      EXPECT_TRUE(message.find("finite") != std::string::npos ||
                  message.find("out of range") != std::string::npos ||
                  message.find("must be greater than") != std::string::npos)
          << message;
      // The simulation (the ParaView source's and the CLI's path) refuses it the same way.
      EXPECT_EQ(simulationError(s), message);
    }
}

// --- zero or negative radii, circulation, dt ----------------------------------------------------

TEST(BadInput, ZeroOrNegativeRadiiCirculationAndDt) {
  struct Case {
    std::function<void(Scene &)> set;
    std::vector<std::string> parts;
  };
  const std::vector<Case> cases = {
      {[](Scene &s) { s.core.coreRadiusFraction = 0.0; },
       {"\"core.core_radius_fraction\" = 0", "(0, 0.05]"}},
      {[](Scene &s) { s.core.coreRadiusFraction = -0.001; },
       {"\"core.core_radius_fraction\" = -0.001", "(0, 0.05]"}},
      {[](Scene &s) { s.funnel.keyframes[0].profile[0].y = 0.0; },
       {"\"funnel.keyframes[0].profile[0].r\" = 0", "(0, inf)"}},
      {[](Scene &s) { s.funnel.keyframes[0].profile[3].y = -10.0; },
       {"\"funnel.keyframes[0].profile[3].r\" = -10", "(0, inf)"}},
      {[](Scene &s) { s.particles.emitRadiusFactor = 0.0; },
       {"\"particles.emit_radius_factor\" = 0", "(0, 100]"}},
      {[](Scene &s) { s.core.circulation = 0.0; },
       {"\"core.circulation\" = 0", "[-1e8, 1e8], not 0"}},
      {[](Scene &s) { s.time.dt = 0.0; }, {"\"time.dt\" = 0", "(0, 1]"}},
      {[](Scene &s) { s.time.dt = -1e-3; }, {"\"time.dt\" = -0.001", "(0, 1]"}},
      {[](Scene &s) { s.time.frameInterval = 0.0; }, {"\"time.frame_interval\" = 0", "(0, 3600]"}},
      {[](Scene &s) { s.particles.lifetime = -1.0; }, {"\"particles.lifetime\" = -1", "(0, 1e6]"}},
  };
  for (const Case &c : cases) {
    Scene s = defaultScene();
    c.set(s);
    expectMessage(validateError(s), c.parts);
  }
  // A negative circulation is a sense of rotation (theory.md §2), not an error.
  Scene s = defaultScene();
  s.core.circulation = -1000.0;
  EXPECT_EQ(validateError(s), "(no error)");
}

// --- non-increasing profile z, keyframe times out of order -------------------------------------

TEST(BadInput, NonIncreasingProfileZ) {
  Scene s = defaultScene();
  s.funnel.keyframes[0].profile[2].x = s.funnel.keyframes[0].profile[1].x; // equal z
  expectMessage(validateError(s),
                {"\"funnel.keyframes[0].profile[2].z\" = 150", "\"funnel.keyframes[0].profile[1].z\"",
                 "strictly increasing"});
}

TEST(BadInput, KeyframeTimesOutOfOrder) {
  Scene s = defaultScene();
  s.funnel.keyframes.push_back({5.0, s.funnel.keyframes[0].profile});
  s.funnel.keyframes.push_back({2.0, s.funnel.keyframes[0].profile});
  expectMessage(validateError(s), {"\"funnel.keyframes[2].time\" = 2",
                                   "\"funnel.keyframes[1].time\" = 5", "strictly increasing"});
  s.funnel.keyframes[2].time = 5.0; // equal times
  expectMessage(validateError(s), {"\"funnel.keyframes[2].time\" = 5", "strictly increasing"});
}

TEST(BadInput, ProfileSplineDippingBelowZero) {
  // Every r_m > 0, but the natural cubic through them overshoots below zero.
  Scene s = defaultScene();
  s.funnel.keyframes[0].profile = {{0, 1}, {1, 100}, {2, 1}, {3, 100}, {3.1, 0.5}};
  expectMessage(validateError(s), {"\"funnel.keyframes[0].profile\"", "dips to r = -",
                                   "must stay in (0, inf)"});
}

// --- huge particle counts: the memory estimate against the cap ---------------------------------

TEST(BadInput, HugeParticleCountIsCheckedAgainstTheMemoryCap) {
  Scene s = defaultScene();
  s.particles.condensationMax = 0; // the dust's cap alone, then both below
  const int limit = int(kParticleMemoryCapBytes / 176.0);
  s.particles.max = 100000000;
  expectMessage(validateError(s), {"\"particles.max\" = 100000000", "GiB",
                                   "memory cap of 8 GiB",
                                   "allowed range [0, " + std::to_string(limit) + "]"});
  s.particles.max = limit + 1;
  expectMessage(validateError(s), {"\"particles.max\"", "memory cap"});
  s.particles.max = limit;
  EXPECT_EQ(validateError(s), "(no error)");
  EXPECT_LE(particleMemoryBytes(s.particles), kParticleMemoryCapBytes);
  // The two kinds' caps count together: one condensation particle more passes the cap.
  s.particles.condensationMax = 1;
  expectMessage(validateError(s), {"\"particles.max\"", "condensation_max = 1", "memory cap",
                                   "for the two together"});
  s.particles.max = limit - 1;
  EXPECT_EQ(validateError(s), "(no error)");
  s.particles.condensationMax = 0;
  s.particles.max = limit;
  // With a heightfield terrain a particle keeps 64 bytes of state (no hint, the positions
  // before the step): 192 bytes a particle, a lower cap, named in the message.
  s.terrain.type = TerrainType::Heightfield;
  const int heightfieldLimit = int(kParticleMemoryCapBytes / 192.0);
  EXPECT_LT(heightfieldLimit, limit);
  EXPECT_DOUBLE_EQ(particleMemoryBytes(s.particles, TerrainType::Heightfield),
                   192.0 * double(s.particles.max));
  s.particles.max = heightfieldLimit + 1;
  expectMessage(validateError(s), {"\"particles.max\"", "64 of state with a heightfield terrain",
                                   "allowed range [0, " + std::to_string(heightfieldLimit) + "]"});
}

TEST(BadInput, SubstepCountsAndParticleIdsStayInRange) {
  Scene s = defaultScene();
  s.time.dt = 1e-9;
  s.time.frameInterval = 3600.0; // 3.6e12 substeps a frame
  expectMessage(validateError(s), {"\"time.frame_interval\" / \"time.dt\"", "[1, 1e6]"});
  s.time.dt = 5e-324; // a denormal: the ratio is inf
  expectMessage(validateError(s), {"\"time.frame_interval\" / \"time.dt\"", "[1, 1e6]"});

  Scene t = defaultScene();
  t.time.frames = 1000000;
  t.time.dt = 1e-6;
  t.time.frameInterval = 1.0; // 1e12 substeps in all
  t.particles.perStep = 10000000;
  expectMessage(validateError(t), {"\"particles.per_step\"", "2^53"});
}

// --- a dt too large for the core's stability ---------------------------------------------------

// The dt limit the check states, read back from its message "allowed range (0, X] s".
double statedLimit(const std::string &message) {
  const std::string tag = "allowed range (0, ";
  const std::size_t at = message.find(tag);
  if (at == std::string::npos)
    return kNaN;
  return std::strtod(message.c_str() + at + tag.size(), nullptr);
}

TEST(Stability, TooLargeDtIsRejectedWithTheCriterionsNumbers) {
  Scene s = defaultScene();
  s.core.circulation = 1e5;
  s.core.segments = 128;
  s.time.dt = 0.04;
  s.time.frameInterval = 0.04;
  const std::string message = simulationError(s);
  expectMessage(message, {"\"time.dt\" = 0.04", "too large for the core's stability",
                          "allowed range (0, ", "w dt <= 4", "rad/s"});
  const double limit = statedLimit(message);
  ASSERT_TRUE(limit > 0.0 && limit < 0.04) << message;
  // Just below the stated limit is accepted.
  s.time.dt = 0.9 * limit;
  s.time.frameInterval = 10 * s.time.dt;
  EXPECT_EQ(simulationError(s), "(no error)");
  // A static core (wind only) has no such limit.
  s.core.selfAdvection = false;
  s.time.dt = 0.04;
  s.time.frameInterval = 0.04;
  EXPECT_EQ(simulationError(s), "(no error)");
}

// The zig-zag amplitude of a polyline: the largest |second difference| minus the neighbour's.
double zigzag(const std::vector<Vec3> &q) {
  double m = 0.0;
  for (std::size_t i = 1; i + 2 < q.size(); ++i) {
    const Vec3 d0 = q[i] - 0.5 * (q[i - 1] + q[i + 1]);
    const Vec3 d1 = q[i + 1] - 0.5 * (q[i] + q[i + 2]);
    m = std::max(m, glm::length(d0 - d1));
  }
  return m;
}

// Growth of a 1e-4 ℓ zig-zag on a vertical core standing on the ground over `steps` RK4 steps
// (no remeshing), or inf when it blew up.
double zigzagGrowth(const FilamentParams &base, int segments, double height, double dt, int steps) {
  FilamentParams p = base;
  p.targetSegmentLength = 0.0;
  Filament f;
  const double ell = height / segments;
  for (int i = 0; i <= segments; ++i) {
    const double s = i == 0 ? 0.0 : (i % 2 ? 1.0 : -1.0) * 1e-4 * ell;
    f.points.push_back(Vec3(s, 0.5 * s, height * i / segments));
  }
  FilamentDynamics d(p);
  d.anchorEnds(f, 1e-6 * ell);
  const double a0 = zigzag(f.points);
  try {
    for (int k = 0; k < steps; ++k)
      d.step(f, dt, k * dt);
  } catch (const Error &) {
    return kInf;
  }
  const double a1 = zigzag(f.points);
  return std::isfinite(a1) ? a1 / a0 : kInf;
}

TEST(Stability, TheStatedLimitIsStableAndThriceItIsNot) {
  // The measured constant (Documentation/reliability.md): RK4 on the shortest waves goes unstable
  // at w dt = 8.4-9.4; the check allows w dt <= 4. At the stated limit a zig-zag perturbation
  // must not grow; at 3x the limit (w dt = 12) it must.
  for (int segments : {32, 64}) {
    Scene s = defaultScene();
    s.core.points = {{0, 0, 0}, {0, 0, 1000}};
    s.core.interpolation = CurveInterpolation::Polyline;
    s.core.segments = segments;
    s.core.circulation = 25000.0;
    s.time.dt = 1.0;
    s.time.frameInterval = 1.0;
    const std::string message = simulationError(s);
    const double limit = statedLimit(message);
    ASSERT_TRUE(limit > 0.0) << message;
    const double a = s.core.coreRadiusFraction * 1000.0;
    const FilamentParams p = TornadoSimulation::filamentParams(s, a);
    const double atLimit = zigzagGrowth(p, segments, 1000.0, limit, 600);
    const double beyond = zigzagGrowth(p, segments, 1000.0, 3.0 * limit, 600);
    SCOPED_TRACE("segments " + std::to_string(segments) + ", stated limit " + std::to_string(limit));
    EXPECT_LT(atLimit, 2.0) << "the zig-zag grows at the stated limit";
    EXPECT_GT(beyond, 100.0) << "3x the stated limit is still stable: the check is far too strict";
  }
}

// --- a filament blow-up during a run -----------------------------------------------------------

Scene blowUpScene() {
  // A kinked core lying 1-1.5 m above the ground with a strong circulation: the core and its
  // image wind around each other and the remeshing multiplies the vertices (as in
  // Testing/Data/scenes/bad_blowup.json).
  Scene s = defaultScene();
  s.core.points = {{0, 0, 1}, {500, 0, 1.5}, {1000, 0, 1}};
  s.core.interpolation = CurveInterpolation::Polyline;
  s.core.segments = 64;
  s.core.circulation = 1e5;
  s.core.top = TopMode::Free;
  s.particles.perStep = 0;
  s.particles.condensationPerStep = 0;
  return s;
}

TEST(BadInput, FilamentBlowUpStopsTheRunWithAnError) {
  TornadoSimulation sim(blowUpScene());
  const auto start = std::chrono::steady_clock::now();
  const std::string message = errorOf([&] { sim.advanceTo(sim.frameCount() - 1); });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  expectMessage(message, {"core: the filament blew up at t = "});
  EXPECT_LT(seconds, 60.0) << "the blow-up took long to be reported";
  for (const Vec3 &q : sim.core().points)
    (void)q; // the state after the error is not used; it must only not crash
}

// What the blow-up message asks to change (theory.md, "The core's own step"): the core keeps
// its own step within its stable step, so a smaller time.dt helps only where the core had to
// take time.dt above it. blowUpScene blows up at t ≈ 0.05 s whatever time.dt: at 1 ms the step
// is within the bound, and the message says that time.dt does not help; at 2 ms the bound has
// fallen below time.dt there, and the message names a time.dt within it — following that
// advice (1 ms) gives a step within the bound.
TEST(BadInput, ABlownUpCoreSaysWhetherTimeDtHelps) {
  auto messageAt = [](double dt) {
    Scene s = blowUpScene();
    s.time.dt = dt;
    TornadoSimulation sim(s);
    return errorOf([&] { sim.advanceTo(sim.frameCount() - 1); });
  };
  const std::string within = messageAt(1e-3);
  expectMessage(within, {"core: the filament blew up at t = ", "was within the core's stable step",
                         "a smaller time.dt does not help", "core.circulation",
                         "core.core_radius_fraction"});
  EXPECT_EQ(within.find("set time.dt"), std::string::npos) << within;
  const std::string above = messageAt(2e-3);
  expectMessage(above, {"core: the filament blew up at t = ", "time.dt = 0.002 s, is above the "
                        "core's stable step", "set time.dt to at most ", "core.circulation"});
  const std::size_t at = above.find("to at most ");
  ASSERT_NE(at, std::string::npos);
  const double most = std::stod(above.substr(at + std::strlen("to at most ")));
  EXPECT_GT(most, 1e-3) << above;
  EXPECT_LT(most, 2e-3) << above;
}

// --- empty and degenerate inputs ---------------------------------------------------------------

TEST(BadInput, EmptyAndDegenerateCores) {
  Scene s = defaultScene();
  s.core.points.clear();
  expectMessage(validateError(s), {"\"core.points\" has 0 points, needs at least 2"});
  s.core.points = {{1, 2, 3}};
  expectMessage(validateError(s), {"\"core.points\" has 1 point, needs at least 2"});
  s.core.points = {{0, 0, 0}, {0, 0, 0}};
  expectMessage(validateError(s), {"\"core.points[1]\" coincides with \"core.points[0]\""});
  s.core.points = {{0, 0, 0}, {0, 0, 1e-300}};
  expectMessage(validateError(s), {"core.points"});
  s.core.points.assign(100001, Vec3(0.0));
  for (std::size_t i = 0; i < s.core.points.size(); ++i)
    s.core.points[i] = Vec3(0.0, 0.0, double(i));
  expectMessage(validateError(s), {"\"core.points\" has 100001 points, more than the allowed 100000"});

  Scene t = defaultScene();
  t.funnel.keyframes.clear();
  expectMessage(validateError(t), {"\"funnel.keyframes\" has 0 keyframes, needs at least 1"});
  t = defaultScene();
  t.funnel.keyframes[0].profile.resize(1);
  expectMessage(validateError(t), {"\"funnel.keyframes[0].profile\" has 1 pair, needs at least 2"});
  t = defaultScene();
  t.terrain.normal = Vec3(0.0);
  expectMessage(validateError(t), {"\"terrain.normal\"", "nonzero"});
}

TEST(BadInput, CoreReadBackFromAPipelineIsChecked) {
  const Scene s = defaultScene();
  const double a = 0.5;
  expectMessage(errorOf([&] { CoreFlowSnapshot(s, {}, a, 0.0); }), {"core points", "at least 2"});
  expectMessage(errorOf([&] { CoreFlowSnapshot(s, {{0, 0, 0}, {0, 0, kNaN}}, a, 0.0); }),
                {"core points", "not finite"});
  expectMessage(errorOf([&] { CoreFlowSnapshot(s, {{0, 0, 0}, {0, 0, 0}}, a, 0.0); }),
                {"core points", "coincides"});
  expectMessage(errorOf([&] { CoreFlowSnapshot(s, {{0, 0, 0}, {0, 0, 9}}, kNaN, 0.0); }),
                {"core radius"});
  expectMessage(errorOf([&] { CoreFlowSnapshot(s, {{0, 0, 0}, {0, 0, 9}}, a, kInf); }), {"time"});
}

// --- one number format and the key of the value -------------------------------------------------

/// The error `f` throws ("(no error)" as its message when it throws none).
Error caught(const std::function<void()> &f) {
  try {
    f();
  } catch (const Error &e) {
    return e;
  }
  return Error("(no error)");
}

TEST(Messages, OneNumberFormatter) {
  EXPECT_EQ(formatNumber(0.1), "0.1");
  EXPECT_EQ(formatNumber(0.001), "0.001");
  EXPECT_EQ(formatNumber(1e8), "1e8");
  EXPECT_EQ(formatNumber(-2.5e-7), "-2.5e-7");
  EXPECT_EQ(formatNumber(0.0), "0");
  EXPECT_EQ(formatNumber(kNaN), "nan");
  EXPECT_EQ(formatNumber(-kInf), "-inf");
  EXPECT_EQ(std::stod(formatNumber(1.0 / 3.0)), 1.0 / 3.0); // reads back to the same double
  EXPECT_EQ(formatVector(Vec3(0.5, -1.0, 1e-3)), "(0.5, -1, 0.001)");
}

TEST(Messages, EngineErrorsWriteNumbersShortestAndNameTheirKey) {
  const Scene s = defaultScene();
  // Numbers as formatNumber writes them, never std::to_string's six decimals.
  const std::string radius =
      errorOf([&] { CoreFlowSnapshot(s, {{0, 0, 0}, {0, 0, 9}}, -0.1, 0.0); });
  expectMessage(radius, {"core radius", "got -0.1"});
  EXPECT_EQ(radius.find("0.100000"), std::string::npos) << radius;
  expectMessage(errorOf([&] { CoreFlowSnapshot(s, {{0, 0, 0}, {0, 0, 9}}, 0.5, kInf); }),
                {"time must be finite, got inf"});
  const Error preset = caught([] { (void)presetProfile(ProfilePreset::Cone, 0.25, -1.0); });
  expectMessage(preset.what(), {"preset.base_radius: must be finite and > 0 (got -1)"});
  EXPECT_EQ(preset.key(), "preset.base_radius");
  EXPECT_EQ(preset.value(), "-1");

  // An error about a scene key carries the key and the value.
  Scene closed = s;
  closed.core.closed = true;
  const Error funnel = caught([&] { CoreFlowSnapshot(closed, {{0, 0, 0}, {0, 0, 9}}, 0.5, 0.0); });
  expectMessage(funnel.what(), {"core.closed = true", "has no funnel"});
  EXPECT_EQ(funnel.key(), "core.closed");
  EXPECT_EQ(funnel.value(), "true");

  Scene vti = s;
  vti.terrain.type = TerrainType::Heightfield;
  vti.terrain.file = "dem.vti";
  const Error file = caught([&] { (void)TornadoSimulation::loadTerrain(vti); });
  expectMessage(file.what(), {"\"terrain.file\" = \"dem.vti\"", "reads .csv files"});
  EXPECT_EQ(file.key(), "terrain.file");
  EXPECT_EQ(file.value(), "\"dem.vti\"");

  Scene csv = vti;
  csv.terrain.file = "no-such-terrain.csv";
  const Error missing = caught([&] { (void)TornadoSimulation::loadTerrain(csv); });
  expectMessage(missing.what(), {"cannot open", "no-such-terrain.csv"});
  EXPECT_EQ(missing.key(), "terrain.file");
  EXPECT_EQ(missing.value(), "\"no-such-terrain.csv\"");

  const Error coincident = caught([] {
    (void)resampleCurve({{0, 0, 0}, {0, 0, 0}, {0, 0, 5}}, CurveInterpolation::Polyline, false, 4);
  });
  expectMessage(coincident.what(), {"core.points[1] coincides with core.points[0]"});
  EXPECT_EQ(coincident.key(), "core.points[1]");
  EXPECT_EQ(coincident.value(), "(0, 0, 0)");
}

// --- missing, unreadable or truncated files ----------------------------------------------------

TEST(BadInput, MissingUnreadableAndTruncatedFiles) {
  TempDir dir;
  const std::string missing = (dir.path() / "none.json").string();
  expectMessage(errorOf([&] { (void)loadSceneFile(missing); }), {missing, "cannot be read"});
  const std::string folder = dir.path().string();
  expectMessage(errorOf([&] { (void)loadSceneFile(folder); }), {"cannot be read"});
  // A FIFO would block an open() for reading forever: refused without opening.
  const std::string fifo = (dir.path() / "pipe.json").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expectMessage(errorOf([&] { (void)loadSceneFile(fifo); }), {"not a regular file"});
  // A device that never ends.
  expectMessage(errorOf([&] { (void)loadSceneFile("/dev/zero"); }), {"not a regular file"});
  // Every truncation of a valid scene is an error naming the file, never a crash.
  const std::string text = sceneToJson(defaultScene());
  const std::size_t end = text.find_last_of('}'); // cut before the last brace: never complete
  for (std::size_t n = 0; n <= end; n += 7) {
    const std::string path = dir.write("cut.json", text.substr(0, n));
    const std::string message = errorOf([&] { (void)loadSceneFile(path); });
    EXPECT_NE(message.find(path), std::string::npos) << n << ": " << message;
  }
  // Binary garbage.
  std::string garbage(4096, '\0');
  for (std::size_t i = 0; i < garbage.size(); ++i)
    garbage[i] = char((i * 2654435761u) >> 13);
  const std::string path = dir.write("garbage.json", garbage);
  expectMessage(errorOf([&] { (void)loadSceneFile(path); }), {path, "not valid JSON"});
}

} // namespace
