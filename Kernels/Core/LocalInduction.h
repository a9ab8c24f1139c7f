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

} // namespace tf
