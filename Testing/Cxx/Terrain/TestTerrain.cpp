// The terrain (theory.md §2, §4, §5): the TIN's height and normal queries against an analytic
// surface within the triangulation's own error bound (computed here, not assumed), the flat
// view against Embree, simplification to a stated vertical error, the core on a flat height
// field against the plane terrain, the image in a tilted plane, the base and the particles over
// rough terrain, and bad terrain input.
#include "Error.h"
#include "Scene/Scene.h"
#include "Terrain/Terrain.h"
#include "Terrain/TerrainMesh.h"
#include "TornadoSimulation.h"
#include "CoreTapeReplay.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

using namespace tf;

namespace {

// z = A sin(kx) cos(ky). Its Hessian [[p, q], [q, p]] (p = −A k² sin kx cos ky,
// q = −A k² cos kx sin ky) has eigenvalues p ± q, so its spectral norm is at most M = A k².
struct Sine {
  double A = 20.0;
  double k = 2.0 * kPi / 400.0;
  double z(double x, double y) const { return A * std::sin(k * x) * std::cos(k * y); }
  Vec2 gradient(double x, double y) const {
    return Vec2(A * k * std::cos(k * x) * std::cos(k * y), -A * k * std::sin(k * x) * std::sin(k * y));
  }
  Vec3 normal(double x, double y) const {
    const Vec2 g = gradient(x, y);
    return glm::normalize(Vec3(-g.x, -g.y, 1.0));
  }
  double M() const { return A * k * k; }
};

Vec3 vertexOf(const TerrainMeshView &m, int v) {
  return Vec3(m.vertices[3 * v], m.vertices[3 * v + 1], m.vertices[3 * v + 2]);
}

double angleBetween(const Vec3 &a, const Vec3 &b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

// The bound on |∇(linear interpolant on triangle t) − ∇f(x_v)| at its vertex v: with edge
// vectors e_j = x_j − x_v, (G − ∇f(x_v))·e_j = ½ e_jᵀ H(ξ) e_j, so |G − ∇f(x_v)| ≤
// ‖E⁻¹‖₂ · ½ M √(|e1|⁴ + |e2|⁴), E the 2 × 2 matrix of rows e1, e2.
double gradientBound(const TerrainMeshView &m, int t, int corner, double M) {
  const int *tri = m.triangles + 3 * t;
  const Vec3 v = vertexOf(m, tri[corner]);
  const Vec3 a = vertexOf(m, tri[(corner + 1) % 3]) - v, b = vertexOf(m, tri[(corner + 2) % 3]) - v;
  const double det = a.x * b.y - a.y * b.x;
  // ‖E⁻¹‖₂ = 1 / σ_min(E); σ_min² = (|E|_F² − √(|E|_F⁴ − 4 det²)) / 2.
  const double f2 = a.x * a.x + a.y * a.y + b.x * b.x + b.y * b.y;
  const double smin2 = 0.5 * (f2 - std::sqrt(std::max(0.0, f2 * f2 - 4.0 * det * det)));
  const double la2 = a.x * a.x + a.y * a.y, lb2 = b.x * b.x + b.y * b.y;
  return 0.5 * M * std::sqrt(la2 * la2 + lb2 * lb2) / std::sqrt(smin2);
}

struct BoundCheck {
  double maxHeightError = 0.0, maxHeightBound = 0.0;
  double maxNormalError = 0.0, maxNormalBound = 0.0;
  int failures = 0;
};

// Height: the interpolant at x is Σλ_i f(x_i) = f(x) + ½ Σ λ_i (x_i − x)ᵀ H (x_i − x), so
// |h − f| ≤ ½ M Σ λ_i |x_i − x|². Normal: the vertex normal at v is a normalized positive
// blend of face normals each within angle δ_v = max over its faces of gradientBound of the
// exact normal at v (the normal as a function of the gradient is 1-Lipschitz in angle), and
// the exact normal turns by at most M |x_v − x| from v to x; a normalized positive blend of
// unit vectors stays in their cone, so the angle error at x is ≤ max_v (δ_v + M |x_v − x|).
BoundCheck checkAgainstSine(const TerrainSurface &s, const Sine &f, int queries,
                            unsigned seed) {
  const TerrainMeshView &m = s.mesh();
  std::vector<double> delta(std::size_t(m.nVertices), 0.0);
  for (int t = 0; t < m.nTriangles; ++t)
    for (int c = 0; c < 3; ++c) {
      const int v = m.triangles[3 * t + c];
      delta[std::size_t(v)] = std::max(delta[std::size_t(v)], gradientBound(m, t, c, f.M()));
    }
  std::mt19937 rng(seed);
  const double *box = s.bounds();
  std::uniform_real_distribution<double> ux(box[0], box[1]), uy(box[2], box[3]);
  BoundCheck r;
  for (int q = 0; q < queries; ++q) {
    const double x = ux(rng), y = uy(rng);
    double lambda[3];
    const int t = s.locate(x, y, lambda);
    if (t < 0)
      continue; // outside the convex hull of scattered points
    double z;
    Vec3 n;
    EXPECT_TRUE(s.heightAt(x, y, z, n));
    const Vec3 p(x, y, 0.0);
    double sum = 0.0, nb = 0.0;
    for (int c = 0; c < 3; ++c) {
      const int v = m.triangles[3 * t + c];
      const Vec3 d = vertexOf(m, v) - Vec3(x, y, vertexOf(m, v).z);
      const double dist2 = glm::dot(d, d);
      sum += lambda[c] * dist2;
      nb = std::max(nb, delta[std::size_t(v)] + f.M() * std::sqrt(dist2));
    }
    const double hb = 0.5 * f.M() * sum;
    const double he = std::abs(z - f.z(x, y));
    const double ne = angleBetween(n, f.normal(x, y));
    r.maxHeightError = std::max(r.maxHeightError, he);
    r.maxHeightBound = std::max(r.maxHeightBound, hb);
    r.maxNormalError = std::max(r.maxNormalError, ne);
    r.maxNormalBound = std::max(r.maxNormalBound, nb);
    if (he > hb + 1e-9 || ne > nb + 1e-12)
      ++r.failures;
  }
  return r;
}

TerrainSamples sineGrid(const Sine &f, double half, double spacing) {
  const int n = int(std::lround(2.0 * half / spacing)) + 1;
  const double origin[2] = {-half, -half}, step[2] = {spacing, spacing};
  std::vector<double> h;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      h.push_back(f.z(-half + i * spacing, -half + j * spacing));
  return TerrainSamples::fromGrid(origin, step, n, n, h);
}

TerrainSamples sineScattered(const Sine &f, double half, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-half, half);
  std::vector<Vec3> pts;
  // The boundary every 25 m (as a survey's edge would be), then random interior points.
  for (int i = 0; i < 40; ++i) {
    const double s = -half + i * (2.0 * half / 40.0);
    for (const Vec2 &q : {Vec2(s, -half), Vec2(half, s), Vec2(-s, half), Vec2(-half, -s)})
      pts.emplace_back(q.x, q.y, f.z(q.x, q.y));
  }
  for (int i = 0; i < count; ++i) {
    const double x = u(rng), y = u(rng);
    pts.emplace_back(x, y, f.z(x, y));
  }
  return TerrainSamples::fromPoints(pts);
}

// A rough terrain: a few sine hills and a hashed bump field, on a grid.
double rough(double x, double y) {
  double z = 25.0 * std::sin(2 * kPi * x / 700.0) * std::cos(2 * kPi * y / 900.0) +
             8.0 * std::sin(2 * kPi * (x + 0.6 * y) / 230.0) + 3.0 * std::cos(2 * kPi * y / 90.0);
  return z;
}

std::shared_ptr<const TerrainSurface> roughTerrain() {
  const double half = 1200.0, spacing = 25.0;
  const int n = int(2 * half / spacing) + 1;
  const double origin[2] = {-half, -half}, step[2] = {spacing, spacing};
  std::vector<double> h;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      h.push_back(rough(-half + i * spacing, -half + j * spacing));
  return std::make_shared<const TerrainSurface>(TerrainSamples::fromGrid(origin, step, n, n, h));
}

Scene smallScene() {
  Scene s = defaultScene();
  s.core.segments = 24;
  s.core.circulation = 2.0e4;
  s.core.wind = Vec3(8.0, 3.0, 0.0);
  s.time.dt = 2e-3;
  s.time.frameInterval = 0.02;
  s.time.frames = 30;
  s.particles.perStep = 20;
  return s;
}

Scene heightfieldScene(Scene s) {
  s.terrain.type = TerrainType::Heightfield;
  s.terrain.file = "given-by-the-test.csv";
  return s;
}

/// `s` as a heightfield scene over `terrain` (roughTerrain): 16 frames, the "local" swirl, the
/// core raised by the surface's height under its base (at the origin).
Scene roughTerrainScene(Scene s, const TerrainSurface &terrain) {
  s = heightfieldScene(s);
  s.funnel.swirl = SwirlMode::Local;
  s.time.frames = 16;
  double z0 = 0.0;
  Vec3 n0;
  EXPECT_TRUE(terrain.heightAt(0.0, 0.0, z0, n0));
  for (Vec3 &p : s.core.points)
    p.z += z0;
  return s;
}

std::shared_ptr<const TerrainSurface> planeGrid(const Vec3 &normal, double level, double half,
                                                double spacing) {
  const int n = int(std::lround(2.0 * half / spacing)) + 1;
  const double origin[2] = {-half, -half}, step[2] = {spacing, spacing};
  std::vector<double> h;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = -half + i * spacing, y = -half + j * spacing;
      h.push_back(level - (normal.x * x + normal.y * y) / normal.z);
    }
  return std::make_shared<const TerrainSurface>(TerrainSamples::fromGrid(origin, step, n, n, h));
}

} // namespace

