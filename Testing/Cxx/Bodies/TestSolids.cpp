// Rigid solids on Bullet (Kernels/Bodies/Solids.h, theory.md §9.2): mass properties against closed
// forms, the per-face pressure drag, breakable joints at their threshold, the house of planks under
// a weak and a strong vortex, determinism.
#include "Error.h"
#include "Terrain/GroundSurface.h"
#include "Bodies/Solids.h"
#include "Scene/Scene.h"
#include "Terrain/Terrain.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

using namespace tf;

namespace {

SolidsSettings quiet() {
  SolidsSettings s;
  s.source = SolidsSource::House;
  s.gravity = 0.0;
  s.anchorToGround = false;
  return s;
}

/// A Rankine-like vortex standing at (cx, cy): solid-body rotation inside R, Γ/(2πr) outside,
/// plus an updraft; the wind of the house tests.
struct Vortex final : WindField {
  double gamma, R, cx, cy;
  Vortex(double g, double r, double x, double y) : gamma(g), R(r), cx(x), cy(y) {}
  Vec3 velocity(const Vec3 &p) const override {
    const double dx = p.x - cx, dy = p.y - cy;
    const double r = std::hypot(dx, dy);
    const double vt = r < R ? gamma * r / (2 * kPi * R * R) : gamma / (2 * kPi * r);
    if (r == 0.0)
      return Vec3(0.0);
    return Vec3(-vt * dy / r, vt * dx / r, 0.2 * vt);
  }
};

} // namespace

// A box a × b × c: V = abc, centroid its centre, I = V (b² + c²)/12 … (unit density); the
// same box with inward triangles gives the same.
TEST(Solids, BoxMassPropertiesAreExact) {
  const Vec3 h(1.5, 0.25, 0.1);
  SolidPiece box = boxPiece(Vec3(3.0, -2.0, 7.0), h);
  for (int flip = 0; flip < 2; ++flip) {
    if (flip)
      for (auto &t : box.triangles)
        std::swap(t[1], t[2]);
    const MassProperties mp = massProperties(box);
    const double a = 2 * h.x, b = 2 * h.y, c = 2 * h.z, V = a * b * c;
    EXPECT_NEAR(mp.volume, V, 1e-14);
    EXPECT_NEAR(glm::length(mp.centroid - Vec3(3.0, -2.0, 7.0)), 0.0, 1e-13);
    EXPECT_NEAR(mp.inertia[0][0], V * (b * b + c * c) / 12.0, 1e-14);
    EXPECT_NEAR(mp.inertia[1][1], V * (a * a + c * c) / 12.0, 1e-14);
    EXPECT_NEAR(mp.inertia[2][2], V * (a * a + b * b) / 12.0, 1e-14);
    EXPECT_NEAR(mp.inertia[0][1], 0.0, 1e-14);
    EXPECT_NEAR(mp.inertia[1][2], 0.0, 1e-14);
  }
}

// A regular tetrahedron of edge s: V = s³/(6√2), I = V s²/20 about any axis through its centre.
TEST(Solids, TetrahedronMassPropertiesAreExact) {
  SolidPiece t;
  t.vertices = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  t.triangles = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  const MassProperties mp = massProperties(t);
  const double s = std::sqrt(8.0), V = s * s * s / (6 * std::sqrt(2.0));
  EXPECT_NEAR(mp.volume, V, 1e-13);
  EXPECT_NEAR(glm::length(mp.centroid), 0.0, 1e-14);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(mp.inertia[k][k], V * s * s / 20.0, 1e-13);
  SolidPiece open = t;
  open.triangles.pop_back();
  open.triangles.pop_back();
  open.triangles.pop_back();
  EXPECT_THROW(massProperties(open), Error);
}

