// Tests of the funnel profile layer (theory.md §3.1, §3.2):
// ProfileSpline, ProfilePresets, ProfileKeyframes. Expected values are closed forms worked out
// by hand (or the defining formulas of theory.md §3), never the code's own output.
#include "Error.h"
#include "Funnel/ProfileKeyframes.h"
#include "Funnel/ProfilePresets.h"
#include "Funnel/ProfileSpline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

using tf::ProfileKeyframes;
using tf::ProfilePreset;
using tf::ProfileSpline;
using tf::Vec2;
using tf::kPi;

namespace {

/// Runs f, expects a tf::Error whose message contains `needle`.
void expectError(const std::function<void()> &f, const std::string &needle) {
  try {
    f();
    ADD_FAILURE() << "expected tf::Error containing \"" << needle << "\"";
  } catch (const tf::Error &e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos)
        << "message \"" << e.what() << "\" does not contain \"" << needle << "\"";
  }
}

/// An irregular, curved profile used by several tests.
std::vector<Vec2> wavyPoints() {
  return {{0.0, 40.0}, {35.0, 25.0}, {90.0, 30.0}, {180.0, 60.0}, {260.0, 55.0}, {400.0, 120.0}};
}

/// n points on the line r = r0 + k z at irregular z in [z0, z1].
std::vector<Vec2> linePoints(double r0, double k, double z0, double z1, int n) {
  std::vector<Vec2> zr;
  for (int i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / (n - 1);
    const double z = z0 + (z1 - z0) * (s + 0.15 * std::sin(kPi * s) * s); // irregular spacing
    zr.emplace_back(z, r0 + k * z);
  }
  return zr;
}

/// Hermite-form value of the two-keyframe blend: with P0 = P1 = f0, P2 = P3 = f1 the
/// Catmull–Rom polynomial of theory.md §3.2 (paper Eq. 12) collapses to
/// f0 + (f1 - f0) (w + 3w² - 2w³) / 2.
double twoKeyBlend(double f0, double f1, double w) {
  return f0 + (f1 - f0) * (w + 3.0 * w * w - 2.0 * w * w * w) / 2.0;
}

} // namespace

// ---------------------------------------------------------------- ProfileSpline

TEST(ProfileSpline, InterpolatesEveryControlPoint) {
  const std::vector<Vec2> zr = wavyPoints();
  const ProfileSpline f(zr);
  for (const Vec2 &p : zr)
    EXPECT_NEAR(f.radius(p.x), p.y, 1e-12 * p.y) << "z = " << p.x;
  EXPECT_EQ(f.zMin(), 0.0);
  EXPECT_EQ(f.zMax(), 400.0);
  ASSERT_EQ(f.points().size(), zr.size());
}

TEST(ProfileSpline, ThreePointKnownAnswer) {
  // Through (0,1), (1,2), (2,1) the natural spline is, on [0,1], f = 1 + 1.5 z - 0.5 z³
  // (f''(0) = 0, f(1) = 2, f''(1) = -3 from 4 M_1 = 6 (-1 - 1)), and its mirror on [1,2].
  const ProfileSpline f({{0.0, 1.0}, {1.0, 2.0}, {2.0, 1.0}});
  for (double z : {0.0, 0.25, 0.5, 0.8, 1.0}) {
    EXPECT_NEAR(f.radius(z), 1.0 + 1.5 * z - 0.5 * z * z * z, 1e-14);
    EXPECT_NEAR(f.radius(2.0 - z), 1.0 + 1.5 * z - 0.5 * z * z * z, 1e-14);
    EXPECT_NEAR(f.slope(z), 1.5 - 1.5 * z * z, 1e-14);
    EXPECT_NEAR(f.slope(2.0 - z), -(1.5 - 1.5 * z * z), 1e-14);
    EXPECT_NEAR(f.curvature2(z), -3.0 * z, 1e-14);
  }
  EXPECT_NEAR(f.knotCurvatures()[1], -3.0, 1e-14);
}

TEST(ProfileSpline, NaturalEndConditions) {
  const ProfileSpline f(wavyPoints());
  EXPECT_EQ(f.knotCurvatures().front(), 0.0);
  EXPECT_EQ(f.knotCurvatures().back(), 0.0);
  EXPECT_NEAR(f.curvature2(f.zMin()), 0.0, 1e-15);
  EXPECT_NEAR(f.curvature2(f.zMax()), 0.0, 1e-15);
  // Independently of curvature2(): a finite difference of f' just inside each end.
  const double h = 1e-4;
  EXPECT_NEAR((f.slope(f.zMin() + 2 * h) - f.slope(f.zMin())) / (2 * h), 0.0, 1e-5);
  EXPECT_NEAR((f.slope(f.zMax()) - f.slope(f.zMax() - 2 * h)) / (2 * h), 0.0, 1e-5);
}

