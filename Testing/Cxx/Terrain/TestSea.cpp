// The "sea" terrain, a ground that moves (theory.md §5.10): the height, gradient and normal
// against the closed form and finite differences, a crest travelling at the deep-water phase
// speed, the first crossing of a segment, the core's base on the moving water every frame,
// the image plane as the tangent plane under the base, no particle below the water, restarts
// bit for bit, and bad wave keys.
#include "Error.h"
#include "Scene/Scene.h"
#include "Terrain/Sea.h"
#include "TornadoSimulation.h"
#include "CoreTapeReplay.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace tf;

namespace {

TerrainSettings twoWaves() {
  TerrainSettings t;
  t.type = TerrainType::Sea;
  t.waves[0] = {0.8, 50.0, 30.0, 0.0, 20.0};  // deep-water speed
  t.waves[1] = {0.3, 18.0, -70.0, 4.0, -45.0}; // a given speed
  t.waves[2] = {0.0, 12.0, 0.0, 0.0, 0.0};    // off
  return t;
}

// The closed form written out independently of Sea.h: degrees, the unit direction vector.
double closedHeight(const TerrainSettings &t, double x, double y, double time, double &hx,
                    double &hy) {
  double h = 0.0;
  hx = hy = 0.0;
  for (const SeaWave &w : t.waves) {
    const double k = 2.0 * kPi / w.wavelength;
    const double c = w.speed > 0.0 ? w.speed : std::sqrt(9.81 * w.wavelength / (2.0 * kPi));
    const double dx = std::cos(w.direction * kPi / 180.0), dy = std::sin(w.direction * kPi / 180.0);
    // A crest at distance c t along the direction: a cos(k (d·x − c t) + φ).
    const double arg = k * (dx * x + dy * y - c * time) + w.phase * kPi / 180.0;
    h += w.amplitude * std::cos(arg);
    hx += -w.amplitude * k * dx * std::sin(arg);
    hy += -w.amplitude * k * dy * std::sin(arg);
  }
  return h;
}

Scene seaScene() {
  Scene s = defaultScene();
  s.core.segments = 24;
  s.core.circulation = 2.0e4;
  s.core.wind = Vec3(8.0, 3.0, 0.0);
  s.time.dt = 2e-3;
  s.time.frameInterval = 0.02;
  s.time.frames = 14;
  s.particles.perStep = 40;
  s.particles.emitRadiusFactor = 1.5;
  s.terrain = twoWaves();
  return s;
}

} // namespace

TEST(Sea, HeightGradientNormalAgainstTheClosedForm) {
  const TerrainSettings t = twoWaves();
  const SeaField field = seaField(t);
  ASSERT_EQ(field.nWaves, 2); // the wave of amplitude 0 is off
  EXPECT_DOUBLE_EQ(seaAmplitudeSum(field), 1.1);
  SeaSurface sea(field);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-300.0, 300.0), ut(0.0, 60.0);
  for (int i = 0; i < 200; ++i) {
    const double x = u(rng), y = u(rng), time = ut(rng);
    sea.setTime(time);
    double hx, hy;
    const double h = closedHeight(t, x, y, time, hx, hy);
    double z;
    Vec3 n;
    ASSERT_TRUE(sea.heightAt(x, y, z, n));
    EXPECT_NEAR(z, h, 1e-12);
    const Vec3 want = glm::normalize(Vec3(-hx, -hy, 1.0));
    EXPECT_LE(glm::length(n - want), 1e-12);
    // The gradient by central differences of the height itself (O(e²) ≈ 1e-8 here).
    const double e = 1e-4;
    double z1, z2, z3, z4;
    Vec3 m;
    sea.heightAt(x + e, y, z1, m);
    sea.heightAt(x - e, y, z2, m);
    sea.heightAt(x, y + e, z3, m);
    sea.heightAt(x, y - e, z4, m);
    double gx, gy;
    seaHeight(field, x, y, time, gx, gy);
    EXPECT_NEAR(gx, (z1 - z2) / (2 * e), 1e-7);
    EXPECT_NEAR(gy, (z3 - z4) / (2 * e), 1e-7);
    // ∂h/∂t by central differences in time.
    double a, b;
    const double dt = 1e-4;
    const double rate = (seaHeight(field, x, y, time + dt, a, b) -
                         seaHeight(field, x, y, time - dt, a, b)) / (2 * dt);
    EXPECT_NEAR(seaHeightRate(field, x, y, time), rate, 1e-6);
  }
}

