// Debris with inertia (Kernels/Bodies/Debris.h, theory.md §9.1) against closed forms: quadratic
// drag (terminal velocity, the transients), exact free fall, the ground (never below it,
// restitution, Coulomb friction, flat and sloped), lift-off, determinism.
#include "Bodies/Debris.h"
#include "Core/Filament.h"
#include "Funnel/FunnelFlow.h"
#include "Funnel/ProfileKeyframes.h"
#include "Error.h"
#include "Terrain/GroundSurface.h"
#include "Scene/Scene.h"

#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>
#include <cstring>

using namespace tf;

namespace {

/// The ground far below: free flight.
PlaneSurface farGround() {
  GroundPlane p;
  p.point = Vec3(0.0, 0.0, -1e9);
  return PlaneSurface(p);
}

PlaneSurface tiltedGround(double angleDeg) {
  GroundPlane p;
  const double a = angleDeg * kPi / 180.0;
  p.normal = Vec3(-std::sin(a), 0.0, std::cos(a)); // rises along +x
  return PlaneSurface(p);
}

DebrisSettings settings(double cd = 1.0, double g = 9.81) {
  DebrisSettings s;
  s.dragCoefficient = cd;
  s.gravity = g;
  s.mass = 0.5;
  s.size = 0.2;
  s.liftoffSpeed = 0.0;
  return s;
}

} // namespace

// k = ρ C_d A / (2 m) with A = π s²/4.
TEST(Debris, DragFactor) {
  DebrisSystem d(settings(0.8));
  d.add(Vec3(0.0), Vec3(0.0), 2.0, 0.3, true);
  EXPECT_NEAR(d.dragFactor(0), 1.225 * 0.8 * kPi * 0.09 / 4.0 / 4.0, 1e-15);
}

// Still air: v(t) = −v_t tanh(g t / v_t), z(t) = z₀ − (v_t²/g) ln cosh(g t / v_t),
// and the error of the midpoint scheme falls as dt² (second order).
TEST(Debris, FallInStillAirMatchesClosedForm) {
  const double g = 9.81;
  auto error = [&](double dt, double &vtOut) {
    DebrisSystem d(settings());
    d.add(Vec3(0.0, 0.0, 1000.0), Vec3(0.0), 0.5, 0.2, true);
    const double k = d.dragFactor(0);
    const double vt = std::sqrt(g / k);
    vtOut = vt;
    const UniformWind still;
    const PlaneSurface ground = farGround();
    const int steps = int(std::lround(4.0 / dt));
    double worst = 0.0;
    for (int n = 1; n <= steps; ++n) {
      d.step(still, ground, dt);
      const double t = n * dt;
      const double z = 1000.0 - vt * vt / g * std::log(std::cosh(g * t / vt));
      const double v = -vt * std::tanh(g * t / vt);
      worst = std::max({worst, std::abs(d.positions()[0].z - z), std::abs(d.velocities()[0].z - v)});
    }
    return worst;
  };
  double vt = 0.0;
  const double e1 = error(1e-2, vt);
  const double e2 = error(5e-3, vt);
  EXPECT_LT(e1, 1e-3);
  EXPECT_NEAR(e1 / e2, 4.0, 0.4); // second order
  EXPECT_GT(vt, 10.0);             // the test exercises the drag (v_t = √(g/k) ≈ 20 m/s)
}

// A long fall reaches the terminal velocity; in a uniform horizontal wind U the piece
// ends at v = (U, 0, −v_t).
TEST(Debris, TerminalVelocityInUniformFlow) {
  const double g = 9.81;
  DebrisSystem d(settings());
  d.add(Vec3(0.0, 0.0, 1e5), Vec3(0.0), 0.5, 0.2, true);
  const double vt = std::sqrt(g / d.dragFactor(0));
  const UniformWind wind(Vec3(12.0, 0.0, 0.0));
  const PlaneSurface ground = farGround();
  for (int n = 0; n < 6000; ++n) // 60 s, many relaxation times (v_t/g ≈ 2 s)
    d.step(wind, ground, 1e-2);
  const Vec3 v = d.velocities()[0];
  EXPECT_NEAR(v.x, 12.0, 1e-9);
  EXPECT_NEAR(v.y, 0.0, 1e-12);
  EXPECT_NEAR(v.z, -vt, 1e-9 * vt);
}

