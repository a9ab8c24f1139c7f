// TwisterForge engine: the scalars a fire's particles carry (theory.md §4.7): temperature and
// flame intensity, their initial values from the seeded noise field (GradientNoise.h), their
// decay, and the buoyant rise they give.
//
// A flame or smoke particle stores two floats, fixed at its seed: θ₀ = T₀ − T_a, its initial
// temperature excess (K), and F₀, its initial flame intensity (0..1). Everything else is a
// closed form of its age t (Newtonian cooling, dT/dt = −(T − T_a)/τ):
//
//   T(t) = T_a + θ₀ e^{−t/τ},   F(t) = F₀ e^{−t/τ_F},
//
// and its buoyant rise speed is proportional to the excess, w_b = b (T − T_a), so over a step
// [t, t + h] it rises by the exact integral
//
//   Δz = ∫ b θ₀ e^{−s/τ} ds = b θ₀ τ (e^{−t/τ} − e^{−(t+h)/τ}),
//
// whose sum over the steps telescopes: in still air z(t) = z₀ + w₀ τ (1 − e^{−t/τ}), w₀ = b θ₀,
// for any step size. The initial values at the seed point p (m) and seed time t_s (s):
//
//   θ₀ = ΔT · clamp(½ + n_T, 0, 1),   F₀ = clamp(½ + n_F, 0, 1)   (F₀ = 0 for smoke),
//
// n_c = gradientNoise4(seed, c, p/L, t_s/τ_n) of channel c (kFireChannelTemperature,
// kFireChannelFlame), L = particles.fire_noise_scale, τ_n = particles.fire_noise_time.
//
// Everything is inline, stateless and allocation-free, inside `omp declare target`: the same
// numbers on the host and on a device, on every thread and rank.
#pragma once

#include "GradientNoise.h"

#include <cmath>
#include <cstdint>

namespace tf {

#pragma omp declare target

/// The noise channels of the fire's scalars (GradientNoise.h: independent fields of one seed).
constexpr std::uint32_t kFireChannelTemperature = 16;
constexpr std::uint32_t kFireChannelFlame = 17;

/// clamp(½ + n, 0, 1): the noise's value as a fraction.
inline double fireNoiseFraction(double n) {
  const double f = 0.5 + n;
  return f < 0.0 ? 0.0 : (f > 1.0 ? 1.0 : f);
}

/// The noise of channel `channel` at point (x, y, z) (m) and time t (s), scales L and τ_n.
inline double fireNoise(std::uint64_t seed, std::uint32_t channel, double x, double y, double z,
                        double t, double scale, double timeScale) {
  return gradientNoise4(seed, channel, x / scale, y / scale, z / scale, t / timeScale);
}

/// θ₀ = ΔT · clamp(½ + n_T, 0, 1) (K) at (x, y, z, t).
inline double fireInitialExcess(std::uint64_t seed, double x, double y, double z, double t,
                                double scale, double timeScale, double deltaT) {
  return deltaT *
         fireNoiseFraction(fireNoise(seed, kFireChannelTemperature, x, y, z, t, scale, timeScale));
}

/// F₀ = clamp(½ + n_F, 0, 1) at (x, y, z, t).
inline double fireInitialFlame(std::uint64_t seed, double x, double y, double z, double t,
                               double scale, double timeScale) {
  return fireNoiseFraction(fireNoise(seed, kFireChannelFlame, x, y, z, t, scale, timeScale));
}

/// The rise over the step [age, age + h] of a particle of initial excess θ₀ (K): b θ₀ τ
/// (e^{−age/τ} − e^{−(age+h)/τ}) (m).
inline double fireBuoyantRise(double theta0, double age, double h, double buoyancy,
                              double coolingTime) {
  return buoyancy * theta0 * coolingTime *
         (std::exp(-age / coolingTime) - std::exp(-(age + h) / coolingTime));
}

#pragma omp end declare target

} // namespace tf
