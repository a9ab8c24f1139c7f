// The funnel flow (theory.md §3) against known answers: rotation log/exp and the core's frames
// (curved core), the smooth closest point on the core (CoreCurve.h), and the funnel velocity
// (FunnelFlow.h) — theory.md §3.3's formulas on a straight core in both swirl modes, the line
// vortex with its image, the divergence, particles staying on the profile surface, Ψ = 0 on the
// swept surface of a curved core, continuity across the places where the closest segment
// changes (against a polyline closest point implemented here only), the ends, and the profile
// table. Every expected value is a closed form or an independent brute-force computation.
#include "Core/BiotSavart.h"
#include "Funnel/CoreCurve.h"
#include "Error.h"
#include "Core/Filament.h"
#include "Core/FilamentFrames.h"
#include "Funnel/FlowField.h"
#include "Funnel/FunnelFlow.h"
#include "Funnel/ProfileKeyframes.h"
#include "Funnel/ProfilePresets.h"
#include "Scene/Scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

using namespace tf;

namespace {

constexpr double kLength = 1000.0; // m, the cores' length
constexpr int kSegments = 64;

double maxAbs(const Mat3 &a, const Mat3 &b) {
  double m = 0.0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      m = std::max(m, std::abs(a[c][r] - b[c][r]));
  return m;
}

// |RᵀR − I| and det R − 1, the distance of R from SO(3).
double orthonormalityError(const Mat3 &R) {
  return std::max(maxAbs(glm::transpose(R) * R, Mat3(1.0)), std::abs(glm::determinant(R) - 1.0));
}

Vec3 toVec(const double *p) { return Vec3(p[0], p[1], p[2]); }

// A vertical core from the ground to z = kLength, evenly spaced, base anchored.
Filament straightCore() {
  Filament f;
  for (int i = 0; i <= kSegments; ++i)
    f.points.emplace_back(0.0, 0.0, kLength * i / kSegments);
  f.baseAnchored = true;
  return f;
}

// A strongly bent 3D core of 64 equal segments of length 1000 m / 64, leaving the ground
// vertically (as tornado cores do) and bending over in a turning plane: the direction at arc
// length s has polar angle β = 1.8 s/L (103° at the top) and azimuth γ = 3 s/L, so the
// curvature κ = √(β'² + sin²β γ'²) grows to 1/290 m⁻¹ (kinks up to 3.4° per vertex) and the
// core has torsion. Segment i follows the direction at its midpoint, so every segment has
// exactly the same length and the top stays above the ground.
Filament bentCore() {
  Filament f;
  const double l = kLength / kSegments;
  Vec3 q(0.0);
  f.points.push_back(q);
  for (int i = 0; i < kSegments; ++i) {
    const double s = (i + 0.5) * l;
    const double beta = 1.8 * s / kLength, gamma = 3.0 * s / kLength;
    q += l * Vec3(std::sin(beta) * std::cos(gamma), std::sin(beta) * std::sin(gamma), std::cos(beta));
    f.points.push_back(q);
  }
  f.baseAnchored = true;
  return f;
}

FilamentParams coreParams(double gamma = 2.0e4) {
  FilamentParams p;
  p.circulation = gamma;
  p.coreRadius = 5e-4 * kLength; // theory.md §2.2: default fraction: a = 0.5 m, δ² = e^{-3/2} a²
  return p;
}

// The paper's filament law (theory.md §3.3): these tests check its closed forms and the flow's
// machinery (closest point, image, table, continuity); the core laws are TestCoreModels'.
FunnelSettings funnelSettings(SwirlMode swirl, double alpha = 50.0) {
  FunnelSettings s;
  s.alpha = alpha;
  s.swirl = swirl;
  s.coreModel = CoreModel::Filament;
  return s;
}

// A cone r = 30 + 0.17 z on [0, 1000]: a straight line, which the natural spline and the cubic
// Hermite table both reproduce exactly, so the straight-core tests can hold f to round-off.
ProfileKeyframes coneProfile(double r0 = 30.0, double r1 = 200.0) {
  return ProfileKeyframes({{0.0, {Vec2(0.0, r0), Vec2(kLength, r1)}}});
}

ProfileKeyframes presetProfileKeyframes(ProfilePreset preset, double height, double baseRadius) {
  return ProfileKeyframes({{0.0, presetProfile(preset, height, baseRadius)}});
}

// The velocity of theory.md §3 assembled from a given local axis (q̂, t, z): the same equations as
// flowVelocity(), so that the polyline closest point below can be compared on equal terms.
Vec3 assembleVelocity(const FlowField &ff, const Vec3 &x, const Vec3 &q, const Vec3 &t, double z) {
  Vec3 d = x - q;
  d -= glm::dot(d, t) * t;
  const double r = glm::length(d);
  double f, fp;
  profileAt(ff, z, f, fp);
  const double rt = std::sqrt(r * r + ff.deltaF2);
  double vt;
  if (ff.swirl == kSwirlLocal) {
    vt = ff.circulation / (2.0 * kPi * rt);
  } else {
    const double p[3] = {x.x, x.y, x.z};
    double vb[3];
    coreBiotSavartVelocity(ff, p, vb);
    vt = std::copysign(glm::length(toVec(vb)), ff.circulation);
  }
  const Vec3 er = d / r;
  return (ff.alpha * fp / rt) * er + vt * glm::cross(t, er) + (ff.alpha / rt) * t;
}

// The paper's construction, for comparison only: the closest point on the POLYLINE (nearest
// segment, the foot on it), its tangent the segment's direction or (interpolatedTangent) the
// vertex tangents blended linearly; beyond the ends the end segments' lines.
struct AxisPoint {
  Vec3 q, t;
  double z;
};

AxisPoint polylineClosest(const FlowField &ff, const Vec3 &x, bool interpolatedTangent) {
  const int segments = ff.nVertices - 1;
  int best = 0;
  double bestD2 = 1e300, bestS = 0.0;
  for (int j = 0; j < segments; ++j) {
    double s;
    const double p[3] = {x.x, x.y, x.z};
    const double d2 = corePolylineDistance2(ff, j, p, s);
    if (d2 < bestD2) {
      bestD2 = d2;
      best = j;
      bestS = s;
    }
  }
  const Vec3 a = toVec(ff.core + 3 * best), b = toVec(ff.core + 3 * best + 3);
  const Vec3 e = glm::normalize(b - a);
  const double l = ff.arcLength[best + 1] - ff.arcLength[best];
  AxisPoint out;
  if (best == 0 && glm::dot(x - a, e) < 0.0) {
    const double s = glm::dot(x - a, e);
    out = {a + s * e, e, s};
  } else if (best == segments - 1 && glm::dot(x - b, e) > 0.0) {
    const double s = glm::dot(x - b, e);
    out = {b + s * e, e, ff.arcLength[segments] + s};
  } else {
    out.q = a + bestS * (b - a);
    out.z = ff.arcLength[best] + bestS * l;
    out.t = e;
    if (interpolatedTangent)
      out.t = glm::normalize((1.0 - bestS) * toVec(ff.tangent + 3 * best) +
                             bestS * toVec(ff.tangent + 3 * best + 3));
  }
  return out;
}

Vec3 flowAt(const FlowField &ff, const Vec3 &x) {
  return toVec(flowVelocity(ff, x.x, x.y, x.z).velocity);
}

struct AxisSample {
  Vec3 velocity;
  double z;
};

// Along a line: the largest |v(x_{k+1}) − v(x_k)| / |v(x_k)| between neighbouring samples,
// and the largest step of the closest point's z.
struct LineJump {
  double velocity = 0.0, zStep = 0.0;
};

template <class Field>
LineJump lineJumps(const Field &field, const Vec3 &from, const Vec3 &direction, double length,
                   double spacing) {
  const int n = int(std::ceil(length / spacing));
  LineJump out;
  AxisSample previous = field(from);
  for (int k = 1; k <= n; ++k) {
    const AxisSample s = field(from + (length * k / n) * direction);
    out.velocity =
        std::max(out.velocity, glm::length(s.velocity - previous.velocity) / glm::length(previous.velocity));
    out.zStep = std::max(out.zStep, std::abs(s.z - previous.z));
    previous = s;
  }
  return out;
}

struct Jumps {
  double velocity = 0.0, zStep = 0.0, zStep15 = 0.0;
  void add(const LineJump &j, double r) {
    velocity = std::max(velocity, j.velocity);
    zStep = std::max(zStep, j.zStep);
    if (r == 15.0)
      zStep15 = std::max(zStep15, j.zStep);
  }
};

} // namespace

