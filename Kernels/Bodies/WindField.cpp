#include "Bodies/WindField.h"

#include "Funnel/FunnelFlow.h"

namespace tf {

Vec3 FlowFieldWind::velocity(const Vec3 &x) const {
  const FlowSample s = flowVelocity(flow_, x.x, x.y, x.z);
  return Vec3(s.velocity[0], s.velocity[1], s.velocity[2]);
}

} // namespace tf
