#include "Terrain/PlanePatch.h"

#include <cmath>

namespace tf {

PlanePatch planePatch(const GroundPlane &plane, const Vec3 &centre, double halfWidth) {
  PlanePatch patch;
  const Vec3 c = plane.project(centre);
  const Vec3 n = plane.normal;
  const Vec3 helper = std::abs(n.z) < 0.9 ? Vec3(0, 0, 1) : Vec3(1, 0, 0);
  const Vec3 e1 = glm::normalize(glm::cross(helper, n)), e2 = glm::cross(n, e1);
  const double corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  for (int k = 0; k < 4; ++k)
    patch.corners[std::size_t(k)] = c + halfWidth * (corners[k][0] * e1 + corners[k][1] * e2);
  patch.normal = n;
  return patch;
}

} // namespace tf
