#include "Core/CoreSmoothing.h"

#include "Core/BiotSavart.h"

#include <cmath>

namespace tf {

void addSmoothingVelocity(const std::vector<Vec3> &pts, bool closed, SmoothingEnd base,
                          SmoothingEnd top, const GroundPlane &ground, double rate,
                          std::vector<Vec3> &d2, std::vector<Vec3> &out) {
  const std::size_t n = pts.size();
  if (!(rate > 0.0) || n < 3 || (closed && n < 4))
    return;
  // d2[i + 1] holds d_i for i = −1 .. n (the ghosts d_{−1} and d_n at both ends of the array).
  d2.assign(n + 2, Vec3(0.0));
  if (closed) {
    for (std::size_t i = 0; i < n; ++i)
      d2[i + 1] = pts[(i + n - 1) % n] - 2.0 * pts[i] + pts[(i + 1) % n];
    d2[0] = d2[n];
    d2[n + 1] = d2[1];
  } else {
    for (std::size_t i = 1; i + 1 < n; ++i)
      d2[i + 1] = pts[i - 1] - 2.0 * pts[i] + pts[i + 1];
    auto mirror = [&](const Vec3 &v) { return v - 2.0 * glm::dot(v, ground.normal) * ground.normal; };
    if (base == SmoothingEnd::Mirror) {
      d2[1] = ground.reflect(pts[1]) - 2.0 * pts[0] + pts[1];
      d2[0] = mirror(d2[2]);
    }
    if (top == SmoothingEnd::Mirror) {
      d2[n] = pts[n - 2] - 2.0 * pts[n - 1] + ground.reflect(pts[n - 2]);
      d2[n + 1] = mirror(d2[n - 1]);
    }
  }
  const double c = -rate / 16.0;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 v = c * (d2[i] - 2.0 * d2[i + 1] + d2[i + 2]);
    if (!closed) {
      const bool isBase = i == 0, isTop = i + 1 == n;
      const SmoothingEnd end = isBase ? base : (isTop ? top : SmoothingEnd::Free);
      if ((isBase || isTop) && end == SmoothingEnd::Held)
        continue;
      if ((isBase || isTop) && end == SmoothingEnd::Mirror)
        v = ground.tangential(v);
    }
    out[i] += v;
  }
}

double smoothingDampingRate(double rate, double wavelengthInSegments) {
  const double s = std::sin(kPi / wavelengthInSegments);
  return rate * s * s * s * s;
}

} // namespace tf