TEST(Sea, ACrestTravelsAtTheDeepWaterPhaseSpeed) {
  // One wave, speed 0: the deep-water relation ω² = g k, c = sqrt(g λ / 2π) = 8.8345 m/s for
  // λ = 50 m. The surface at (x + c t d, t) is the surface at (x, 0).
  TerrainSettings t;
  t.type = TerrainType::Sea;
  t.waves[0] = {0.5, 50.0, 120.0, 0.0, 10.0};
  t.waves[1].amplitude = t.waves[2].amplitude = 0.0;
  const SeaField field = seaField(t);
  const double c = std::sqrt(9.81 * 50.0 / (2.0 * kPi));
  EXPECT_NEAR(field.waves[0].omega, std::sqrt(9.81 * 2.0 * kPi / 50.0), 1e-14);
  EXPECT_NEAR(c, 8.8355, 1e-4);
  const Vec2 d(std::cos(120.0 * kPi / 180.0), std::sin(120.0 * kPi / 180.0));
  double a, b;
  for (double time : {0.5, 3.0, 17.0})
    for (double x : {-20.0, 0.0, 33.0})
      EXPECT_NEAR(seaHeight(field, x + c * time * d.x, 5.0 + c * time * d.y, time, a, b),
                  seaHeight(field, x, 5.0, 0.0, a, b), 1e-11);
  // A given speed: ω = k c.
  t.waves[0].speed = 3.0;
  EXPECT_NEAR(seaField(t).waves[0].omega, 2.0 * kPi / 50.0 * 3.0, 1e-15);
}

// The lift onto the water moves a particle after its step, so its persistent hint's certificate
// (a lower bound on its distance to the core's far segments, FlowField.h ParticleHint) must be
// lowered by the lift: a lifted particle's by its lift (rounded down, never more than 1e-5 m
// more), one lifted farther than its bound to none, an unlifted one's and a hint without a
// certificate untouched.
TEST(Sea, LiftedParticlesHintsStillBoundTheirDistances) {
  const SeaField field = seaField(twoWaves());
  const double t = 1.3;
  const double xs[5] = {3.0, -40.0, 17.5, 60.0, -8.0}, ys[5] = {1.0, 22.0, -5.0, 9.0, -30.0};
  const double depth[5] = {0.4, -1.0, 2.5, 11.0, 0.7}; // below the water; < 0: above it
  std::vector<double> x(5), y(5), z(5), h(5);
  std::vector<ParticleHint> hints(5);
  for (int i = 0; i < 5; ++i) {
    double hx, hy;
    h[i] = seaHeight(field, xs[i], ys[i], t, hx, hy);
    x[i] = xs[i];
    y[i] = ys[i];
    z[i] = h[i] - depth[i];
    hints[i].segment = 3;
    hints[i].far = i == 4 ? 0.0f : 10.0f;
  }
  EXPECT_EQ(liftOntoSea(field, t, x.data(), y.data(), z.data(), 5, 1, hints.data()), 4u);
  for (int i = 0; i < 5; ++i) {
    const double lift = depth[i] > 0.0 ? depth[i] : 0.0;
    EXPECT_EQ(z[i], depth[i] > 0.0 ? h[i] : h[i] - depth[i]) << i;
    EXPECT_EQ(hints[i].segment, 3) << i;
    const double want = std::max(0.0, (i == 4 ? 0.0 : 10.0) - lift);
    EXPECT_LE(double(hints[i].far), want) << i;
    EXPECT_GE(double(hints[i].far), want - 1e-5) << i;
  }
  EXPECT_EQ(hints[1].far, 10.0f); // not lifted: untouched
  EXPECT_EQ(hints[3].far, 0.0f);  // lifted 11 m, beyond its 10 m: no certificate left
}