// No gravity, uniform wind U from rest: U − v(t) = U/(1 + kUt), x(t) = U t − ln(1 + kUt)/k.
TEST(Debris, CatchUpWithWindMatchesClosedForm) {
  DebrisSystem d(settings(1.0, 0.0));
  d.add(Vec3(0.0, 0.0, 10.0), Vec3(0.0), 0.5, 0.2, true);
  const double k = d.dragFactor(0);
  const double U = 30.0;
  const UniformWind wind(Vec3(U, 0.0, 0.0));
  const PlaneSurface ground = farGround();
  const double dt = 1e-3;
  for (int n = 1; n <= 3000; ++n) {
    d.step(wind, ground, dt);
    const double t = n * dt;
    // The midpoint rule's O(dt²) error: k U dt ≈ 1e-3, about 1e-6 of U.
    ASSERT_NEAR(d.velocities()[0].x, U - U / (1.0 + k * U * t), 1e-5) << "t = " << t;
    ASSERT_NEAR(d.positions()[0].x, U * t - std::log(1.0 + k * U * t) / k, 1e-5) << "t = " << t;
    ASSERT_EQ(d.positions()[0].z, 10.0);
  }
}

// Without drag the midpoint scheme is exact for the constant acceleration: z = z₀ + v₀t − g t²/2.
TEST(Debris, FreeFallIsExact) {
  DebrisSystem d(settings(0.0));
  d.add(Vec3(1.0, 2.0, 500.0), Vec3(3.0, 0.0, 4.0), 0.5, 0.2, true);
  const UniformWind wind(Vec3(50.0, 0.0, 0.0)); // ignored: C_d = 0
  const PlaneSurface ground = farGround();
  const double dt = 1e-3;
  for (int n = 1; n <= 5000; ++n) {
    d.step(wind, ground, dt);
    const double t = n * dt;
    ASSERT_NEAR(d.positions()[0].z, 500.0 + 4.0 * t - 0.5 * 9.81 * t * t, 1e-11);
    ASSERT_NEAR(d.velocities()[0].z, 4.0 - 9.81 * t, 1e-11);
    ASSERT_NEAR(d.positions()[0].x, 1.0 + 3.0 * t, 1e-11);
  }
}

// Never below the ground, flat and tilted, in a gusty wind pushing pieces into it.
class DebrisGround : public ::testing::TestWithParam<double> {};

struct GustWind final : WindField {
  Vec3 velocity(const Vec3 &x) const override {
    return Vec3(25.0 * std::sin(0.3 * x.y), 25.0 * std::cos(0.2 * x.x), -20.0 + 5.0 * std::sin(x.x + x.y));
  }
};

TEST_P(DebrisGround, NeverEndsAStepBelowTheGround) {
  const PlaneSurface ground = GetParam() == 0.0 ? PlaneSurface() : tiltedGround(GetParam());
  DebrisSettings s = settings();
  s.restitution = 0.6;
  s.friction = 0.3;
  DebrisSystem d(s);
  for (int i = 0; i < 200; ++i) {
    const double x = -50.0 + i * 0.5, y = 10.0 * std::sin(double(i));
    double z0;
    Vec3 n;
    ground.heightAt(x, y, z0, n);
    d.add(Vec3(x, y, z0 + 0.01 * (i % 7)), Vec3(0.0, 0.0, -30.0), 0.05 + 0.01 * (i % 5), 0.1, true);
  }
  const GustWind wind;
  for (int step = 0; step < 2000; ++step) {
    d.step(wind, ground, 1e-3);
    for (std::size_t i = 0; i < d.count(); ++i)
      ASSERT_GE(ground.heightAbove(d.positions()[i]), 0.0) << "piece " << i << " step " << step;
  }
  EXPECT_GT(d.stats().collisions, 0u);
}

INSTANTIATE_TEST_SUITE_P(FlatAndTilted, DebrisGround, ::testing::Values(0.0, 20.0, 40.0));

