// Physics of the vortex-filament core (theory.md §2) against known answers: numerical quadrature
// of the regularized Biot–Savart integral, the infinite line vortex, Kelvin's thin-ring speed,
// the image-filament equivalence of a half ring and a full ring, RK4's order, and the
// invariants of a static core and a straight core, a free end against a quadrature of the same
// filament, and the frames carried in time.
#include "Core/BiotSavart.h"
#include "Core/CurveResampling.h"
#include "Error.h"
#include "Core/Filament.h"
#include "Core/FilamentFrames.h"
#include "Core/LocalInduction.h"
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

// −Γ/(4π) ∫_A^B (p − q) × t / (|p − q|² + δ²)^{3/2} ds by composite 8-point Gauss–Legendre.
Vec3 segmentVelocityByQuadrature(const Vec3 &p, const Vec3 &a, const Vec3 &b, double gamma,
                                 double delta2, int panels) {
  static const double x[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                              -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                              0.7966664774136267,  0.9602898564975363};
  static const double w[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                              0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                              0.2223810344533745, 0.1012285362903763};
  const double length = glm::length(b - a);
  const Vec3 t = (b - a) / length;
  const double h = length / panels;
  Vec3 sum(0.0);
  for (int k = 0; k < panels; ++k) {
    const double mid = (k + 0.5) * h;
    for (int g = 0; g < 8; ++g) {
      const Vec3 q = a + (mid + 0.5 * h * x[g]) * t;
      const Vec3 r = p - q;
      const double d = glm::dot(r, r) + delta2;
      sum += (0.5 * h * w[g]) * glm::cross(r, t) / (d * std::sqrt(d));
    }
  }
  return -gamma / (4.0 * kPi) * sum;
}

std::vector<Vec3> ring(double radius, int n, double z0 = 0.0) {
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) {
    const double phi = 2.0 * kPi * i / n;
    pts.emplace_back(radius * std::cos(phi), radius * std::sin(phi), z0);
  }
  return pts;
}

double kelvinSpeed(double gamma, double radius, double a) {
  return gamma / (4.0 * kPi * radius) * (std::log(8.0 * radius / a) - 0.25);
}

FilamentParams freeSpace(double gamma, double a) {
  FilamentParams p;
  p.circulation = gamma;
  p.coreRadius = a;
  p.hasGround = false;
  return p;
}

double maxDistance(const std::vector<Vec3> &a, const std::vector<Vec3> &b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    m = std::max(m, glm::length(a[i] - b[i]));
  return m;
}

} // namespace

TEST(BiotSavart, ClosedFormMatchesQuadrature) {
  const Vec3 a(0.1, -0.2, 0.0), b(0.4, 0.5, 2.0);
  const double gamma = 3.7, delta2 = std::exp(-1.5) * 0.05 * 0.05;
  const Vec3 probes[] = {Vec3(1.0, 0.0, 1.0),  Vec3(0.3, 0.2, 1.1),   Vec3(-2.0, 3.0, -1.0),
                         Vec3(0.5, 0.6, 3.5),  Vec3(0.26, 0.16, 1.0), Vec3(10.0, -4.0, 7.0)};
  for (const Vec3 &p : probes) {
    const Vec3 exact = segmentVelocity(p, a, b, gamma, delta2);
    const Vec3 quad = segmentVelocityByQuadrature(p, a, b, gamma, delta2, 4000);
    ASSERT_GT(glm::length(quad), 0.0);
    EXPECT_LT(glm::length(exact - quad) / glm::length(quad), 1e-6)
        << "probe " << p.x << " " << p.y << " " << p.z;
  }
}

TEST(BiotSavart, LongStraightFilamentGivesLineVortex) {
  // A filament along z from −1e5 to 1e5 in 200 segments; probe at r ≫ a on the x axis.
  const double gamma = 2.0e4, a = 0.5, delta2 = std::exp(-1.5) * a * a;
  std::vector<Vec3> pts;
  for (int i = 0; i <= 200; ++i)
    pts.emplace_back(0.0, 0.0, -1.0e5 + 1.0e3 * i);
  for (double r : {10.0, 50.0, 200.0}) {
    const Vec3 v = polylineVelocity(Vec3(r, 0.0, 0.0), pts.data(), pts.size(), false, gamma,
                                    delta2, pts.size());
    const double expected = gamma / (2.0 * kPi * r);
    // Right-hand rule about +z: at +x the swirl points to +y. The regularization changes
    // 1/r into r/(r² + δ²), a relative deficit of δ²/r² (5.6e-4 at r = 20 a); the finite
    // half length Z = 1e5 adds r²/(2Z²) (the ends are seen under cos θ = Z/√(Z² + r²)).
    const double halfLength = 1.0e5;
    const double tolerance =
        (delta2 / (r * r) + r * r / (2.0 * halfLength * halfLength) + 1e-9) * expected;
    EXPECT_NEAR(v.y, expected, tolerance) << "r = " << r;
    EXPECT_LT(v.y, expected) << "the regularized kernel is weaker than 1/r";
    EXPECT_NEAR(v.x, 0.0, 1e-9 * expected);
    EXPECT_NEAR(v.z, 0.0, 1e-9 * expected);
  }
}