TEST(Sea, SegmentMeetsTheWaterAtItsFirstCrossing) {
  SeaSurface sea(seaField(twoWaves()));
  sea.setTime(2.5);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-100.0, 100.0), dz(0.1, 3.0);
  int hits = 0;
  for (int i = 0; i < 300; ++i) {
    const double x = u(rng), y = u(rng);
    // From above the water to below it, across up to 40 m in xy (several crests).
    Vec3 a(x, y, 0.0);
    double za;
    Vec3 n;
    sea.heightAt(x, y, za, n);
    a.z = za + dz(rng);
    const Vec3 b(x + 0.2 * u(rng), y + 0.2 * u(rng), -2.0);
    GroundHit hit;
    ASSERT_TRUE(sea.intersect(a, b, hit)) << i; // b lies below every trough (Σa = 1.1 m)
    ++hits;
    EXPECT_LE(std::abs(sea.heightAbove(hit.point)), 1e-9);
    // No earlier crossing: every point before it is above the water.
    for (int k = 0; k < 200; ++k) {
      const double s = hit.t * k / 200.0;
      EXPECT_GE(sea.heightAbove(a + s * (b - a)), -1e-9);
    }
    double z;
    Vec3 nn;
    sea.heightAt(hit.point.x, hit.point.y, z, nn);
    EXPECT_LE(glm::length(hit.normal - nn), 1e-12);
  }
  EXPECT_EQ(hits, 300);
  GroundHit hit;
  EXPECT_FALSE(sea.intersect(Vec3(0, 0, 5), Vec3(10, 0, 4), hit)); // stays above the crests
}

TEST(SeaCore, BaseOnTheMovingWaterImagePlaneTangentNoParticleBelow) {
  const Scene s = seaScene();
  TornadoSimulation sim(s);
  ASSERT_TRUE(sim.core().baseAnchored);
  ASSERT_NE(sim.sea(), nullptr);
  double zMin = INFINITY, zMax = -INFINITY;
  std::size_t lifted = 0;
  for (int frame = 0; frame < s.time.frames; ++frame) {
    ASSERT_TRUE(sim.advanceTo(frame));
    const double time = sim.time();
    EXPECT_NEAR(time, frame * s.time.frameInterval, 1e-12);
    const Vec3 b = sim.core().points.front();
    double hx, hy;
    const double h = closedHeight(s.terrain, b.x, b.y, time, hx, hy);
    // The base on the water at the frame's time (the stated tolerance: 1e-9 m).
    ASSERT_LE(std::abs(b.z - h), 1e-9) << "frame " << frame;
    zMin = std::min(zMin, b.z);
    zMax = std::max(zMax, b.z);
    // The image plane is the water's tangent plane under the base.
    const GroundPlane &g = sim.dynamics().params().ground;
    EXPECT_LE(glm::length(g.normal - glm::normalize(Vec3(-hx, -hy, 1.0))), 1e-12);
    EXPECT_LE(glm::length(g.point - Vec3(b.x, b.y, h)), 1e-9);
    // No particle below the water at the frame's time (tolerance 1e-9 m).
    const ParticleSystem &p = *sim.particles();
    for (std::size_t i = 0; i < p.count(); ++i) {
      double px, py;
      const double hp = closedHeight(s.terrain, p.x()[i], p.y()[i], time, px, py);
      ASSERT_GE(p.z()[i], hp - 1e-9) << "particle " << p.id()[i] << " below, frame " << frame;
    }
    lifted += p.stats().slid;
  }
  std::printf("the base rode the waves over %.3g m; %zu particles lifted at the frames' last "
              "steps; %zu particles at the end\n", zMax - zMin, lifted, sim.particles()->count());
  EXPECT_GT(zMax - zMin, 0.05); // the base did ride the waves
  EXPECT_GT(sim.particles()->count(), 0u);
  // The flow around the given core (the Tornado Velocity filter's path) mirrors the image in
  // the same plane: the water's tangent plane under the base at the given time.
  {
    const CoreFlowSnapshot snapshot(s, sim.core().points, sim.coreRadius(), sim.time());
    const FlowField &f = snapshot.flow();
    const GroundPlane &g = sim.dynamics().params().ground;
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(f.groundPoint[k], g.point[k], 1e-9);
      EXPECT_NEAR(f.groundNormal[k], g.normal[k], 1e-12);
    }
  }
  // Back in time and forward again: the same base bit for bit.
  const Vec3 last = sim.core().points.front();
  ASSERT_TRUE(sim.advanceTo(3));
  ASSERT_TRUE(sim.advanceTo(s.time.frames - 1));
  EXPECT_EQ(sim.core().points.front(), last);
}