// A bad piece after good ones (an open surface has no volume) is an error naming the piece,
// not a crash: the bodies not made yet are not taken out of Bullet's world.
TEST(Solids, BadPieceAfterAGoodOneIsAnError) {
  SolidPiece open;
  open.vertices = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  open.triangles = {{0, 1, 2}};
  std::vector<SolidPiece> pieces{boxPiece(Vec3(0.0, 0.0, 50.0), Vec3(0.5, 1.0, 1.5)), open,
                                 boxPiece(Vec3(5.0, 0.0, 50.0), Vec3(0.5, 1.0, 1.5))};
  try {
    SolidsSystem solids(quiet(), pieces, PlaneSurface(), 1e-3);
    ADD_FAILURE() << "an open piece must be refused";
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find("(piece 1)"), std::string::npos) << e.what();
  }
}

// The pressure law: a box face-on to a uniform wind W feels ½ ρ C W² A on its windward face
// only, no torque; at rest its mass is density × volume.
TEST(Solids, FaceOnDragIsHalfRhoCW2A) {
  std::vector<SolidPiece> pieces{boxPiece(Vec3(0.0, 0.0, 50.0), Vec3(0.5, 1.0, 1.5))};
  SolidsSettings s = quiet();
  SolidsSystem solids(s, pieces, PlaneSurface(), 1e-3);
  EXPECT_NEAR(solids.mass(0), s.density * 1.0 * 2.0 * 3.0, 1e-9);
  Vec3 F, T;
  solids.drag(UniformWind(Vec3(20.0, 0.0, 0.0)), 0, F, T);
  EXPECT_NEAR(F.x, 0.5 * s.airDensity * s.dragCoefficient * 400.0 * (2.0 * 3.0), 1e-9);
  EXPECT_NEAR(F.y, 0.0, 1e-9);
  EXPECT_NEAR(F.z, 0.0, 1e-9);
  EXPECT_NEAR(glm::length(T), 0.0, 1e-9);
  // Diagonal wind: two windward faces, each with (w·n)² = W²/2.
  solids.drag(UniformWind(Vec3(20.0, 20.0, 0.0)), 0, F, T);
  const double q = 0.5 * s.airDensity * s.dragCoefficient * 400.0;
  EXPECT_NEAR(F.x, q * 6.0, 1e-9);
  EXPECT_NEAR(F.y, q * 3.0, 1e-9);
  // One step in the wind: Δv = F dt / m (gravity off).
  solids.step(UniformWind(Vec3(20.0, 0.0, 0.0)));
  EXPECT_NEAR(solids.velocity(0).x, q * 6.0 * 1e-3 / solids.mass(0), 1e-12);
}

// A joint holds below its threshold and breaks above it: a block anchored to the ground
// pulled straight up, and two blocks pulled apart.
TEST(Solids, JointHoldsBelowThresholdAndBreaksAbove) {
  for (double ratio : {0.8, 1.25}) {
    SolidsSettings s = quiet();
    s.anchorToGround = true;
    s.jointBreakingForce = 5000.0;
    std::vector<SolidPiece> one{boxPiece(Vec3(0.0, 0.0, 0.5), Vec3(0.5))};
    SolidsSystem solids(s, one, PlaneSurface(), 1e-3);
    ASSERT_EQ(solids.jointCount(), 1u);
    ASSERT_EQ(solids.groundJointCount(), 1u);
    for (int n = 0; n < 200; ++n) {
      solids.applyForce(0, Vec3(0.0, 0.0, ratio * s.jointBreakingForce));
      solids.step(UniformWind());
    }
    const double rise = solids.centerOfMass(0).z - 0.5;
    if (ratio < 1.0) {
      EXPECT_EQ(solids.brokenJointCount(), 0u);
      EXPECT_FALSE(solids.broken(0));
      EXPECT_LT(std::abs(rise), 1e-3);
    } else {
      EXPECT_EQ(solids.brokenJointCount(), 1u);
      EXPECT_TRUE(solids.broken(0));
      EXPECT_GT(rise, 0.1);
    }
  }
  for (double ratio : {0.8, 1.25}) {
    SolidsSettings s = quiet();
    s.jointBreakingForce = 3000.0;
    std::vector<SolidPiece> two{boxPiece(Vec3(-0.5, 0.0, 10.0), Vec3(0.5)),
                                boxPiece(Vec3(0.5, 0.0, 10.0), Vec3(0.5))};
    SolidsSystem solids(s, two, PlaneSurface(), 1e-3);
    ASSERT_EQ(solids.jointCount(), 1u);
    for (int n = 0; n < 200; ++n) {
      solids.applyForce(0, Vec3(-ratio * s.jointBreakingForce, 0.0, 0.0));
      solids.applyForce(1, Vec3(ratio * s.jointBreakingForce, 0.0, 0.0));
      solids.step(UniformWind());
    }
    const double gap = solids.centerOfMass(1).x - solids.centerOfMass(0).x - 1.0;
    EXPECT_EQ(solids.brokenJointCount(), ratio < 1.0 ? 0u : 1u) << ratio;
    if (ratio < 1.0)
      EXPECT_LT(std::abs(gap), 1e-3);
    else
      EXPECT_GT(gap, 0.1);
  }
}