// Restitution: dropped in still air without drag, each rebound height is e² times the last.
class DebrisRestitution : public ::testing::TestWithParam<double> {};

TEST_P(DebrisRestitution, ReboundHeightRatioIsESquared) {
  const double angle = GetParam();
  const PlaneSurface ground = angle == 0.0 ? PlaneSurface() : tiltedGround(angle);
  const GroundPlane &plane = ground.plane();
  DebrisSettings s = settings(0.0);
  s.restitution = 0.7;
  s.friction = 0.0; // on the slope: frictionless, the normal motion is that of a flat bounce
  DebrisSystem d(s);
  // Height along the normal h₀ = 2 m; gravity's normal part g cos θ.
  d.add(plane.point + 2.0 * plane.normal, Vec3(0.0), 1.0, 0.1, true);
  const UniformWind still;
  double maxH = 0.0, prevPeak = 2.0;
  bool rising = false;
  int peaks = 0;
  for (int n = 0; n < 40000 && peaks < 3; ++n) {
    const double before = plane.height(d.positions()[0]);
    d.step(still, ground, 1e-4);
    const double h = plane.height(d.positions()[0]);
    if (h > before) {
      rising = true;
      maxH = std::max(maxH, h);
    } else if (rising) { // a peak
      EXPECT_NEAR(maxH / prevPeak, 0.49, 2e-3) << "peak " << peaks;
      prevPeak = maxH;
      maxH = 0.0;
      rising = false;
      ++peaks;
    }
  }
  EXPECT_EQ(peaks, 3);
}

INSTANTIATE_TEST_SUITE_P(FlatAndSloped, DebrisRestitution, ::testing::Values(0.0, 25.0));

// Coulomb friction at an impact: |Δv_τ| ≤ μ J, with equality while the piece keeps sliding.
TEST(Debris, FrictionAtImpactIsCoulomb) {
  for (double angle : {0.0, 30.0}) {
    const PlaneSurface ground = angle == 0.0 ? PlaneSurface() : tiltedGround(angle);
    const GroundPlane &plane = ground.plane();
    const Vec3 n = plane.normal;
    const Vec3 tangent = glm::normalize(Vec3(n.z, 0.0, -n.x)); // in the plane, along x
    for (double mu : {0.1, 0.5, 3.0}) {
      DebrisSettings s = settings(0.0, 0.0); // no gravity, no drag: only the collision
      s.restitution = 0.5;
      s.friction = mu;
      DebrisSystem d(s);
      const Vec3 v0 = 4.0 * tangent - 6.0 * n; // into the ground at 6 m/s, sliding at 4
      d.add(plane.point + 0.003 * n, v0, 1.0, 0.1, true);
      d.step(UniformWind(), ground, 1e-3);
      const Vec3 v1 = d.velocities()[0];
      const double J = glm::dot(v1 - v0, n);           // normal impulse per unit mass
      EXPECT_NEAR(J, (1.0 + 0.5) * 6.0, 1e-9) << angle; // (1 + e)|v_n|
      const double dvt = std::abs(glm::dot(v1 - v0, tangent));
      EXPECT_LE(dvt, mu * J + 1e-9);
      EXPECT_NEAR(dvt, std::min(4.0, mu * J), 1e-9) << "angle " << angle << " mu " << mu;
      EXPECT_GE(plane.height(d.positions()[0]), -1e-12);
    }
  }
}

