// The suction vortices (theory.md §2.8): secondary filaments advected together with the core
// by each other's Biot–Savart velocity (FilamentDynamics::stepCoupled), against the orbit rates
// of the point-vortex law; the flow's extra velocity against an independent sum; no change by
// default; bad keys.
//
// The orbit rates. A straight vortex of circulation Γ induces at distance ρ the speed Γ/(2πρ),
// perpendicular to the separation (counter-clockwise seen from its tip for Γ > 0). Straight
// parallel filaments therefore move as point vortices in the plane across them.
//  * Two of equal Γ at separation d: each moves at Γ/(2πd) perpendicular to the line joining
//    them, in opposite directions: the pair turns about its midpoint at Ω = 2 · Γ/(2πd) / d =
//    Γ/(π d²).
//  * N of circulation Γ_s on a ring of radius R (vortex j at angle φ_j = 2πj/N) around a core
//    of Γ_0 on the axis. At vortex 0, p_0 = (R, 0), vortex j (φ = φ_j) is at s = p_0 − p_j =
//    R (1 − cos φ, −sin φ), |s| = 2R sin(φ/2), and induces Γ_s/(2π|s|²) ẑ × s =
//    Γ_s R/(2π|s|²) (sin φ, 1 − cos φ). Its azimuthal (y) part is Γ_s R · 2 sin²(φ/2) /
//    (2π · 4R² sin²(φ/2)) = Γ_s/(4πR), the same for every j; the radial parts of φ and 2π − φ
//    cancel. With the core's Γ_0/(2πR): v_θ = Γ_0/(2πR) + (N − 1) Γ_s/(4πR), so the ring turns
//    rigidly at Ω = v_θ/R = (Γ_0 + (N − 1) Γ_s/2)/(2π R²); the core at the centre feels nothing
//    (the ring's velocities there cancel, N >= 2).
// Here the filaments stand on the ground (z = 0) and reach H = 1000 m: with its image each is
// a straight line from −H to H, and its base vertex, at the middle, moves as the point vortex
// up to the finite length, a factor H/√(H² + ρ²) = 1 − O(ρ²/(2H²)) ≤ 2e-4 for ρ ≤ 20 m, and
// the regularization, ρ²/(ρ² + δ²) = 1 − 1e-5 (a = 0.1 m). The free tops move at about half the
// speed (a semi-infinite line) and bend the filaments near the top, which changes the bases'
// velocity by O((R/H)²) only. So the bases' measured turning rate must be the formula's within
// 0.1 % (measured: 1e-4 below it, the finite length's share; RK4's own error is far smaller).
#include "Core/BiotSavart.h"
#include "Core/Filament.h"
#include "Error.h"
#include "Funnel/FunnelFlow.h"
#include "Scene/Scene.h"
#include "Terrain/Terrain.h"
#include "TornadoSimulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

using namespace tf;

