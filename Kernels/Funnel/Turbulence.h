// TwisterForge engine: divergence-free turbulence added to the air's velocity (theory.md §3.7).
//
// Curl noise (Bridson, Houriham & Nordenstam, "Curl-noise for procedural fluid flow",
// SIGGRAPH 2007): a vector potential ψ from three channels of the seeded gradient noise
// (GradientNoise.h, theory.md §4.6) at the point in lattice units and the snapshot's phase,
//
//     ψ_c(x) = n_c(x/L, y/L, z/L, t/T),   c = 0, 1, 2,
//
// multiplied by a ramp ρ of the height h above the ground plane, and its curl
//
//     u_turb = (A / C) · L ∇×(ρ ψ) = (A / C) · (ρ ∇_p×n + ρ̂'(h/L) N × n),
//
// ∇_p the gradient in lattice units (the noise's analytic gradient), N the ground's unit normal,
// ρ(h) = ρ̂(h/L) with Bridson's smooth ramp ρ̂(s) = 15/8 s − 10/8 s³ + 3/8 s⁵ on |s| <= 1 and
// sign(s) beyond (C², odd). Properties:
//   - divergence-free by construction: u_turb is a curl (of the modulated potential ρψ, so the
//     ramp keeps it so), ∇·∇×(ρψ) = 0 identically; only the derivatives are analytic, so it
//     holds to round-off (Testing/Cxx/Funnel/TestTurbulence.cpp: central differences);
//   - no flow through the ground: at h = 0, ρ = 0 and u_turb = (A/C) ρ̂'(0) N × n ⟂ N; the
//     tangential part stays (a slip), the normal part grows as h/L above the ground;
//   - A is the RMS of |u_turb| where ρ = 1 (one lattice spacing L or more above the ground):
//     C = kTurbulenceCurlRms, the RMS of |∇_p×n| of the noise, measured once (below);
//   - a pure function of (seed, x, phase): the same bits on every thread, rank and device.
// Everything inline, allocation-free, inside `omp declare target`.
#pragma once

#include "Funnel/FlowField.h"
#include "GradientNoise.h"

namespace tf {

#pragma omp declare target

/// The RMS of |∇_p × (n₀, n₁, n₂)| of gradientNoise4 in lattice units, measured once over
/// 1.2·10⁷ uniform points of [−1000, 1000)⁴ for six seeds: 1.7582 to 1.7597 per seed, mean
/// 1.7588 (each component's RMS 1.015, isotropic). Of |∇_p×n| / C: 99 % of points below 1.90,
/// 99.9 % below 2.27, the largest 3.5. Dividing by it makes A the RMS of |u_turb|.
constexpr double kTurbulenceCurlRms = 1.7588;

/// Bridson's ramp ρ̂(s) = 15/8 s − 10/8 s³ + 3/8 s⁵ for |s| <= 1, ±1 beyond, and its derivative
/// (C²: ρ̂' and ρ̂'' vanish at ±1).
inline double turbulenceRamp(double s, double &slope) {
  if (s >= 1.0 || s <= -1.0) {
    slope = 0.0;
    return s > 0.0 ? 1.0 : -1.0;
  }
  const double s2 = s * s;
  slope = 1.875 - 3.75 * s2 + 1.875 * s2 * s2;
  return s * (1.875 - 1.25 * s2 + 0.375 * s2 * s2);
}

/// u_turb at (x, y, z) (the equations above), into u; zero when ff.turbulenceAmplitude is 0.
inline void turbulenceVelocity(const FlowField &ff, double x, double y, double z, double u[3]) {
  u[0] = u[1] = u[2] = 0.0;
  const double A = ff.turbulenceAmplitude;
  if (A == 0.0)
    return;
  const double L = ff.turbulenceLength;
  const double px = x / L, py = y / L, pz = z / L, pt = ff.turbulencePhase;
  double n[3], g[3][4];
  gradientNoise4Channels3(ff.turbulenceSeed, px, py, pz, pt, n, g); // channels 0, 1, 2
  // ∇_p × n, from the analytic gradients (g[c][j] = ∂n_c/∂p_j).
  double cx = g[2][1] - g[1][2], cy = g[0][2] - g[2][0], cz = g[1][0] - g[0][1];
  if (ff.hasGround) {
    const double *N = ff.groundNormal;
    const double h = (x - ff.groundPoint[0]) * N[0] + (y - ff.groundPoint[1]) * N[1] +
                     (z - ff.groundPoint[2]) * N[2];
    double slope;
    const double rho = turbulenceRamp(h / L, slope);
    // ρ ∇_p×n + ρ̂'(h/L) N × n (L ∇ρ = ρ̂'(h/L) N); from h = L up (ρ = 1, ρ̂' = 0) the free-air
    // field, bit for bit.
    if (rho != 1.0 || slope != 0.0) {
      cx = rho * cx + slope * (N[1] * n[2] - N[2] * n[1]);
      cy = rho * cy + slope * (N[2] * n[0] - N[0] * n[2]);
      cz = rho * cz + slope * (N[0] * n[1] - N[1] * n[0]);
    }
  }
  const double scale = A / kTurbulenceCurlRms;
  u[0] = scale * cx;
  u[1] = scale * cy;
  u[2] = scale * cz;
}

/// v += u_turb(x) (theory.md §3.7) when the snapshot has turbulence; without it v is left
/// alone (the same bits as a flow without the turbulence keys). The flow (FunnelFlow.h) adds
/// it at its sample point, the particle steps (ParticleKernels.h) at the particle's own.
inline void flowAddTurbulence(const FlowField &ff, double px, double py, double pz,
                              double v[3]) {
  if (ff.turbulenceAmplitude == 0.0)
    return;
  double u[3];
  turbulenceVelocity(ff, px, py, pz, u);
  v[0] = v[0] + u[0];
  v[1] = v[1] + u[1];
  v[2] = v[2] + u[2];
}

/// The length that sizes a particle's substeps in the turbulence (ParticleKernels.h
/// rk2SubstepCount, theory.md §4.4): L when the snapshot has turbulence, else 0 (none).
inline double turbulenceSubstepLength(const FlowField &ff) {
  return ff.turbulenceAmplitude != 0.0 ? ff.turbulenceLength : 0.0;
}

#pragma omp end declare target

} // namespace tf