// The generator: 4 walls of ⌈H/h⌉ rows and ⌈W/h⌉ roof planks; joints between the planks that
// share a face and to the ground for the lowest row.
TEST(Solids, HouseOfPlanksIsBuiltAndJointed) {
  SolidsSettings s;
  s.source = SolidsSource::House;
  s.position = Vec3(10.0, 0.0, 0.0);
  s.houseSize = Vec3(4.0, 3.0, 2.0);
  s.plankHeight = 0.5;
  const std::vector<SolidPiece> house = houseOfPlanks(s, PlaneSurface());
  ASSERT_EQ(house.size(), 4u * 4u + 8u);
  SolidsSystem solids(s, house, PlaneSurface(), 1e-3);
  EXPECT_EQ(solids.groundJointCount(), 4u);
  // Per row: the front and back planks each touch both side planks (4); between rows, each
  // wall's plank touches the one above (4 × 3); the roof: 7 between neighbours, and each roof
  // plank rests on the front and back top planks (16), the two end ones on the side walls (2).
  EXPECT_EQ(solids.jointCount() - solids.groundJointCount(), 4u * 4u + 4u * 3u + 7u + 16u + 2u);
  double total = 0.0;
  for (std::size_t i = 0; i < solids.pieceCount(); ++i)
    total += solids.mass(i);
  const double t = s.plankThickness;
  const double volume = 2 * (4.0 * t * 2.0) + 2 * ((3.0 - 2 * t) * t * 2.0) + 4.0 * 3.0 * t;
  EXPECT_NEAR(total, s.density * volume, 1e-9 * total);
}

namespace {

struct HouseRun {
  std::size_t broken = 0, joints = 0, moved = 0, pieces = 0, clusters = 0; // moved: more than 1 m
  double maxMove = 0.0;
  std::vector<Vec3> positions;
};

HouseRun runHouse(double gamma, int steps) {
  SolidsSettings s;
  s.source = SolidsSource::House;
  s.position = Vec3(0.0, 0.0, 0.0);
  const PlaneSurface ground;
  SolidsSystem solids(s, houseOfPlanks(s, ground), ground, 1e-3);
  const Vortex wind(gamma, 15.0, -20.0, 0.0); // the house 20 m from the axis, in the swirl
  for (int n = 0; n < steps; ++n)
    solids.step(wind);
  HouseRun r;
  r.broken = solids.brokenJointCount();
  r.joints = solids.jointCount();
  r.pieces = solids.pieceCount();
  r.clusters = solids.clusterCount();
  for (std::size_t i = 0; i < solids.pieceCount(); ++i) {
    const double move = glm::length(solids.centerOfMass(i) - solids.initialCenterOfMass(i));
    r.maxMove = std::max(r.maxMove, move);
    r.moved += move > 1.0;
    r.positions.push_back(solids.centerOfMass(i));
  }
  return r;
}

} // namespace

