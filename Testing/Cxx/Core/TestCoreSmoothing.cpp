// The core's smoothing (CoreSmoothing.h, theory.md §2.6) against its closed form: with the
// self-induction off the core moves by the smoothing alone, and a wave of P segments on a
// periodic polyline decays as e^{−σ sin⁴(π/P) t}; the ends' treatment keeps straight cores
// straight, anchored ends on the ground, a tethered top in place; and the default scene's core
// converges when dt halves.
#include "Core/BiotSavart.h"
#include "Core/CoreSmoothing.h"
#include "Core/CurveResampling.h"
#include "Error.h"
#include "Core/Filament.h"
#include "Scene/Scene.h"
#include "TornadoSimulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

using namespace tf;

namespace {

// A closed polyline along x (periodic in index) with a wave y = A cos(2π i / P), z = A sin(…)
// for P > 2 (a helix-like wave: both transverse components), y = A (−1)^i for the zig-zag.
// The smoothing acts on each coordinate separately (it is linear, the same stencil for x, y,
// z), so y and z evolve as the periodic wave alone, whatever x does at the wrap-around.
Filament wave(int n, int period, double amplitude) {
  Filament f;
  f.closed = true;
  for (int i = 0; i < n; ++i) {
    const double phase = 2.0 * kPi * i / period;
    f.points.emplace_back(double(i), amplitude * std::cos(phase),
                          period > 2 ? amplitude * std::sin(phase) : 0.0);
  }
  return f;
}

// The amplitude of the y wave of period P (its Fourier coefficient).
double amplitude(const Filament &f, int period) {
  const std::size_t n = f.points.size();
  double a = 0.0, b = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double phase = 2.0 * kPi * double(i) / period;
    a += f.points[i].y * std::cos(phase);
    b += f.points[i].y * std::sin(phase);
  }
  const double norm = period == 2 ? 1.0 / double(n) : 2.0 / double(n);
  return norm * std::sqrt(a * a + b * b);
}

FilamentParams smoothingOnly(double rate) {
  FilamentParams p;
  p.coreRadius = 0.01;
  p.selfAdvection = false; // the velocity is the wind (zero) and the smoothing
  p.hasGround = false;
  p.smoothingRate = rate;
  return p;
}

// Runs f for `seconds` at dt.
void run(FilamentDynamics &d, Filament &f, double dt, double seconds) {
  const long steps = std::lround(seconds / dt);
  for (long s = 0; s < steps; ++s)
    d.step(f, dt, double(s) * dt);
}

double bendingEnergy(const std::vector<Vec3> &q) {
  double e = 0.0;
  for (std::size_t i = 1; i + 1 < q.size(); ++i) {
    const Vec3 d = q[i - 1] - 2.0 * q[i] + q[i + 1];
    e += glm::dot(d, d);
  }
  return e;
}

} // namespace

TEST(CoreSmoothing, EachWaveDecaysAtItsClosedFormRate) {
  const double rate = 4.0, dt = 1e-3, seconds = 6.0;
  for (int period : {2, 3, 4, 8, 16, 32, 64}) {
    Filament f = wave(192, period, 1.0);
    FilamentDynamics d(smoothingOnly(rate));
    run(d, f, dt, seconds);
    const double expected = std::exp(-smoothingDampingRate(rate, period) * seconds);
    // λ = σ sin⁴(π/P) directly, not through the function under test.
    const double s = std::sin(kPi / period);
    EXPECT_DOUBLE_EQ(smoothingDampingRate(rate, period), rate * s * s * s * s);
    EXPECT_NEAR(amplitude(f, period), expected, 1e-7 * expected + 1e-12) << "period " << period;
  }
}