// ---- Frames (theory.md §3.4) ------------------------------------------------------------------

TEST(Rotation, LogExpRoundTripNearZeroAndPi) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss;
  const double angles[] = {0.0,  1e-15, 1e-12,         1e-8,           1e-6,          1e-6 * 1.0001,
                           1e-3, 0.5,   kPi / 2 - 1e-9, kPi / 2 + 1e-9, 2.5,           kPi - 1e-3,
                           kPi - 1e-6, kPi - 1e-9,  kPi - 1e-12,   kPi};
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3 axis = glm::normalize(Vec3(gauss(rng), gauss(rng), gauss(rng)));
    for (double angle : angles) {
      const Vec3 omega = angle * axis;
      const Mat3 R = rotationExp(omega);
      EXPECT_LT(orthonormalityError(R), 1e-14) << "angle " << angle;
      // exp(log R) = R everywhere, θ = π included (where ±ω are both logarithms).
      EXPECT_LT(maxAbs(rotationExp(rotationLog(R)), R), 1e-13) << "angle " << angle;
      // log(exp ω) = ω for θ < π. Near π the axis comes from the symmetric part, whose
      // entries carry round-off ε; the antisymmetric part fixes the sign while sin θ ≫ ε.
      const Vec3 back = rotationLog(R);
      if (angle < kPi - 1e-9)
        EXPECT_LT(glm::length(back - omega), 1e-12 + 1e-12 * angle) << "angle " << angle;
      else
        EXPECT_NEAR(glm::length(back), angle, 1e-12);
      // Rodrigues: R rotates a vector by the angle about the axis.
      const Vec3 v(0.3, -1.2, 0.7);
      EXPECT_LT(glm::length(R * v - rotateAbout(v, axis, angle)), 1e-14);
    }
  }
}

TEST(FilamentFrames, VertexFrameIsTheGeodesicMeanAndTheHalfWayRotation) {
  Filament f = bentCore();
  FilamentDynamics dynamics(coreParams());
  const FilamentGeometry g = filamentGeometry(f, dynamics);
  ASSERT_EQ(g.segmentFrame.size(), std::size_t(kSegments));
  for (std::size_t j = 0; j < g.segmentFrame.size(); ++j) {
    EXPECT_LT(orthonormalityError(g.segmentFrame[j]), 1e-14);
    EXPECT_LT(glm::length(g.segmentFrame[j][0] - glm::normalize(f.points[j + 1] - f.points[j])),
              1e-14);
  }
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    const Mat3 R = vertexFrame(g, i);
    EXPECT_LT(orthonormalityError(R), 1e-14) << "vertex " << i;
    if (i == 0 || i + 1 == f.points.size()) {
      // An open end takes its only segment's frame.
      EXPECT_LT(maxAbs(R, g.segmentFrame[i == 0 ? 0 : i - 1]), 1e-14);
      continue;
    }
    const Mat3 &A = g.segmentFrame[i - 1], &B = g.segmentFrame[i];
    EXPECT_LT(maxAbs(R, geodesicMean(A, B)), 1e-14) << "vertex " << i;
    // The half-way construction: A rotated by half the minimal rotation T_A → T_B.
    const Vec3 c = glm::cross(A[0], B[0]);
    const Vec3 axis = glm::normalize(c);
    const double half = 0.5 * std::atan2(glm::length(c), glm::dot(A[0], B[0]));
    EXPECT_LT(glm::length(g.tangent[i] - rotateAbout(A[0], axis, half)), 1e-13) << i;
    EXPECT_LT(glm::length(g.normal[i] - rotateAbout(A[1], axis, half)), 1e-13) << i;
    // The geodesic mean is equidistant: the same angle from each segment frame.
    EXPECT_NEAR(glm::length(rotationLog(glm::transpose(A) * R)),
                glm::length(rotationLog(glm::transpose(R) * B)), 1e-13);
    // Bishop frames: B_j is A_j moved by the minimal rotation, so the relative rotation's axis
    // is perpendicular to the tangent (no twist about it) and its angle is the kink angle.
    const Vec3 w = A * rotationLog(glm::transpose(A) * B); // in world coordinates
    EXPECT_NEAR(glm::dot(w, A[0]), 0.0, 1e-13);
    EXPECT_NEAR(glm::length(w), 2.0 * half, 1e-13);
  }
}

TEST(FilamentFrames, InterpolationHitsTheEndFramesAndStaysOrthonormal) {
  Filament f = bentCore();
  FilamentDynamics dynamics(coreParams());
  const FilamentGeometry g = filamentGeometry(f, dynamics);
  for (std::size_t j = 0; j < f.points.size() - 1; ++j) {
    EXPECT_LT(maxAbs(interpolateFrame(g, j, 0.0), vertexFrame(g, j)), 1e-14) << j;
    EXPECT_LT(maxAbs(interpolateFrame(g, j, 1.0), vertexFrame(g, j + 1)), 1e-13) << j;
    for (double w : {0.1, 0.25, 0.5, 0.75, 0.9}) {
      const Mat3 R = interpolateFrame(g, j, w);
      EXPECT_LT(orthonormalityError(R), 1e-14);
      // Constant speed along the geodesic: the angle covered is w times the whole.
      const double whole = glm::length(rotationLog(glm::transpose(vertexFrame(g, j)) *
                                                   vertexFrame(g, j + 1)));
      EXPECT_NEAR(glm::length(rotationLog(glm::transpose(vertexFrame(g, j)) * R)), w * whole,
                  1e-13);
    }
  }
  // The midpoint of a vertex's two half segments is the vertex frame, from either side.
  EXPECT_LT(maxAbs(interpolateFrame(vertexFrame(g, 3), vertexFrame(g, 3), 0.5), vertexFrame(g, 3)),
            1e-15);
}