namespace {

constexpr double kHeight = 1000.0;

/// A vertical straight filament from (x, y, 0) to (x, y, H), anchored on the ground.
Filament vertical(double x, double y, int segments) {
  Filament f;
  for (int i = 0; i <= segments; ++i)
    f.points.emplace_back(x, y, kHeight * double(i) / double(segments));
  f.baseAnchored = true;
  return f;
}

FilamentParams params(double gamma) {
  FilamentParams p;
  p.circulation = gamma;
  p.coreRadius = 0.1;
  p.top = TopMode::Free;
  p.hasGround = true;
  p.targetSegmentLength = 0.0; // no remeshing: the straight filaments keep their vertices
  p.smoothingRate = 0.0;
  return p;
}

/// Steps the filaments together `steps` times by dt.
void run(std::vector<FilamentDynamics> &d, std::vector<Filament> &f, int steps, double dt) {
  std::vector<FilamentDynamics *> dp;
  std::vector<Filament *> fp;
  for (std::size_t k = 0; k < f.size(); ++k) {
    dp.push_back(&d[k]);
    fp.push_back(&f[k]);
  }
  for (int n = 0; n < steps; ++n)
    FilamentDynamics::stepCoupled(dp.data(), fp.data(), fp.size(), dt, n * dt);
}

/// The angle turned from a to b about the origin of the plane (in (−π, π]).
double turned(const Vec3 &a, const Vec3 &b) {
  return std::atan2(a.x * b.y - a.y * b.x, a.x * b.x + a.y * b.y);
}

std::string errorOf(const std::function<void()> &f) {
  try {
    f();
  } catch (const Error &e) {
    return std::string(e.what()) + " [key " + e.key() + "]";
  }
  return "(no error)";
}

bool sameBits(const std::vector<Vec3> &a, const std::vector<Vec3> &b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

/// A straight vertical core of 1000 m, a constant profile (f = 40 m, κ = 1), no wind: the
/// scene of the simulation-level tests.
Scene straightScene() {
  Scene s = defaultScene();
  s.core.points = {{0.0, 0.0, 0.0}, {0.0, 0.0, 1000.0}};
  s.core.interpolation = CurveInterpolation::Polyline;
  s.core.segments = 50;
  s.core.wind = Vec3(0.0);
  s.funnel.keyframes = {ProfileKeyframe{0.0, {{0.0, 40.0}, {1000.0, 40.0}}}};
  s.funnel.maxWindRadius = 1.0;
  s.particles.perStep = 0;
  s.particles.condensationPerStep = 0;
  s.time.frames = 3;
  return s;
}

} // namespace

TEST(SuctionVortices, PairOfEqualFilamentsTurnsAtGammaOverPiDSquared) {
  const double gamma = 1000.0, d = 10.0;
  std::vector<Filament> f = {vertical(-0.5 * d, 0.0, 50), vertical(0.5 * d, 0.0, 50)};
  std::vector<FilamentDynamics> dyn = {FilamentDynamics(params(gamma)),
                                       FilamentDynamics(params(gamma))};
  const double omega = gamma / (kPi * d * d); // 3.18 rad/s
  const double dt = 0.004;
  const int steps = 75; // 0.3 s: 0.95 rad
  const Vec3 before = f[1].points[0] - f[0].points[0];
  run(dyn, f, steps, dt);
  const Vec3 after = f[1].points[0] - f[0].points[0];
  const double measured = turned(before, after) / (steps * dt);
  EXPECT_NEAR(measured, omega, 1e-3 * omega) << "measured " << measured << " rad/s";
  // The separation and the centre of vorticity (the midpoint) are kept.
  EXPECT_NEAR(glm::length(after), d, 5e-3 * d);
  const Vec3 mid = 0.5 * (f[0].points[0] + f[1].points[0]);
  EXPECT_LT(std::hypot(mid.x, mid.y), 1e-3 * d);
  // The bases stay on the ground.
  EXPECT_EQ(f[0].points[0].z, 0.0);
  EXPECT_EQ(f[1].points[0].z, 0.0);
}

TEST(SuctionVortices, RingAroundACoreTurnsAtThePointVortexRate) {
  const double gamma0 = 1000.0, gammaS = 200.0, radius = 10.0;
  for (int n : {2, 3, 4, 6}) {
    SCOPED_TRACE("N = " + std::to_string(n));
    std::vector<Filament> f = {vertical(0.0, 0.0, 20)};
    std::vector<FilamentDynamics> dyn = {FilamentDynamics(params(gamma0))};
    for (int k = 0; k < n; ++k) {
      const double phi = 2.0 * kPi * k / n;
      f.push_back(vertical(radius * std::cos(phi), radius * std::sin(phi), 20));
      dyn.emplace_back(params(gammaS));
    }
    const double omega = (gamma0 + (n - 1) * gammaS / 2.0) / (2.0 * kPi * radius * radius);
    const double dt = 0.005;
    const int steps = 80; // 0.4 s: 0.8 to 1.2 rad
    std::vector<Vec3> before;
    for (int k = 1; k <= n; ++k)
      before.push_back(f[std::size_t(k)].points[0]);
    run(dyn, f, steps, dt);
    for (int k = 1; k <= n; ++k) {
      const Vec3 &after = f[std::size_t(k)].points[0];
      const double measured = turned(before[std::size_t(k - 1)], after) / (steps * dt);
      EXPECT_NEAR(measured, omega, 1e-3 * omega) << "vortex " << k << " measured " << measured;
      EXPECT_NEAR(std::hypot(after.x, after.y), radius, 5e-3 * radius) << "vortex " << k;
    }
    // The core on the axis does not move (the ring's velocities cancel there).
    EXPECT_LT(std::hypot(f[0].points[0].x, f[0].points[0].y), 1e-6 * radius);
  }
}

TEST(SuctionVortices, OneFilamentCoupledIsStepBitForBit) {
  // The coupled step of a single filament is step()'s arithmetic: a curved, remeshed core with
  // the smoothing and a tethered top.
  Filament a;
  for (int i = 0; i <= 40; ++i) {
    const double s = double(i) / 40.0;
    a.points.emplace_back(60.0 * s * s, 20.0 * std::sin(3.0 * s), 800.0 * s);
  }
  a.baseAnchored = true;
  Filament b = a;
  FilamentParams p = params(20000.0);
  p.coreRadius = 0.4;
  p.top = TopMode::Tethered;
  p.targetSegmentLength = 20.0;
  p.smoothingRate = 4.0;
  p.wind = Vec3(8.0, 3.0, 0.0);
  FilamentDynamics da(p), db(p);
  FilamentDynamics *dp = &db;
  Filament *fp = &b;
  for (int n = 0; n < 30; ++n) {
    da.step(a, 0.005, n * 0.005);
    FilamentDynamics::stepCoupled(&dp, &fp, 1, 0.005, n * 0.005);
  }
  EXPECT_TRUE(sameBits(a.points, b.points));
}

TEST(SuctionVortices, NoneByDefaultChangesNothing) {
  // core.suction_vortices = 0 (the default): the other suction keys have no effect, the run
  // has no suction vortices and its flow none.
  Scene s = defaultScene();
  s.time.frames = 4;
  Scene t = s;
  t.core.suctionCirculationFraction = 0.9;
  t.core.suctionRadius = 0.3;
  t.core.suctionCoreRadius = 12.0;
  TornadoSimulation a(s), b(t);
  a.advanceTo(3);
  b.advanceTo(3);
  EXPECT_TRUE(sameBits(a.core().points, b.core().points));
  EXPECT_TRUE(a.suctionVortices().empty());
  EXPECT_EQ(a.flow().nSuction, 0);
  ASSERT_EQ(a.particles()->count(), b.particles()->count());
  const ParticleSystem &pa = *a.particles(), &pb = *b.particles();
  for (std::size_t i = 0; i < pa.count(); ++i)
    ASSERT_TRUE(pa.x()[i] == pb.x()[i] && pa.y()[i] == pb.y()[i] && pa.z()[i] == pb.z()[i]) << i;
}

TEST(SuctionVortices, StartOnTheRingOfTheRadiusOfMaximumWind) {
  // R = suction_radius · κ f(z): a constant profile of 40 m, κ = 1, suction_radius 0.5: 20 m
  // from the straight core, at equal angles, the bases on the ground.
  Scene s = straightScene();
  s.core.suctionVortices = 4;
  s.core.suctionRadius = 0.5;
  TornadoSimulation sim(s);
  const std::vector<Filament> &v = sim.suctionVortices();
  ASSERT_EQ(v.size(), 4u);
  for (std::size_t k = 0; k < v.size(); ++k) {
    ASSERT_EQ(v[k].points.size(), sim.core().points.size());
    EXPECT_TRUE(v[k].baseAnchored);
    EXPECT_NEAR(v[k].points.front().z, 0.0, 1e-12);
    for (std::size_t i = 0; i < v[k].points.size(); ++i) {
      const Vec3 d = v[k].points[i] - sim.core().points[i];
      EXPECT_NEAR(glm::length(d), 20.0, 1e-9) << k << " " << i;
      EXPECT_NEAR(d.z, 0.0, 1e-9);
    }
    const Vec3 d0 = v[0].points[5] - sim.core().points[5];
    const Vec3 dk = v[k].points[5] - sim.core().points[5];
    EXPECT_NEAR(std::cos(turned(d0, dk)), std::cos(2.0 * kPi * double(k) / 4.0), 1e-9);
  }
}

TEST(SuctionVortices, TheAirFeelsTheirBiotSavartVelocity) {
  // The flow with suction vortices minus the same flow without them is the Biot–Savart
  // velocity of the suction vortices and of their images (δ_s = suction_core_radius), summed
  // here independently with segmentVelocity (BiotSavart.h) over the mirrored, reversed
  // polylines; also in the simulation's own snapshot (the tree swirl of the core).
  Scene s = straightScene();
  s.core.suctionVortices = 3;
  s.core.suctionCirculationFraction = 0.2;
  s.core.suctionCoreRadius = 4.0;
  s.funnel.swirl = SwirlMode::BiotSavart;
  TornadoSimulation sim(s);
  sim.advanceTo(1);
  const FlowField &with = sim.flow();
  ASSERT_EQ(with.nSuction, 3);
  FlowField without = with;
  without.nSuction = 0;
  const double gammaS = 0.2 * s.core.circulation, delta2 = 16.0;
  const GroundPlane ground;
  const Vec3 probes[] = {{20.0, 4.0, 30.0}, {-15.0, 12.0, 300.0}, {3.0, -25.0, 5.0},
                         {60.0, 0.0, 600.0}};
  for (const Vec3 &x : probes) {
    Vec3 expected(0.0);
    for (const Filament &f : sim.suctionVortices())
      for (std::size_t j = 0; j + 1 < f.points.size(); ++j) {
        expected += segmentVelocity(x, f.points[j], f.points[j + 1], gammaS, delta2);
        expected += segmentVelocity(x, ground.reflect(f.points[j + 1]),
                                    ground.reflect(f.points[j]), gammaS, delta2);
      }
    const FlowSample a = flowVelocity(with, x.x, x.y, x.z);
    const FlowSample b = flowVelocity(without, x.x, x.y, x.z);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(a.velocity[k] - b.velocity[k], expected[k], 1e-9 * (1.0 + glm::length(expected)))
          << "probe " << x.x << " " << x.y << " " << x.z << " component " << k;
    EXPECT_GT(glm::length(expected), 1.0); // it is felt (m/s)
  }
  // Near a suction vortex, across it, its own wind peaks at about Γ_s/(4π r_s) at r_s.
  const Filament &v0 = sim.suctionVortices()[0];
  const Vec3 c = v0.points[10];
  const Vec3 out = glm::normalize(Vec3(c.x, c.y, 0.0));
  const Vec3 x = c + 4.0 * Vec3(-out.y, out.x, 0.0); // r_s across, at the same height
  const FlowSample a = flowVelocity(with, x.x, x.y, x.z);
  const FlowSample b = flowVelocity(without, x.x, x.y, x.z);
  const double own = glm::length(Vec3(a.velocity[0] - b.velocity[0], a.velocity[1] - b.velocity[1],
                                      a.velocity[2] - b.velocity[2]));
  EXPECT_NEAR(own, gammaS / (4.0 * kPi * 4.0), 0.2 * gammaS / (4.0 * kPi * 4.0));
}

TEST(SuctionVortices, OrbitInTheSimulationAtThePointVortexRate) {
  // The scene's suction vortices about the scene's core: N = 4, Γ_s = 0.1 Γ at R = 0.5 · 40 m,
  // Ω = (Γ + 3 Γ_s / 2)/(2π R²) (see the top of this file), measured at the bases over 0.1 s.
  // The core's top is tethered and the vortices' tops free: at the bases, 1000 m below, that
  // changes the rate by O((R/H)²).
  Scene s = straightScene();
  s.core.suctionVortices = 4;
  s.core.suctionCirculationFraction = 0.1;
  s.core.suctionRadius = 0.5;
  s.core.smoothing = 0.0;
  s.time.frameInterval = 0.05;
  s.time.dt = 0.005;
  TornadoSimulation sim(s);
  const double gamma = s.core.circulation, gammaS = 0.1 * gamma, radius = 20.0;
  const double omega = (gamma + 3.0 * gammaS / 2.0) / (2.0 * kPi * radius * radius);
  const Vec3 before = sim.suctionVortices()[1].points[0] - sim.core().points[0];
  sim.advanceTo(2);
  const Vec3 after = sim.suctionVortices()[1].points[0] - sim.core().points[0];
  EXPECT_NEAR(turned(before, after) / sim.time(), omega, 1e-3 * omega);
  // The Core output's velocity of a suction vortex's base: v_θ = Ω R.
  const std::vector<Vec3> v = sim.suctionVelocity(1);
  EXPECT_NEAR(glm::length(v[0]), omega * radius, 5e-3 * omega * radius);
}

TEST(SuctionVortices, ScrubbingGivesTheFreshFrameBitForBit) {
  // The suction vortices are state of the run, kept in its checkpoints: a frame reached back
  // from a checkpoint is a fresh run's, bit for bit.
  Scene s = straightScene();
  s.core.points = {{0.0, 0.0, 0.0}, {30.0, 0.0, 500.0}, {60.0, 40.0, 1000.0}};
  s.core.interpolation = CurveInterpolation::Spline;
  s.core.suctionVortices = 3;
  s.particles.perStep = 5;
  s.time.frames = 8;
  s.time.frameInterval = 0.01;
  TornadoSimulation scrubbed(s), fresh(s);
  scrubbed.setCheckpointPolicy(2, std::size_t(64) << 20);
  ASSERT_TRUE(scrubbed.advanceTo(7));
  ASSERT_TRUE(scrubbed.advanceTo(5)); // from the checkpoint at frame 4
  EXPECT_EQ(scrubbed.lastStartFrame(), 4);
  ASSERT_TRUE(fresh.advanceTo(5));
  EXPECT_TRUE(sameBits(scrubbed.core().points, fresh.core().points));
  ASSERT_EQ(scrubbed.suctionVortices().size(), 3u);
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_TRUE(sameBits(scrubbed.suctionVortices()[k].points, fresh.suctionVortices()[k].points))
        << k;
  ASSERT_EQ(scrubbed.particles()->count(), fresh.particles()->count());
  for (std::size_t i = 0; i < fresh.particles()->count(); ++i)
    ASSERT_EQ(scrubbed.particles()->x()[i], fresh.particles()->x()[i]) << i;
}

TEST(SuctionVortices, BasesStayOnAHeightfield) {
  // On a terrain (a tilted plane as a height field, 5 % slope) their bases are put onto the
  // surface after every step, like the core's.
  Scene s = straightScene();
  s.core.suctionVortices = 2;
  s.core.wind = Vec3(8.0, 3.0, 0.0);
  s.terrain.type = TerrainType::Heightfield;
  s.terrain.file = "given-by-the-test.csv";
  const double half = 1500.0, spacing = 50.0;
  const int n = int(2.0 * half / spacing) + 1;
  const double origin[2] = {-half, -half}, step[2] = {spacing, spacing};
  std::vector<double> h;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      h.push_back(0.05 * (-half + i * spacing));
  auto terrain = std::make_shared<const TerrainSurface>(TerrainSamples::fromGrid(origin, step, n, n, h));
  TornadoSimulation sim(s, terrain);
  for (int frame = 0; frame < 3; ++frame) {
    ASSERT_TRUE(sim.advanceTo(frame));
    for (const Filament &f : sim.suctionVortices()) {
      const Vec3 &b = f.points.front();
      EXPECT_NEAR(b.z, 0.05 * b.x, 1e-6) << "frame " << frame;
    }
  }
}

TEST(SuctionVortices, BadKeysNameTheKeyAndTheRange) {
  auto error = [](const std::string &doc) { return errorOf([&] { (void)parseScene(doc); }); };
  auto expectHas = [](const std::string &message, const std::vector<std::string> &parts) {
    for (const std::string &p : parts)
      EXPECT_NE(message.find(p), std::string::npos) << message << "\nexpected: " << p;
  };
  expectHas(error(R"({"core": {"suction_vortices": 7}})"),
            {"core.suction_vortices", "[0, 6]", "[key core.suction_vortices]"});
  expectHas(error(R"({"core": {"suction_vortices": 2.5}})"), {"core.suction_vortices"});
  expectHas(error(R"({"core": {"suction_circulation_fraction": 0}})"),
            {"core.suction_circulation_fraction", "(0, 1]"});
  expectHas(error(R"({"core": {"suction_radius": 1.5}})"), {"core.suction_radius", "(0, 1]"});
  expectHas(error(R"({"core": {"suction_core_radius": -1}})"),
            {"core.suction_core_radius", "(0, 10000]"});
  expectHas(error(R"({"core": {"closed": true, "segments": 16, "suction_vortices": 2,
                     "points": [[0,0,0], [1,0,0], [0,1,0]]}})"),
            {"core.suction_vortices", "closed core", "[key core.suction_vortices]"});
}
