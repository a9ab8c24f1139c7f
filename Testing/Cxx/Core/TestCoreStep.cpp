// The core's own step (theory.md §2.4, "Stability" and "The core's own step").
//
// The stability bound. RK4's amplification of a mode of rate iω is |R(iω dt)|, ≤ 1 for
// ω dt ≤ 2√2 and > 1 beyond. The fastest mode of the discretized filament is the zig-zag,
// whose rate the bound takes from the LIA's linearization (FilamentDynamics::stableStep). The
// constant is checked on the default scene's core stepped on its own at a fixed step: at
// 0.9 × the bound the core stays smooth for 2 s, at 1.6 × it blows up (the engine's blow-up
// error, or its zig-zag grows by orders of magnitude) — so the bound lies within a factor 1.6
// of the true limit, on the safe side.
//
// The large step against the 1 ms run. The engine's core step (kCoreStepSafety × the bound,
// a divisor of the frame) against a core stepped every time.dt (setCoreStepLimit(1), the
// stepping before): the cores after 2 s and 6 s, the default scene and the curved dynamic one
// (a strongly bent core whose bends travel), and the instants inside a core step (cubic
// Hermite interpolation) against the 1 ms run's at the same instants; the anchored base on the
// plane and on the sea at every instant.
#include "Core/Filament.h"
#include "Error.h"
#include "Scene/Scene.h"
#include "TornadoSimulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace tf;

namespace {

Scene sceneFile(const std::string &name) {
  return loadSceneFile(std::string(TWISTERFORGE_SOURCE_DIR) + "/Data/scenes/" + name);
}

// The largest second difference |q_{i−1} − 2 q_i + q_{i+1}| along a core: the zig-zag's size.
double zigZag(const Filament &f) {
  double most = 0.0;
  for (std::size_t i = 1; i + 1 < f.points.size(); ++i)
    most = std::max(most, glm::length(f.points[i - 1] - 2.0 * f.points[i] + f.points[i + 1]));
  return most;
}

// The distance from p to the polyline q.
double distanceToPolyline(const Vec3 &p, const std::vector<Vec3> &q) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j + 1 < q.size(); ++j) {
    const Vec3 e = q[j + 1] - q[j];
    const double l2 = glm::dot(e, e);
    const double u = l2 > 0.0 ? std::clamp(glm::dot(p - q[j], e) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, glm::length(p - (q[j] + u * e)));
  }
  return best;
}

// The largest distance between two cores: vertex by vertex when the vertex counts agree, else
// the symmetric largest distance of a vertex to the other polyline.
double coreDistance(const Filament &a, const Filament &b) {
  double most = 0.0;
  if (a.points.size() == b.points.size()) {
    for (std::size_t i = 0; i < a.points.size(); ++i)
      most = std::max(most, glm::length(a.points[i] - b.points[i]));
    return most;
  }
  for (const Vec3 &p : a.points)
    most = std::max(most, distanceToPolyline(p, b.points));
  for (const Vec3 &p : b.points)
    most = std::max(most, distanceToPolyline(p, a.points));
  return most;
}

// Steps the scene's initial core on its own at a fixed step h for `seconds`; returns the
// zig-zag's growth (inf when it blew up).
double growthAtStep(const Scene &scene, double h, double seconds) {
  TornadoSimulation sim(scene);
  Filament f = sim.core();
  FilamentDynamics d(sim.dynamics().params());
  const double start = zigZag(f);
  try {
    for (double t = 0.0; t < seconds; t += h)
      d.step(f, h, t);
  } catch (const Error &) {
    return std::numeric_limits<double>::infinity();
  }
  const double end = zigZag(f);
  return std::isfinite(end) ? end / start : std::numeric_limits<double>::infinity();
}

// Advances `sim` by one time.dt (aborting the advance to `frame` after one substep).
void advanceOneSubstep(TornadoSimulation &sim, int frame) {
  int calls = 0;
  sim.advanceTo(frame, [&](double) { return calls++ < 1; });
}

Scene coreOnly(Scene scene) {
  scene.particles.perStep = 0;
  scene.particles.condensationPerStep = 0;
  scene.time.frames = 151;
  return scene;
}

} // namespace