// The core-only run's tape on the sea: the replay sets the water's time and the image plane
// under the recorded base again, so the core, the ground and the spray are a fresh run's.
TEST(SeaCore, ACoreTapeReplaysTheCoreOnTheWater) {
  expectCoreTapeReplay(seaScene(), nullptr, 8, 5, 12);
}

TEST(SeaCore, SuctionVortexBasesRideTheWaterToo) {
  // Suction vortices (theory.md §2.8) over a sea: their anchored bases are put on the moving
  // water after every core step, like the core's (the closed form, within 1e-9 m).
  Scene s = seaScene();
  s.core.suctionVortices = 3;
  s.time.frames = 5;
  TornadoSimulation sim(s);
  ASSERT_EQ(sim.suctionVortices().size(), 3u);
  for (int frame = 1; frame < s.time.frames; ++frame) {
    ASSERT_TRUE(sim.advanceTo(frame));
    for (const Filament &v : sim.suctionVortices()) {
      ASSERT_TRUE(v.baseAnchored);
      const Vec3 b = v.points.front();
      double hx, hy;
      const double h = closedHeight(s.terrain, b.x, b.y, sim.time(), hx, hy);
      EXPECT_LE(std::abs(b.z - h), 1e-9) << "frame " << frame;
    }
  }
}

TEST(SeaCore, SpraySeededOnTheWater) {
  // The "base" seeds (the spray) of one particle step at t = 1.3 s, advected over 1e-9 s: each
  // lies on the water at that time, z = h(x, y, 1.3), to within the step's motion (the flow is
  // below 200 m/s: 2e-7 m) — not on the tangent plane under the base, which departs from the
  // water by up to 2 Σa = 2.2 m across the seeding disk.
  Scene s = seaScene();
  s.particles.condensationPerStep = 0;
  s.particles.perStep = 200;
  s.particles.emitRadiusFactor = 3.0;
  TornadoSimulation sim(s);
  const double t0 = 1.3;
  const FlowField &flow = sim.flow();
  const ParticleDomain domain = sim.particleDomain();
  ParticleSystem spray(s.particles);
  spray.setSea(&sim.sea()->field(), t0);
  spray.stepSubstepped(flow, 0, 1e-9, 1, sim.dynamics().params().ground, domain);
  ASSERT_EQ(spray.count(), 200u);
  const GroundPlane &g = sim.dynamics().params().ground;
  double offPlane = 0.0;
  for (std::size_t i = 0; i < spray.count(); ++i) {
    double hx, hy;
    const Vec3 p(spray.x()[i], spray.y()[i], spray.z()[i]);
    const double h = closedHeight(s.terrain, p.x, p.y, t0, hx, hy);
    EXPECT_NEAR(p.z, h, 2e-7) << "seed " << i;
    offPlane = std::max(offPlane, std::abs(g.height(p)));
  }
  EXPECT_GT(offPlane, 0.1); // the water is not the tangent plane there: the test can fail
}

