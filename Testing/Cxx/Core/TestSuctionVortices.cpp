// The suction vortices (theory.md §2.8): secondary filaments advected together with the core
// (FilamentDynamics::stepCoupled), the core carrying them in its flow (ParentVortexFlow.h: the
// air's swirl of the core law plus the core's own velocity), they moving the core and each
// other by Biot–Savart; against the orbit rates of the point-vortex law and of the core laws'
// closed forms; the flow's extra velocity against an independent sum; no change by default;
// bad keys.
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
//    cancel. With a thin core's Γ_0/(2πR): v_θ = Γ_0/(2πR) + (N − 1) Γ_s/(4πR), so the ring
//    turns rigidly at Ω = v_θ/R = (Γ_0 + (N − 1) Γ_s/2)/(2π R²); the core at the centre feels
//    nothing (the ring's velocities there cancel, N >= 2). In the parent's flow the core's
//    Γ_0/(2πR) becomes the core law's v_θ(R) (OrbitInTheParentsFlowAtTheCoreLawsSwirl).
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
#include "Funnel/ParentVortexFlow.h"
#include "Scene/Scene.h"
#include "Terrain/Terrain.h"
#include "TornadoSimulation.h"

#include <gtest/gtest.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include <algorithm>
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

/// The point of the polyline at height z (its first crossing, linear in the segment).
bool pointAtHeight(const std::vector<Vec3> &p, double z, Vec3 &out) {
  for (std::size_t i = 0; i + 1 < p.size(); ++i)
    if ((p[i].z - z) * (p[i + 1].z - z) <= 0.0 && p[i].z != p[i + 1].z) {
      out = p[i] + (z - p[i].z) / (p[i + 1].z - p[i].z) * (p[i + 1] - p[i]);
      return true;
    }
  return false;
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
  // stepCoupled without a parent's flow: every pair thin-filament Biot–Savart, the core too.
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

TEST(SuctionVortices, OrbitInTheParentsFlowAtTheCoreLawsSwirl) {
  // In the simulation the core carries the suction vortices in its flow (ParentVortexFlow.h):
  // at R = 0.5 · 40 m from the straight core, inside its core of maximum wind r_c = κ f = 40 m,
  // each turns with the core law's swirl v_θ(R) (theory.md §3.3, closed forms below, written
  // out here independently of the engine), not the thin filament's Γ/(2πR), plus the others'
  // (N − 1) Γ_s/(4πR) of the point-vortex ring (see the top of this file):
  //   Ω = v_θ(R)/R + (N − 1) Γ_s/(4π R²)                 (N >= 2: the core at rest),
  //   Ω = (v_θ(R) + Γ_s/(2πR))/R                         (N = 1: the secondary moves the core
  //                                                        by Γ_s/(2πR), the separation turns
  //                                                        at the sum of the two speeds over R).
  // Measured at the bases over 0.1 s, against the turning of the separation from the core's
  // base. Tolerance 0.1 %: the others' finite length (1 − O(ρ²/2H²), 2e-4 at ρ = 40 m) and the
  // bending of the free tops, 1000 m above; in "biot_savart" mode the law also carries the end
  // factor ½ (cos α₊ + cos α₋) = 1 − 2e-4 at the base (theory.md §3.3).
  const double gamma = 20000.0, gammaS = 0.1 * gamma, radius = 20.0, rc = 40.0;
  const double a = 5e-4 * 1000.0, deltaF2 = std::exp(-1.5) * a * a; // δ_f = δ of the core
  struct Law {
    CoreModel model;
    SwirlMode swirl;
    const char *name;
    double vt; // v_θ(R)
  };
  const double g2pi = gamma / (2.0 * kPi);
  const Law laws[] = {
      {CoreModel::Vatistas, SwirlMode::Local, "vatistas",
       g2pi * radius / std::sqrt(std::pow(rc, 4) + std::pow(radius, 4))},
      {CoreModel::Vatistas, SwirlMode::BiotSavart, "vatistas, biot_savart",
       g2pi * radius / std::sqrt(std::pow(rc, 4) + std::pow(radius, 4))},
      {CoreModel::Rankine, SwirlMode::Local, "rankine", g2pi * radius / (rc * rc)},
      {CoreModel::BurgersRott, SwirlMode::Local, "burgers_rott",
       g2pi / radius * (1.0 - std::exp(-std::pow(radius * 1.1209064227785341 / rc, 2)))},
      {CoreModel::Filament, SwirlMode::Local, "filament",
       g2pi / std::sqrt(radius * radius + deltaF2)},
  };
  for (const Law &law : laws) {
    for (int n : {1, 2, 3, 4, 6}) {
      SCOPED_TRACE(std::string(law.name) + ", N = " + std::to_string(n));
      Scene s = straightScene();
      s.funnel.coreModel = law.model;
      s.funnel.swirl = law.swirl;
      s.core.suctionVortices = n;
      s.core.suctionCirculationFraction = 0.1;
      s.core.suctionRadius = 0.5;
      s.core.smoothing = 0.0;
      s.time.frameInterval = 0.05;
      s.time.dt = 0.005;
      TornadoSimulation sim(s);
      const double omega = n == 1 ? (law.vt + gammaS / (2.0 * kPi * radius)) / radius
                                  : law.vt / radius + (n - 1) * gammaS / (4.0 * kPi * radius * radius);
      std::vector<Vec3> before;
      for (int k = 0; k < n; ++k)
        before.push_back(sim.suctionVortices()[std::size_t(k)].points[0] - sim.core().points[0]);
      ASSERT_TRUE(sim.advanceTo(2));
      for (int k = 0; k < n; ++k) {
        const Vec3 after = sim.suctionVortices()[std::size_t(k)].points[0] - sim.core().points[0];
        EXPECT_NEAR(turned(before[std::size_t(k)], after) / sim.time(), omega, 1e-3 * omega)
            << "vortex " << k << ", the thin filament's rate would be "
            << (gamma / (2.0 * kPi * radius) + (n - 1) * gammaS / (4.0 * kPi * radius)) / radius;
        EXPECT_NEAR(std::hypot(after.x, after.y), radius, 1e-3 * radius) << "vortex " << k;
      }
      if (n == 4) {
        // The Core output's velocity of a suction vortex's base: Ω R, the core at rest.
        const std::vector<Vec3> v = sim.suctionVelocity(1);
        EXPECT_NEAR(glm::length(v[0]), omega * radius, 5e-3 * omega * radius);
        EXPECT_LT(glm::length(sim.core().points[0]), 1e-6 * radius);
      }
    }
  }
}

TEST(SuctionVortices, TheirSwirlIsTheAirsSwirl) {
  // On a bent, tilted core the core's swirl at a suction vortex's vertex is the air's swirl
  // there: the azimuthal part of the funnel flow (flowVelocity of the simulation's snapshot,
  // exact swirl) about the closest point's tangent; for "local" and "biot_savart".
  for (SwirlMode mode : {SwirlMode::Local, SwirlMode::BiotSavart}) {
    Scene s = straightScene();
    s.core.points = {{0.0, 0.0, 0.0}, {30.0, 0.0, 500.0}, {60.0, 40.0, 1000.0}};
    s.core.interpolation = CurveInterpolation::Spline;
    s.funnel.swirl = mode;
    s.funnel.keyframes = {ProfileKeyframe{0.0, {{0.0, 40.0}, {500.0, 55.0}, {1000.0, 80.0}}}};
    s.core.suctionVortices = 3;
    TornadoSimulation sim(s);
    FlowField air = sim.flow();
    air.swirlTolerance = 0.0; // the exact sum, as the parent's flow takes it
    air.nSuction = 0;
    ParentVortexFlow parent(s.funnel, sim.profile());
    const std::vector<Vec3> own(sim.core().points.size(), Vec3(0.0));
    parent.prepare(sim.core(), sim.core().points, sim.dynamics().params(), own, 0.0);
    for (const Filament &f : sim.suctionVortices())
      for (std::size_t i = 1; i < f.points.size(); i += 7) {
        const Vec3 &x = f.points[i];
        const CorePoint cp = coreClosestPoint(air, x.x, x.y, x.z);
        const Vec3 t(cp.tangent[0], cp.tangent[1], cp.tangent[2]);
        Vec3 d = x - Vec3(cp.point[0], cp.point[1], cp.point[2]);
        d -= glm::dot(d, t) * t;
        const Vec3 eTheta = glm::cross(t, glm::normalize(d));
        const FlowSample a = flowVelocity(air, x.x, x.y, x.z);
        const Vec3 va(a.velocity[0] - air.wind[0], a.velocity[1] - air.wind[1],
                      a.velocity[2] - air.wind[2]);
        const Vec3 mine = parent.velocityAt(x);
        EXPECT_NEAR(glm::dot(mine, eTheta), glm::dot(va, eTheta), 1e-9 * glm::length(va)) << i;
        EXPECT_NEAR(glm::length(mine - glm::dot(mine, eTheta) * eTheta), 0.0,
                    1e-9 * glm::length(va)) << i; // with U = 0: the swirl alone
        EXPECT_GT(glm::dot(va, eTheta), 10.0); // felt (m/s)
      }
  }
}

TEST(SuctionVortices, TheyMoveWithTheCoresOwnTranslation) {
  // U (ParentVortexFlow.h): the core's own velocity at the closest point, linear in the arc
  // length between the vertices, is added to the swirl: with a given own velocity U_i = (i, 2i, 0)
  // m/s at vertex i of the straight core (50 segments of 20 m), a point at height z gets
  // (z/20, z/10, 0) m/s on top of its swirl, and one above the top the top vertex's.
  Scene s = straightScene();
  s.core.suctionVortices = 2;
  TornadoSimulation sim(s);
  ParentVortexFlow parent(s.funnel, sim.profile());
  std::vector<Vec3> own, none(sim.core().points.size(), Vec3(0.0));
  for (std::size_t i = 0; i < sim.core().points.size(); ++i)
    own.emplace_back(double(i), 2.0 * double(i), 0.0);
  const FilamentParams p = TornadoSimulation::filamentParams(s, 0.5);
  for (const Vec3 x : {Vec3(12.0, -5.0, 0.0), Vec3(-3.0, 17.0, 333.0), Vec3(9.0, 9.0, 1200.0)}) {
    parent.prepare(sim.core(), sim.core().points, p, none, 0.0);
    const Vec3 swirl = parent.velocityAt(x);
    parent.prepare(sim.core(), sim.core().points, p, own, 0.0);
    const double z = std::min(x.z, 1000.0);
    const Vec3 expected = swirl + Vec3(z / 20.0, z / 10.0, 0.0);
    EXPECT_LT(glm::length(parent.velocityAt(x) - expected), 1e-9 * glm::length(expected)) << x.z;
  }
}

TEST(SuctionVortices, TheRingStaysOnTheWedgesCore) {
  // The shipped multivortex_wedge scene (a bent core that translates by its own induction,
  // Γ = 8e4 m²/s, four vortices at R = 84 m from it at the ground): after 3 s the ring's centre
  // at the ground and at 450 m stays within 3 m of the core, and its mean radius within 6 %
  // of the start, each vortex within 8 %. Before the vortices rode in the parent's flow (the
  // thin filament's velocity, the core's own translation not shared) the centre was 25 m off
  // the core and the radius +12 % (84 → 94 m at the ground, 6 s: 130 m); now 1.1 m and +5 %:
  // the slow spreading that is left comes from the vortices' own induction once the core's
  // differential rotation winds them (theory.md §2.8). The particles are left out (the
  // vortices do not feel them).
  Scene s = loadSceneFile(std::string(TWISTERFORGE_SOURCE_DIR) + "/Data/scenes/multivortex_wedge.json");
  s.particles.perStep = 0;
  s.particles.condensationPerStep = 0;
  s.time.frames = 76;
  TornadoSimulation sim(s);
  auto ringAt = [&](double z, Vec3 &offset, double &mean, double &lo, double &hi) {
    Vec3 c(0.0);
    ASSERT_TRUE(pointAtHeight(sim.core().points, z, c));
    Vec3 centre(0.0);
    std::vector<double> r;
    for (const Filament &f : sim.suctionVortices()) {
      Vec3 p(0.0);
      ASSERT_TRUE(pointAtHeight(f.points, z, p));
      centre += p / double(sim.suctionVortices().size());
      r.push_back(std::hypot(p.x - c.x, p.y - c.y));
    }
    offset = centre - c;
    mean = 0.0;
    for (double v : r)
      mean += v / double(r.size());
    lo = *std::min_element(r.begin(), r.end());
    hi = *std::max_element(r.begin(), r.end());
  };
  const double heights[] = {0.0, 450.0};
  double start[2];
  for (int h = 0; h < 2; ++h) {
    Vec3 offset;
    double lo, hi;
    ringAt(heights[h], offset, start[h], lo, hi);
  }
  EXPECT_NEAR(start[0], 84.0, 1e-3); // 0.6 κ f(0) = 0.6 · 0.4 · 350 m, in the base's frame
  ASSERT_TRUE(sim.advanceTo(75)); // 3 s
  for (int h = 0; h < 2; ++h) {
    SCOPED_TRACE("z = " + std::to_string(heights[h]));
    Vec3 offset;
    double mean, lo, hi;
    ringAt(heights[h], offset, mean, lo, hi);
    EXPECT_LT(std::hypot(offset.x, offset.y), 3.0);
    EXPECT_NEAR(mean, start[h], 0.06 * start[h]);
    EXPECT_GT(lo, 0.92 * start[h]);
    EXPECT_LT(hi, 1.08 * start[h]);
  }
}

TEST(SuctionVortices, TheSameBitsOnOneAndFourThreads) {
  // The coupled step in the parent's flow on a bent core long enough (200 segments) for the
  // velocity sums to run on threads: the same core and suction vortices, bit for bit.
  Scene s = straightScene();
  s.core.points = {{0.0, 0.0, 0.0}, {30.0, 0.0, 500.0}, {60.0, 40.0, 1000.0}};
  s.core.interpolation = CurveInterpolation::Spline;
  s.core.segments = 200;
  s.core.suctionVortices = 3;
  s.time.frames = 2;
  s.time.frameInterval = 0.008; // 4 steps
  auto runOn = [&](int threads) {
#ifdef _OPENMP
    const int saved = omp_get_max_threads();
    omp_set_num_threads(threads);
#else
    (void)threads;
#endif
    TornadoSimulation sim(s);
    EXPECT_TRUE(sim.advanceTo(1));
#ifdef _OPENMP
    omp_set_num_threads(saved);
#endif
    std::vector<std::vector<Vec3>> out{sim.core().points};
    for (const Filament &f : sim.suctionVortices())
      out.push_back(f.points);
    return out;
  };
  const auto one = runOn(1), four = runOn(4);
  ASSERT_EQ(one.size(), four.size());
  for (std::size_t k = 0; k < one.size(); ++k)
    EXPECT_TRUE(sameBits(one[k], four[k])) << "filament " << k;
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