TEST(FilamentFrames, NoTwistAboutTheTangentForAPlanarCurve) {
  // A core bent in the xz plane (a quarter of an ellipse). Parallel transport keeps the frame
  // vector normal to the plane (±y) exactly so, at the vertices, inside every segment
  // (log-space interpolation) and on the smooth curve (coreCurveFrame).
  Filament f;
  for (int i = 0; i <= kSegments; ++i) {
    const double th = 0.5 * kPi * i / kSegments;
    f.points.emplace_back(400.0 * (1.0 - std::cos(th)), 0.0, 900.0 * std::sin(th));
  }
  FilamentDynamics dynamics(coreParams());
  const FilamentGeometry g = filamentGeometry(f, dynamics);
  const int offPlane = std::abs(g.normal[0].y) > 0.5 ? 1 : 2; // the column along ±y
  FlowFieldStorage storage;
  const FlowField ff = makeFlowField(storage, f, coreParams(), funnelSettings(SwirlMode::Local),
                                     coneProfile(), 0.0);
  for (std::size_t j = 0; j + 1 < f.points.size(); ++j) {
    for (double w : {0.0, 0.2, 0.5, 0.8, 1.0}) {
      const Mat3 R = interpolateFrame(g, j, w);
      EXPECT_NEAR(std::abs(R[offPlane].y), 1.0, 1e-13) << j << " " << w;
      EXPECT_NEAR(R[0].y, 0.0, 1e-13);
      const CurveFrame cf = coreCurveFrame(ff, g, int(j), w);
      const Vec3 off = offPlane == 1 ? cf.normal : cf.binormal;
      EXPECT_NEAR(std::abs(off.y), 1.0, 1e-13) << j << " " << w;
      EXPECT_NEAR(cf.point.y, 0.0, 1e-12);
      EXPECT_NEAR(glm::dot(cf.tangent, cf.normal), 0.0, 1e-14);
      EXPECT_NEAR(glm::length(cf.binormal - glm::cross(cf.tangent, cf.normal)), 0.0, 1e-14);
    }
  }
}

// ---- The smooth closest point (CoreCurve.h) -------------------------------------------------

TEST(CoreCurve, CurvePassesThroughTheVerticesAndIsC1) {
  const Filament f = bentCore();
  FlowFieldStorage storage;
  const FlowField ff = makeFlowField(storage, f, coreParams(), funnelSettings(SwirlMode::Local),
                                     coneProfile(), 0.0);
  ASSERT_EQ(ff.nVertices, kSegments + 1);
  for (int j = 0; j < kSegments; ++j) {
    double c[3], d[3], c1[3], d1[3];
    coreSpanEval(ff, j, 0.0, c, d);
    EXPECT_LT(glm::length(toVec(c) - f.points[j]), 1e-12);
    // m_j = (q_{j+1} − q_{j−1})/2; at the base the parabola's (−3q_0 + 4q_1 − q_2)/2. The
    // tangent array is its direction.
    const Vec3 m = j == 0 ? 0.5 * (-3.0 * f.points[0] + 4.0 * f.points[1] - f.points[2])
                          : 0.5 * (f.points[j + 1] - f.points[j - 1]);
    EXPECT_LT(glm::length(toVec(d) - m), 1e-12);
    EXPECT_LT(glm::length(toVec(ff.tangent + 3 * j) - glm::normalize(m)), 1e-14);
    coreSpanEval(ff, j, 1.0, c1, d1);
    EXPECT_LT(glm::length(toVec(c1) - f.points[j + 1]), 1e-9);
    if (j + 1 == kSegments) {
      const Vec3 mTop = 0.5 * (3.0 * f.points[j + 1] - 4.0 * f.points[j] + f.points[j - 1]);
      EXPECT_LT(glm::length(toVec(d1) - mTop), 1e-12);
    }
    // The curvature of every span stays near the core's (≤ 1/290 m⁻¹ by construction): no
    // inflection or doubled curvature in the end spans.
    for (double u : {0.0, 0.25, 0.5, 0.75, 1.0}) {
      double c0[3], k1[3], k2[3], k3[3];
      coreSpanCoefficients(ff, j, c0, k1, k2, k3);
      Vec3 du(0.0), duu(0.0);
      for (int k = 0; k < 3; ++k) {
        du[k] = k1[k] + u * (2.0 * k2[k] + 3.0 * u * k3[k]);
        duu[k] = 2.0 * k2[k] + 6.0 * u * k3[k];
      }
      const double kappa = glm::length(glm::cross(du, duu)) / std::pow(glm::length(du), 3);
      EXPECT_LT(kappa, 1.0 / 280.0) << j << " " << u;
      EXPECT_GT(kappa, 1.0 / 700.0) << j << " " << u;
    }
    if (j + 1 < kSegments) {
      double c2[3], d2[3];
      coreSpanEval(ff, j + 1, 0.0, c2, d2);
      EXPECT_LT(glm::length(toVec(d1) - toVec(d2)), 1e-9) << "C¹ at vertex " << j + 1;
    }
  }
}

TEST(CoreCurve, StraightCoreGivesTheExactAxis) {
  const Filament f = straightCore();
  FlowFieldStorage storage;
  const FlowField ff = makeFlowField(storage, f, coreParams(), funnelSettings(SwirlMode::Local),
                                     coneProfile(), 0.0);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> xy(-300.0, 300.0), zz(-200.0, 1200.0);
  for (int k = 0; k < 2000; ++k) {
    const Vec3 x(xy(rng), xy(rng), zz(rng));
    const CorePoint cp = coreClosestPoint(ff, x.x, x.y, x.z);
    EXPECT_LT(glm::length(toVec(cp.point) - Vec3(0.0, 0.0, x.z)), 1e-9);
    EXPECT_LT(glm::length(toVec(cp.tangent) - Vec3(0.0, 0.0, 1.0)), 1e-14);
    EXPECT_NEAR(cp.z, x.z, 1e-9); // below the base z < 0, above the top z > L
    EXPECT_EQ(cp.span, x.z < 0.0 ? -1 : (x.z > kLength ? kSegments : std::min(kSegments - 1,
                                                                              int(x.z / (kLength / kSegments)))));
  }
}