TEST(ProfileSpline, C2ContinuousAtEveryKnot) {
  const std::vector<Vec2> zr = wavyPoints();
  const ProfileSpline f(zr);
  const double eps = 1e-7;
  for (std::size_t k = 1; k + 1 < zr.size(); ++k) {
    const double z = zr[k].x;
    EXPECT_NEAR(f.radius(z - eps), f.radius(z + eps), 1e-5) << "f jumps at knot " << k;
    EXPECT_NEAR(f.slope(z - eps), f.slope(z + eps), 1e-6) << "f' jumps at knot " << k;
    EXPECT_NEAR(f.curvature2(z - eps), f.curvature2(z + eps), 1e-7) << "f'' jumps at knot " << k;
    // The one-sided limits also agree with the values at the knot itself.
    EXPECT_NEAR(f.slope(z - eps), f.slope(z), 1e-6);
    EXPECT_NEAR(f.curvature2(z - eps), f.curvature2(z), 1e-7);
  }
}

TEST(ProfileSpline, DerivativesMatchFiniteDifferences) {
  const ProfileSpline f(wavyPoints());
  const double h = 1e-4;
  for (double z = 1.0; z < 400.0; z += 13.7) {
    const double fd1 = (f.radius(z + h) - f.radius(z - h)) / (2 * h);
    const double fd2 = (f.slope(z + h) - f.slope(z - h)) / (2 * h);
    EXPECT_NEAR(f.slope(z), fd1, 1e-7) << "z = " << z;
    EXPECT_NEAR(f.curvature2(z), fd2, 1e-7) << "z = " << z;
  }
}

TEST(ProfileSpline, ReproducesAStraightLineExactly) {
  // All chord slopes equal: the right-hand side of the tridiagonal system is zero, M = 0.
  const ProfileSpline f(linePoints(5.0, 0.3, -10.0, 500.0, 17));
  for (double z = -10.0; z <= 500.0; z += 3.3) {
    EXPECT_NEAR(f.radius(z), 5.0 + 0.3 * z, 1e-12) << "z = " << z;
    EXPECT_NEAR(f.slope(z), 0.3, 1e-13);
    EXPECT_NEAR(f.curvature2(z), 0.0, 1e-13);
  }
}

TEST(ProfileSpline, TwoPointsAreAStraightLine) {
  const ProfileSpline f({{10.0, 2.0}, {30.0, 12.0}});
  for (double z : {10.0, 12.5, 20.0, 29.0, 30.0}) {
    EXPECT_NEAR(f.radius(z), 2.0 + 0.5 * (z - 10.0), 1e-14);
    EXPECT_NEAR(f.slope(z), 0.5, 1e-14);
    EXPECT_EQ(f.curvature2(z), 0.0);
  }
}

TEST(ProfileSpline, ManyKnotsBinarySearch) {
  // 1000 knots: every interval must be found (the line is only exact if each z lands in the
  // piece that contains it).
  const ProfileSpline f(linePoints(100.0, -0.05, 0.0, 1000.0, 1000));
  for (double z = 0.05; z < 1000.0; z += 0.731)
    EXPECT_NEAR(f.radius(z), 100.0 - 0.05 * z, 1e-10) << "z = " << z;
}

TEST(ProfileSpline, C1ExtensionBeyondTheEndsMatchesItsClosedForm) {
  // theory.md §3.1: f = f_e + f'_e h (1 − e^{−u/h}) above the top knot, the mirror form below
  // the base, u the distance past the end, h the end span, shortened to f_e / (2 |f'_e|) where
  // f narrows outward. On the line r = 5 + 0.3 z over [−10, 500]: f'_e = 0.3 at both ends;
  // above, it widens (h = the last span); below, it narrows toward f_b = 2 (h = 2 / 0.6).
  const std::vector<Vec2> zr = linePoints(5.0, 0.3, -10.0, 500.0, 17);
  const ProfileSpline f(zr);
  const double hTop = zr[16].x - zr[15].x, hBottom = std::min(zr[1].x - zr[0].x, 2.0 / 0.6);
  EXPECT_NEAR(f.extensionLength(true), hTop, 1e-12);
  EXPECT_NEAR(f.extensionLength(false), hBottom, 1e-12);
  for (double u : {1e-9, 0.5, 3.0, 40.0, 1e3, 1e9}) {
    const double eTop = std::exp(-u / hTop), eBottom = std::exp(-u / hBottom);
    EXPECT_NEAR(f.radius(500.0 + u), 155.0 + 0.3 * hTop * (1.0 - eTop), 1e-10) << u;
    EXPECT_NEAR(f.slope(500.0 + u), 0.3 * eTop, 1e-13) << u;
    EXPECT_NEAR(f.curvature2(500.0 + u), -0.3 / hTop * eTop, 1e-13) << u;
    EXPECT_NEAR(f.radius(-10.0 - u), 2.0 - 0.3 * hBottom * (1.0 - eBottom), 1e-12) << u;
    EXPECT_NEAR(f.slope(-10.0 - u), 0.3 * eBottom, 1e-13) << u;
    EXPECT_NEAR(f.curvature2(-10.0 - u), 0.3 / hBottom * eBottom, 1e-13) << u;
    EXPECT_GE(f.radius(-10.0 - u), 0.5 * 2.0); // f >= f_e / 2 > 0
  }
  EXPECT_NEAR(f.radius(-1e9), 1.0, 1e-12); // the shortened h: the limit is exactly f_e / 2
}