TEST(BiotSavart, IncidentSegmentsContributeNothing) {
  const Vec3 a(0, 0, 0), b(1, 2, 3);
  EXPECT_EQ(glm::length(segmentVelocity(a, a, b, 1.0, 1e-4)), 0.0);
  EXPECT_LT(glm::length(segmentVelocity(b, a, b, 1.0, 1e-4)), 1e-14);
}

TEST(LocalInduction, CurvatureBinormalOfACircle) {
  // Three points on a circle of radius R, dφ apart: κb points along the binormal (+z for a
  // counter-clockwise arc) with length 2 sin(dφ)/(ℓ₋ + ℓ₊) = cos(dφ/2)/R, i.e. 1/R to
  // second order in dφ (the formula uses ℓ₋ + ℓ₊ for the chord q_{i+1} − q_{i−1}).
  const double radius = 3.0;
  for (double dphi : {0.2, 0.1, 0.05}) {
    const Vec3 prev(radius * std::cos(-dphi), radius * std::sin(-dphi), 0.0);
    const Vec3 cur(radius, 0.0, 0.0);
    const Vec3 next(radius * std::cos(dphi), radius * std::sin(dphi), 0.0);
    const Vec3 kb = curvatureBinormal(prev, cur, next);
    EXPECT_NEAR(kb.z, std::cos(0.5 * dphi) / radius, 1e-12);
    EXPECT_NEAR(glm::length(Vec3(kb.x, kb.y, 0.0)), 0.0, 1e-12);
    EXPECT_NEAR(kb.z, 1.0 / radius, dphi * dphi / 8.0 / radius * 1.01);
  }
}

class KelvinRing : public ::testing::TestWithParam<int> {};

TEST_P(KelvinRing, MovesAtThinRingSpeed) {
  const int n = GetParam();
  const double gamma = 1.0, radius = 1.0, a = 1e-3;
  Filament f;
  f.points = ring(radius, n);
  f.closed = true;
  FilamentDynamics dynamics(freeSpace(gamma, a));
  std::vector<Vec3> v;
  dynamics.velocity(f, f.points, v);
  const double expected = kelvinSpeed(gamma, radius, a);
  for (const Vec3 &vi : v) {
    // Counter-clockwise about +z with Γ > 0: the ring moves along +z.
    EXPECT_NEAR(vi.z, expected, 0.01 * expected); // theory.md §2: about 1 %
    EXPECT_NEAR(glm::length(Vec3(vi.x, vi.y, 0.0)), 0.0, 1e-9 * expected);
  }
  // And it keeps doing so when advanced (dt well inside RK4's stability limit for the
  // shortest waves the segments carry: ω ≈ Γ/(4π) (π/ℓ)² ln(ℓ/a), ω dt ≲ 1).
  const double dt = 1e-3;
  const int steps = 200;
  for (int s = 0; s < steps; ++s)
    dynamics.step(f, dt);
  double meanZ = 0.0, spread = 0.0;
  for (const Vec3 &q : f.points)
    meanZ += q.z / n;
  for (const Vec3 &q : f.points)
    spread = std::max(spread, std::abs(glm::length(Vec3(q.x, q.y, 0.0)) - radius));
  EXPECT_NEAR(meanZ, expected * steps * dt, 0.02 * expected * steps * dt);
  EXPECT_LT(spread, 1e-6) << "the ring keeps its radius";
}

INSTANTIATE_TEST_SUITE_P(Segments, KelvinRing, ::testing::Values(64, 128));

TEST(KelvinRing, ReversedCirculationReversesMotion) {
  Filament f;
  f.points = ring(1.0, 64);
  f.closed = true;
  FilamentDynamics dynamics(freeSpace(-1.0, 1e-3));
  std::vector<Vec3> v;
  dynamics.velocity(f, f.points, v);
  EXPECT_LT(v[0].z, 0.0);
}