TEST(TerrainQueries, GridSineWithinTheTriangulationBound) {
  const Sine f;
  const TerrainSurface s(sineGrid(f, 500.0, 10.0));
  EXPECT_EQ(s.vertexCount(), 101u * 101u);
  const BoundCheck r = checkAgainstSine(s, f, 20000, 7);
  std::printf("grid 101x101, spacing 10 m, A = %g m, k = %g /m: height error %.4g m <= bound "
              "%.4g m, normal error %.4g rad <= bound %.4g rad\n",
              f.A, f.k, r.maxHeightError, r.maxHeightBound, r.maxNormalError, r.maxNormalBound);
  EXPECT_EQ(r.failures, 0);
  // The bounds mean something: below 1 % of A, and well below the largest slope A k.
  EXPECT_LT(r.maxHeightBound, 0.01 * f.A);
  EXPECT_LT(r.maxNormalBound, 0.6 * f.A * f.k);
  EXPECT_GT(r.maxHeightError, 0.0);
}

TEST(TerrainQueries, ScatteredSineWithinTheTriangulationBound) {
  const Sine f;
  const TerrainSurface s(sineScattered(f, 500.0, 4000, 3));
  const BoundCheck r = checkAgainstSine(s, f, 20000, 11);
  std::printf("4160 scattered points: height error %.4g m <= bound %.4g m, normal error %.4g "
              "rad <= bound %.4g rad\n",
              r.maxHeightError, r.maxHeightBound, r.maxNormalError, r.maxNormalBound);
  EXPECT_EQ(r.failures, 0);
  EXPECT_GT(r.maxHeightError, 0.0);
  EXPECT_LT(r.maxHeightBound, 0.2 * f.A);
}