TEST(ProfileSpline, C1ExtensionIsContinuousAndItsSlopeIsTheDerivative) {
  // A wavy profile (both ends widening outward) and a C-shape narrowing at both ends: f and f'
  // continuous at the end knots (left and right limits), f' the derivative of f beyond them
  // (central differences), and f >= f_e / 2 everywhere beyond.
  const std::vector<std::vector<Vec2>> profiles = {
      wavyPoints(), {{100.0, 40.0}, {350.0, 90.0}, {600.0, 70.0}, {640.0, 30.0}}};
  for (const std::vector<Vec2> &zr : profiles) {
    const ProfileSpline f(zr);
    for (bool top : {false, true}) {
      const double ze = top ? f.zMax() : f.zMin(), fe = top ? zr.back().y : zr.front().y;
      const double out = top ? 1.0 : -1.0; // the outward direction
      const double eps = 1e-7;
      EXPECT_NEAR(f.radius(ze + out * eps), f.radius(ze - out * eps), 1e-5) << ze;
      EXPECT_NEAR(f.slope(ze + out * eps), f.slope(ze - out * eps), 1e-5) << ze;
      EXPECT_EQ(f.radius(ze), fe);
      EXPECT_NEAR(f.endSlope(top), f.slope(ze - out * 1e-9), 1e-6);
      for (double u : {0.1, 1.0, 7.0, 30.0, 200.0, 1e4}) {
        const double z = ze + out * u, h = 1e-4;
        const double fd = (f.radius(z + h) - f.radius(z - h)) / (2 * h);
        EXPECT_NEAR(f.slope(z), fd, 1e-7 * (1.0 + std::abs(fd))) << "z = " << z;
        EXPECT_GE(f.radius(z), 0.5 * fe) << "z = " << z;
      }
    }
  }
}

TEST(ProfileSpline, InputErrorsNameTheProblem) {
  expectError([] { ProfileSpline::fromPoints({{0, 1}, {5, 1}, {12, 1}, {10, 1}}); },
              "profile: z must be strictly increasing (point 3: z = 10 <= previous 12)");
  expectError([] { ProfileSpline::fromPoints({{0, 1}, {5, 1}, {5, 2}}); },
              "z must be strictly increasing (point 2: z = 5 <= previous 5)");
  expectError([] { ProfileSpline::fromPoints({{0, 1}, {5, -3}}); },
              "profile: r must be > 0 (point 1: r = -3)");
  expectError([] { ProfileSpline::fromPoints({{0, 0}, {5, 1}}); }, "r must be > 0 (point 0: r = 0)");
  expectError([] { ProfileSpline::fromPoints({{0, 1}}); },
              "profile: needs at least 2 control points (z, r) (got 1)");
  expectError([] { ProfileSpline::fromPoints({}); }, "(got 0)");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  expectError([nan] { ProfileSpline::fromPoints({{0, 1}, {nan, 2}}); }, "profile: z and r must be finite (point 1");
  expectError([inf] { ProfileSpline::fromPoints({{0, inf}, {1, 2}}); }, "must be finite (point 0");
  expectError([] { ProfileSpline({{0, 1}, {-1, 1}}, "funnel.profile"); }, "funnel.profile: z must be");
}

TEST(ProfileSpline, MinRadiusReportsADipBelowZero) {
  // A spike between flat points: every r_m > 0 but the cubic pieces beside the spike overshoot
  // far below zero. radius() returns what the spline gives; minRadius() exposes it.
  const ProfileSpline f({{0.0, 1.0}, {1.0, 1.0}, {1.1, 20.0}, {2.0, 1.0}, {3.0, 1.0}});
  EXPECT_LT(f.radius(0.6), 0.0);
  EXPECT_LT(f.minRadius(301), 0.0);
  EXPECT_LE(f.minRadius(301), f.radius(0.6)); // z = 0.6 is one of the 301 samples
}