TEST(ImageFilament, HalfRingMovesLikeTheFullRing) {
  // A vertical half ring standing on z = 0 in the xz plane, feet at x = ±R.
  const double gamma = 1.0, radius = 1.0, a = 1e-3;
  const int half = 64;
  Filament f;
  for (int i = 0; i <= half; ++i) {
    const double phi = kPi * i / half; // from (R,0,0) over the top to (−R,0,0)
    f.points.emplace_back(radius * std::cos(phi), 0.0, radius * std::sin(phi));
  }
  FilamentParams p;
  p.circulation = gamma;
  p.coreRadius = a;
  p.top = TopMode::Free;
  FilamentDynamics dynamics(p);
  dynamics.anchorEnds(f, 1e-9);
  ASSERT_TRUE(f.baseAnchored);
  ASSERT_TRUE(f.topAnchored);

  std::vector<Vec3> v;
  dynamics.velocity(f, f.points, v);
  // The full ring, tangent from +x over +z: its binormal is t × n = −y.
  const double expected = kelvinSpeed(gamma, radius, a);
  for (std::size_t i = 0; i < v.size(); ++i) {
    EXPECT_NEAR(v[i].y, -expected, 0.02 * expected) << "vertex " << i;
    EXPECT_NEAR(v[i].z, 0.0, 1e-3 * expected) << "vertex " << i;
  }

  const double dt = 1e-3;
  const int steps = 300;
  for (int s = 0; s < steps; ++s)
    dynamics.step(f, dt);
  EXPECT_EQ(f.points.front().z, 0.0);
  EXPECT_EQ(f.points.back().z, 0.0);
  for (const Vec3 &q : f.points)
    EXPECT_NEAR(q.y, -expected * steps * dt, 0.02 * expected * steps * dt);
}

TEST(ImageFilament, HalfEllipseFlexesLikeTheFullEllipse) {
  // The full ellipse in free space and its upper half over the ground must agree vertex
  // for vertex: the image filament is exactly the missing lower half (paper Fig. 5).
  const double gamma = 1.0, a = 2e-3, ax = 1.0, az = 0.6;
  const int half = 48;
  Filament full, top;
  full.closed = true;
  for (int i = 0; i < 2 * half; ++i) {
    const double phi = kPi * i / half;
    full.points.emplace_back(ax * std::cos(phi), 0.0, az * std::sin(phi));
  }
  for (int i = 0; i <= half; ++i)
    top.points.push_back(full.points[std::size_t(i % (2 * half))]);
  top.points.back() = Vec3(-ax, 0.0, 0.0);
  top.points.front() = Vec3(ax, 0.0, 0.0);

  FilamentDynamics fullDynamics(freeSpace(gamma, a));
  FilamentParams p;
  p.circulation = gamma;
  p.coreRadius = a;
  p.top = TopMode::Free;
  FilamentDynamics topDynamics(p);
  topDynamics.anchorEnds(top, 1e-12);
  ASSERT_TRUE(top.baseAnchored && top.topAnchored);

  const std::vector<Vec3> start = top.points;
  const double dt = 2e-3;
  for (int s = 0; s < 100; ++s) {
    fullDynamics.step(full, dt);
    topDynamics.step(top, dt);
  }
  double deviation = 0.0;
  for (int i = 0; i <= half; ++i)
    deviation = std::max(deviation, glm::length(top.points[std::size_t(i)] -
                                                full.points[std::size_t(i % (2 * half))]));
  const double moved = maxDistance(top.points, start);
  ASSERT_GT(moved, 0.05);
  EXPECT_LT(deviation, 1e-6 * moved);

  // It flexes: the shape changes, not only its position.
  const double widthNow = top.points.front().x - top.points.back().x;
  const double heightNow = top.points[half / 2].z;
  EXPECT_GT(std::abs(heightNow / widthNow - az / (2 * ax)), 1e-3);
}

TEST(Integration, RK4ConvergesAtFourthOrder) {
  // A flexing ellipse ring in free space, integrated to T with dt, dt/2 and a reference.
  const double gamma = 1.0, a = 5e-3, T = 0.4;
  Filament start;
  start.closed = true;
  const int n = 48;
  for (int i = 0; i < n; ++i) {
    const double phi = 2.0 * kPi * i / n;
    start.points.emplace_back(std::cos(phi), 0.7 * std::sin(phi), 0.1 * std::sin(2 * phi));
  }
  auto run = [&](int steps) {
    Filament f = start;
    FilamentDynamics d(freeSpace(gamma, a));
    for (int s = 0; s < steps; ++s)
      d.step(f, T / steps);
    return f.points;
  };
  const std::vector<Vec3> reference = run(640);
  const double e1 = maxDistance(run(20), reference);
  const double e2 = maxDistance(run(40), reference);
  ASSERT_GT(e2, 0.0);
  const double ratio = e1 / e2;
  EXPECT_GT(ratio, 13.0);
  EXPECT_LT(ratio, 19.0);
}

