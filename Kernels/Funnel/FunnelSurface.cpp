#include "Funnel/FunnelSurface.h"

#include "Core/BiotSavart.h"
#include "Funnel/CoreCurve.h"
#include "Error.h"
#include "Funnel/FunnelFlow.h"

#include <algorithm>
#include <cmath>

namespace tf {

namespace {

// The smooth core's frame at arc length s ∈ [0, L].
CurveFrame frameAtArcLength(const FlowField &flow, const FilamentGeometry &g, double s) {
  const std::vector<double> &arc = g.arcLength;
  const std::size_t spans = arc.size() - 1;
  const auto it = std::upper_bound(arc.begin(), arc.end(), s);
  const std::size_t j =
    std::min(spans - 1, std::size_t(std::max<long>(0, long(it - arc.begin()) - 1)));
  const double l = arc[j + 1] - arc[j];
  const double u = l > 0.0 ? std::clamp((s - arc[j]) / l, 0.0, 1.0) : 0.0;
  return coreCurveFrame(flow, g, int(j), u);
}

double radiusAt(const FlowField &flow, double z) {
  double f = 0.0, slope = 0.0;
  profileAt(flow, z, f, slope);
  return f;
}

} // namespace

SweptSurface sweepFunnel(const FlowField &flow, const FilamentGeometry &geometry,
                         int ringPoints, int ringsPerSegment) {
  if (flow.nVertices < 2 || geometry.arcLength.size() != std::size_t(flow.nVertices))
    throw Error("funnel: the core has fewer than two vertices");
  ringPoints = std::max(3, ringPoints);
  ringsPerSegment = std::max(1, ringsPerSegment);
  SweptSurface s;
  s.ringPoints = ringPoints;
  s.rings = (flow.nVertices - 1) * ringsPerSegment + 1;
  s.points.reserve(std::size_t(s.rings) * std::size_t(ringPoints));
  s.height.reserve(s.points.capacity());
  for (int k = 0; k < s.rings; ++k) {
    const int span = std::min(k / ringsPerSegment, flow.nVertices - 2);
    const double u = double(k - span * ringsPerSegment) / double(ringsPerSegment);
    const CurveFrame f = coreCurveFrame(flow, geometry, span, u);
    const double r = radiusAt(flow, f.z);
    for (int a = 0; a < ringPoints; ++a) {
      const double phi = 2.0 * kPi * double(a) / double(ringPoints);
      s.points.push_back(f.point + r * (std::cos(phi) * f.normal + std::sin(phi) * f.binormal));
      s.height.push_back(f.z);
    }
  }
  return s;
}

std::vector<Vec3> glyphLattice(const FlowField &flow, const FilamentGeometry &geometry,
                               int levels, const std::vector<double> &radiusFractions,
                               int angles) {
  std::vector<Vec3> pts;
  if (flow.nVertices < 2 || levels < 1 || angles < 1)
    return pts;
  const double length = geometry.arcLength.back();
  for (int k = 0; k < levels; ++k) {
    // Levels at the centres of `levels` equal slices of the core, rings staggered.
    const CurveFrame f = frameAtArcLength(flow, geometry, length * (k + 0.5) / levels);
    const double r = radiusAt(flow, f.z);
    for (double fraction : radiusFractions) {
      for (int a = 0; a < angles; ++a) {
        const double phi = 2.0 * kPi * (double(a) + 0.5 * (k % 2)) / double(angles);
        pts.push_back(f.point +
                      fraction * r * (std::cos(phi) * f.normal + std::sin(phi) * f.binormal));
      }
    }
  }
  return pts;
}

} // namespace tf