TEST(CoreCurve, ClosestPointIsTheTrueMinimumOnABentCore) {
  // Brute force: the curve sampled every ℓ/4000 ≈ 4 mm over every span and along the end
  // lines. The Newton answer must be orthogonal, at least as close as every sample, and no
  // farther than the best sample by more than the sampling error (Δs)²/(8r) < 1e-6 m.
  const Filament f = bentCore();
  FlowFieldStorage storage;
  const FlowField ff = makeFlowField(storage, f, coreParams(), funnelSettings(SwirlMode::Local),
                                     coneProfile(), 0.0);
  FilamentDynamics dynamics(coreParams());
  const FilamentGeometry g = filamentGeometry(f, dynamics);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const int samplesPerSpan = 4000;
  for (int k = 0; k < 60; ++k) {
    const int j = int(uni(rng) * kSegments);
    const double r = 3.0 + 120.0 * uni(rng), phi = 2.0 * kPi * uni(rng);
    const CurveFrame cf = coreCurveFrame(ff, g, j, uni(rng));
    const Vec3 x = cf.point + r * (std::cos(phi) * cf.normal + std::sin(phi) * cf.binormal) +
                   (uni(rng) - 0.5) * 20.0 * cf.tangent;
    const CorePoint cp = coreClosestPoint(ff, x.x, x.y, x.z);
    const double d = glm::length(x - toVec(cp.point));
    EXPECT_NEAR(glm::dot(x - toVec(cp.point), toVec(cp.tangent)), 0.0, 1e-8 * d);
    double brute = 1e300;
    for (int s = 0; s < kSegments; ++s) {
      for (int m = 0; m <= samplesPerSpan; ++m) {
        double c[3], dd[3];
        coreSpanEval(ff, s, double(m) / samplesPerSpan, c, dd);
        brute = std::min(brute, glm::length(x - toVec(c)));
      }
    }
    EXPECT_LE(d, brute + 1e-9) << "sample " << k;
    EXPECT_GE(d, brute - 1e-6) << "sample " << k;
  }
}

TEST(CoreCurve, BeyondTheEndsTheEndTangentLinesContinue) {
  const Filament f = bentCore();
  FlowFieldStorage storage;
  const FlowField ff = makeFlowField(storage, f, coreParams(), funnelSettings(SwirlMode::Local),
                                     coneProfile(), 0.0);
  const double L = ff.arcLength[kSegments];
  FilamentDynamics dynamics(coreParams());
  const FilamentGeometry g = filamentGeometry(f, dynamics);
  // The curve's end tangents (the tangent array) are within the end kink (≤ 3.4°) of the end
  // vertex frames; the end lines run along them.
  for (int end = 0; end < 2; ++end) {
    const std::size_t i = end == 0 ? 0 : std::size_t(kSegments);
    const Vec3 t = toVec(ff.tangent + 3 * i);
    EXPECT_GT(glm::dot(t, g.tangent[i]), std::cos(0.06));
    const Vec3 n0 = glm::normalize(g.normal[i] - glm::dot(g.normal[i], t) * t);
    const Vec3 b0 = glm::cross(t, n0);
    for (double r : {0.0, 10.0, 50.0})
      for (double phi : {0.0, 2.0, 4.0})
        for (double s : {1e-6, 0.5, 30.0, 300.0}) {
          const double along = end == 0 ? -s : s;
          const Vec3 x = f.points[i] + along * t + r * (std::cos(phi) * n0 + std::sin(phi) * b0);
          const CorePoint cp = coreClosestPoint(ff, x.x, x.y, x.z);
          EXPECT_EQ(cp.span, end == 0 ? -1 : kSegments);
          EXPECT_NEAR(cp.z, end == 0 ? -s : L + s, 1e-9);
          EXPECT_LT(glm::length(toVec(cp.point) - (f.points[i] + along * t)), 1e-9);
          EXPECT_LT(glm::length(toVec(cp.tangent) - t), 1e-14);
          const FlowSample fs = flowVelocity(ff, x.x, x.y, x.z);
          EXPECT_NEAR(fs.r, r, 1e-9);
        }
  }
}

// ---- Straight core: theory.md §3.3's formulas ----------------------------------------------

TEST(FunnelFlow, StraightCoreLocalSwirlMatchesTheFormulas) {
  for (double gamma : {2.0e4, -7.0e3}) {
    const FilamentParams params = coreParams(gamma);
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, straightCore(), params,
                                       funnelSettings(SwirlMode::Local, 60.0), coneProfile(), 0.0);
    const double delta2 = params.delta2();
    EXPECT_DOUBLE_EQ(ff.deltaF2, delta2); // δ_f defaults to the core's δ
    for (double r : {0.05, 0.3, 1.0, 5.0, 20.0, 100.0, 400.0})
      for (double z : {-50.0, 0.0, 10.0, 333.3, 999.0, 1000.0, 1100.0})
        for (int a = 0; a < 7; ++a) {
          const double phi = 0.9 * a;
          const Vec3 er(std::cos(phi), std::sin(phi), 0.0), et(-std::sin(phi), std::cos(phi), 0.0);
          const Vec3 x = Vec3(0.0, 0.0, z) + r * er;
          const FlowSample fs = flowVelocity(ff, x.x, x.y, x.z);
          const Vec3 v = toVec(fs.velocity);
          // The cone, continued C¹ beyond its ends (theory.md §3.1): the fading length is the
          // span, 1000 m, above the top, and 30 / (2 · 0.17) m below the base (it narrows there).
          const double hTop = kLength, hBottom = 30.0 / (2.0 * 0.17);
          double f = 30.0 + 0.17 * z, fp = 0.17;
          if (z > kLength) {
            f = 200.0 + 0.17 * hTop * (1.0 - std::exp(-(z - kLength) / hTop));
            fp = 0.17 * std::exp(-(z - kLength) / hTop);
          } else if (z < 0.0) {
            f = 30.0 - 0.17 * hBottom * (1.0 - std::exp(z / hBottom));
            fp = 0.17 * std::exp(z / hBottom);
          }
          const double rt = std::sqrt(r * r + delta2);
          const double scale = glm::length(v);
          EXPECT_NEAR(glm::dot(v, er), 60.0 * fp / rt, 1e-12 * scale) << r << " " << z;
          EXPECT_NEAR(glm::dot(v, Vec3(0, 0, 1)), 60.0 / rt, 1e-12 * scale) << r << " " << z;
          // Right-hand rule: Γ > 0 turns counter-clockwise about +z.
          EXPECT_NEAR(glm::dot(v, et), gamma / (2.0 * kPi * rt), 1e-12 * scale) << r << " " << z;
          EXPECT_NEAR(fs.psi, 60.0 * (r - f), 1e-9 * (1.0 + std::abs(fs.psi)));
          EXPECT_NEAR(fs.r, r, 1e-12 * (1.0 + r));
          EXPECT_NEAR(fs.z, z, 1e-9);
        }
  }
}

