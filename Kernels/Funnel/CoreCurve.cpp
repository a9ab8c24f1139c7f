// TwisterForge engine: host side of the smooth closest point (theory.md §3.4); the
// device-side evaluation and the construction of the curve are documented in CoreCurve.h.
#include "Funnel/CoreCurve.h"

#include "Error.h"
#include "Core/Filament.h"
#include "Core/FilamentFrames.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace tf {

void CoreCurveStorage::fill(const Filament &f) {
  if (f.closed)
    throw Error("funnel: the flow needs an open core with a base and a top (core.closed is true)");
  const std::size_t n = f.points.size();
  if (n < 2)
    throw Error("funnel: the core needs at least 2 vertices (got " + std::to_string(n) + ")");
  core.resize(3 * n);
  arcLength.resize(n);
  tangent.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 &q = f.points[i];
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) {
      std::ostringstream os;
      os << "funnel: core vertex " << i << " of " << n << " is not finite";
      throw Error(os.str());
    }
    core[3 * i] = q.x;
    core[3 * i + 1] = q.y;
    core[3 * i + 2] = q.z;
    arcLength[i] = i == 0 ? 0.0 : arcLength[i - 1] + glm::length(q - f.points[i - 1]);
  }
  FlowField ff; // the plain arrays only: the coefficients below come from the vertices
  ff.nVertices = int(n);
  ff.core = core.data();
  ff.arcLength = arcLength.data();
  for (std::size_t i = 0; i < n; ++i) {
    double m[3];
    coreVertexDerivative(ff, int(i), m);
    const double len = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    for (int k = 0; k < 3; ++k)
      tangent[3 * i + k] = len > 0.0 ? m[k] / len : (k == 2 ? 1.0 : 0.0);
  }

  // Acceleration (theory.md §8.2): the same numbers coreClosestPoint would compute per call.
  const std::size_t spans = n - 1;
  spanCoefficients.resize(12 * spans);
  for (std::size_t j = 0; j < spans; ++j) {
    double *c = spanCoefficients.data() + 12 * j;
    coreSpanCoefficients(ff, int(j), c, c + 3, c + 6, c + 9);
  }
  // The span-to-chord distance: C_j(u) − (q_j + u (q_{j+1} − q_j)) = c1 u + c2 u² + c3 u³ −
  // (c1 + c2 + c3) u = u (u − 1) (c2 + c3 + c3 u), at most 1/4 · max(|c2 + c3|, |c2 + 2 c3|)
  // (u(1 − u) <= 1/4, and a linear function of u is largest in norm at an end). Rounded up
  // by a relative 1e-12 for the arithmetic here; coreSpanCannotWin adds the distances' own.
  curveDeviation = 0.0;
  for (std::size_t j = 0; j < spans; ++j) {
    const double *c = spanCoefficients.data() + 12 * j;
    double a2 = 0.0, b2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double a = c[6 + k] + c[9 + k], b = c[6 + k] + 2.0 * c[9 + k];
      a2 += a * a;
      b2 += b * b;
    }
    curveDeviation = std::max(curveDeviation, 0.25 * std::sqrt(std::max(a2, b2)) * (1.0 + 1e-12));
  }
  coreSoA.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k)
      coreSoA[k * n + i] = core[3 * i + k];
  segmentTangentSoA.resize(3 * spans);
  for (std::size_t j = 0; j < spans; ++j) {
    const double e[3] = {core[3 * j + 3] - core[3 * j], core[3 * j + 4] - core[3 * j + 1],
                         core[3 * j + 5] - core[3 * j + 2]};
    const double l2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    const double il = l2 > 0.0 ? 1.0 / std::sqrt(l2) : 0.0;
    for (int k = 0; k < 3; ++k)
      segmentTangentSoA[k * spans + j] = e[k] * il;
  }
  tree.build(core.data(), int(n));
}

void CoreCurveStorage::attach(FlowField &ff) const {
  ff.nVertices = int(arcLength.size());
  ff.core = core.data();
  ff.arcLength = arcLength.data();
  ff.tangent = tangent.data();
  ff.spanCoefficients = spanCoefficients.empty() ? nullptr : spanCoefficients.data();
  ff.coreSoA = coreSoA.empty() ? nullptr : coreSoA.data();
  ff.segmentTangentSoA = segmentTangentSoA.empty() ? nullptr : segmentTangentSoA.data();
  ff.curveDeviation = spanCoefficients.empty() ? -1.0 : curveDeviation;
  const SegmentTreeView<float> t = tree.view();
  ff.treeLeaves = t.leaves;
  ff.treeNodes = t.nodes;
  ff.treeVertices = t.vertices;
  ff.treeTangents = t.tangents;
  for (int k = 0; k < 3; ++k)
    ff.treeOrigin[k] = t.origin[k];
}

CurveFrame coreCurveFrame(const FlowField &ff, const FilamentGeometry &g, int span, double u) {
  if (span < 0 || span + 1 >= ff.nVertices || g.tangent.size() != std::size_t(ff.nVertices))
    throw Error("coreCurveFrame: span " + std::to_string(span) + " is not a segment of the core");
  double c[3], d1[3];
  coreSpanEval(ff, span, u, c, d1);
  CurveFrame out;
  out.point = Vec3(c[0], c[1], c[2]);
  Vec3 t(d1[0], d1[1], d1[2]);
  const double len = glm::length(t);
  const Mat3 R = interpolateFrame(g, std::size_t(span), u);
  t = len > 0.0 ? t / len : R[0];
  // The minimal rotation taking the interpolated tangent R[0] onto t, applied to N.
  const Vec3 t0 = glm::normalize(R[0]);
  const Vec3 axis = glm::cross(t0, t);
  const double s = glm::length(axis);
  Vec3 nrm = R[1];
  if (s > 1e-15)
    nrm = rotateAbout(nrm, axis / s, std::atan2(s, glm::dot(t0, t)));
  nrm = glm::normalize(nrm - glm::dot(nrm, t) * t);
  out.tangent = t;
  out.normal = nrm;
  out.binormal = glm::cross(t, nrm);
  out.z = ff.arcLength[span] + u * (ff.arcLength[span + 1] - ff.arcLength[span]);
  return out;
}

} // namespace tf