TEST(TerrainQueries, FlatViewGivesEmbreesAnswers) {
  const Sine f;
  const TerrainSurface s(sineScattered(f, 500.0, 3000, 5));
  const TerrainMeshView &m = s.mesh();
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-520.0, 520.0), step(-3.0, 3.0), lift(-1.0, 3.0);
  int inside = 0, hits = 0;
  for (int q = 0; q < 20000; ++q) {
    const double x = u(rng), y = u(rng);
    double z1 = 0, z2 = 0, n2[3];
    Vec3 n1;
    const bool a = s.heightAt(x, y, z1, n1), b = terrainHeightAt(m, x, y, z2, n2);
    ASSERT_EQ(a, b) << "at " << x << ", " << y;
    if (!a)
      continue;
    ++inside;
    ASSERT_NEAR(z1, z2, 1e-9 * (1.0 + std::abs(z1)));
    ASSERT_NEAR(n1.x, n2[0], 1e-12);
    ASSERT_NEAR(n1.y, n2[1], 1e-12);
    ASSERT_NEAR(n1.z, n2[2], 1e-12);
    // A short step from above the surface (a particle's step is a few cm to a few m).
    const Vec3 pa(x, y, z1 + std::abs(lift(rng)) + 1e-3);
    const Vec3 pb = pa + Vec3(step(rng), step(rng), -4.0 * std::abs(lift(rng)));
    GroundHit hit;
    const double da[3] = {pa.x, pa.y, pa.z}, db[3] = {pb.x, pb.y, pb.z};
    double t = 0.0;
    const bool e = s.intersect(pa, pb, hit);
    const bool g = terrainSegmentEntry(m, da, db, t) >= 0;
    ASSERT_EQ(e, g) << "segment from " << pa.x << "," << pa.y << "," << pa.z;
    if (e) {
      ++hits;
      ASSERT_NEAR(hit.t, t, 1e-9);
      double zh;
      Vec3 nh;
      ASSERT_TRUE(s.heightAt(hit.point.x, hit.point.y, zh, nh));
      ASSERT_NEAR(hit.point.z, zh, 1e-7); // the hit lies on the surface
    }
  }
  EXPECT_GT(inside, 15000);
  EXPECT_GT(hits, 1000);
}