TEST(ProfileSpline, MinRadiusOfTheThreePointSpline) {
  // f = 1 + 1.5 z - 0.5 z³ on [0,1] and its mirror: minimum 1 at both ends.
  const ProfileSpline f({{0.0, 1.0}, {1.0, 2.0}, {2.0, 1.0}});
  EXPECT_NEAR(f.minRadius(101), 1.0, 1e-15);
  expectError([&f] { f.minRadius(1); }, "minRadius: samples must be >= 2 (got 1)");
}

// ---------------------------------------------------------------- ProfilePresets

TEST(ProfilePresets, NamesRoundTrip) {
  const std::vector<std::string> names = {"cone", "v", "wedge", "cylinder", "hourglass", "c_shape", "shtern"};
  ASSERT_EQ(tf::allProfilePresets().size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(tf::profilePresetName(tf::allProfilePresets()[i]), names[i]);
    EXPECT_EQ(tf::profilePresetFromName(names[i]), tf::allProfilePresets()[i]);
  }
  EXPECT_EQ(tf::profilePresetFromName("hourglass"), ProfilePreset::HourGlass);
  EXPECT_EQ(tf::profilePresetFromName("c_shape"), ProfilePreset::CShape);
  expectError([] { tf::profilePresetFromName("Cone"); },
              "preset: unknown profile preset \"Cone\" (allowed: \"cone\", \"v\", \"wedge\", "
              "\"cylinder\", \"hourglass\", \"c_shape\", \"shtern\")");
}

TEST(ProfilePresets, EveryPresetIsAValidProfile) {
  for (ProfilePreset p : tf::allProfilePresets())
    for (const Vec2 hr : {Vec2(1000.0, 50.0), Vec2(300.0, 150.0), Vec2(1.0, 1.0)}) {
      const double H = hr.x, R = hr.y;
      const std::vector<Vec2> zr = tf::presetProfile(p, H, R);
      const std::string what = tf::profilePresetName(p);
      ASSERT_GE(zr.size(), 2u) << what;
      EXPECT_EQ(zr.front().x, 0.0) << what;
      EXPECT_EQ(zr.back().x, H) << what;
      EXPECT_NEAR(zr.front().y, R, 1e-12 * R) << what << ": r(0) is the base radius";
      const ProfileSpline f = ProfileSpline::fromPoints(zr); // throws if invalid
      EXPECT_GT(f.minRadius(2000), 0.0) << what;
    }
}

TEST(ProfilePresets, ShapesOfRealTornadoes) {
  const double H = 800.0, R = 40.0;
  auto spline = [&](ProfilePreset p) { return ProfileSpline::fromPoints(tf::presetProfile(p, H, R)); };
  const ProfileSpline cone = spline(ProfilePreset::Cone), v = spline(ProfilePreset::V);
  EXPECT_NEAR(cone.radius(H), 3.0 * R, 1e-9);            // g = 1 + 2 s
  EXPECT_NEAR(cone.radius(0.5 * H), 2.0 * R, 1e-9);      // a straight line, reproduced exactly
  EXPECT_NEAR(v.radius(H), 9.0 * R, 1e-9);               // g = 1 + 8 s
  EXPECT_NEAR(spline(ProfilePreset::Wedge).radius(H), 1.5 * R, 1e-9); // g = 1 + 0.5 s²
  const ProfileSpline cyl = spline(ProfilePreset::Cylinder);
  for (double z = 0.0; z <= H; z += 37.0)
    EXPECT_NEAR(cyl.radius(z), R, 1e-12);
  // Hour-glass: g(0.42) = 1 + 0.21 - 0.65 sin(0.42π) ≈ 0.580, below the ground (1) and cloud (1.5).
  const ProfileSpline hg = spline(ProfilePreset::HourGlass);
  EXPECT_NEAR(hg.radius(0.42 * H) / R, 1.21 - 0.65 * std::sin(0.42 * kPi), 0.01);
  EXPECT_NEAR(hg.radius(H), 1.5 * R, 1e-9);
  // C-shape: g(0.5) = 1.25 + 0.8 = 2.05, bulging beyond both ends (1 and 1.5).
  const ProfileSpline c = spline(ProfilePreset::CShape);
  EXPECT_NEAR(c.radius(0.5 * H), 2.05 * R, 1e-9);
  EXPECT_NEAR(c.radius(H), 1.5 * R, 1e-9);
  // Shtern: narrow at the ground, top radius rMax / rMin base radii.
  const ProfileSpline sh = spline(ProfilePreset::Shtern);
  EXPECT_NEAR(sh.radius(H), R * tf::ShternDefaults::rMax / tf::ShternDefaults::rMin, 1e-9);
}