TEST(FunnelFlow, StraightCoreBiotSavartSwirlIsTheLineVortexWithItsImage) {
  // The core from the ground to L and its image from −L to 0 (reversed, same Γ) make one
  // straight filament on [−L, L]. Its collinear segments telescope to the closed form
  //   v_θ = Γ/(4π) · r/(r² + δ²) · [ cos α₊ + cos α₋ ],  cos α± = (L ∓ z)/√((L ∓ z)² + r² + δ²)
  // (to round-off), which differs from the line vortex Γ/(2πr) by the relative deficit
  //   D = 1 − r²/(r² + δ²) · ½ [cos α₊ + cos α₋]  ≤  δ²/r² + (r² + δ²)/4 · [1/(L − z)² + 1/(L + z)²]
  // (regularization δ²/r² ≤ 2.2e-3 at r ≥ 5 m = 10 a; finite length ≤ 0.25 % at r ≤ 50 m,
  // z ≤ L/2), since 1 − cos α ≤ tan²α / 2.
  for (double gamma : {2.0e4, -2.0e4}) {
    const FilamentParams params = coreParams(gamma);
    const double delta2 = params.delta2(), L = kLength;
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, straightCore(), params,
                                       funnelSettings(SwirlMode::BiotSavart), coneProfile(), 0.0);
    for (double r : {5.0, 10.0, 20.0, 50.0})
      for (double z : {0.0, 1.0, 50.0, 200.0, 500.0})
        for (double phi : {0.0, 1.3, 4.0}) {
          const Vec3 er(std::cos(phi), std::sin(phi), 0.0), et(-std::sin(phi), std::cos(phi), 0.0);
          const Vec3 x = Vec3(0.0, 0.0, z) + r * er;
          const Vec3 v = toVec(flowVelocity(ff, x.x, x.y, x.z).velocity);
          const double rt = std::sqrt(r * r + delta2);
          const double cp = (L - z) / std::sqrt((L - z) * (L - z) + r * r + delta2);
          const double cm = (L + z) / std::sqrt((L + z) * (L + z) + r * r + delta2);
          const double closed = gamma / (4.0 * kPi) * r / (r * r + delta2) * (cp + cm);
          const double vt = glm::dot(v, et);
          EXPECT_NEAR(vt, closed, 1e-11 * std::abs(closed)) << r << " " << z;
          const double line = gamma / (2.0 * kPi * r);
          const double deficit = 1.0 - vt / line;
          const double bound = delta2 / (r * r) + 0.25 * (r * r + delta2) *
                                                      (1.0 / ((L - z) * (L - z)) + 1.0 / ((L + z) * (L + z)));
          EXPECT_GT(deficit, 0.0) << r << " " << z;
          EXPECT_LE(deficit, bound * (1.0 + 1e-9)) << r << " " << z;
          EXPECT_LT(bound, 4e-3);
          // v_r and v_z are the same as in the local mode.
          EXPECT_NEAR(glm::dot(v, er), 50.0 * 0.17 / rt, 1e-12 * glm::length(v));
          EXPECT_NEAR(v.z, 50.0 / rt, 1e-12 * glm::length(v));
        }
    // Without the image, the swirl at the ground is about half the line vortex (theory.md §3).
    FilamentParams freeParams = params;
    freeParams.hasGround = false;
    FlowFieldStorage freeStorage;
    const FlowField free = makeFlowField(freeStorage, straightCore(), freeParams,
                                         funnelSettings(SwirlMode::BiotSavart), coneProfile(), 0.0);
    const Vec3 v = toVec(flowVelocity(free, 20.0, 0.0, 0.0).velocity);
    EXPECT_NEAR(v.y / (gamma / (2.0 * kPi * 20.0)), 0.5, 1e-3);
  }
}

TEST(FunnelFlow, BiotSavartSwirlIsTheMagnitudeOfTheCoreAndImageVelocity) {
  // On the bent core and a TILTED ground plane: the swirl magnitude equals |v_BS + v_image|
  // computed from the explicit image polyline (mirrored vertices, reversed orientation, same
  // Γ: here as the mirrored polyline in order with −Γ) by BiotSavart.h, which checks the
  // mirrored-point evaluation v_image(x) = M v_BS(M x) of FunnelFlow.h.
  const Filament f = bentCore();
  FilamentParams params = coreParams(1.5e4);
  params.ground.point = Vec3(-10.0, 5.0, -3.0);
  params.ground.normal = glm::normalize(Vec3(0.2, -0.1, 1.0));
  FlowFieldStorage storage;
  const FlowField ff = makeFlowField(storage, f, params, funnelSettings(SwirlMode::BiotSavart),
                                     coneProfile(), 0.0);
  std::vector<Vec3> image;
  for (const Vec3 &q : f.points)
    image.push_back(params.ground.reflect(q));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-150.0, 150.0), h(0.0, 1000.0);
  for (int k = 0; k < 200; ++k) {
    const Vec3 x(-150.0 + u(rng), 100.0 + u(rng), h(rng));
    const Vec3 expected =
        polylineVelocity(x, f.points.data(), f.points.size(), false, params.circulation,
                         params.delta2(), f.points.size()) +
        polylineVelocity(x, image.data(), image.size(), false, -params.circulation,
                         params.delta2(), image.size());
    const double p[3] = {x.x, x.y, x.z};
    double vb[3];
    coreBiotSavartVelocity(ff, p, vb);
    EXPECT_LT(glm::length(toVec(vb) - expected), 1e-11 * glm::length(expected));
    // The swirl component of the funnel velocity is that magnitude, with the sign of Γ.
    const FlowSample fs = flowVelocity(ff, x.x, x.y, x.z);
    const CorePoint cp = coreClosestPoint(ff, x.x, x.y, x.z);
    const Vec3 er = glm::normalize(x - toVec(cp.point));
    const Vec3 et = glm::cross(toVec(cp.tangent), er);
    EXPECT_NEAR(glm::dot(toVec(fs.velocity), et), glm::length(expected),
                1e-11 * glm::length(expected));
  }
}

// ---- Divergence (straight core, axisymmetric) -----------------------------------------------

TEST(FunnelFlow, AxisymmetricDivergenceVanishes) {
  // (1/r) ∂(r v_r)/∂r + ∂v_z/∂z by central differences of flowVelocity's components, on an
  // hour-glass profile (f' and f'' vary). Unregularized (δ_f = 0): v_r = α f'/r, v_z = α/r, so
  // r v_r does not depend on r and v_z not on z: the divergence is 0 up to round-off; bound
  // 1e-9 α/r² (α/r² is the size of each derivative). Regularized: the exact divergence is
  //   (α f'/r) ∂(r/r̃)/∂r = α f' δ_f² / (r r̃³),
  // small away from the core (≤ |f'| δ_f²/r² · α/r² ≤ 6e-4 α/r² at r ≥ 10 m); the differences
  // must match it to 1e-7 α/r² (truncation O(h²) with h = 1e-3 r). The Cartesian divergence
  // (swirl included, whose terms are ~|v|/r each) is checked the same way, to its central
  // differences' truncation error: measured ≤ 2e-6 |v|/r = 2 (h/r)² |v|/r; bound 5e-6 |v|/r.
  const ProfileKeyframes profile = presetProfileKeyframes(ProfilePreset::HourGlass, kLength, 120.0);
  const double alpha = 80.0;
  for (bool regularized : {false, true}) {
    FlowFieldStorage storage;
    FlowField ff = makeFlowField(storage, straightCore(), coreParams(),
                                 funnelSettings(SwirlMode::Local, alpha), profile, 0.0);
    if (!regularized)
      ff.deltaF2 = 0.0;
    const double d2 = ff.deltaF2;
    for (double r : {10.0, 25.0, 60.0, 150.0})
      for (double z : {80.0, 260.0, 420.0, 610.0, 870.0})
        for (double phi : {0.0, 2.1}) {
          const Vec3 er(std::cos(phi), std::sin(phi), 0.0);
          auto vr = [&](double rr, double zz) {
            return glm::dot(flowAt(ff, Vec3(0, 0, zz) + rr * er), er);
          };
          auto vz = [&](double rr, double zz) { return flowAt(ff, Vec3(0, 0, zz) + rr * er).z; };
          const double h = 1e-3 * r;
          const double div = ((r + h) * vr(r + h, z) - (r - h) * vr(r - h, z)) / (2.0 * h * r) +
                             (vz(r, z + h) - vz(r, z - h)) / (2.0 * h);
          double f, fp;
          profileAt(ff, z, f, fp);
          const double rt = std::sqrt(r * r + d2);
          const double exact = alpha * fp * d2 / (r * rt * rt * rt);
          const double scale = alpha / (r * r);
          EXPECT_NEAR(div, exact, (regularized ? 1e-7 : 1e-9) * scale) << r << " " << z;
          EXPECT_LE(std::abs(exact), 6e-4 * scale);
          // Cartesian: ∂v_x/∂x + ∂v_y/∂y + ∂v_z/∂z, the swirl Γ/(2π r̃) e_θ included.
          const Vec3 x = Vec3(0, 0, z) + r * er;
          double cart = 0.0;
          for (int k = 0; k < 3; ++k) {
            Vec3 e(0.0);
            e[k] = h;
            cart += (flowAt(ff, x + e)[k] - flowAt(ff, x - e)[k]) / (2.0 * h);
          }
          const double speed = glm::length(flowAt(ff, x));
          EXPECT_NEAR(cart, exact, 5e-6 * speed / r) << r << " " << z;
        }
  }
}