TEST(CoreSmoothing, LongWavesKeepTheirAmplitudeAndGridScaleWavesDie) {
  // At the default rate, over 6 s: waves 16 segments long or longer keep >= 95 %, the zig-zag
  // and the three-segment wave are gone, the four-segment wave is below 0.5 %.
  const double rate = CoreSettings{}.smoothing, dt = 1e-3, seconds = 6.0;
  ASSERT_GT(rate, 0.0);
  for (int period : {16, 32, 64}) {
    Filament f = wave(64, period, 1.0);
    FilamentDynamics d(smoothingOnly(rate));
    run(d, f, dt, seconds);
    EXPECT_GE(amplitude(f, period), 0.95) << "period " << period;
  }
  for (int period : {2, 3, 4}) {
    Filament f = wave(192, period, 1.0);
    FilamentDynamics d(smoothingOnly(rate));
    run(d, f, dt, seconds);
    EXPECT_LT(amplitude(f, period), period == 4 ? 5e-3 : 1e-5) << "period " << period;
  }
}

TEST(CoreSmoothing, DampingPerSecondDoesNotDependOnTheStep) {
  const double rate = 20.0;
  for (int period : {2, 4, 8}) {
    const double expected = std::exp(-smoothingDampingRate(rate, period) * 1.0);
    for (double dt : {2e-3, 1e-3, 5e-4, 2.5e-4}) {
      Filament f = wave(64, period, 1.0);
      FilamentDynamics d(smoothingOnly(rate));
      run(d, f, dt, 1.0);
      EXPECT_NEAR(amplitude(f, period) / expected, 1.0, 1e-6)
          << "period " << period << ", dt " << dt;
    }
  }
}

TEST(CoreSmoothing, ZeroRateChangesNothing) {
  Filament f = wave(64, 2, 1.0);
  const std::vector<Vec3> start = f.points;
  FilamentDynamics d(smoothingOnly(0.0));
  run(d, f, 1e-3, 0.1);
  EXPECT_EQ(f.points, start);
}

TEST(CoreSmoothing, StraightCoresDoNotMove) {
  // A straight polyline is in the kernel of every end treatment: free ends, a held top, and a
  // base anchored on the ground (a line normal to the ground continues straight into its image).
  std::vector<Vec3> tilted, vertical;
  for (int i = 0; i <= 20; ++i) {
    tilted.emplace_back(3.0 + 0.5 * i, -1.0 + 0.3 * i, 2.0 * i);
    vertical.emplace_back(3.0, -1.0, 2.0 * i);
  }
  const GroundPlane ground;
  std::vector<Vec3> d2;
  for (SmoothingEnd top : {SmoothingEnd::Free, SmoothingEnd::Held}) {
    std::vector<Vec3> v(tilted.size(), Vec3(0.0)), w(vertical.size(), Vec3(0.0));
    addSmoothingVelocity(tilted, false, SmoothingEnd::Free, top, ground, 10.0, d2, v);
    addSmoothingVelocity(vertical, false, SmoothingEnd::Mirror, top, ground, 10.0, d2, w);
    for (std::size_t i = 0; i < v.size(); ++i) {
      EXPECT_LT(glm::length(v[i]), 1e-12) << "vertex " << i;
      EXPECT_LT(glm::length(w[i]), 1e-12) << "vertex " << i;
    }
  }
}

TEST(CoreSmoothing, OpenEndsZigZagDiesAnchoredBaseStaysOnTheGroundTetheredTopStays) {
  // A vertical core standing on the ground with a zig-zag on it, its base anchored (mirrored)
  // and its top tethered (held) or free: the zig-zag dies everywhere, the bending energy
  // never grows, the base stays on the ground, the tethered top does not move.
  for (TopMode top : {TopMode::Tethered, TopMode::Free}) {
    Filament f;
    for (int i = 0; i <= 32; ++i)
      f.points.emplace_back((i % 2 ? 0.2 : -0.2) * (i > 0), (i % 2 ? 0.1 : -0.1) * (i > 0),
                            double(i));
    FilamentParams p = smoothingOnly(CoreSettings{}.smoothing);
    p.hasGround = true;
    p.top = top;
    FilamentDynamics d(p);
    d.anchorEnds(f, 1e-9);
    ASSERT_TRUE(f.baseAnchored);
    const Vec3 topStart = f.points.back();
    double energy = bendingEnergy(f.points);
    const double energy0 = energy;
    for (int k = 0; k < 30; ++k) { // 30 × 0.1 s
      run(d, f, 1e-3, 0.1);
      const double e = bendingEnergy(f.points);
      EXPECT_LE(e, energy * (1.0 + 1e-12));
      energy = e;
      EXPECT_EQ(f.points.front().z, 0.0);
    }
    // After 3 s at σ = 4/s the zig-zag (e^{−12} in the interior) has lost 99.9 % of its
    // bending energy near the ends too.
    EXPECT_LT(energy, 1e-3 * energy0) << (top == TopMode::Free ? "free" : "tethered");
    if (top == TopMode::Tethered) {
      EXPECT_EQ(f.points.back(), topStart);
    }
  }
}