// Sliding down a slope steeper than the friction angle: the speed along the slope grows at
// g (sin θ − μ cos θ) exactly; on a slope gentler than it, a resting piece stays.
TEST(Debris, SlidingOnASlopeIsCoulomb) {
  const double g = 9.81, mu = 0.3, theta = 30.0 * kPi / 180.0;
  const PlaneSurface ground = tiltedGround(30.0);
  const GroundPlane &plane = ground.plane();
  DebrisSettings s = settings(0.0);
  s.friction = mu;
  s.restitution = 0.5;
  DebrisSystem d(s);
  d.add(plane.point, Vec3(0.0), 1.0, 0.1, true);
  const double dt = 1e-3;
  const UniformWind still;
  for (int n = 1; n <= 2000; ++n) {
    d.step(still, ground, dt);
    const Vec3 v = d.velocities()[0];
    const double along = -glm::dot(v, Vec3(plane.normal.z, 0.0, -plane.normal.x)); // downhill
    ASSERT_NEAR(along, g * (std::sin(theta) - mu * std::cos(theta)) * n * dt, 1e-9 * n);
    ASSERT_NEAR(glm::dot(v, plane.normal), 0.0, 1e-12);
    ASSERT_GE(ground.heightAbove(d.positions()[0]), 0.0);
  }

  DebrisSettings h = s;
  h.friction = 0.7; // tan 30° = 0.577 < 0.7: held
  DebrisSystem rest(h);
  rest.add(plane.point, Vec3(0.0), 1.0, 0.1, true);
  for (int n = 0; n < 200; ++n)
    rest.step(still, ground, dt);
  EXPECT_FALSE(rest.flying(0));
  EXPECT_LT(glm::length(rest.positions()[0] - plane.point), 1e-5);
}

// Lift-off only where the wind exceeds the threshold.
TEST(Debris, LiftOffOnlyAboveThreshold) {
  struct Split final : WindField { // strong for x > 0, weak for x < 0, blowing up and along x
    Vec3 velocity(const Vec3 &x) const override {
      return x.x > 0.0 ? Vec3(40.0, 0.0, 30.0) : Vec3(8.0, 0.0, 6.0);
    }
  };
  DebrisSettings s = settings();
  s.liftoffSpeed = 20.0;
  DebrisSystem d(s);
  d.add(Vec3(-5.0, 0.0, 0.0), Vec3(0.0), 0.5, 0.2, false);
  d.add(Vec3(5.0, 0.0, 0.0), Vec3(0.0), 0.5, 0.2, false);
  const PlaneSurface ground;
  for (int n = 0; n < 100; ++n)
    d.step(Split(), ground, 1e-3);
  EXPECT_FALSE(d.flying(0));
  EXPECT_EQ(d.positions()[0], Vec3(-5.0, 0.0, 0.0));
  EXPECT_TRUE(d.flying(1));
  EXPECT_GT(d.positions()[1].z, 0.0);
  EXPECT_GT(d.velocities()[1].x, 0.0);
}

// Emission: count pieces at rest on the ground inside the disk, ages and ids set.
TEST(Debris, EmitsOnTheGroundInTheDisk) {
  DebrisSettings s = settings();
  s.count = 500;
  s.emitRadius = 30.0;
  DebrisSystem d(s);
  const PlaneSurface ground = tiltedGround(10.0);
  d.emitOnGround(ground, Vec3(100.0, 50.0, 0.0));
  ASSERT_EQ(d.count(), 500u);
  for (std::size_t i = 0; i < d.count(); ++i) {
    const Vec3 &p = d.positions()[i];
    EXPECT_LE(std::hypot(p.x - 100.0, p.y - 50.0), 30.0);
    EXPECT_NEAR(ground.heightAbove(p), 0.0, 1e-9);
    EXPECT_FALSE(d.flying(i));
    EXPECT_EQ(d.ids()[i], std::int64_t(i));
  }
}

