// TwisterForge engine: the core's frames and per-vertex geometry (SPEC §3 "Curved core", §6).
//
// Bishop (parallel-transport) frames: segment j has the frame (T_j, N_j, B_j) with T_j its unit
// direction; N_{j+1} is N_j carried by the minimal rotation that takes T_j to T_{j+1}, so the
// frame never twists about the tangent. The frame of a vertex is the geodesic mean of its two
// segment frames, i.e. the first one rotated half way towards the second; an open end takes
// its only segment's frame. The first normal is the world axis least aligned with T_0, made
// perpendicular to it (x for a vertical core).
#pragma once

#include "Filament.h"
#include "Vec.h"

#include <vector>

namespace tf {

struct FilamentGeometry {
  std::vector<Vec3> tangent, normal, binormal; ///< the vertex frames
  std::vector<double> curvature;               ///< |κb| of LocalInduction.h (0 at a free end)
  std::vector<double> arcLength;               ///< from the base along the polyline
};

/// v rotated about the unit axis k by angle theta (Rodrigues).
Vec3 rotateAbout(const Vec3 &v, const Vec3 &k, double theta);

/// The frames, curvature and arc length of f's vertices; `dynamics` supplies the end
/// neighbours (image vertices for anchored ends), so the curvature is the one LIA uses.
FilamentGeometry filamentGeometry(const Filament &f, const FilamentDynamics &dynamics);

} // namespace tf