TEST(StaticCore, TranslatesExactlyWithTheWind) {
  Filament f;
  f.points = resampleCurve({Vec3(0, 0, 0), Vec3(50, 10, 300), Vec3(120, -20, 700)},
                           CurveInterpolation::Spline, false, 32);
  FilamentParams p;
  p.circulation = 3e4;
  p.coreRadius = 0.5;
  p.selfAdvection = false;
  p.wind = Vec3(12.0, -3.0, 0.0);
  FilamentDynamics dynamics(p);
  dynamics.anchorEnds(f, 1e-9);
  const std::vector<Vec3> start = f.points;
  const double dt = 1e-3;
  const int steps = 400;
  for (int s = 0; s < steps; ++s)
    dynamics.step(f, dt);
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    const Vec3 expected = start[i] + double(steps) * dt * p.wind;
    EXPECT_LT(glm::length(f.points[i] - expected), 1e-9) << "vertex " << i;
  }
}

TEST(StraightCore, StaysStraight) {
  for (TopMode top : {TopMode::Tethered, TopMode::Free}) {
    Filament f;
    for (int i = 0; i <= 32; ++i)
      f.points.emplace_back(5.0, -2.0, 1000.0 * i / 32);
    FilamentParams p;
    p.circulation = 5e4;
    p.coreRadius = 0.5;
    p.top = top;
    p.wind = Vec3(10.0, 0.0, 0.0);
    FilamentDynamics dynamics(p);
    dynamics.anchorEnds(f, 1e-9);
    ASSERT_TRUE(f.baseAnchored);
    for (int s = 0; s < 200; ++s)
      dynamics.step(f, 1e-3);
    for (const Vec3 &q : f.points) {
      EXPECT_NEAR(q.x, 5.0 + 10.0 * 0.2, 1e-9);
      EXPECT_NEAR(q.y, -2.0, 1e-9);
    }
    EXPECT_EQ(f.points.front().z, 0.0);
  }
}

TEST(Filament, AnchoredBaseHasNoNormalVelocityOnATiltedPlane) {
  FilamentParams p;
  p.circulation = 2e4;
  p.coreRadius = 0.5;
  p.ground.normal = glm::normalize(Vec3(0.2, 0.0, 1.0));
  FilamentDynamics dynamics(p);
  Filament f;
  f.points = resampleCurve({Vec3(0, 0, 0), Vec3(80, 40, 400), Vec3(100, 150, 800)},
                           CurveInterpolation::Spline, false, 48);
  dynamics.anchorEnds(f, 1e-9);
  ASSERT_TRUE(f.baseAnchored);
  std::vector<Vec3> v;
  dynamics.velocity(f, f.points, v);
  EXPECT_NEAR(glm::dot(v[0], dynamics.params().ground.normal), 0.0, 1e-9);
  EXPECT_GT(glm::length(v[0]), 0.0);
}

