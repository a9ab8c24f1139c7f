#include "Core/BiotSavart.h"

namespace tf {

Vec3 polylineVelocity(const Vec3 &p, const Vec3 *pts, std::size_t n, bool closed, double gamma,
                      double delta2, std::size_t skipVertex) {
  if (n < 2)
    return Vec3(0.0);
  const std::size_t segments = closed ? n : n - 1;
  Vec3 v(0.0);
  for (std::size_t j = 0; j < segments; ++j) {
    const std::size_t k = (j + 1 == n) ? 0 : j + 1;
    if (j == skipVertex || k == skipVertex)
      continue; // incident segment: its contribution is the local induction term's
    v += segmentVelocity(p, pts[j], pts[k], gamma, delta2);
  }
  return v;
}

} // namespace tf