TEST(SeaCore, DebrisFloatsOnTheWater) {
  // Debris emitted on the water at t = 0 never ends a frame below it (the contact rules of
  // theory.md §9.1 run against the water at each step's end), and the water moves it: some
  // piece rises or sinks with the waves by more than a centimetre.
  Scene s = seaScene();
  s.particles.perStep = 0;
  s.particles.condensationPerStep = 0;
  s.debris.count = 200;
  s.time.frames = 10;
  TornadoSimulation sim(s);
  ASSERT_NE(sim.debris(), nullptr);
  std::vector<double> z0;
  double moved = 0.0;
  for (int frame = 0; frame < s.time.frames; ++frame) {
    ASSERT_TRUE(sim.advanceTo(frame));
    const std::vector<Vec3> &x = sim.debris()->positions();
    for (std::size_t i = 0; i < x.size(); ++i) {
      double hx, hy;
      const double h = closedHeight(s.terrain, x[i].x, x[i].y, sim.time(), hx, hy);
      ASSERT_GE(x[i].z, h - 1e-9) << "piece " << i << " below the water, frame " << frame;
      if (frame == 0)
        z0.push_back(x[i].z);
      else if (i < z0.size())
        moved = std::max(moved, std::abs(x[i].z - z0[i]));
    }
  }
  EXPECT_GT(moved, 0.01);
}

TEST(SeaScene, BadWaveKeysNameTheKeyAndRange) {
  auto expectError = [](const std::string &json, std::vector<std::string> needles) {
    try {
      validateScene(parseScene(json));
      ADD_FAILURE() << "no error for " << json;
    } catch (const Error &e) {
      for (const std::string &n : needles)
        EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what() << " / " << n;
    }
  };
  expectError(R"({"terrain": {"type": "sea", "wave1_amplitude": -1}})",
              {"terrain.wave1_amplitude", "[0, 100]"});
  expectError(R"({"terrain": {"type": "sea", "wave2_wavelength": 0}})",
              {"terrain.wave2_wavelength", "[0.5, 10000]"});
  expectError(R"({"terrain": {"type": "sea", "wave3_direction": 400}})",
              {"terrain.wave3_direction", "[-360, 360]"});
  expectError(R"({"terrain": {"type": "sea", "wave1_speed": -2}})",
              {"terrain.wave1_speed", "[0, 1000]"});
  // Steeper than H/λ = 1/7: a = 5 m on λ = 20 m (limit 20/14 = 1.43 m).
  expectError(R"({"terrain": {"type": "sea", "wave2_amplitude": 5, "wave2_wavelength": 20}})",
              {"terrain.wave2_amplitude", "breaks", "allowed range [0, 1.428"});
  expectError(R"({"terrain": {"type": "plane", "wave1_amplitude": 1}})",
              {"unknown key \"terrain.wave1_amplitude\"", "plane"});
  expectError(R"({"terrain": {"type": "sea"}, "solids": {"source": "house"}})",
              {"solids.source", "sea"});
  // A core that starts under the water.
  {
    Scene s = seaScene();
    s.core.points.front().z = -30.0;
    try {
      TornadoSimulation sim(s);
      ADD_FAILURE() << "no error for a core under the sea";
    } catch (const Error &e) {
      EXPECT_NE(std::string(e.what()).find("starts below the sea"), std::string::npos) << e.what();
      EXPECT_EQ(e.key(), "core.points");
    }
  }
  // A sea scene reads and writes its waves.
  const Scene a = parseScene(
      R"({"terrain": {"type": "sea", "wave1_amplitude": 0.7, "wave1_wavelength": 33, "wave3_phase": 45}})");
  EXPECT_EQ(a.terrain.type, TerrainType::Sea);
  EXPECT_EQ(a.terrain.waves[0].amplitude, 0.7);
  EXPECT_EQ(a.terrain.waves[0].wavelength, 33.0);
  EXPECT_EQ(a.terrain.waves[2].phase, 45.0);
  const Scene b = parseScene(sceneToJson(a));
  for (int k = 0; k < kSeaWaves; ++k) {
    EXPECT_EQ(b.terrain.waves[k].amplitude, a.terrain.waves[k].amplitude);
    EXPECT_EQ(b.terrain.waves[k].wavelength, a.terrain.waves[k].wavelength);
    EXPECT_EQ(b.terrain.waves[k].direction, a.terrain.waves[k].direction);
    EXPECT_EQ(b.terrain.waves[k].speed, a.terrain.waves[k].speed);
    EXPECT_EQ(b.terrain.waves[k].phase, a.terrain.waves[k].phase);
  }
}