TEST(TerrainQueries, SimplifiedToTheStatedVerticalError) {
  const Sine f;
  const TerrainSamples samples = sineGrid(f, 500.0, 10.0); // 101 x 101
  TerrainOptions options;
  options.simplifyError = 1.0;
  const TerrainSurface s(samples, options);
  EXPECT_LE(s.maxSampleError(), options.simplifyError);
  EXPECT_LT(s.vertexCount(), samples.points.size() / 4);
  double worst = 0.0;
  for (const Vec3 &p : samples.points) {
    double z;
    Vec3 n;
    ASSERT_TRUE(s.heightAt(p.x, p.y, z, n));
    worst = std::max(worst, std::abs(z - p.z));
  }
  std::printf("simplified %zu samples to %zu vertices, largest vertical error %.4g m (stated "
              "%.4g m)\n",
              samples.points.size(), s.vertexCount(), worst, options.simplifyError);
  EXPECT_LE(worst, options.simplifyError + 1e-9);
}

TEST(TerrainCore, FlatHeightfieldEqualsThePlane) {
  Scene plane = smallScene();
  plane.particles.perStep = 0; // the core only
  plane.particles.condensationPerStep = 0;
  const Scene field = heightfieldScene(plane);
  auto flat = planeGrid(Vec3(0, 0, 1), 0.0, 1500.0, 50.0);
  TornadoSimulation a(plane), b(field, flat);
  double moved = 0.0;
  for (int frame = 1; frame < 30; frame += 4) {
    ASSERT_TRUE(a.advanceTo(frame));
    ASSERT_TRUE(b.advanceTo(frame));
    ASSERT_EQ(a.core().points.size(), b.core().points.size());
    for (std::size_t i = 0; i < a.core().points.size(); ++i)
      ASSERT_LE(glm::length(a.core().points[i] - b.core().points[i]), 1e-9)
          << "frame " << frame << " vertex " << i;
    moved = glm::length(a.core().points.front());
  }
  EXPECT_GT(moved, 2.0); // the base did travel
}

TEST(TerrainCore, TiltedPlaneMirrorsInItsNormal) {
  // A straight core along the tilted normal: with the image mirrored in that plane, core and
  // image are one straight line and induce nothing on it. Mirrored in z = 0 instead, the
  // image would be bent away and move every vertex.
  const Vec3 n = glm::normalize(Vec3(0.3, -0.2, 1.0));
  Scene s = defaultScene();
  s.core.points = {Vec3(0.0), 1000.0 * n};
  s.core.interpolation = CurveInterpolation::Polyline;
  s.core.segments = 32;
  s.core.circulation = 2.0e4;
  s.core.wind = Vec3(6.0, 2.0, 0.0);
  s.core.wind -= glm::dot(s.core.wind, n) * n; // along the plane: the line stays straight
  s.time.dt = 2e-3;
  s.time.frameInterval = 0.02;
  s.time.frames = 20;
  s.particles.perStep = 0;
  s.particles.condensationPerStep = 0;
  s.terrain.normal = n;
  for (int variant = 0; variant < 2; ++variant) {
    const Scene scene = variant == 0 ? s : heightfieldScene(s);
    auto tin = planeGrid(n, 0.0, 1500.0, 100.0);
    TornadoSimulation sim = variant == 0 ? TornadoSimulation(scene) : TornadoSimulation(scene, tin);
    ASSERT_TRUE(sim.core().baseAnchored);
    const Vec3 start = sim.core().points.front();
    // Every vertex moves with the wind alone (the top is tethered, the base slides).
    std::vector<Vec3> v = sim.coreVelocity();
    for (std::size_t i = 1; i + 1 < v.size(); ++i)
      ASSERT_LE(glm::length(v[i] - s.core.wind), 1e-6 * glm::length(s.core.wind))
          << "variant " << variant << " vertex " << i;
    for (int frame = 1; frame < 20; ++frame) {
      ASSERT_TRUE(sim.advanceTo(frame));
      const Vec3 b = sim.core().points.front();
      EXPECT_LE(std::abs(glm::dot(b, n)), 1e-9) << "base off the plane, frame " << frame;
      v = sim.coreVelocity();
      EXPECT_LE(std::abs(glm::dot(v.front(), n)), 1e-9 * glm::length(v.front()));
    }
    // The base slid along the plane with the wind: 0.38 s of it.
    const Vec3 slide = sim.core().points.front() - start;
    const Vec3 expected = 0.38 * s.core.wind;
    EXPECT_LE(glm::length(slide - expected), 1e-6 * glm::length(expected)) << "variant " << variant;
  }
}