TEST(ProfilePresets, ShternSamplesSatisfyTheFormula) {
  const double Wc = 2.0, Wp = -0.3, Wr = 0.1, Re = 5.5, rMin = 0.2, rMax = 1.3;
  const int n = 25;
  const std::vector<Vec2> zr = tf::presetProfileShtern(Wc, Wp, Wr, Re, rMin, rMax, n);
  ASSERT_EQ(zr.size(), static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double r = rMin + (rMax - rMin) * k / (n - 1);
    // theory.md §3: z = (W_c r²/2 + W_p r⁴/4 + W_r r^{Re+2}/(Re+2)) / Re.
    const double z = (Wc * r * r / 2 + Wp * r * r * r * r / 4 + Wr * std::pow(r, 7.5) / 7.5) / Re;
    EXPECT_NEAR(zr[k].y, r, 1e-15);
    EXPECT_NEAR(zr[k].x, z, 1e-15 * std::max(1.0, std::fabs(z)));
  }
}

TEST(ProfilePresets, ShternPresetIsTheDocumentedScaling) {
  using D = tf::ShternDefaults;
  const double H = 1200.0, R = 60.0;
  const std::vector<Vec2> zr = tf::presetProfile(ProfilePreset::Shtern, H, R);
  ASSERT_EQ(zr.size(), static_cast<std::size_t>(D::samples));
  auto zOf = [](double r) {
    return (D::Wc * r * r / 2 + D::Wp * std::pow(r, 4) / 4 + D::Wr * std::pow(r, D::Re + 2) / (D::Re + 2)) / D::Re;
  };
  const double z0 = zOf(D::rMin), z1 = zOf(D::rMax);
  for (int k = 0; k < D::samples; ++k) {
    const double r = D::rMin + (D::rMax - D::rMin) * k / (D::samples - 1);
    EXPECT_NEAR(zr[k].y, r / D::rMin * R, 1e-12 * R);
    EXPECT_NEAR(zr[k].x, (zOf(r) - z0) / (z1 - z0) * H, 1e-11 * H);
  }
  // The funnel widens all the way up (r increasing with z).
  for (std::size_t k = 1; k < zr.size(); ++k)
    EXPECT_GT(zr[k].y, zr[k - 1].y);
}

TEST(ProfilePresets, Errors) {
  expectError([] { tf::presetProfile(ProfilePreset::Cone, 0.0, 10.0); },
              "preset.height: must be finite and > 0 (got 0)");
  expectError([] { tf::presetProfile(ProfilePreset::Shtern, 100.0, -1.0); },
              "preset.base_radius: must be finite and > 0 (got -1)");
  // z' = (r + 0.5 r³ - r⁴·r)/3 changes sign at r = 1.197: sampling up to 2 is not a function r(z).
  expectError([] { tf::presetProfileShtern(1.0, 0.5, -1.0, 3.0, 0.35, 2.0, 12); },
              "shtern: z(r) must be strictly increasing over [rMin, rMax] = [0.35, 2]");
  expectError([] { tf::presetProfileShtern(1.0, 0.5, -1.0, 0.0, 0.35, 1.0, 12); },
              "shtern.Re: must be finite and nonzero (> 0 an updraft, < 0 a vortex sink; got 0)");
  expectError([] { tf::presetProfileShtern(1.0, 0.5, -1.0, 3.0, 0.0, 1.0, 12); }, "shtern.rMin");
  expectError([] { tf::presetProfileShtern(1.0, 0.5, -1.0, 3.0, 0.5, 0.5, 12); },
              "shtern.rMax: must be finite and > shtern.rMin = 0.5 (got 0.5)");
  expectError([] { tf::presetProfileShtern(1.0, 0.5, -1.0, 3.0, 0.35, 1.0, 1); },
              "shtern.samples: must be >= 2 (got 1)");
  expectError([] { tf::presetProfileShtern(std::nan(""), 0.5, -1.0, 3.0, 0.35, 1.0, 5); },
              "shtern.Wc: must be finite");
}

// ---------------------------------------------------------------- ProfileKeyframes

