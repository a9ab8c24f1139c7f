// TwisterForge engine: the ground plane and the image filament it implies (theory.md §2).
//
// No flow through the ground: every vertex is mirrored, q' = q − 2((q − g)·n) n, and every
// image segment gets the REVERSED orientation (the image of A→B is B'→A'), same Γ. On flat
// ground the plane is z = 0; on a terrain it is the tangent plane under the base.
#pragma once

#include "Vec.h"

namespace tf {

struct GroundPlane {
  Vec3 point{0.0, 0.0, 0.0};   ///< g, a point of the plane
  Vec3 normal{0.0, 0.0, 1.0};  ///< n, unit normal pointing into the air

  /// Signed height of q above the plane.
  double height(const Vec3 &q) const { return glm::dot(q - point, normal); }
  /// The mirror image q'.
  Vec3 reflect(const Vec3 &q) const { return q - 2.0 * height(q) * normal; }
  /// The foot of q on the plane.
  Vec3 project(const Vec3 &q) const { return q - height(q) * normal; }
  /// v without its component along the normal.
  Vec3 tangential(const Vec3 &v) const { return v - glm::dot(v, normal) * normal; }
};

} // namespace tf