// ---- Particles stay on the profile surface --------------------------------------------------

TEST(FunnelFlow, ParticlesReleasedOnTheProfileStayOnIt) {
  // Straight core, local swirl, the hour-glass profile (table of 1024 nodes), regularized
  // δ_f: dr/dz = v_r/v_z = f'(z) for any δ_f, so r − f(z) = Ψ/α is conserved. Classical RK4
  // with dt = 0.02 s (the swirl turns ω dt ≤ 0.02 rad a step) from six release points on
  // r = f(z) until the particle leaves the profile's z range or 150 s have passed. Measured
  // drift 1.1e-8 m; bound 1e-6 m (1e-8 of the radius).
  const ProfileKeyframes profile = presetProfileKeyframes(ProfilePreset::HourGlass, kLength, 120.0);
  FlowFieldStorage storage;
  const FlowField ff = makeFlowField(storage, straightCore(), coreParams(2.0e4),
                                     funnelSettings(SwirlMode::Local, 1500.0), profile, 0.0);
  const double dt = 0.02;
  double worst = 0.0, zTravel = 1e300;
  for (double z0 : {20.0, 300.0, 550.0})
    for (double phi : {0.0, 2.5}) {
      double f, fp;
      profileAt(ff, z0, f, fp);
      Vec3 x = Vec3(0.0, 0.0, z0) + f * Vec3(std::cos(phi), std::sin(phi), 0.0);
      EXPECT_NEAR(flowVelocity(ff, x.x, x.y, x.z).psi, 0.0, 1e-9 * 1500.0);
      double t = 0.0;
      while (t < 150.0 && x.z < kLength - 10.0) {
        const Vec3 k1 = flowAt(ff, x);
        const Vec3 k2 = flowAt(ff, x + 0.5 * dt * k1);
        const Vec3 k3 = flowAt(ff, x + 0.5 * dt * k2);
        const Vec3 k4 = flowAt(ff, x + dt * k3);
        x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        t += dt;
        worst = std::max(worst, std::abs(flowVelocity(ff, x.x, x.y, x.z).psi) / ff.alpha);
      }
      zTravel = std::min(zTravel, x.z - z0);
    }
  std::printf("[ measured ] particles on the profile: max |r - f(z)| = %.3g m\n", worst);
  EXPECT_GT(zTravel, 300.0); // every particle climbed along a good part of the funnel
  EXPECT_LT(worst, 1e-6);
}

// ---- Curved core ----------------------------------------------------------------------------

TEST(FunnelFlow, StreamFunctionVanishesOnTheSweptSurface) {
  // The profile swept around the smooth curve with coreCurveFrame() (the log-interpolated
  // Bishop frame aligned with the curve's tangent): the closest point of every surface point
  // is its ring's centre, so r = f(z) and Ψ = 0 (to the closest point's tolerance).
  const Filament f = bentCore();
  FilamentDynamics dynamics(coreParams());
  const FilamentGeometry g = filamentGeometry(f, dynamics);
  const ProfileKeyframes profile = presetProfileKeyframes(ProfilePreset::HourGlass, kLength, 90.0);
  for (SwirlMode swirl : {SwirlMode::BiotSavart, SwirlMode::Local}) {
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, f, coreParams(), funnelSettings(swirl), profile, 0.0);
    double worst = 0.0;
    for (int j = 0; j < kSegments; ++j)
      for (double u : {0.0, 0.13, 0.5, 0.77, 1.0})
        for (int a = 0; a < 12; ++a) {
          const CurveFrame cf = coreCurveFrame(ff, g, j, u);
          double r, rp;
          profileAt(ff, cf.z, r, rp);
          const double phi = 2.0 * kPi * a / 12.0;
          const Vec3 x = cf.point + r * (std::cos(phi) * cf.normal + std::sin(phi) * cf.binormal);
          const FlowSample fs = flowVelocity(ff, x.x, x.y, x.z);
          worst = std::max(worst, std::abs(fs.psi) / ff.alpha);
          EXPECT_NEAR(fs.z, cf.z, 1e-8);
          EXPECT_NEAR(fs.r, r, 1e-8);
        }
    EXPECT_LT(worst, 1e-8); // metres
  }
}