TEST(Filament, BlowUpIsReportedNotHidden) {
  Filament f;
  f.points = ring(1.0, 32);
  f.closed = true;
  f.points[5].x = std::numeric_limits<double>::quiet_NaN();
  FilamentDynamics dynamics(freeSpace(1.0, 1e-3));
  try {
    dynamics.step(f, 1e-3, 0.5);
    FAIL() << "a non-finite vertex must stop the run";
  } catch (const FilamentBlowUp &e) { // (TornadoSimulation adds what to change)
    EXPECT_NE(std::string(e.what()).find("blew up"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("is not finite"), std::string::npos)
      << e.what();
  }
}

TEST(Filament, RemeshKeepsSegmentsInTheBand) {
  FilamentParams p;
  p.circulation = 1.0;
  p.coreRadius = 1e-3;
  p.hasGround = false;
  p.targetSegmentLength = 1.0;
  FilamentDynamics dynamics(p);
  Filament f;
  // Uneven spacing along a gentle arc: lengths 0.2 … 3.1.
  double x = 0.0;
  for (double l : {1.0, 0.2, 1.0, 3.1, 1.0, 0.3, 0.3, 1.2}) {
    f.points.emplace_back(x, 0.01 * x * x, 0.0);
    x += l;
  }
  f.points.emplace_back(x, 0.01 * x * x, 0.0);
  const Vec3 first = f.points.front(), last = f.points.back();
  EXPECT_TRUE(dynamics.remesh(f));
  for (std::size_t j = 0; j + 1 < f.points.size(); ++j) {
    const double l = glm::length(f.points[j + 1] - f.points[j]);
    EXPECT_GE(l, 0.5 - 1e-12);
    EXPECT_LE(l, 1.5 + 1e-12);
  }
  EXPECT_EQ(f.points.front(), first);
  EXPECT_EQ(f.points.back(), last);
  EXPECT_FALSE(dynamics.remesh(f));
}

TEST(CurveResampling, EqualArcLengthAndEndsKept) {
  const std::vector<Vec3> cp = {Vec3(0, 0, 0), Vec3(10, 0, 40), Vec3(60, 30, 100),
                                Vec3(70, 80, 200)};
  const std::vector<Vec3> pts = resampleCurve(cp, CurveInterpolation::Spline, false, 64);
  ASSERT_EQ(pts.size(), 65u);
  EXPECT_EQ(pts.front(), cp.front());
  EXPECT_EQ(pts.back(), cp.back());
  const double mean = polylineLength(pts, false) / 64;
  for (std::size_t j = 0; j + 1 < pts.size(); ++j)
    EXPECT_NEAR(glm::length(pts[j + 1] - pts[j]), mean, 1e-3 * mean);
}

TEST(CurveResampling, PolylineOfALineIsExact) {
  const std::vector<Vec3> pts =
      resampleCurve({Vec3(0, 0, 0), Vec3(0, 0, 3), Vec3(0, 0, 10)}, CurveInterpolation::Polyline,
                    false, 10);
  ASSERT_EQ(pts.size(), 11u);
  for (int i = 0; i <= 10; ++i)
    EXPECT_NEAR(pts[std::size_t(i)].z, double(i), 1e-12);
}

TEST(CurveResampling, ClosedSplineThroughCircleIsACircle) {
  const std::vector<Vec3> pts =
      resampleCurve(ring(2.0, 12), CurveInterpolation::Spline, true, 96);
  ASSERT_EQ(pts.size(), 96u);
  for (const Vec3 &q : pts)
    EXPECT_NEAR(glm::length(q), 2.0, 5e-3);
}

TEST(CurveResampling, RejectsDegenerateCurves) {
  EXPECT_THROW(resampleCurve({Vec3(1, 2, 3)}, CurveInterpolation::Spline, false, 8), Error);
  EXPECT_THROW(resampleCurve({Vec3(1, 2, 3), Vec3(1, 2, 3)}, CurveInterpolation::Spline, false, 8),
               Error);
}

TEST(FilamentFrames, OrthonormalAndUntwistedForAPlanarCurve) {
  Filament f;
  f.points = resampleCurve({Vec3(0, 0, 0), Vec3(30, 0, 200), Vec3(150, 0, 400), Vec3(170, 0, 600)},
                           CurveInterpolation::Spline, false, 40);
  FilamentParams p;
  p.coreRadius = 0.5;
  FilamentDynamics dynamics(p);
  dynamics.anchorEnds(f, 1e-9);
  const FilamentGeometry g = filamentGeometry(f, dynamics);
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    EXPECT_NEAR(glm::length(g.tangent[i]), 1.0, 1e-12);
    EXPECT_NEAR(glm::length(g.normal[i]), 1.0, 1e-12);
    EXPECT_NEAR(glm::dot(g.tangent[i], g.normal[i]), 0.0, 1e-12);
    EXPECT_NEAR(glm::dot(g.binormal[i], glm::cross(g.tangent[i], g.normal[i])), 1.0, 1e-12);
    // Parallel transport of a curve in the xz plane: the frame vector that starts normal to
    // the plane (±y) stays exactly so at every vertex, i.e. the frame does not twist.
    const Vec3 &offPlane = std::abs(g.normal[0].y) > 0.5 ? g.normal[i] : g.binormal[i];
    EXPECT_NEAR(std::abs(offPlane.y), 1.0, 1e-12) << "vertex " << i;
  }
  EXPECT_DOUBLE_EQ(g.arcLength.front(), 0.0);
  EXPECT_NEAR(g.arcLength.back(), polylineLength(f.points, false), 1e-9);
  EXPECT_GT(g.curvature[20], 0.0);
}