// Bit for bit the same run to run and for 1 or several threads.
TEST(Debris, DeterministicBitForBit) {
  auto run = [](int threads) {
    omp_set_num_threads(threads);
    DebrisSettings s = settings();
    s.count = 300;
    s.emitRadius = 20.0;
    s.liftoffSpeed = 10.0;
    s.restitution = 0.4;
    DebrisSystem d(s);
    const PlaneSurface ground = tiltedGround(5.0);
    d.emitOnGround(ground, Vec3(0.0));
    const GustWind wind;
    for (int n = 0; n < 300; ++n)
      d.step(wind, ground, 1e-3);
    return d.saveState();
  };
  const int threads = omp_get_max_threads();
  const DebrisState a = run(1), b = run(1), c = run(std::max(2, threads));
  omp_set_num_threads(threads);
  ASSERT_EQ(a.position.size(), 300u);
  EXPECT_EQ(std::memcmp(a.position.data(), b.position.data(), a.position.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(a.position.data(), c.position.data(), a.position.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(a.velocity.data(), c.velocity.data(), a.velocity.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(a.flying, c.flying);
}

// The debris settings are checked once, by the scene's rules (Scene/SceneKeys.h).
TEST(Debris, BadSettingsNameTheKey) {
  const auto validate = [](const DebrisSettings &d) {
    Scene scene = defaultScene();
    scene.debris = d;
    validateScene(scene);
  };
  DebrisSettings s;
  s.mass = 0.0;
  try {
    validate(s);
    FAIL();
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find("\"debris.mass\""), std::string::npos) << e.what();
  }
  s = DebrisSettings();
  s.restitution = 1.5;
  EXPECT_THROW(validate(s), Error);
  DebrisSystem d{DebrisSettings()};
  EXPECT_THROW(d.add(Vec3(0.0), Vec3(0.0), -1.0, 0.1, true), Error);
}

// ---- Through the tornado (TornadoSimulation) ------------------------------------------------

#include "TornadoSimulation.h"

// A debris cloud at the base of the default tornado: pieces near the core lift off, pieces
// far out (wind below the lift-off speed) stay; a checkpoint restart replays bit for bit.
TEST(Debris, CloudAtTheBaseOfTheTornado) {
  Scene scene = defaultScene();
  scene.core.circulation = 20000.0;
  scene.core.selfAdvection = false;
  scene.particles.perStep = 0;
  scene.particles.condensationPerStep = 0;
  scene.funnel.swirl = SwirlMode::Local;
  scene.time.frames = 11;
  scene.debris.count = 300;
  scene.debris.emitRadius = 150.0;
  scene.debris.liftoffSpeed = 40.0;
  TornadoSimulation sim(scene);
  ASSERT_NE(sim.debris(), nullptr);
  ASSERT_EQ(sim.debris()->count(), 300u);
  sim.advanceTo(10);
  const DebrisSystem &d = *sim.debris();
  std::size_t flying = 0, still = 0;
  for (std::size_t i = 0; i < d.count(); ++i) {
    EXPECT_GE(sim.groundSurface().heightAbove(d.positions()[i]), 0.0);
    if (d.flying(i))
      ++flying;
    else
      ++still;
  }
  EXPECT_GT(flying, 10u);
  EXPECT_GT(still, 10u);
  const DebrisState first = d.saveState();
  sim.advanceTo(3);
  sim.advanceTo(10);
  const DebrisState again = sim.debris()->saveState();
  ASSERT_EQ(first.position.size(), again.position.size());
  EXPECT_EQ(std::memcmp(first.position.data(), again.position.data(),
                        first.position.size() * sizeof(Vec3)),
            0);
}

// The "debris" and "solids" scene keys: read, written back, and every bad value an error
// naming the key and its range.
TEST(Debris, SceneKeys) {
  const Scene s = parseScene(R"({"version": 1,
    "debris": {"count": 50, "mass": 2.0, "size": 0.3, "drag_coefficient": 0.47,
               "air_density": 1.2, "gravity": 9.8, "liftoff_speed": 30, "restitution": 0.5,
               "friction": 0.4, "emit_center": [10, 20, 0], "emit_radius": 40, "seed": 7},
    "solids": {"source": "house", "position": [30, 0, 0], "house_size": [5, 4, 2.5],
               "plank_thickness": 0.04, "plank_height": 0.2, "density": 450,
               "drag_coefficient": 1.1, "joint_breaking_force": 8000,
               "anchor_to_ground": false, "friction": 0.5, "restitution": 0.2}})");
  EXPECT_EQ(s.debris.count, 50);
  EXPECT_EQ(s.debris.dragCoefficient, 0.47);
  EXPECT_FALSE(s.debris.emitAtCore);
  EXPECT_EQ(s.debris.emitCenter, Vec3(10, 20, 0));
  EXPECT_EQ(s.debris.seed, 7u);
  EXPECT_EQ(s.solids.source, SolidsSource::House);
  EXPECT_EQ(s.solids.houseSize, Vec3(5, 4, 2.5));
  EXPECT_EQ(s.solids.jointBreakingForce, 8000.0);
  EXPECT_FALSE(s.solids.anchorToGround);
  EXPECT_EQ(sceneToJson(parseScene(sceneToJson(s))), sceneToJson(s));
  EXPECT_TRUE(defaultScene().debris.emitAtCore);

  auto error = [](const std::string &body) {
    try {
      parseScene("{\"version\": 1, " + body + "}");
    } catch (const Error &e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  auto names = [&](const std::string &body, const std::string &key) {
    const std::string e = error(body);
    EXPECT_NE(e.find("\"" + key + "\""), std::string::npos) << body << " -> " << e;
  };
  names(R"("debris": {"restitution": 1.5})", "debris.restitution");
  names(R"("debris": {"mass": 0})", "debris.mass");
  names(R"("debris": {"count": -1})", "debris.count");
  names(R"("debris": {"size": "big"})", "debris.size");
  names(R"("debris": {"colour": 1})", "debris.colour");
  names(R"("debris": {"emit_center": [1, 2]})", "debris.emit_center");
  names(R"("solids": {"source": "castle"})", "solids.source");
  names(R"("solids": {"joint_breaking_force": 0})", "solids.joint_breaking_force");
  names(R"("solids": {"source": "house", "plank_thickness": 3})", "solids.plank_thickness");
  names(R"("solids": {"source": "file"})", "solids.file");
  names(R"("solids": {"house_size": [1, 0, 1]})", "solids.house_size[1]");
}

// theory.md §3.3: the ambient wind carries the debris too. A piece resting on the ground 5 km
// from a weak core (Γ = 10 m²/s, α = 1 m²/s: the funnel adds < 1e-3 m/s there) in the tornado's
// own flow (FlowFieldWind of makeFlowField) with a wind U = 30 m/s, above the lift-off speed
// 15 m/s: it lifts off and, without gravity, catches up with the wind as the closed form of the
// quadratic drag, U − v(t) = U/(1 + kUt), x(t) = U t − ln(1 + kUt)/k. Without the wind the same
// flow leaves it resting.
TEST(Debris, CarriedByTheAmbientWindAtItsSpeed) {
  Filament core;
  for (int i = 0; i <= 16; ++i)
    core.points.emplace_back(5000.0, 0.0, 1000.0 * i / 16);
  core.baseAnchored = true;
  FunnelSettings funnel;
  funnel.alpha = 1.0;
  const ProfileKeyframes profile({{0.0, {Vec2(0.0, 30.0), Vec2(1000.0, 100.0)}}});
  const double U = 30.0;
  for (bool windy : {true, false}) {
    FilamentParams params;
    params.circulation = 10.0;
    params.wind = windy ? Vec3(U, 0.0, 0.0) : Vec3(0.0);
    FlowFieldStorage storage;
    const FlowField flow = makeFlowField(storage, core, params, funnel, profile, 0.0);
    const FlowFieldWind wind(flow);
    ASSERT_LT(glm::length(wind.velocity(Vec3(0.0)) - params.wind), 1e-3);
    DebrisSettings s = settings(1.0, 0.0);
    s.liftoffSpeed = 15.0;
    DebrisSystem d(s);
    d.add(Vec3(0.0), Vec3(0.0), 0.5, 0.2, false);
    const double k = d.dragFactor(0);
    const PlaneSurface ground;
    const double dt = 1e-3;
    for (int n = 1; n <= 10000; ++n) {
      d.step(wind, ground, dt);
      if (!windy)
        continue;
      // The midpoint rule's error (1e-6 of U) and the funnel's share of the wind (< 1e-3 m/s).
      const double t = n * dt;
      ASSERT_NEAR(d.velocities()[0].x, U - U / (1.0 + k * U * t), 2e-3) << "t = " << t;
      ASSERT_NEAR(d.positions()[0].x, U * t - std::log(1.0 + k * U * t) / k, 2e-3 * t) << "t = " << t;
    }
    EXPECT_EQ(d.flying(0), windy);
    if (!windy)
      EXPECT_EQ(d.positions()[0], Vec3(0.0));
    else
      EXPECT_GT(d.velocities()[0].x, 0.9 * U); // carried at (nearly) the wind's speed after 10 s
  }
}
