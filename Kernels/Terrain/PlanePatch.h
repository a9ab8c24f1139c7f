// TwisterForge engine: a square patch of the "plane" terrain, what the Terrain output shows
// of an infinite plane (Documentation/theory.md, "Outputs").
//
// The square lies in the ground plane, centred at the foot of a given point on it (the core's
// base), with half-width h. Its edges run along two unit vectors of the plane,
//
//     e1 = normalize(a × n),   e2 = n × e1,
//
// a = (1, 0, 0) for a plane near the horizontal (|n_z| >= 0.9; flat ground gives e1 = −y,
// e2 = x), a = (0, 0, 1) for a steeper one, so that (e1, e2, n) is a right-handed orthonormal
// frame. The corners are c + h (±e1 ± e2), counter-clockwise seen from the air:
// c − h e1 − h e2, c + h e1 − h e2, c + h e1 + h e2, c − h e1 + h e2, split into the two
// triangles (0, 1, 2) and (0, 2, 3), whose normals are n.
#pragma once

#include "Core/GroundPlane.h"
#include "Vec.h"

#include <array>

namespace tf {

struct PlanePatch {
  std::array<Vec3, 4> corners;                ///< counter-clockwise about the normal
  Vec3 normal{0.0, 0.0, 1.0};                 ///< the plane's unit normal (every corner's)
  std::array<std::array<int, 3>, 2> triangles{{{0, 1, 2}, {0, 2, 3}}}; ///< into corners
};

/// The square of `plane` centred at the foot of `centre` on it, edges 2 `halfWidth` long.
PlanePatch planePatch(const GroundPlane &plane, const Vec3 &centre, double halfWidth);

} // namespace tf
