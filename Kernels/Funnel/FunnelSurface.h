// TwisterForge engine: the funnel surface and the velocity-glyph lattice (theory.md §6).
//
// The funnel surface is the profile r = f_t(z) swept around the curved core: a generalized
// cylinder whose ring at arc length z is the circle of radius f_t(z) around the smooth core
// curve, in the plane of the log-space interpolated Bishop frame there (CoreCurve.h:
// coreCurveFrame), so the sweep has no twist and is exactly the flow's Ψ = 0 stream surface.
// Both take the core and the profile at time t from the flow snapshot (FunnelFlow.h).
// The glyph lattice is a set of sample points around the core — rings at fractions of the
// funnel radius at several heights — at which the caller evaluates the flow for Glyph.
#pragma once

#include "Core/FilamentFrames.h"
#include "Funnel/FlowField.h"
#include "Vec.h"

#include <vector>

namespace tf {

/// A ring-major quad grid: ring k holds points [k·ringPoints, (k+1)·ringPoints), periodic in
/// the angle; `height` is the arc length z of each point's ring.
struct SweptSurface {
  int rings = 0;
  int ringPoints = 0;
  std::vector<Vec3> points;
  std::vector<double> height;
};

/// Sweeps f_t around the core: one ring per core vertex, subdivided `ringsPerSegment` times
/// along each segment (the frame interpolated between the vertex frames), `ringPoints`
/// points per ring (>= 3).
SweptSurface sweepFunnel(const FlowField &flow, const FilamentGeometry &geometry,
                         int ringPoints = 48, int ringsPerSegment = 2);

/// Sample points for velocity glyphs: at `levels` heights evenly spaced along the core, rings
/// of `angles` points at each radius fraction × f_t(z).
std::vector<Vec3> glyphLattice(const FlowField &flow, const FilamentGeometry &geometry,
                               int levels = 16,
                               const std::vector<double> &radiusFractions = {0.5, 1.0, 1.5},
                               int angles = 12);

} // namespace tf
