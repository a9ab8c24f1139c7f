// TwisterForge engine: the regularized Biot–Savart law of a straight vortex segment (theory.md §2).
//
// Rosenhead–Moore kernel, integrated exactly along a straight segment A→B (length ℓ, unit
// tangent t). For a point p, with r0 = p − A, r1 = p − B, c = r0 × t, h² = |c|² + δ²:
//
//   v_seg(p) = −Γ/(4π) · c / h² · [ (r0·t)/√(|r0|²+δ²) − (r1·t)/√(|r1|²+δ²) ]
//
// This is ∫ −Γ/(4π) (p − q(s)) × t / (|p − q(s)|² + δ²)^{3/2} ds over the segment; for an
// infinite straight filament it gives Γ/(2πr) at r ≫ δ. Positive Γ turns counter-clockwise
// about t (right-hand rule). A point on the segment's own line gets exactly zero (c = 0).
#pragma once

#include "Vec.h"

#include <cmath>
#include <cstddef>

namespace tf {

/// Velocity induced at p by the straight segment A→B of circulation gamma, regularization δ².
inline Vec3 segmentVelocity(const Vec3 &p, const Vec3 &a, const Vec3 &b, double gamma,
                            double delta2) {
  const Vec3 e = b - a;
  const double length2 = glm::dot(e, e);
  if (length2 <= 0.0)
    return Vec3(0.0);
  const Vec3 t = e / std::sqrt(length2);
  const Vec3 r0 = p - a;
  const Vec3 r1 = p - b;
  const Vec3 c = glm::cross(r0, t);
  const double h2 = glm::dot(c, c) + delta2;
  const double bracket = glm::dot(r0, t) / std::sqrt(glm::dot(r0, r0) + delta2) -
                         glm::dot(r1, t) / std::sqrt(glm::dot(r1, r1) + delta2);
  return (-gamma / (4.0 * kPi) * bracket / h2) * c;
}

/// Velocity induced at p by the polyline pts[0..n-1] (segments pts[j]→pts[j+1], and
/// pts[n-1]→pts[0] when closed), skipping the segments incident on vertex `skipVertex`
/// (pass n or more to skip none).
Vec3 polylineVelocity(const Vec3 &p, const Vec3 *pts, std::size_t n, bool closed, double gamma,
                      double delta2, std::size_t skipVertex);

} // namespace tf