TEST(FunnelFlow, VelocityIsContinuousWhereTheClosestSegmentChanges) {
  // theory.md §3: the bent 64-segment core, sample lines parallel to every interior vertex's
  // tangent at r = 15, 30, 60 m in 8 directions around it, 1.2 segment lengths long (so each
  // crosses the bisector plane where the closest segment changes), probed every 4 cm. The
  // largest relative jump between neighbouring samples must stay at the level of the field's
  // smooth variation (≈ spacing / r = 0.27 % at r = 15 m): ≤ 1 %, and it must be a smooth
  // variation: probing every 2 cm halves it (a discontinuity would not shrink). The closest
  // point's z must advance by about the spacing (dz/dτ ≈ 1/(1 − κ r cos φ) ≤ 1.06 at r = 15 m).
  // The polyline closest point (implemented above, for comparison) jumps by the kink angle.
  const Filament f = bentCore();
  FilamentDynamics dynamics(coreParams());
  const FilamentGeometry g = filamentGeometry(f, dynamics);
  // A cone taller than the core, so that f' has no jump at the profile's end inside the probe.
  const ProfileKeyframes profile = presetProfileKeyframes(ProfilePreset::Cone, 1.2 * kLength, 40.0);
  for (SwirlMode swirl : {SwirlMode::BiotSavart, SwirlMode::Local}) {
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, f, coreParams(), funnelSettings(swirl), profile, 0.0);
    auto smooth = [&](const Vec3 &x) {
      const FlowSample fs = flowVelocity(ff, x.x, x.y, x.z);
      return AxisSample{toVec(fs.velocity), fs.z};
    };
    auto polyline = [&](const Vec3 &x) {
      const AxisPoint a = polylineClosest(ff, x, false);
      return AxisSample{assembleVelocity(ff, x, a.q, a.t, a.z), a.z};
    };
    auto polylineTangents = [&](const Vec3 &x) {
      const AxisPoint a = polylineClosest(ff, x, true);
      return AxisSample{assembleVelocity(ff, x, a.q, a.t, a.z), a.z};
    };
    Jumps smooth4, smooth2, poly4, poly2, tangents4;
    for (int i = 1; i < kSegments; ++i) {
      const double l = g.arcLength[i + 1] - g.arcLength[i];
      for (double r : {15.0, 30.0, 60.0})
        for (int a = 0; a < 8; ++a) {
          const double phi = 2.0 * kPi * (a + 0.5) / 8.0;
          const Vec3 from = f.points[i] +
                            r * (std::cos(phi) * g.normal[i] + std::sin(phi) * g.binormal[i]) -
                            0.6 * l * g.tangent[i];
          smooth4.add(lineJumps(smooth, from, g.tangent[i], 1.2 * l, 0.04), r);
          if (r == 15.0) {
            smooth2.add(lineJumps(smooth, from, g.tangent[i], 1.2 * l, 0.02), r);
            if (swirl == SwirlMode::BiotSavart) {
              poly4.add(lineJumps(polyline, from, g.tangent[i], 1.2 * l, 0.04), r);
              poly2.add(lineJumps(polyline, from, g.tangent[i], 1.2 * l, 0.02), r);
              tangents4.add(lineJumps(polylineTangents, from, g.tangent[i], 1.2 * l, 0.04), r);
            }
          }
        }
    }
    std::printf("[ measured ] %s swirl, largest jump between samples 4 cm apart (r >= 15 m): smooth "
                "closest point %.3f %% (2 cm apart: %.3f %%), z step <= %.4f m\n",
                swirl == SwirlMode::BiotSavart ? "biot_savart" : "local", 100.0 * smooth4.velocity,
                100.0 * smooth2.velocity, smooth4.zStep);
    if (swirl == SwirlMode::BiotSavart)
      std::printf("[ measured ] polyline closest point (r = 15 m): %.2f %% (2 cm apart: %.2f %%), z "
                  "step up to %.3f m; with interpolated tangents and e_r made normal to them: "
                  "%.2f %%, z step up to %.3f m\n",
                  100.0 * poly4.velocity, 100.0 * poly2.velocity, poly4.zStep,
                  100.0 * tangents4.velocity, tangents4.zStep);
    EXPECT_LE(smooth4.velocity, 0.01);
    EXPECT_LE(smooth2.velocity, 0.6 * smooth4.velocity); // it shrinks with the spacing: smooth
    EXPECT_LE(smooth2.zStep15, 0.02 * 1.07); // 1/(1 − 15/280) = 1.057
    EXPECT_GE(smooth2.zStep15, 0.02 * 0.95);
    if (swirl == SwirlMode::BiotSavart) {
      EXPECT_GT(poly4.velocity, 0.03); // the test can see a discontinuity ...
      EXPECT_GT(poly2.velocity, 0.8 * poly4.velocity); // ... which does not shrink
      EXPECT_GT(poly4.zStep, 0.5);       // z (hence Ψ) jumps with the polyline closest point
      EXPECT_GT(tangents4.zStep, 0.5);
    }
  }
}

TEST(FunnelFlow, ContinuousAcrossAndBeyondTheEnds) {
  // Lines through the base and the top along the end tangent at r = 15..60 m, 80 m long: z < 0
  // below the base and z > L above the top (z = the signed distance along the end line), and
  // no jump larger than the smooth variation (≤ 1 %, halved by halving the spacing). The
  // profile is taller than the core (its own ends are probed by TestContinuousFunnel).
  const Filament f = bentCore();
  FilamentDynamics dynamics(coreParams());
  const FilamentGeometry g = filamentGeometry(f, dynamics);
  const ProfileKeyframes profile = ProfileKeyframes(
      {{0.0, {Vec2(-100.0, 30.0), Vec2(0.5 * kLength, 50.0), Vec2(1.2 * kLength, 90.0)}}});
  for (SwirlMode swirl : {SwirlMode::BiotSavart, SwirlMode::Local}) {
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, f, coreParams(), funnelSettings(swirl), profile, 0.0);
    const double L = ff.arcLength[kSegments];
    auto field = [&](const Vec3 &x) {
      const FlowSample fs = flowVelocity(ff, x.x, x.y, x.z);
      return AxisSample{toVec(fs.velocity), fs.z};
    };
    Jumps j4, j2;
    for (std::size_t i : {std::size_t(0), std::size_t(kSegments)})
      for (double r : {15.0, 30.0, 60.0})
        for (int a = 0; a < 8; ++a) {
          const Vec3 t = toVec(ff.tangent + 3 * i); // the curve's end tangent: the end line's
          const Vec3 n0 = glm::normalize(g.normal[i] - glm::dot(g.normal[i], t) * t);
          const double phi = 2.0 * kPi * a / 8.0;
          const Vec3 side = r * (std::cos(phi) * n0 + std::sin(phi) * glm::cross(t, n0));
          const Vec3 from = f.points[i] + side - 40.0 * t;
          j4.add(lineJumps(field, from, t, 80.0, 0.04), r);
          j2.add(lineJumps(field, from, t, 80.0, 0.02), r);
          const Vec3 below = f.points[i] + side - 5.0 * t;
          const Vec3 above = f.points[i] + side + 5.0 * t;
          const double zBelow = flowVelocity(ff, below.x, below.y, below.z).z;
          const double zAbove = flowVelocity(ff, above.x, above.y, above.z).z;
          if (i == 0) {
            EXPECT_NEAR(zBelow, -5.0, 1e-9);
            EXPECT_GT(zAbove, 0.0);
          } else {
            EXPECT_NEAR(zAbove, L + 5.0, 1e-9);
            EXPECT_LT(zBelow, L);
          }
        }
    std::printf("[ measured ] %s swirl, through the ends: largest jump %.3f %% (2 cm apart: %.3f %%)\n",
                swirl == SwirlMode::BiotSavart ? "biot_savart" : "local", 100.0 * j4.velocity,
                100.0 * j2.velocity);
    EXPECT_LE(j4.velocity, 0.01);
    EXPECT_LE(j2.velocity, 0.6 * j4.velocity);
    // dz/dτ ≈ 1/(1 − κ r cos φ) ≤ 1/(1 − 60/280) = 1.27 next to the curved end spans.
    EXPECT_LE(j4.zStep, 0.04 * 1.3);
  }
}