TEST(CoreStep, BoundIsTheClosedFormOnAStraightLine) {
  // A straight line standing on the ground, uniform segments ℓ: every vertex has ℓ₋ = ℓ₊ = ℓ
  // (the base's missing neighbour is its image), so the bound is 2√2 π ℓ² / (|Γ| Λ), Λ =
  // ln(2ℓ/(e^{1/4} a)); with the smoothing on, at most 0.5/σ.
  FilamentParams p;
  p.circulation = -20000.0;
  p.coreRadius = 0.55;
  Filament f;
  f.baseAnchored = true;
  const double l = 17.0;
  for (int i = 0; i <= 64; ++i)
    f.points.push_back(Vec3(0.0, 0.0, l * i));
  const double lambda = std::log(2.0 * l / (std::exp(0.25) * p.coreRadius));
  const double expected = 2.0 * std::sqrt(2.0) * kPi * l * l / (20000.0 * lambda);
  EXPECT_NEAR(FilamentDynamics(p).stableStep(f), expected, 1e-12 * expected);
  p.smoothingRate = 4.0;
  EXPECT_NEAR(FilamentDynamics(p).stableStep(f), expected, 1e-12 * expected); // 0.125 s > it
  p.smoothingRate = 40.0;
  EXPECT_DOUBLE_EQ(FilamentDynamics(p).stableStep(f), 0.5 / 40.0);
  // Halving the segments quarters it (up to the logarithm); a static core has none.
  Filament fine;
  fine.baseAnchored = true;
  for (int i = 0; i <= 128; ++i)
    fine.points.push_back(Vec3(0.0, 0.0, 0.5 * l * i));
  p.smoothingRate = 0.0;
  const double lambdaFine = std::log(l / (std::exp(0.25) * p.coreRadius));
  EXPECT_NEAR(FilamentDynamics(p).stableStep(fine), expected / 4.0 * lambda / lambdaFine,
              1e-12 * expected);
  p.selfAdvection = false;
  EXPECT_TRUE(std::isinf(FilamentDynamics(p).stableStep(f)));
}

TEST(CoreStep, BoundIsWithinTheMeasuredBlowUp) {
  // The default scene's core alone at fixed steps c × the bound for 3 s: its zig-zag decays
  // (the smoothing) up to c = 1.2 and grows beyond (measured: ×0.57 at c ≤ 1.2, ×2.2 at 1.3,
  // ×5.5 at 1.5, ×27 at 2): the true limit is 1.2–1.3 × the bound.
  const Scene scene = defaultScene();
  TornadoSimulation sim(scene);
  const double bound = sim.dynamics().stableStep(sim.core());
  EXPECT_GT(bound, 0.025);
  EXPECT_LT(bound, 0.04);
  EXPECT_LT(growthAtStep(scene, 0.5 * bound, 3.0), 1.0);
  EXPECT_LT(growthAtStep(scene, 1.0 * bound, 3.0), 1.0);
  EXPECT_LT(growthAtStep(scene, 1.2 * bound, 3.0), 1.0);
  EXPECT_GT(growthAtStep(scene, 1.4 * bound, 3.0), 2.0);
  EXPECT_GT(growthAtStep(scene, 2.0 * bound, 3.0), 10.0);
}

TEST(CoreStep, TheStepIsTheLargestDivisorOfTheFrameWithinTheBound) {
  // Over segment counts (the bound falls as ℓ²) the core's own step m · time.dt is the largest
  // divisor of the frame's 40 substeps within kCoreStepSafety × the bound: a step above it is
  // never taken (reduced to the next divisor below), nor below it without need; a cap
  // (setCoreStepLimit) reduces it further.
  for (int segments : {32, 64, 128, 192}) {
    Scene scene = coreOnly(defaultScene());
    scene.core.segments = segments;
    TornadoSimulation sim(scene);
    const double bound = TornadoSimulation::kCoreStepSafety *
                         sim.dynamics().stableStep(sim.core());
    sim.advanceTo(1);
    const int m = sim.coreSubsteps();
    const double dt = scene.time.dt;
    EXPECT_LE(m * dt, bound) << segments;
    int next = m + 1;
    while (next < 40 && 40 % next != 0)
      ++next;
    EXPECT_TRUE(m == 40 || next * dt > bound) << segments << " m " << m;
    EXPECT_EQ(40 % m, 0);
    if (segments == 64) {
      EXPECT_EQ(m, 10); // the default: 0.5 × 31.8 ms → 10 ms
    }
    sim.setCoreStepLimit(4);
    sim.advanceTo(1);
    EXPECT_EQ(sim.coreSubsteps(), std::min(m, 4));
  }
}