TEST(TerrainCore, RoughTerrainBaseOnSurfaceNoParticleBelow) {
  auto terrain = roughTerrain();
  for (TerrainCollision mode : {TerrainCollision::Remove, TerrainCollision::Slide}) {
    Scene s = roughTerrainScene(smallScene(), *terrain);
    s.terrain.collision = mode;
    s.particles.perStep = 40;
    s.particles.emitRadiusFactor = 1.5;
    double z0;
    Vec3 n0;
    ASSERT_TRUE(terrain->heightAt(0.0, 0.0, z0, n0));
    TornadoSimulation sim(s, terrain);
    ASSERT_TRUE(sim.core().baseAnchored);
    std::size_t hit = 0, slid = 0;
    double climb = 0.0;
    for (int frame = 1; frame < 16; ++frame) {
      ASSERT_TRUE(sim.advanceTo(frame));
      const Vec3 b = sim.core().points.front();
      double z;
      Vec3 n;
      ASSERT_TRUE(terrain->heightAt(b.x, b.y, z, n));
      ASSERT_LE(std::abs(b.z - z), 1e-9) << "frame " << frame; // the stated tolerance
      climb = std::max(climb, std::abs(b.z - z0));
      // The image plane is the tangent plane under the base.
      EXPECT_LE(glm::length(sim.dynamics().params().ground.normal - n), 1e-12);
      const ParticleSystem &p = *sim.particles();
      for (std::size_t i = 0; i < p.count(); ++i) {
        double zp;
        Vec3 np;
        ASSERT_TRUE(terrain->heightAt(p.x()[i], p.y()[i], zp, np)) << "particle off the TIN";
        ASSERT_GE(p.z()[i], zp - 1e-9) << "particle " << p.id()[i] << " below, frame " << frame;
      }
      hit += p.stats().hitTerrain;
      slid += p.stats().slid;
    }
    std::printf("%s: the base climbed %.3g m; at the frames' last steps %zu particles were "
                "removed, %zu slid\n",
                mode == TerrainCollision::Remove ? "remove" : "slide", climb, hit, slid);
    EXPECT_GT(climb, 0.5); // the base did follow the relief
    if (mode == TerrainCollision::Slide) {
      EXPECT_GT(sim.particles()->count(), 0u);
    }
  }
}

// The core-only run's tape over a height field (the particles in parts replay it): the replay
// puts the image plane under the recorded base again, so the core, the ground and the particles
// are a fresh run's, bit for bit, with suction vortices too.
TEST(TerrainCore, ACoreTapeReplaysTheCoreOverTheTerrain) {
  auto terrain = roughTerrain();
  for (int suction : {0, 2}) {
    Scene s = roughTerrainScene(smallScene(), *terrain);
    s.terrain.collision = TerrainCollision::Slide;
    s.core.suctionVortices = suction;
    expectCoreTapeReplay(s, terrain, 10, 7, 14);
  }
}