// A house stays standing in a weak vortex (10 m/s at the house) and comes apart in a strong
// one (about 100 m/s): torn off its foundation, carried, and broken up by the vortex's uneven
// load and its landing, within two seconds.
TEST(Solids, HouseStandsInWeakWindAndComesApartInStrong) {
  const double weak = 2 * kPi * 20.0 * 10.0, strong = 2 * kPi * 20.0 * 100.0;
  const HouseRun calm = runHouse(weak, 2000);
  EXPECT_EQ(calm.broken, 0u);
  EXPECT_EQ(calm.clusters, 1u);
  EXPECT_LT(calm.maxMove, 0.01);
  const HouseRun storm = runHouse(strong, 2000);
  std::printf("calm: %zu of %zu joints broken, %zu cluster(s), max move %g m; storm: %zu "
              "broken, %zu clusters of %zu pieces, %zu moved > 1 m, max move %g m\n",
              calm.broken, calm.joints, calm.clusters, calm.maxMove, storm.broken, storm.clusters,
              storm.pieces, storm.moved, storm.maxMove);
  EXPECT_GE(storm.broken, storm.joints / 10) << storm.broken << " of " << storm.joints;
  EXPECT_GE(storm.moved, storm.pieces / 10) << storm.moved << " of " << storm.pieces;
  EXPECT_GE(storm.clusters, storm.pieces / 5) << storm.clusters << " of " << storm.pieces;
}

// Bit for bit the same run to run.
TEST(Solids, DeterministicBitForBit) {
  const double strong = 2 * kPi * 20.0 * 100.0;
  const HouseRun a = runHouse(strong, 400), b = runHouse(strong, 400);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  EXPECT_EQ(std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(a.broken, b.broken);
}

// The solids' settings are checked once, by the scene's rules (Scene/SceneKeys.h).
TEST(Solids, BadSettingsNameTheKey) {
  const auto validate = [](const SolidsSettings &g) {
    Scene scene = defaultScene();
    scene.solids = g;
    validateScene(scene);
  };
  SolidsSettings s;
  s.source = SolidsSource::House;
  s.jointBreakingForce = -1.0;
  try {
    validate(s);
    FAIL();
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find("\"solids.joint_breaking_force\""), std::string::npos) << e.what();
  }
  s = SolidsSettings();
  s.source = SolidsSource::House;
  s.plankThickness = 5.0;
  EXPECT_THROW(validate(s), Error);
}

// ---- Through the tornado (TornadoSimulation: the funnel flow of a scene) -------------------

#include "TornadoSimulation.h"

namespace {

/// A vertical static core with a house of planks 30 m from its foot, Γ given.
Scene houseScene(double circulation) {
  Scene scene = defaultScene();
  scene.core.points = {{0.0, 0.0, 0.0}, {0.0, 0.0, 300.0}, {0.0, 0.0, 600.0}};
  scene.core.selfAdvection = false;
  scene.core.circulation = circulation;
  scene.funnel.swirl = SwirlMode::Local;
  scene.funnel.keyframes = {ProfileKeyframe{0.0, {{0.0, 20.0}, {600.0, 100.0}}}};
  scene.particles.perStep = 0;
  scene.particles.condensationPerStep = 0;
  scene.time.frameInterval = 0.1;
  scene.time.frames = 21;
  scene.solids.source = SolidsSource::House;
  scene.solids.position = Vec3(30.0, 0.0, 0.0);
  return scene;
}

} // namespace

// The house under a weak tornado (v ≈ Γ/(2π r) ≈ 5 m/s at the house) stays standing; under a
// strong one (≈ 110 m/s) it comes apart.
TEST(Solids, HouseInTheTornadoWeakStandsStrongComesApart) {
  for (double gamma : {1000.0, 20000.0}) {
    TornadoSimulation sim(houseScene(gamma));
    ASSERT_NE(sim.solids(), nullptr);
    sim.advanceTo(20); // 2 s
    const SolidsSystem &s = *sim.solids();
    double maxMove = 0.0;
    for (std::size_t i = 0; i < s.pieceCount(); ++i)
      maxMove = std::max(maxMove, glm::length(s.centerOfMass(i) - s.initialCenterOfMass(i)));
    std::printf("circulation %g: %zu of %zu joints broken, %zu clusters of %zu pieces, max move "
                "%g m\n",
                gamma, s.brokenJointCount(), s.jointCount(), s.clusterCount(), s.pieceCount(),
                maxMove);
    if (gamma < 5000.0) {
      EXPECT_EQ(s.brokenJointCount(), 0u);
      EXPECT_EQ(s.clusterCount(), 1u);
      EXPECT_LT(maxMove, 0.01);
    } else {
      EXPECT_GE(s.clusterCount(), s.pieceCount() / 5);
      EXPECT_GT(maxMove, 5.0);
    }
  }
}