namespace {

// The distance from p to the polyline q.
double distanceToPolyline(const Vec3 &p, const std::vector<Vec3> &q) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j + 1 < q.size(); ++j) {
    const Vec3 e = q[j + 1] - q[j];
    const double u = std::clamp(glm::dot(p - q[j], e) / glm::dot(e, e), 0.0, 1.0);
    best = std::min(best, glm::length(p - (q[j] + u * e)));
  }
  return best;
}

// The symmetric Hausdorff distance between two polylines, measured from their vertices.
double polylineDistance(const std::vector<Vec3> &a, const std::vector<Vec3> &b) {
  double d = 0.0;
  for (const Vec3 &p : a)
    d = std::max(d, distanceToPolyline(p, b));
  for (const Vec3 &p : b)
    d = std::max(d, distanceToPolyline(p, a));
  return d;
}

std::vector<Vec3> defaultCoreAfter(double dt, double seconds) {
  Scene s = defaultScene();
  s.particles.perStep = 0;
  s.particles.condensationPerStep = 0;
  s.time.dt = dt;
  TornadoSimulation sim(s);
  sim.setCoreStepLimit(1); // the core's own step is dt (its own, longer step: TestCoreStep)
  EXPECT_TRUE(sim.advanceTo(int(std::lround(seconds / s.time.frameInterval))));
  return sim.core().points;
}

} // namespace

TEST(CoreSmoothing, DefaultSceneCoreConvergesInTime) {
  // The whole core pipeline (RK4 of the induced velocity and the smoothing, remeshing, the
  // anchored base and the tethered top) of the default scene after 3 s, at dt = 1 ms, 0.5 ms and
  // 0.25 ms: the cores at dt and dt/2 agree to 1 µm (6e-8 of a segment of about 17 m; measured
  // 8e-9 m), and halving again shrinks the difference at least 8-fold (RK4's fourth order:
  // measured 15-fold). (The former grid-scale filter, 2 % a step, gave 0.41 m, then 0.60 m.)
  const std::vector<Vec3> a = defaultCoreAfter(1e-3, 3.0);
  const std::vector<Vec3> b = defaultCoreAfter(5e-4, 3.0);
  const std::vector<Vec3> c = defaultCoreAfter(2.5e-4, 3.0);
  const double segment = polylineLength(a, false) / double(a.size() - 1);
  const double ab = polylineDistance(a, b), bc = polylineDistance(b, c);
  RecordProperty("dt_vs_half_m", std::to_string(ab));
  RecordProperty("half_vs_quarter_m", std::to_string(bc));
  EXPECT_LT(ab, 1e-6) << "segment " << segment << " m";
  EXPECT_LT(ab, 1e-7 * segment);
  EXPECT_LT(bc, ab / 8.0);
}

TEST(CoreSmoothing, ScenesOutsideTheRuleAreRefusedNamingTheKey) {
  // core.smoothing in [0, 1000] 1/s, and core.smoothing × time.dt <= 0.5 (RK4 then integrates
  // the damping to 4e-4 a step).
  Scene s = defaultScene();
  s.core.smoothing = 0.5 / s.time.dt; // the largest allowed at this dt
  EXPECT_NO_THROW(validateScene(s));
  for (double bad : {-1.0, 0.51 / s.time.dt, 2000.0}) {
    s.core.smoothing = bad;
    try {
      validateScene(s);
      ADD_FAILURE() << "core.smoothing = " << bad << " accepted";
    } catch (const Error &e) {
      EXPECT_EQ(e.key(), "core.smoothing") << e.what();
    }
  }
}