TEST(ProfileKeyframes, CatmullRomWeights) {
  for (double w : {0.0, 0.1, 0.37, 0.5, 0.9, 1.0}) {
    const auto c = tf::catmullRomWeights(w);
    EXPECT_NEAR(c[0] + c[1] + c[2] + c[3], 1.0, 1e-15) << "w = " << w;
    // Against the polynomial of theory.md §3.2 (paper Eq. 12) with arbitrary P0..P3.
    const double P0 = 3.0, P1 = -1.0, P2 = 7.0, P3 = 2.0;
    const double p = 0.5 * (2 * P1 + (-P0 + P2) * w + (2 * P0 - 5 * P1 + 4 * P2 - P3) * w * w +
                            (-P0 + 3 * P1 - 3 * P2 + P3) * w * w * w);
    EXPECT_NEAR(c[0] * P0 + c[1] * P1 + c[2] * P2 + c[3] * P3, p, 1e-13);
  }
  const auto c0 = tf::catmullRomWeights(0.0), c1 = tf::catmullRomWeights(1.0), ch = tf::catmullRomWeights(0.5);
  EXPECT_EQ(c0[0], 0.0); EXPECT_EQ(c0[1], 1.0); EXPECT_EQ(c0[2], 0.0); EXPECT_EQ(c0[3], 0.0);
  EXPECT_EQ(c1[0], 0.0); EXPECT_EQ(c1[1], 0.0); EXPECT_EQ(c1[2], 1.0); EXPECT_EQ(c1[3], 0.0);
  EXPECT_DOUBLE_EQ(ch[0], -1.0 / 16); EXPECT_DOUBLE_EQ(ch[1], 9.0 / 16);
  EXPECT_DOUBLE_EQ(ch[2], 9.0 / 16); EXPECT_DOUBLE_EQ(ch[3], -1.0 / 16);
}

namespace {

/// Four curved keyframes of different point counts at uneven times.
std::vector<ProfileKeyframes::Keyframe> fourKeyframes() {
  return {{0.0, wavyPoints()},
          {2.0, {{0.0, 30.0}, {150.0, 45.0}, {400.0, 90.0}}},
          {5.0, {{0.0, 20.0}, {100.0, 20.0}, {200.0, 35.0}, {300.0, 60.0}, {500.0, 150.0}}},
          {6.0, {{-50.0, 25.0}, {450.0, 80.0}}}};
}

} // namespace

TEST(ProfileKeyframes, EqualsEachKeyframeAtItsTime) {
  const auto keys = fourKeyframes();
  const ProfileKeyframes kf(keys);
  ASSERT_EQ(kf.size(), 4u);
  for (const auto &key : keys) {
    const ProfileSpline f(key.points);
    for (double z = -100.0; z <= 600.0; z += 17.0) {
      EXPECT_NEAR(kf.radius(key.time, z), f.radius(z), 1e-12) << "t = " << key.time << ", z = " << z;
      EXPECT_NEAR(kf.slope(key.time, z), f.slope(z), 1e-12);
    }
  }
}

TEST(ProfileKeyframes, HoldsBeforeTheFirstAndAfterTheLast) {
  const auto keys = fourKeyframes();
  const ProfileKeyframes kf(keys);
  const ProfileSpline first(keys.front().points), last(keys.back().points);
  for (double z : {-60.0, 0.0, 123.0, 400.0, 700.0}) {
    for (double t : {-1e6, -3.0, -1e-12}) {
      EXPECT_EQ(kf.radius(t, z), first.radius(z));
      EXPECT_EQ(kf.slope(t, z), first.slope(z));
    }
    for (double t : {6.0 + 1e-12, 7.0, 1e6}) {
      EXPECT_EQ(kf.radius(t, z), last.radius(z));
      EXPECT_EQ(kf.slope(t, z), last.slope(z));
    }
  }
}

TEST(ProfileKeyframes, SingleKeyframeIsHeldForever) {
  const ProfileKeyframes kf({{3.0, wavyPoints()}});
  const ProfileSpline f(wavyPoints());
  for (double t : {-10.0, 3.0, 10.0})
    for (double z : {0.0, 77.0, 399.0})
      EXPECT_EQ(kf.radius(t, z), f.radius(z));
}

TEST(ProfileKeyframes, TwoKeyframesFollowTheBoundaryRules) {
  // f0 = 10 + 0.1 z, f1 = 30 - 0.02 z (straight lines, so f(z) is known exactly).
  const ProfileKeyframes kf({{1.0, linePoints(10.0, 0.1, 0.0, 300.0, 4)},
                             {3.0, linePoints(30.0, -0.02, 0.0, 300.0, 6)}});
  for (double w : {0.0, 0.1, 0.25, 0.5, 0.8, 0.999}) {
    const double t = 1.0 + 2.0 * w;
    for (double z : {0.0, 50.0, 200.0, 300.0}) {
      EXPECT_NEAR(kf.radius(t, z), twoKeyBlend(10.0 + 0.1 * z, 30.0 - 0.02 * z, w), 1e-11)
          << "w = " << w << ", z = " << z;
      EXPECT_NEAR(kf.slope(t, z), twoKeyBlend(0.1, -0.02, w), 1e-12);
    }
  }
}