namespace {

// The regularized Biot–Savart velocity −Γ/(4π) ∫ (p − γ) × γ' / (|p − γ|² + δ²)^{3/2} dθ of
// the circular arc γ(θ) = c + R (−cos θ e₁ + sin θ e₂), θ ∈ [θ₀, θ₁], at p = γ(θ₁) (the arc's
// end), by 8-point Gauss–Legendre on intervals graded geometrically away from the end (the
// integrand varies on the scale δ/R there): an independent reference for the velocity of a
// free end.
Vec3 arcEndVelocityByQuadrature(const Vec3 &c, double radius, const Vec3 &e1, const Vec3 &e2,
                                double theta0, double theta1, double gamma, double delta2) {
  static const double x[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                              -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                              0.7966664774136267,  0.9602898564975363};
  static const double w[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                              0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                              0.2223810344533745, 0.1012285362903763};
  auto point = [&](double th) { return c + radius * (-std::cos(th) * e1 + std::sin(th) * e2); };
  auto derivative = [&](double th) { return radius * (std::sin(th) * e1 + std::cos(th) * e2); };
  const Vec3 p = point(theta1);
  const double span = theta1 - theta0;
  Vec3 sum(0.0);
  // u = θ₁ − θ from 0 to span: [0, u₁], [u₁, 2u₁], [2u₁, 4u₁], … with u₁ = δ/(64 R), 16
  // panels each.
  double lo = 0.0, hi = std::sqrt(delta2) / (64.0 * radius);
  while (lo < span) {
    hi = std::min(hi, span);
    const int panels = 16;
    const double h = (hi - lo) / panels;
    for (int k = 0; k < panels; ++k) {
      const double mid = lo + (k + 0.5) * h;
      for (int g = 0; g < 8; ++g) {
        const double th = theta1 - (mid + 0.5 * h * x[g]);
        const Vec3 r = p - point(th);
        const double d = glm::dot(r, r) + delta2;
        sum += (0.5 * h * w[g]) * glm::cross(r, derivative(th)) / (d * std::sqrt(d));
      }
    }
    lo = hi;
    hi *= 2.0;
  }
  return -gamma / (4.0 * kPi) * sum;
}

} // namespace

TEST(FreeTop, EndMovesAsTheQuadratureOfTheSameFilamentGives) {
  // A quarter ring standing on the ground: the base vertical at the origin, bending over to
  // a horizontal free top at (R, 0, R). With its image it is the half ring from (R, 0, −R)
  // over the origin to (R, 0, R), centre (R, 0, 0), and the top is that half ring's end:
  // the reference is the regularized Biot–Savart integral of the smooth half ring at its end.
  // In free space, the quarter ring alone (both ends free) against its own integral.
  const double gamma = 2e4, radius = 500.0, a = 0.5;
  const int n = 64;
  for (bool ground : {true, false}) {
    Filament f;
    for (int i = 0; i <= n; ++i) {
      const double th = 0.5 * kPi * i / n;
      f.points.emplace_back(radius - radius * std::cos(th), 0.0, radius * std::sin(th));
    }
    FilamentParams p;
    p.circulation = gamma;
    p.coreRadius = a;
    p.top = TopMode::Free;
    p.hasGround = ground;
    FilamentDynamics dynamics(p);
    dynamics.anchorEnds(f, 1e-9);
    ASSERT_EQ(f.baseAnchored, ground);
    ASSERT_FALSE(f.topAnchored);
    std::vector<Vec3> v;
    dynamics.velocity(f, f.points, v);
    const Vec3 reference =
        arcEndVelocityByQuadrature(Vec3(radius, 0.0, 0.0), radius, Vec3(1, 0, 0), Vec3(0, 0, 1),
                                   ground ? -0.5 * kPi : 0.0, 0.5 * kPi, gamma, p.delta2());
    // The end's binormal: t = +x, the centre below it (n = −z), b = t × n = +y.
    EXPECT_GT(reference.y, 0.0);
    EXPECT_LT(std::hypot(reference.x, reference.z), 1e-3 * reference.y);
    const Vec3 top = v.back();
    RecordProperty(ground ? "top_ground" : "top_free_space", std::to_string(top.y));
    RecordProperty(ground ? "reference_ground" : "reference_free_space", std::to_string(reference.y));
    EXPECT_NEAR(top.y, reference.y, 0.02 * reference.y) << (ground ? "on the ground" : "free space");
    EXPECT_LT(glm::length(top - reference), 0.02 * glm::length(reference));
    if (!ground) { // the aloft base is a free end too: by symmetry it moves as the top
      EXPECT_NEAR(v.front().y, top.y, 1e-9 * top.y);
      EXPECT_LT(std::hypot(v.front().x, v.front().z), 1e-9 * top.y);
    }
  }
}

