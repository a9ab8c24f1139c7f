#include "Core/CurveResampling.h"

#include "Error.h"
#include "Format.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace tf {

namespace {

// Knot spacing of the centripetal parameterization, |Δp|^½, kept away from zero.
double knotStep(const Vec3 &a, const Vec3 &b) {
  return std::max(std::sqrt(glm::length(b - a)), 1e-12);
}

// Samples per span of the dense curve that the arc-length table is built from.
constexpr int kSamplesPerSpan = 256;

} // namespace

Vec3 centripetalCatmullRom(const Vec3 &p0, const Vec3 &p1, const Vec3 &p2, const Vec3 &p3,
                           double u) {
  // Barry–Goldman pyramid with knots t0 = 0 < t1 < t2 < t3.
  const double t0 = 0.0;
  const double t1 = t0 + knotStep(p0, p1);
  const double t2 = t1 + knotStep(p1, p2);
  const double t3 = t2 + knotStep(p2, p3);
  const double t = t1 + u * (t2 - t1);
  const Vec3 a1 = ((t1 - t) * p0 + (t - t0) * p1) / (t1 - t0);
  const Vec3 a2 = ((t2 - t) * p1 + (t - t1) * p2) / (t2 - t1);
  const Vec3 a3 = ((t3 - t) * p2 + (t - t2) * p3) / (t3 - t2);
  const Vec3 b1 = ((t2 - t) * a1 + (t - t0) * a2) / (t2 - t0);
  const Vec3 b2 = ((t3 - t) * a2 + (t - t1) * a3) / (t3 - t1);
  return ((t2 - t) * b1 + (t - t1) * b2) / (t2 - t1);
}

double polylineLength(const std::vector<Vec3> &pts, bool closed) {
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i)
    length += glm::length(pts[i + 1] - pts[i]);
  if (closed && pts.size() > 2)
    length += glm::length(pts.front() - pts.back());
  return length;
}

std::vector<Vec3> resampleCurve(const std::vector<Vec3> &controlPoints,
                                CurveInterpolation interpolation, bool closed, int segments) {
  std::vector<Vec3> cp = controlPoints;
  if (closed && cp.size() > 1 && glm::length(cp.front() - cp.back()) == 0.0)
    cp.pop_back();
  const std::size_t minimum = closed ? 3 : 2;
  if (cp.size() < minimum)
    throw Error("core.points: at least " + std::to_string(minimum) + " points are needed, got " +
                    std::to_string(cp.size()),
                "core.points", "");
  // A precondition of the resampling itself (a polyline needs a segment, a closed one three);
  // the key core.segments has its own, stricter range in the scene's rules.
  if (segments < (closed ? 3 : 1))
    throw Error("resampleCurve: a " + std::string(closed ? "closed curve needs at least 3" : "curve needs at least 1") +
                " segments, got " + std::to_string(segments));

  const std::size_t m = cp.size();
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t k = (i + 1) % m;
    if ((k > 0 || closed) && glm::length(cp[k] - cp[i]) == 0.0)
      throw Error("core.points[" + std::to_string(k) + "] coincides with core.points[" +
                      std::to_string(i) + "]",
                  "core.points[" + std::to_string(k) + "]", formatVector(cp[k]));
  }
  const std::size_t spans = closed ? m : m - 1;
  auto controlPoint = [&](long i) -> Vec3 {
    if (closed)
      return cp[static_cast<std::size_t>((i % long(m) + long(m)) % long(m))];
    if (i < 0)
      return 2.0 * cp[0] - cp[1];
    if (i >= long(m))
      return 2.0 * cp[m - 1] - cp[m - 2];
    return cp[static_cast<std::size_t>(i)];
  };
  auto curvePoint = [&](std::size_t span, double u) -> Vec3 {
    const long s = long(span);
    if (interpolation == CurveInterpolation::Polyline)
      return (1.0 - u) * controlPoint(s) + u * controlPoint(s + 1);
    return centripetalCatmullRom(controlPoint(s - 1), controlPoint(s), controlPoint(s + 1),
                                 controlPoint(s + 2), u);
  };

  // Dense arc-length table over the global parameter g = span + u.
  const int perSpan = interpolation == CurveInterpolation::Polyline ? 1 : kSamplesPerSpan;
  const std::size_t samples = spans * std::size_t(perSpan);
  std::vector<double> cumulative(samples + 1, 0.0);
  Vec3 previous = curvePoint(0, 0.0);
  for (std::size_t k = 1; k <= samples; ++k) {
    const std::size_t span = std::min((k - 1) / std::size_t(perSpan), spans - 1);
    const double u = double(k - span * std::size_t(perSpan)) / perSpan;
    const Vec3 current = curvePoint(span, u);
    cumulative[k] = cumulative[k - 1] + glm::length(current - previous);
    previous = current;
  }
  const double total = cumulative.back();
  if (!(total > 0.0) || !std::isfinite(total))
    throw Error("core.points: the curve has zero or non-finite length", "core.points", "");

  // Invert the table; refine the parameter by the local linear map, then evaluate exactly.
  const std::size_t count = closed ? std::size_t(segments) : std::size_t(segments) + 1;
  std::vector<Vec3> out(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double target = total * double(i) / double(segments);
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), target);
    std::size_t k = std::size_t(std::max<long>(1, long(it - cumulative.begin())));
    k = std::min(k, samples);
    const double s0 = cumulative[k - 1];
    const double s1 = cumulative[k];
    const double fraction = s1 > s0 ? std::clamp((target - s0) / (s1 - s0), 0.0, 1.0) : 0.0;
    const double g = (double(k - 1) + fraction) / perSpan;
    const std::size_t span = std::min(std::size_t(g), spans - 1);
    out[i] = curvePoint(span, std::clamp(g - double(span), 0.0, 1.0));
  }
  if (!closed) {
    out.front() = cp.front();
    out.back() = cp.back();
  }
  return out;
}

} // namespace tf
