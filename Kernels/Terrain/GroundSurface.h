// TwisterForge engine: the ground as a surface that can be queried (theory.md §5).
//
// One interface for every user of the ground on the host: the core's anchoring (the tangent
// plane under the base, GroundPlane.h), particle and debris collisions (a segment against the
// surface) and seeding on the surface. Three implementations: PlaneSurface (the "plane" terrain,
// flat or tilted, closed form), the triangulated height field of the "heightfield" terrain
// (Terrain.h: CGAL TIN queried through Embree) and the "sea" (Sea.h: travelling waves, a
// surface at one time that its owner moves on). Host only: device kernels use a flat form of
// the same data.
#pragma once

#include "Core/GroundPlane.h"
#include "Vec.h"

#include <array>
#include <cmath>
#include <vector>

namespace tf {

/// Where a segment first meets the ground.
struct GroundHit {
  double t = 0.0;          ///< fraction along the segment a→b, in [0, 1]
  Vec3 point{0.0};         ///< a + t (b − a), on the surface
  Vec3 normal{0.0, 0.0, 1.0}; ///< the surface's smooth unit normal there, pointing into the air
};

class GroundSurface {
public:
  virtual ~GroundSurface() = default;

  /// The surface's height above (x, y) and its smooth unit normal (pointing up, n_z > 0).
  /// False when (x, y) lies outside the surface's xy extent (z and normal are then untouched).
  virtual bool heightAt(double x, double y, double &z, Vec3 &normal) const = 0;

  /// The first point where the segment a→b crosses the surface going from the air into the
  /// ground (a above the surface, b below it). False when it does not cross.
  virtual bool intersect(const Vec3 &a, const Vec3 &b, GroundHit &hit) const = 0;

  /// For the rigid solids' static collider (Solids.h): true, with the plane, when the surface
  /// is a plane; otherwise false.
  virtual bool asPlane(GroundPlane &) const { return false; }

  /// For the rigid solids' static collider: the surface as a triangle mesh (vertices and
  /// index triples), when it has one; false otherwise (the default).
  virtual bool meshTriangles(std::vector<Vec3> &, std::vector<std::array<int, 3>> &) const {
    return false;
  }

  /// The tangent plane of the surface under (x, y); false outside the xy extent.
  bool tangentPlane(double x, double y, GroundPlane &plane) const {
    double z = 0.0;
    Vec3 n{0.0, 0.0, 1.0};
    if (!heightAt(x, y, z, n)) {
      return false;
    }
    plane.point = Vec3(x, y, z);
    plane.normal = n;
    return true;
  }

  /// Signed vertical distance of q above the surface (−inf outside the xy extent).
  double heightAbove(const Vec3 &q) const {
    double z = 0.0;
    Vec3 n{0.0, 0.0, 1.0};
    if (!heightAt(q.x, q.y, z, n)) {
      return -INFINITY;
    }
    return q.z - z;
  }
};

/// The "plane" terrain: an infinite plane (flat ground z = 0 by default, or tilted).
class PlaneSurface final : public GroundSurface {
public:
  PlaneSurface() = default;
  /// `plane.normal` must be a unit vector with n_z > 0 (a plane that is not vertical).
  explicit PlaneSurface(const GroundPlane &plane) : plane_(plane) {}

  const GroundPlane &plane() const { return plane_; }

  bool heightAt(double x, double y, double &z, Vec3 &normal) const override {
    const Vec3 &n = plane_.normal;
    const Vec3 &g = plane_.point;
    // n · ((x, y, z) − g) = 0 solved for z.
    z = g.z - (n.x * (x - g.x) + n.y * (y - g.y)) / n.z;
    normal = n;
    return true;
  }

  bool asPlane(GroundPlane &plane) const override {
    plane = plane_;
    return true;
  }

  bool intersect(const Vec3 &a, const Vec3 &b, GroundHit &hit) const override {
    const double ha = plane_.height(a);
    const double hb = plane_.height(b);
    if (!(ha >= 0.0 && hb < 0.0)) {
      return false;
    }
    const double t = ha / (ha - hb);
    hit.t = t;
    hit.point = a + t * (b - a);
    hit.normal = plane_.normal;
    return true;
  }

private:
  GroundPlane plane_;
};

} // namespace tf