TEST(FreeTop, SceneWithAFreeTopMovesItByItsSelfInduction) {
  // The same quarter ring as a scene (core.top = "free", no wind, the default smoothing):
  // in its first step (1 ms) the top moves along +y at the quadrature's speed. (The end then
  // lags its neighbours, which move at 20 m/s, and the end region bends: over a frame of
  // 0.04 s its speed falls by 15 %, by the filament's own dynamics.)
  const double radius = 500.0;
  Scene s = defaultScene();
  s.core.points.clear();
  for (int i = 0; i <= 64; ++i) {
    const double th = 0.5 * kPi * i / 64;
    s.core.points.emplace_back(radius - radius * std::cos(th), 0.0, radius * std::sin(th));
  }
  s.core.interpolation = CurveInterpolation::Polyline; // the vertices are these points
  s.core.segments = 64;
  s.core.top = TopMode::Free;
  s.core.wind = Vec3(0.0);
  s.particles.perStep = 0;
  s.particles.condensationPerStep = 0;
  s.time.frameInterval = s.time.dt;
  TornadoSimulation sim(s);
  ASSERT_TRUE(sim.core().baseAnchored);
  const Vec3 start = sim.core().points.back();
  ASSERT_LT(glm::length(start - Vec3(radius, 0.0, radius)), 1e-9);
  ASSERT_TRUE(sim.advanceTo(1));
  const double seconds = sim.time();
  const Vec3 velocity = (sim.core().points.back() - start) / seconds;
  const Vec3 reference = arcEndVelocityByQuadrature(
      Vec3(radius, 0.0, 0.0), radius, Vec3(1, 0, 0), Vec3(0, 0, 1), -0.5 * kPi, 0.5 * kPi,
      s.core.circulation, std::exp(-1.5) * sim.coreRadius() * sim.coreRadius());
  EXPECT_GT(reference.y, 5.0);
  EXPECT_LT(glm::length(velocity - reference), 0.02 * reference.y)
      << "top velocity " << velocity.x << ", " << velocity.y << ", " << velocity.z
      << " m/s; reference " << reference.y << " m/s along +y";
}

namespace {

// The angle about t' between n' and n carried by the minimal rotation from t to t': how much
// a frame turned between two times beyond the rotation its tangent made (0 for parallel
// transport).
double twistAngle(const Vec3 &t, const Vec3 &n, const Vec3 &t2, const Vec3 &n2) {
  const Vec3 c = glm::cross(t, t2);
  const double s = glm::length(c);
  Vec3 carried = n;
  if (s > 1e-14)
    carried = rotateAbout(n, c / s, std::atan2(s, glm::dot(t, t2)));
  return std::abs(std::atan2(glm::dot(glm::cross(carried, n2), t2), glm::dot(carried, n2)));
}

// The largest twist between two geometries of the same vertices.
double largestTwist(const FilamentGeometry &a, const FilamentGeometry &b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.normal.size(); ++i)
    m = std::max(m, twistAngle(a.tangent[i], a.normal[i], b.tangent[i], b.normal[i]));
  return m;
}

// The largest angle between the normals of two geometries of the same vertices.
double largestNormalTurn(const FilamentGeometry &a, const FilamentGeometry &b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.normal.size(); ++i)
    m = std::max(m, std::acos(std::clamp(glm::dot(a.normal[i], b.normal[i]), -1.0, 1.0)));
  return m;
}

} // namespace

TEST(FilamentFrames, CarriedNormalDoesNotJumpWhenTheBaseTangentTurnsThroughTheAxes) {
  // A bent core tilted 17° at its base precesses about z, 2° a frame, two full turns: its base
  // tangent passes |t_x| = |t_y| eight times, where the world axis least aligned with it
  // switches between x and y. Halfway, the first segment is split at its midpoint (the
  // polyline unchanged, one vertex more: remeshing). The carried normal turns by the rotation
  // only: between consecutive frames every vertex's normal turns by at most the 2° of the
  // precession (measured 1.1°), and beyond its tangent's own minimal rotation by at most 0.5°
  // (measured 0.24°: none at the base, the change of the curve's holonomy elsewhere); the
  // world-axis choice jumps by 90°.
  Filament shape;
  shape.points = resampleCurve({Vec3(0, 0, 0), Vec3(60, 0, 200), Vec3(200, 30, 450),
                                Vec3(260, 120, 700)},
                               CurveInterpolation::Spline, false, 32);
  FilamentParams p;
  p.coreRadius = 0.5;
  FilamentDynamics dynamics(p);
  const double step = 2.0 * kPi / 180.0;
  auto at = [&](int k, bool split) {
    Filament f = shape;
    const double c = std::cos(k * step), s = std::sin(k * step);
    for (Vec3 &q : f.points)
      q = Vec3(c * q.x - s * q.y, s * q.x + c * q.y, q.z);
    if (split)
      f.points.insert(f.points.begin() + 1, 0.5 * (f.points[0] + f.points[1]));
    dynamics.anchorEnds(f, 1e-9);
    return f;
  };
  Filament f = at(0, false);
  CoreFrameReference reference = CoreFrameReference::initial(f);
  FilamentGeometry previous = filamentGeometry(f, dynamics, &reference);
  FilamentGeometry previousWorld = filamentGeometry(f, dynamics);
  double worstTurn = 0.0, worstTwist = 0.0, worstWorld = 0.0;
  for (int k = 1; k <= 360; ++k) {
    const bool split = k >= 180;
    f = at(k, split);
    reference.carry(f);
    FilamentGeometry g = filamentGeometry(f, dynamics, &reference);
    FilamentGeometry w = filamentGeometry(f, dynamics);
    if (split && k == 180) { // the same vertices: drop the inserted one
      for (FilamentGeometry *x : {&g, &w}) {
        x->tangent.erase(x->tangent.begin() + 1);
        x->normal.erase(x->normal.begin() + 1);
      }
    }
    worstTurn = std::max(worstTurn, largestNormalTurn(previous, g));
    worstTwist = std::max(worstTwist, largestTwist(previous, g));
    worstWorld = std::max(worstWorld, largestNormalTurn(previousWorld, w));
    previous = filamentGeometry(f, dynamics, &reference);
    previousWorld = filamentGeometry(f, dynamics);
  }
  RecordProperty("worst_turn_deg", std::to_string(worstTurn * 180.0 / kPi));
  RecordProperty("worst_twist_deg", std::to_string(worstTwist * 180.0 / kPi));
  EXPECT_LT(worstTurn, step);
  EXPECT_LT(worstTwist, 0.25 * step);
  EXPECT_GT(worstWorld, kPi / 3.0); // the world-axis choice jumps (the test can fail)
}

