// TwisterForge engine: the local induction approximation (LIA) at a filament vertex (theory.md §2).
//
// With e₋ = q_i − q_{i−1}, e₊ = q_{i+1} − q_i and ℓ∓ their lengths, the discrete curvature
// binormal (the circumscribed-circle curvature κ times the binormal b) is
//
//   κb_i ≈ 2 e₋ × e₊ / ( ℓ₋ ℓ₊ (ℓ₋ + ℓ₊) )
//
// and the self-induced velocity of the two segments incident on q_i is
//
//   v_LIA(q_i) = Γ/(4π) · κb_i · ln( 2 √(ℓ₋ ℓ₊) / (e^{1/4} a) ).
//
// Together with the Biot–Savart velocity of all other segments this moves a thin ring of
// radius R at Kelvin's speed Γ/(4πR)(ln(8R/a) − 1/4).
//
// A free end q_N has one incident segment (length ℓ). The regularized Biot–Savart integral of
// the curved filament over the arc s ∈ [0, ℓ] from its end, γ(s) ≈ q_N − s t + ½ s² κ n, is
// Γ/(4π) · ½ κb · (asinh(ℓ/δ) − ℓ/√(ℓ² + δ²)) ≈ Γ/(8π) κb ln(2ℓ/(e^{1/4} a)): half the
// two-sided term, with the curvature of the end. The chord's own Biot–Savart velocity at its
// end is zero, so this one-sided LIA is what the end lacks; κb is that of the circle through
// the last three vertices (theory.md §2.3; tested against a quadrature of a quarter ring).
#pragma once

#include "Core/BiotSavart.h"
#include "Vec.h"

#include <cmath>

namespace tf {

/// κb at `cur` from its neighbours; zero when a neighbouring segment has zero length.
inline Vec3 curvatureBinormal(const Vec3 &prev, const Vec3 &cur, const Vec3 &next) {
  const Vec3 em = cur - prev;
  const Vec3 ep = next - cur;
  const double lm = glm::length(em);
  const double lp = glm::length(ep);
  const double denominator = lm * lp * (lm + lp);
  if (denominator <= 0.0)
    return Vec3(0.0);
  return (2.0 / denominator) * glm::cross(em, ep);
}

/// v_LIA at `cur` for circulation gamma and core radius a.
inline Vec3 localInductionVelocity(const Vec3 &prev, const Vec3 &cur, const Vec3 &next,
                                   double gamma, double coreRadius) {
  const double lm = glm::length(cur - prev);
  const double lp = glm::length(next - cur);
  if (lm <= 0.0 || lp <= 0.0)
    return Vec3(0.0);
  const double logTerm = std::log(2.0 * std::sqrt(lm * lp) / (std::exp(0.25) * coreRadius));
  return (gamma / (4.0 * kPi) * logTerm) * curvatureBinormal(prev, cur, next);
}

/// The one-sided v_LIA of a free end `end` whose neighbours along the core are `neighbour`
/// and `second`: Γ/(8π) κb ln(2ℓ/(e^{1/4} a)), ℓ = |end − neighbour|, κb the curvature binormal
/// of the three points taken in the core's order (`baseEnd`: the end is q_0, else q_N).
inline Vec3 endLocalInductionVelocity(const Vec3 &end, const Vec3 &neighbour, const Vec3 &second,
                                      bool baseEnd, double gamma, double coreRadius) {
  const double l = glm::length(end - neighbour);
  if (l <= 0.0)
    return Vec3(0.0);
  const Vec3 kb = baseEnd ? curvatureBinormal(end, neighbour, second)
                          : curvatureBinormal(second, neighbour, end);
  const double logTerm = std::log(2.0 * l / (std::exp(0.25) * coreRadius));
  return (gamma / (8.0 * kPi) * logTerm) * kb;
}

} // namespace tf
