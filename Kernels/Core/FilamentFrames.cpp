#include "Core/FilamentFrames.h"

#include "Core/LocalInduction.h"

#include <algorithm>
#include <cmath>

namespace tf {

namespace {

// The axis and angle of the minimal rotation taking unit a to unit b.
bool minimalRotation(const Vec3 &a, const Vec3 &b, Vec3 &axis, double &angle) {
  const Vec3 c = glm::cross(a, b);
  const double s = glm::length(c);
  angle = std::atan2(s, glm::dot(a, b));
  if (s < 1e-14)
    return false; // parallel (or antiparallel: no unique minimal rotation, keep the frame)
  axis = c / s;
  return true;
}

Vec3 initialNormal(const Vec3 &t) {
  const Vec3 axes[3] = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  Vec3 best = axes[0];
  double bestDot = std::abs(glm::dot(t, best));
  for (const Vec3 &a : axes) {
    if (std::abs(glm::dot(t, a)) < bestDot - 1e-12) {
      best = a;
      bestDot = std::abs(glm::dot(t, a));
    }
  }
  return glm::normalize(best - glm::dot(best, t) * t);
}

// [ω]×, the cross-product matrix: [ω]× v = ω × v. glm takes the columns.
Mat3 crossMatrix(const Vec3 &w) {
  return Mat3(Vec3(0.0, w.z, -w.y), Vec3(-w.z, 0.0, w.x), Vec3(w.y, -w.x, 0.0));
}

} // namespace

Vec3 rotateAbout(const Vec3 &v, const Vec3 &k, double theta) {
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  return v * c + glm::cross(k, v) * s + k * (glm::dot(k, v) * (1.0 - c));
}

Mat3 frameMatrix(const Vec3 &t, const Vec3 &n, const Vec3 &b) { return Mat3(t, n, b); }

Vec3 rotationLog(const Mat3 &R) {
  // R = cos θ I + sin θ [k]× + (1 − cos θ) k kᵀ, so
  //   vee(R − Rᵀ) = 2 sin θ k,   tr R = 1 + 2 cos θ,   (R + Rᵀ)/2 − cos θ I = (1 − cos θ) k kᵀ.
  // Element (row r, column c) is R[c][r] in glm.
  const Vec3 v(R[1][2] - R[2][1], R[2][0] - R[0][2], R[0][1] - R[1][0]); // 2 sin θ k
  const double s = 0.5 * glm::length(v);
  const double c = std::clamp(0.5 * (R[0][0] + R[1][1] + R[2][2] - 1.0), -1.0, 1.0);
  const double theta = std::atan2(s, c); // accurate over [0, π], unlike acos or asin alone
  if (c > 0.0) {
    // θ < π/2: ω = θ/sin θ · vee/2; θ/sin θ → 1 (and ω → vee/2) as θ → 0.
    if (s <= 0.0)
      return Vec3(0.0);
    return (0.5 * theta / s) * v;
  }
  // θ ≥ π/2: sin θ may vanish, take the axis from the symmetric part instead: its column with
  // the largest diagonal is (1 − cos θ) k_i k, well conditioned since 1 − cos θ ≥ 1.
  const Mat3 sym = 0.5 * (R + glm::transpose(R)) - c * Mat3(1.0);
  int best = 0;
  for (int i = 1; i < 3; ++i)
    if (sym[i][i] > sym[best][best])
      best = i;
  Vec3 k = glm::normalize(sym[best]); // (symmetric: column = row)
  if (glm::dot(k, v) < 0.0)
    k = -k; // the sign of sin θ k; at θ = π exactly, v = 0 and both signs are right
  return theta * k;
}

Mat3 rotationExp(const Vec3 &omega) {
  // exp([ω]×) = I + (sin θ/θ) [ω]× + ((1 − cos θ)/θ²) [ω]×², θ = |ω| (Rodrigues), with
  // 1 − cos θ = 2 sin²(θ/2) to avoid the cancellation, and Taylor series below 1e-6.
  const double theta2 = glm::dot(omega, omega);
  const double theta = std::sqrt(theta2);
  double a, b;
  if (theta < 1e-6) {
    a = 1.0 - theta2 / 6.0;
    b = 0.5 - theta2 / 24.0;
  } else {
    const double h = std::sin(0.5 * theta);
    a = std::sin(theta) / theta;
    b = 2.0 * h * h / theta2;
  }
  const Mat3 K = crossMatrix(omega);
  return Mat3(1.0) + a * K + b * (K * K);
}

Mat3 geodesicMean(const Mat3 &a, const Mat3 &b) { return interpolateFrame(a, b, 0.5); }

Mat3 interpolateFrame(const Mat3 &a, const Mat3 &b, double w) {
  return a * rotationExp(w * rotationLog(glm::transpose(a) * b));
}

Mat3 vertexFrame(const FilamentGeometry &g, std::size_t i) {
  return frameMatrix(g.tangent[i], g.normal[i], g.binormal[i]);
}

Mat3 interpolateFrame(const FilamentGeometry &g, std::size_t j, double w) {
  const std::size_t n = g.tangent.size();
  return interpolateFrame(vertexFrame(g, j), vertexFrame(g, (j + 1) % n), w);
}

Vec3 firstSegmentTangent(const Filament &f) {
  if (f.points.size() < 2)
    return Vec3(0, 0, 1);
  const Vec3 e = f.points[1] - f.points[0];
  const double l = glm::length(e);
  return l > 0.0 ? e / l : Vec3(0, 0, 1);
}

CoreFrameReference CoreFrameReference::initial(const Filament &f) {
  CoreFrameReference r;
  r.tangent = firstSegmentTangent(f);
  r.normal = initialNormal(r.tangent);
  return r;
}

void CoreFrameReference::carry(const Filament &f) {
  const Vec3 t = firstSegmentTangent(f);
  Vec3 axis;
  double angle;
  Vec3 nrm = normal;
  if (minimalRotation(tangent, t, axis, angle))
    nrm = rotateAbout(nrm, axis, angle);
  nrm -= glm::dot(nrm, t) * t;
  const double l = glm::length(nrm);
  normal = l > 1e-6 ? nrm / l : initialNormal(t);
  tangent = t;
}

FilamentGeometry filamentGeometry(const Filament &f, const FilamentDynamics &dynamics,
                                  const CoreFrameReference *reference) {
  FilamentGeometry g;
  const std::vector<Vec3> &q = f.points;
  const std::size_t n = q.size();
  g.tangent.assign(n, Vec3(0, 0, 1));
  g.normal.assign(n, Vec3(1, 0, 0));
  g.binormal.assign(n, Vec3(0, 1, 0));
  g.curvature.assign(n, 0.0);
  g.arcLength.assign(n, 0.0);
  if (n < 2)
    return g;

  for (std::size_t i = 1; i < n; ++i)
    g.arcLength[i] = g.arcLength[i - 1] + glm::length(q[i] - q[i - 1]);

  // Segment frames by parallel transport.
  const std::size_t segments = f.segmentCount();
  std::vector<Vec3> segT(segments), segN(segments);
  for (std::size_t j = 0; j < segments; ++j) {
    const Vec3 e = q[(j + 1) % n] - q[j];
    const double l = glm::length(e);
    segT[j] = l > 0.0 ? e / l : (j > 0 ? segT[j - 1] : Vec3(0, 0, 1));
  }
  segN[0] = initialNormal(segT[0]);
  if (reference) {
    const Vec3 r = reference->normal - glm::dot(reference->normal, segT[0]) * segT[0];
    if (glm::length(r) > 1e-6)
      segN[0] = glm::normalize(r);
  }
  for (std::size_t j = 1; j < segments; ++j) {
    Vec3 axis;
    double angle;
    Vec3 nrm = segN[j - 1];
    if (minimalRotation(segT[j - 1], segT[j], axis, angle))
      nrm = rotateAbout(nrm, axis, angle);
    // Re-orthogonalize against round-off drift.
    segN[j] = glm::normalize(nrm - glm::dot(nrm, segT[j]) * segT[j]);
  }
  g.segmentFrame.resize(segments);
  for (std::size_t j = 0; j < segments; ++j)
    g.segmentFrame[j] = frameMatrix(segT[j], segN[j], glm::cross(segT[j], segN[j]));

  // Vertex frames: the geodesic mean of the incident segments' frames (theory.md §3.6), which for
  // these Bishop frames is the half-way minimal rotation (tested against it).
  for (std::size_t i = 0; i < n; ++i) {
    const bool hasBefore = f.closed || i > 0;
    const bool hasAfter = f.closed || i < segments;
    const std::size_t jb = (i + segments - 1) % segments;
    const std::size_t ja = i % segments;
    Mat3 R;
    if (hasBefore && hasAfter)
      R = geodesicMean(g.segmentFrame[jb], g.segmentFrame[ja]);
    else
      R = g.segmentFrame[hasAfter ? ja : jb];
    const Vec3 t = glm::normalize(R[0]);
    const Vec3 nrm = glm::normalize(R[1] - glm::dot(R[1], t) * t);
    g.tangent[i] = t;
    g.normal[i] = nrm;
    g.binormal[i] = glm::cross(t, nrm);

    Vec3 prev, next;
    if (dynamics.neighbours(f, q, i, prev, next))
      g.curvature[i] = glm::length(curvatureBinormal(prev, q[i], next));
    else if (!f.closed && n >= 3) // a free or tethered end: the circle through its last three vertices
      g.curvature[i] = i == 0 ? glm::length(curvatureBinormal(q[0], q[1], q[2]))
                              : glm::length(curvatureBinormal(q[n - 3], q[n - 2], q[n - 1]));
  }
  return g;
}

} // namespace tf