TEST(ProfileKeyframes, InteriorAndEndIntervalWeights) {
  // Cylinders r = a_k: at the middle of each interval the blend is Σ c_k(½) a_k with
  // c(½) = (-1, 9, 9, -1)/16 and the end keyframes duplicated where a neighbour is missing.
  auto cylinder = [](double a) { return std::vector<Vec2>{{0.0, a}, {100.0, a}}; };
  const double a[4] = {10.0, 20.0, 50.0, 30.0};
  const ProfileKeyframes kf({{0.0, cylinder(a[0])}, {1.0, cylinder(a[1])}, {3.0, cylinder(a[2])},
                             {4.0, cylinder(a[3])}});
  EXPECT_NEAR(kf.radius(0.5, 40.0), (8 * a[0] + 9 * a[1] - a[2]) / 16, 1e-12);         // P0 = P1
  EXPECT_NEAR(kf.radius(2.0, 40.0), (-a[0] + 9 * a[1] + 9 * a[2] - a[3]) / 16, 1e-12); // interior
  EXPECT_NEAR(kf.radius(3.5, 40.0), (-a[1] + 9 * a[2] + 8 * a[3]) / 16, 1e-12);        // P3 = P2
}

TEST(ProfileKeyframes, DifferentPointCountsAndRanges) {
  // f0: 2 points, r = 10 + 0.1 z on [0, 100]; f1: 5 points, r = 20 + 0.05 z on [0, 200].
  // Beyond z = 100, f0 continues C¹ (theory.md §3.1): 20 + 0.1 h (1 − e^{−(z − 100)/h}),
  // h = 100 (its only span); beyond z = 200 f1 as 30 + 0.05 h1 (1 − e^{−(z − 200)/h1}),
  // h1 = its last span.
  const ProfileKeyframes kf({{0.0, linePoints(10.0, 0.1, 0.0, 100.0, 2)},
                             {1.0, linePoints(20.0, 0.05, 0.0, 200.0, 5)}});
  EXPECT_EQ(kf.zMin(), 0.0);
  EXPECT_EQ(kf.zMax(), 200.0);
  const double w = 0.3;
  EXPECT_NEAR(kf.radius(w, 40.0), twoKeyBlend(14.0, 22.0, w), 1e-12);
  const std::vector<Vec2> p1 = linePoints(20.0, 0.05, 0.0, 200.0, 5);
  const double h1 = p1[4].x - p1[3].x;
  const auto f0 = [](double z) { return 20.0 + 10.0 * (1.0 - std::exp(-(z - 100.0) / 100.0)); };
  EXPECT_NEAR(kf.radius(w, 150.0), twoKeyBlend(f0(150.0), 27.5, w), 1e-12);
  EXPECT_NEAR(kf.slope(w, 150.0), twoKeyBlend(0.1 * std::exp(-0.5), 0.05, w), 1e-12);
  EXPECT_NEAR(kf.radius(w, 250.0),
              twoKeyBlend(f0(250.0), 30.0 + 0.05 * h1 * (1.0 - std::exp(-50.0 / h1)), w), 1e-12);
  // The blend beyond the common end as its extension terms (ProfileKeyframes::extension):
  // f_t(200 + u) = f_t(200) + Σ s_k h_k (1 − e^{−u/h_k}), the slopes c_k f'_k(200).
  double slope[4], length[4];
  const std::array<double, 4> c = tf::catmullRomWeights(w); // P0 = P1 = f0, P2 = P3 = f1
  ASSERT_EQ(kf.extension(w, true, slope, length), 2);
  EXPECT_NEAR(length[0], 100.0, 1e-12);
  EXPECT_NEAR(slope[0], (c[0] + c[1]) * 0.1 * std::exp(-1.0), 1e-14);
  EXPECT_NEAR(length[1], h1, 1e-12);
  EXPECT_NEAR(slope[1], (c[2] + c[3]) * 0.05, 1e-14);
  for (double u : {0.0, 5.0, 80.0, 700.0}) {
    double f = kf.radius(w, 200.0), fp = 0.0;
    for (int k = 0; k < 2; ++k) {
      f += slope[k] * length[k] * (1.0 - std::exp(-u / length[k]));
      fp += slope[k] * std::exp(-u / length[k]);
    }
    EXPECT_NEAR(kf.radius(w, 200.0 + u), f, 1e-12) << u;
    EXPECT_NEAR(kf.slope(w, 200.0 + u), fp, 1e-14) << u;
  }
}