TEST(FunnelFlow, OnTheAxisGivesNoNaN) {
  for (SwirlMode swirl : {SwirlMode::BiotSavart, SwirlMode::Local})
    for (bool regularized : {true, false}) {
      FlowFieldStorage storage;
      FlowField ff = makeFlowField(storage, straightCore(), coreParams(), funnelSettings(swirl),
                                   coneProfile(), 0.0);
      if (!regularized)
        ff.deltaF2 = 0.0;
      for (double z : {-10.0, 0.0, 1.0, kLength / kSegments, 500.0, kLength, 2000.0}) {
        const FlowSample fs = flowVelocity(ff, 0.0, 0.0, z);
        for (double c : fs.velocity)
          EXPECT_TRUE(std::isfinite(c)) << z;
        EXPECT_EQ(fs.r, 0.0);
        // Only the axial part is left on the axis: v = v_z t = α/r̃ ẑ.
        EXPECT_EQ(fs.velocity[0], 0.0);
        EXPECT_EQ(fs.velocity[1], 0.0);
        if (regularized) {
          EXPECT_NEAR(fs.velocity[2], ff.alpha / std::sqrt(ff.deltaF2), 1e-9);
        }
      }
      // On a vertex of a bent core, too.
      const Filament bent = bentCore();
      FlowFieldStorage bentStorage;
      FlowField bf = makeFlowField(bentStorage, bent, coreParams(), funnelSettings(swirl),
                                   coneProfile(), 0.0);
      if (!regularized)
        bf.deltaF2 = 0.0;
      for (const Vec3 &q : bent.points) {
        const FlowSample fs = flowVelocity(bf, q.x, q.y, q.z);
        for (double c : fs.velocity)
          EXPECT_TRUE(std::isfinite(c));
        EXPECT_LT(fs.r, 1e-9);
      }
    }
}

// ---- The profile table and the snapshot -----------------------------------------------------

TEST(FunnelFlow, ProfileTableReproducesTheKeyframes) {
  // Three keyframes over [0, 1000] m blended at t = 7.3 s (between the first two), tabulated
  // on 1024 nodes (dz = 0.98 m). The blend is a C² piecewise cubic whose knots (every 125 m)
  // fall inside table intervals, so the Hermite table is exact to round-off at the nodes and
  // off by O(dz³ · jump of f''') next to a knot. Bounds: |Δf| ≤ 1e-6 m, |Δf'| ≤ 1e-5.
  // A keyframe ending inside the range (here one of height 800 m, continued C¹ above it,
  // theory.md §3.1) makes the blend only C¹ there (f'' jumps): the table may miss that
  // within one interval, |Δf| ≤ dz · |f'_e| and |Δf'| ≤ |f'_e| there as a loose bound, and
  // matches to the tight bounds everywhere else (more than one interval away). Beyond the
  // table's ends, -50 m to 0 and 1000 to 1050 m, it follows the blend's own extension.
  const ProfileKeyframes sameRange({{0.0, presetProfile(ProfilePreset::Cone, kLength, 40.0)},
                                    {10.0, presetProfile(ProfilePreset::HourGlass, kLength, 60.0)},
                                    {20.0, presetProfile(ProfilePreset::CShape, kLength, 50.0)}});
  const ProfileKeyframes shortOne({{0.0, presetProfile(ProfilePreset::Cone, kLength, 40.0)},
                                   {10.0, presetProfile(ProfilePreset::HourGlass, 800.0, 60.0)},
                                   {20.0, presetProfile(ProfilePreset::CShape, kLength, 50.0)}});
  const double time = 7.3;
  for (int which = 0; which < 2; ++which) {
    const ProfileKeyframes &kf = which == 0 ? sameRange : shortOne;
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, straightCore(), coreParams(),
                                       funnelSettings(SwirlMode::Local), kf, time);
    ASSERT_EQ(ff.nProfile, 1024);
    EXPECT_DOUBLE_EQ(ff.zMin, 0.0);
    EXPECT_NEAR(ff.zMin + (ff.nProfile - 1) * ff.dz, kLength, 1e-9);
    const double jump = std::abs(kf.keyframe(1).slope(800.0)) * 2.0; // |c1(w)| ≤ ... < 2
    double worstF = 0.0, worstFp = 0.0;
    for (int k = 0; k <= 200000; ++k) {
      const double z = -50.0 + 1100.0 * k / 200000.0;
      double f, fp;
      profileAt(ff, z, f, fp);
      const double ef = std::abs(f - kf.radius(time, z));
      const double efp = std::abs(fp - kf.slope(time, z)); // beyond the ends: the C¹ extension
      if (which == 1 && std::abs(z - 800.0) <= ff.dz) {
        EXPECT_LE(ef, ff.dz * jump) << z;
        EXPECT_LE(efp, jump) << z;
        continue;
      }
      worstF = std::max(worstF, ef);
      worstFp = std::max(worstFp, efp);
    }
    std::printf("[ measured ] profile table (%s): max |df| = %.3g m, max |df'| = %.3g\n",
                which == 0 ? "same z ranges" : "a shorter keyframe, away from its end", worstF,
                worstFp);
    EXPECT_LE(worstF, 1e-6);
    EXPECT_LE(worstFp, 1e-5);
    // At the nodes: exact.
    for (int k = 0; k < ff.nProfile; k += 37) {
      double f, fp;
      profileAt(ff, ff.zMin + k * ff.dz, f, fp);
      EXPECT_NEAR(f, kf.radius(time, ff.zMin + k * ff.dz), 1e-12 * f);
    }
  }
  // The default profile and time blending reach the table: a later time gives the last keyframe.
  FlowFieldStorage storage;
  const FlowField late = makeFlowField(storage, straightCore(), coreParams(),
                                       funnelSettings(SwirlMode::Local), sameRange, 30.0);
  double f, fp;
  profileAt(late, 500.0, f, fp);
  EXPECT_NEAR(f, sameRange.keyframe(2).radius(500.0), 1e-6);
}

TEST(FunnelFlow, SnapshotReusesItsStorageAndRejectsBadInput) {
  const Filament f = bentCore();
  FlowFieldStorage storage;
  const FlowField a = makeFlowField(storage, f, coreParams(), funnelSettings(SwirlMode::BiotSavart),
                                    coneProfile(), 0.0, 256);
  const double *core = a.core, *table = a.profileRadius;
  Filament moved = f;
  for (Vec3 &q : moved.points)
    q += Vec3(3.0, -1.0, 0.0);
  const FlowField b = makeFlowField(storage, moved, coreParams(), funnelSettings(SwirlMode::Local),
                                    coneProfile(), 1.0, 256);
  EXPECT_EQ(b.core, core); // no reallocation once the storage has its size
  EXPECT_EQ(b.profileRadius, table);
  EXPECT_EQ(b.swirl, kSwirlLocal);
  EXPECT_EQ(b.hasGround, 1);
  EXPECT_DOUBLE_EQ(b.core[0], moved.points[0].x);
  EXPECT_DOUBLE_EQ(b.arcLength[kSegments], a.arcLength[kSegments]);

  Filament ring = f;
  ring.closed = true;
  EXPECT_THROW(makeFlowField(storage, ring, coreParams(), funnelSettings(SwirlMode::Local),
                             coneProfile(), 0.0),
               Error);
  Filament one;
  one.points = {Vec3(0.0)};
  EXPECT_THROW(makeFlowField(storage, one, coreParams(), funnelSettings(SwirlMode::Local),
                             coneProfile(), 0.0),
               Error);
  EXPECT_THROW(makeFlowField(storage, f, coreParams(), funnelSettings(SwirlMode::Local),
                             coneProfile(), 0.0, 1),
               Error);
}