TEST(CoreStep, LargeStepMatchesTheOneDtRun) {
  // After 2 s and 6 s (measured: default 1.1e-4 / 5.6e-5 m, curved dynamic 2.0e-3 / 1.1e-3 m;
  // a segment is ~17 m): within 1 mm and 1 cm.
  struct Case {
    const char *scene;
    double bound;
    int m;
  };
  for (const Case &c : {Case{"default.json", 1e-3, 10}, Case{"curved_dynamic.json", 1e-2, 10}}) {
    const Scene scene = coreOnly(sceneFile(c.scene));
    TornadoSimulation one(scene), big(scene);
    one.setCoreStepLimit(1);
    for (int frame : {50, 150}) {
      one.advanceTo(frame);
      big.advanceTo(frame);
      EXPECT_EQ(big.coreSubsteps(), c.m) << c.scene;
      EXPECT_EQ(one.coreSubsteps(), 1);
      EXPECT_LT(coreDistance(one.core(), big.core()), c.bound) << c.scene << " frame " << frame;
      EXPECT_EQ(big.core().points.front().z, 0.0); // the base on the ground
    }
    // 40 own steps of the core a frame against 4.
    EXPECT_EQ(one.coreStepCount(), 40 * 150);
    EXPECT_EQ(big.coreStepCount(), 4 * 150);
  }
}

TEST(CoreStep, InstantsInsideAStepMatchTheOneDtRunAndResumeBitForBit) {
  // Every time.dt instant of the frame from 2 s to 2.04 s (4 own steps of 10 ms, 36 of the
  // instants interpolated) against the 1 ms run's core at that instant: within 1 mm; the base on the ground at every instant; the run stepped
  // one instant at a time (aborted advances) ends on the uninterrupted run's bits.
  const Scene scene = coreOnly(defaultScene());
  TornadoSimulation one(scene), big(scene), straight(scene);
  one.setCoreStepLimit(1);
  one.advanceTo(50);
  big.advanceTo(50);
  std::vector<Filament> ones{one.core()}, bigs{big.core()};
  for (int n = 1; n <= 40; ++n) {
    advanceOneSubstep(one, 51);
    advanceOneSubstep(big, 51);
    ASSERT_EQ(big.step(), 2000 + n);
    EXPECT_NEAR(big.core().points.front().z, 0.0, 1e-9) << n;
    ones.push_back(one.core());
    bigs.push_back(big.core());
  }
  // The interpolated instants against the 1 ms run, and against the chord between the step's
  // ends (linear interpolation), which misses the curvature of the vertices' paths.
  double most = 0.0, linear = 0.0;
  for (int n = 0; n <= 40; ++n) {
    most = std::max(most, coreDistance(ones[n], bigs[n]));
    const int a = n / 10 * 10, b = std::min(40, a + 10);
    if (n % 10 == 0 || bigs[a].points.size() != bigs[b].points.size())
      continue;
    Filament chord = bigs[a];
    const double w = double(n - a) / 10.0;
    for (std::size_t i = 0; i < chord.points.size(); ++i)
      chord.points[i] = (1.0 - w) * bigs[a].points[i] + w * bigs[b].points[i];
    linear = std::max(linear, coreDistance(ones[n], chord));
  }
  // Measured: 1.1e-4 m (the steps' ends' own difference), the chord 1.0e-3 m.
  EXPECT_LT(most, 1e-3);
  EXPECT_GT(linear, 5.0 * most);
  straight.advanceTo(51);
  ASSERT_EQ(straight.core().points.size(), big.core().points.size());
  for (std::size_t i = 0; i < big.core().points.size(); ++i) {
    EXPECT_EQ(straight.core().points[i].x, big.core().points[i].x);
    EXPECT_EQ(straight.core().points[i].y, big.core().points[i].y);
    EXPECT_EQ(straight.core().points[i].z, big.core().points[i].z);
  }
}

TEST(CoreStep, OnTheSeaTheBaseIsOnTheWaterAtEveryInstant) {
  // The waterspout on the sea: the core steps a whole frame (40 ms) at once; at every 1 ms
  // instant the base is on the moving water (z = h(x, y, t)), and the core after 2 s is the
  // 1 ms run's within 1 cm (measured 1.2e-3 m).
  const Scene scene = coreOnly(sceneFile("waterspout_sea.json"));
  TornadoSimulation one(scene), big(scene);
  one.setCoreStepLimit(1);
  big.advanceTo(10);
  EXPECT_EQ(big.coreSubsteps(), 40);
  for (int n = 1; n <= 40; ++n) {
    advanceOneSubstep(big, 11);
    const Vec3 b = big.core().points.front();
    double z = 0.0;
    Vec3 normal;
    ASSERT_TRUE(big.sea()->heightAt(b.x, b.y, z, normal));
    EXPECT_NEAR(b.z, z, 1e-9) << n;
  }
  big.advanceTo(50);
  one.advanceTo(50);
  EXPECT_LT(coreDistance(one.core(), big.core()), 1e-2);
}