// Same scene, same solids, bit for bit; going back in time replays the same frames.
TEST(Solids, SimulationRestartIsBitForBit) {
  TornadoSimulation a(houseScene(20000.0)), b(houseScene(20000.0));
  a.advanceTo(2);
  b.advanceTo(3);
  b.advanceTo(2); // back: restarts from t = 0
  SolidsOutput oa, ob;
  a.solids()->output(oa);
  b.solids()->output(ob);
  ASSERT_EQ(oa.points.size(), ob.points.size());
  EXPECT_EQ(std::memcmp(oa.points.data(), ob.points.data(), oa.points.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(oa.cellBroken, ob.cellBroken);
}

// A heightfield terrain is the solids' static collider (its TIN through meshTriangles): a box
// dropped on a TIN of the plane z = x tan 10° (μ = 0.6 > tan 10°: it comes to rest) ends on
// that plane, as on the same plane given as a PlaneSurface, and never sinks through it.
TEST(Solids, BoxRestsOnAHeightfieldTerrainAsOnItsPlane) {
  const double slope = std::tan(10.0 * kPi / 180.0);
  const double origin[2] = {-20.0, -20.0}, spacing[2] = {2.0, 2.0};
  const int n = 21;
  std::vector<double> heights(std::size_t(n * n));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      heights[std::size_t(j * n + i)] = slope * (origin[0] + i * spacing[0]);
  const TerrainSurface tin(TerrainSamples::fromGrid(origin, spacing, n, n, heights));
  GroundPlane tilted;
  tilted.normal = glm::normalize(Vec3(-slope, 0.0, 1.0));
  const PlaneSurface plane(tilted);

  SolidsSettings s;
  s.source = SolidsSource::House; // the settings' validation; the pieces are given here
  s.anchorToGround = false;
  const Vec3 start(1.0, 0.5, slope * 1.0 + 1.0);
  double lowest[2] = {0.0, 0.0};
  Vec3 rest[2];
  for (int k = 0; k < 2; ++k) {
    const GroundSurface &ground = k == 0 ? static_cast<const GroundSurface &>(tin) : plane;
    std::vector<SolidPiece> one{boxPiece(start, Vec3(0.5, 0.5, 0.25))};
    SolidsSystem solids(s, one, ground, 1e-3);
    double minClearance = INFINITY;
    for (int step = 0; step < 3000; ++step) {
      solids.step(UniformWind());
      SolidsOutput out;
      solids.output(out);
      for (const Vec3 &p : out.points)
        minClearance = std::min(minClearance, p.z - slope * p.x);
    }
    lowest[k] = minClearance;
    rest[k] = solids.centerOfMass(0);
    EXPECT_LT(glm::length(solids.velocity(0)), 1e-2) << "ground " << k << ": not at rest";
  }
  // On either ground: never more than 1 cm through the plane z = x tan 10°, and at rest lying
  // flat on it (the centre a half-height, 0.25 m, from it, within 1 cm). Where it stops along
  // the slope depends on the contact's bounce, which differs between Bullet's plane and mesh
  // colliders, so that is not compared.
  for (int k = 0; k < 2; ++k) {
    EXPECT_GT(lowest[k], -0.01) << "ground " << k;
    EXPECT_NEAR(glm::dot(rest[k], tilted.normal), 0.25, 0.01) << "ground " << k;
  }
}
