// TwisterForge engine: smoothing of the core as a physical rate (theory.md §2.6).
//
// The discrete filament (Biot–Savart without the incident segments, plus LIA) carries
// neutrally stable waves down to the segment length. Any local disturbance — the tethered top
// moving with the wind only while its neighbours move with the induced velocity, a remeshing
// split — excites the shortest of them, which never decay: the core keeps its shape to a few
// centimetres but its vertex velocities zig-zag by several m/s (the stripes of a core
// coloured by speed). A fourth-derivative hyperviscosity, part of the core's velocity,
//
//   ∂q/∂t = −ν₄ ∂⁴q/∂s⁴,   ν₄ = σ ℓ⁴ / 16,
//
// discretized on the vertices as  dq_i/dt = −(σ/16) D⁴q_i,  D⁴ the fourth difference
// q_{i−2} − 4 q_{i−1} + 6 q_i − 4 q_{i+1} + q_{i+2}, damps a wave of wavenumber k at the rate
//
//   λ(k) = σ sin⁴(kℓ/2)   (1/s):
//
// the zig-zag (two segments a wave, kℓ = π) at σ, a wave of 16 segments at σ · 1.45e-3, a
// 64-segment wave at σ · 5.7e-6. The rate is per second, so it does not depend on the time
// step: it is integrated with the rest of the velocity by the core's RK4 (σ dt ≤ 0.5, checked
// by the scene's validation, keeps RK4's damping factor a step within 4e-4 of e^{−λ dt}, relative).
//
// D⁴ is written as the second difference of the second differences d_i = q_{i−1} − 2 q_i + q_{i+1},
// D⁴q_i = d_{i−1} − 2 d_i + d_{i+1}; the ends give the d's the polyline lacks:
//   * Mirror (an end anchored on the ground): the filament continues into its image, so
//     d_0 = q₁' − 2 q₀ + q₁ and d_{−1} = M d₁ (q' the mirrored vertex, M = I − 2 n nᵀ). The
//     smoothing is that of the filament and its image together; its normal component at the
//     end vanishes (the end stays on the ground).
//   * Free (a free end): d = 0 at the end and beyond (the polyline continues straight). This
//     is the gradient of ½ Σ |d_i|² over the interior vertices: the smoothing only ever
//     lowers the bending energy, and a straight polyline does not move.
//   * Held (a tethered top): as Free, and the end vertex itself is not moved.
// A closed filament is periodic. The operator is symmetric and never amplifies a wave.
#pragma once

#include "Core/GroundPlane.h"
#include "Vec.h"

#include <vector>

namespace tf {

/// How an open end of the polyline enters the fourth difference (see above).
enum class SmoothingEnd { Mirror, Free, Held };

/// Adds −(rate/16) D⁴q_i to out[i] for every vertex of `pts` (rate σ in 1/s; 0 adds nothing).
/// `ground` is the mirror plane of the Mirror ends; `d2` is scratch.
void addSmoothingVelocity(const std::vector<Vec3> &pts, bool closed, SmoothingEnd base,
                          SmoothingEnd top, const GroundPlane &ground, double rate,
                          std::vector<Vec3> &d2, std::vector<Vec3> &out);

/// λ(k) = σ sin⁴(π / wavelength): the damping rate (1/s) of a wave `wavelength` segments long.
double smoothingDampingRate(double rate, double wavelengthInSegments);

} // namespace tf