TEST(ProfileKeyframes, ContinuousInTime) {
  const ProfileKeyframes kf(fourKeyframes());
  const double z = 180.0;
  // Across every keyframe time, from both sides.
  for (double ti : kf.times())
    EXPECT_NEAR(kf.radius(ti - 1e-9, z), kf.radius(ti + 1e-9, z), 1e-6) << "t = " << ti;
  // Everywhere: |dr/dt| is bounded, so a fine step gives a proportionally small change.
  const double dt = 1e-4;
  double prev = kf.radius(-1.0, z), maxJump = 0.0;
  for (double t = -1.0 + dt; t <= 7.0; t += dt) {
    const double r = kf.radius(t, z);
    maxJump = std::max(maxJump, std::fabs(r - prev));
    prev = r;
  }
  EXPECT_LT(maxJump, 50.0 * dt); // radii differ by < 50 m over >= 1 s intervals
}

TEST(ProfileKeyframes, AllKeyframesEqualGiveThatProfile) {
  const std::vector<Vec2> zr = wavyPoints();
  const ProfileKeyframes kf({{0.0, zr}, {1.0, zr}, {1.5, zr}, {4.0, zr}, {9.0, zr}});
  const ProfileSpline f(zr);
  for (double t = -1.0; t <= 10.0; t += 0.173)
    for (double z = -10.0; z <= 410.0; z += 23.0) {
      EXPECT_NEAR(kf.radius(t, z), f.radius(z), 1e-12) << "t = " << t << ", z = " << z;
      EXPECT_NEAR(kf.slope(t, z), f.slope(z), 1e-13);
    }
}

TEST(ProfileKeyframes, SlopeIsTheZDerivativeOfTheBlend) {
  const ProfileKeyframes kf(fourKeyframes());
  const double h = 1e-4;
  for (double t : {0.7, 2.9, 5.4})
    for (double z = 5.0; z < 440.0; z += 21.0)
      EXPECT_NEAR(kf.slope(t, z), (kf.radius(t, z + h) - kf.radius(t, z - h)) / (2 * h), 1e-6)
          << "t = " << t << ", z = " << z;
}

TEST(ProfileKeyframes, Sampled) {
  const ProfileKeyframes kf(fourKeyframes());
  EXPECT_EQ(kf.zMin(), -50.0);
  EXPECT_EQ(kf.zMax(), 500.0);
  const std::vector<Vec2> s = kf.sampled(2.5, kf.zMin(), kf.zMax(), 12);
  ASSERT_EQ(s.size(), 12u);
  EXPECT_EQ(s.front().x, -50.0);
  EXPECT_EQ(s.back().x, 500.0);
  for (std::size_t k = 0; k < s.size(); ++k) {
    EXPECT_NEAR(s[k].x, -50.0 + 50.0 * k, 1e-12);
    EXPECT_EQ(s[k].y, kf.radius(2.5, s[k].x));
  }
  expectError([&kf] { kf.sampled(0.0, 0.0, 1.0, 1); }, "profile samples: n must be >= 2 (got 1)");
  expectError([&kf] { kf.sampled(0.0, 1.0, 1.0, 5); }, "profile samples: need finite zMin < zMax");
}

TEST(ProfileKeyframes, Errors) {
  const std::vector<Vec2> ok = {{0.0, 1.0}, {1.0, 2.0}};
  expectError([] { ProfileKeyframes({}); }, "keyframes: at least 1 keyframe is required (got 0)");
  expectError([&ok] { ProfileKeyframes({{0.0, ok}, {1.0, ok}, {1.0, ok}}); },
              "keyframes[2].time: must be > keyframes[1].time = 1 (times strictly increasing; got 1)");
  expectError([&ok] { ProfileKeyframes({{2.0, ok}, {1.0, ok}}); }, "keyframes[1].time: must be >");
  expectError([&ok] { ProfileKeyframes({{std::nan(""), ok}}); }, "keyframes[0].time: must be finite");
  expectError([&ok] { ProfileKeyframes({{0.0, ok}, {1.0, {{0.0, 1.0}, {1.0, -2.0}}}}); },
              "keyframes[1].profile: r must be > 0 (point 1: r = -2)");
  expectError([&ok] { ProfileKeyframes({{0.0, ok}, {1.0, {{0.0, 1.0}}}}); },
              "keyframes[1].profile: needs at least 2 control points");
}
