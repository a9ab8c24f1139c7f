#include "FunnelSurface.h"

#include "BiotSavart.h"
#include "Error.h"

#include <algorithm>
#include <cmath>

namespace tf {

namespace {

// The core's frame and position at arc length s (linear between vertices, the normal
// re-orthogonalized against the interpolated tangent).
struct CoreFrame {
  Vec3 origin, tangent, normal, binormal;
};

CoreFrame frameAt(const Filament &core, const FilamentGeometry &g, double s) {
  const std::vector<double> &arc = g.arcLength;
  const std::size_t n = core.points.size();
  const std::size_t j = std::min<std::size_t>(
    n - 2, std::size_t(std::max<long>(
             0, long(std::upper_bound(arc.begin(), arc.end(), s) - arc.begin()) - 1)));
  const double l = arc[j + 1] - arc[j];
  const double w = l > 0.0 ? std::clamp((s - arc[j]) / l, 0.0, 1.0) : 0.0;
  CoreFrame f;
  f.origin = (1.0 - w) * core.points[j] + w * core.points[j + 1];
  f.tangent = glm::normalize((1.0 - w) * g.tangent[j] + w * g.tangent[j + 1]);
  const Vec3 nrm = (1.0 - w) * g.normal[j] + w * g.normal[j + 1];
  f.normal = glm::normalize(nrm - glm::dot(nrm, f.tangent) * f.tangent);
  f.binormal = glm::cross(f.tangent, f.normal);
  return f;
}

} // namespace

SweptSurface sweepFunnel(const Filament &core, const FilamentGeometry &geometry,
                         const ProfileKeyframes &profile, double t, int ringPoints,
                         int ringsPerSegment) {
  if (core.points.size() < 2)
    throw Error("funnel: the core has fewer than two vertices");
  ringPoints = std::max(3, ringPoints);
  ringsPerSegment = std::max(1, ringsPerSegment);
  SweptSurface s;
  s.ringPoints = ringPoints;
  s.rings = int(core.points.size() - 1) * ringsPerSegment + 1;
  s.points.reserve(std::size_t(s.rings) * std::size_t(ringPoints));
  s.height.reserve(s.points.capacity());
  const double length = geometry.arcLength.back();
  for (int k = 0; k < s.rings; ++k) {
    const double z = length * double(k) / double(s.rings - 1);
    const CoreFrame f = frameAt(core, geometry, z);
    const double r = profile.radius(t, z);
    for (int a = 0; a < ringPoints; ++a) {
      const double phi = 2.0 * kPi * double(a) / double(ringPoints);
      s.points.push_back(f.origin + r * (std::cos(phi) * f.normal + std::sin(phi) * f.binormal));
      s.height.push_back(z);
    }
  }
  return s;
}

std::vector<Vec3> glyphLattice(const Filament &core, const FilamentGeometry &geometry,
                               const ProfileKeyframes &profile, double t, int levels,
                               const std::vector<double> &radiusFractions, int angles) {
  std::vector<Vec3> pts;
  if (core.points.size() < 2 || levels < 1 || angles < 1)
    return pts;
  const double length = geometry.arcLength.back();
  for (int k = 0; k < levels; ++k) {
    // Levels at the centres of `levels` equal slices of the core.
    const double z = length * (double(k) + 0.5) / double(levels);
    const CoreFrame f = frameAt(core, geometry, z);
    const double r = profile.radius(t, z);
    for (double fraction : radiusFractions) {
      for (int a = 0; a < angles; ++a) {
        const double phi = 2.0 * kPi * (double(a) + 0.5 * (k % 2)) / double(angles);
        pts.push_back(f.origin +
                      fraction * r * (std::cos(phi) * f.normal + std::sin(phi) * f.binormal));
      }
    }
  }
  return pts;
}

} // namespace tf