TEST(FilamentFrames, SimulationFramesDoNotJumpAndScrubBitForBit) {
  // The default scene's core over its 150 frames (6 s): its base tangent wanders around the
  // vertical and crosses the diagonals |t_x| = |t_y| several times (the world-axis choice of
  // the first normal jumps by 90° there). The frames carried in time turn between consecutive
  // frames by the core's own motion only: at most 3° a frame at any vertex (measured 1.4°), and
  // beyond each tangent's minimal rotation by at most 0.5° (measured 0.11°). Going back to a
  // frame (from a checkpoint or from t = 0) gives the frames of a fresh run bit for bit.
  Scene s = defaultScene();
  s.particles.perStep = 0;
  s.particles.condensationPerStep = 0;
  TornadoSimulation sim(s);
  sim.setCheckpointPolicy(10, std::size_t(64) << 20);
  FilamentGeometry previous = sim.coreGeometry();
  FilamentGeometry previousWorld = filamentGeometry(sim.core(), sim.dynamics());
  const FilamentGeometry first = previous;
  FilamentGeometry at77;
  double worstTurn = 0.0, worstTwist = 0.0, worstWorld = 0.0;
  for (int k = 1; k < sim.frameCount(); ++k) {
    ASSERT_TRUE(sim.advanceTo(k));
    const FilamentGeometry g = sim.coreGeometry();
    const FilamentGeometry w = filamentGeometry(sim.core(), sim.dynamics());
    if (g.normal.size() == previous.normal.size()) {
      worstTurn = std::max(worstTurn, largestNormalTurn(previous, g));
      worstTwist = std::max(worstTwist, largestTwist(previous, g));
      worstWorld = std::max(worstWorld, largestNormalTurn(previousWorld, w));
    }
    if (k == 77)
      at77 = g;
    previous = g;
    previousWorld = w;
  }
  RecordProperty("worst_turn_deg", std::to_string(worstTurn * 180.0 / kPi));
  RecordProperty("worst_twist_deg", std::to_string(worstTwist * 180.0 / kPi));
  const double degree = kPi / 180.0;
  EXPECT_LT(worstTurn, 3.0 * degree);
  EXPECT_LT(worstTwist, 0.5 * degree);
  EXPECT_GT(worstWorld, 60.0 * degree); // the base tangent did turn through the axes
  const FilamentGeometry last = previous;

  // Scrub: back to 77 (from the checkpoint at 70), to 0, and forward to the end again.
  ASSERT_TRUE(sim.advanceTo(77));
  EXPECT_EQ(sim.lastStartFrame(), 70);
  FilamentGeometry g = sim.coreGeometry();
  EXPECT_EQ(g.normal, at77.normal);
  EXPECT_EQ(g.binormal, at77.binormal);
  ASSERT_TRUE(sim.advanceTo(0));
  EXPECT_EQ(sim.coreGeometry().normal, first.normal);
  ASSERT_TRUE(sim.advanceTo(sim.frameCount() - 1));
  EXPECT_EQ(sim.coreGeometry().normal, last.normal);
  TornadoSimulation fresh(s);
  ASSERT_TRUE(fresh.advanceTo(77));
  EXPECT_EQ(fresh.coreGeometry().normal, at77.normal);
  ASSERT_TRUE(sim.advanceTo(77));
  EXPECT_EQ(sim.coreFrameReference().normal, fresh.coreFrameReference().normal);
}