// core.base "ground" on a height field: a base sketched 40 m above the rough terrain is put
// onto the surface below it and follows it (a real DEM is never hit to a metre by hand).
TEST(TerrainCore, BaseSketchedAboveTheTerrainIsPutOnIt) {
  auto terrain = roughTerrain();
  Scene s = heightfieldScene(smallScene());
  s.particles.perStep = 0;
  s.particles.condensationPerStep = 0;
  s.time.frames = 12;
  double z0;
  Vec3 n0;
  ASSERT_TRUE(terrain->heightAt(0.0, 0.0, z0, n0));
  for (Vec3 &p : s.core.points)
    p.z += z0 + 40.0;
  TornadoSimulation sim(s, terrain);
  ASSERT_TRUE(sim.core().baseAnchored);
  for (int frame = 0; frame < 12; ++frame) {
    ASSERT_TRUE(sim.advanceTo(frame));
    const Vec3 b = sim.core().points.front();
    double z;
    Vec3 n;
    ASSERT_TRUE(terrain->heightAt(b.x, b.y, z, n));
    ASSERT_LE(std::abs(b.z - z), 1e-9) << "frame " << frame;
  }
  s.core.base = CoreBase::Aloft;
  TornadoSimulation aloft(s, terrain);
  EXPECT_FALSE(aloft.core().baseAnchored);
  EXPECT_GT(aloft.core().points.front().z, z0 + 39.0);
}

TEST(TerrainErrors, BadTerrainInputIsNamed) {
  auto expectError = [](auto &&f, const std::string &needle) {
    try {
      f();
      ADD_FAILURE() << "no error; expected one naming \"" << needle << "\"";
    } catch (const Error &e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  const double o[2] = {0, 0}, d[2] = {1, 1};
  expectError([&] { TerrainSamples::fromGrid(o, d, 1, 5, std::vector<double>(5, 0.0)); },
              "1 x 5 grid");
  expectError(
      [&] {
        std::vector<double> h(9, 1.0);
        h[4] = std::nan("");
        TerrainSamples::fromGrid(o, d, 3, 3, h);
      },
      "elevation at grid sample (1, 1)");
  expectError([&] { TerrainSamples::fromPoints({}); }, "0 points given");
  expectError([&] { TerrainSurface(TerrainSamples::fromPoints({{0, 0, 0}, {1, 1, 0}, {2, 2, 1}})); },
              "span no area");
  expectError(
      [&] {
        TerrainOptions opt;
        opt.simplifyError = -1.0;
        TerrainSurface(TerrainSamples::fromPoints({{0, 0, 0}, {1, 0, 0}, {0, 1, 1}}), opt);
      },
      "terrain.simplify_error");
  auto terrain = roughTerrain();
  // A core whose base is under the hill (z = 0 where the terrain is ~10 m up)...
  Scene s = heightfieldScene(smallScene());
  double z0;
  Vec3 n0;
  ASSERT_TRUE(terrain->heightAt(0.0, 0.0, z0, n0));
  s.core.points.front().z = z0 - 5.0;
  expectError([&] { TornadoSimulation sim(s, terrain); }, "starts below the terrain");
  // ... or off the terrain's extent.
  s = heightfieldScene(smallScene());
  for (Vec3 &p : s.core.points)
    p += Vec3(5000.0, 0.0, 0.0);
  expectError([&] { TornadoSimulation sim(s, terrain); }, "lies outside the terrain");
  // A .vti is the VTK layer's to read.
  s = heightfieldScene(smallScene());
  s.terrain.file = "dem.vti";
  expectError([&] { TornadoSimulation sim(s); }, "terrain.file");
  // Scene keys.
  expectError([] { parseScene(R"({"terrain": {"type": "heightfield", "file": "a.csv",
                                  "collision": "bounce"}})"); },
              "terrain.collision");
  expectError([] { parseScene(R"({"terrain": {"type": "heightfield", "file": "a.csv",
                                  "simplify_error": -2}})"); },
              "terrain.simplify_error");
}

TEST(TerrainFiles, CsvPointsAreRead) {
  const std::string path = testing::TempDir() + "terrain_test.csv";
  {
    std::ofstream out(path);
    out << "x,y,z\n# a comment\n0,0,1\n10,0,2\n0,10,3\n10,10,4\n";
  }
  const TerrainSamples s = readTerrainCsv(path);
  ASSERT_EQ(s.points.size(), 4u);
  EXPECT_EQ(s.points[3], Vec3(10, 10, 4));
  const TerrainSurface t(s);
  double z;
  Vec3 n;
  ASSERT_TRUE(t.heightAt(5.0, 5.0, z, n));
  EXPECT_NEAR(z, 2.5, 1e-12); // the plane z = 1 + 0.1 x + 0.2 y
  {
    std::ofstream out(path);
    out << "x,y,z\n0,0,1\n10,0\n";
  }
  try {
    readTerrainCsv(path);
    ADD_FAILURE() << "no error for a short line";
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}
