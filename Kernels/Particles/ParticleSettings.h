// TwisterForge engine: the settings of the particles (the scene's "particles" section).
//
// A section of the scene file (Scene/SceneKeys.h holds its keys' descriptors: key path,
// default, range, unit, help, ParaView property). Each member's default is its initializer;
// the JSON key it comes from is named beside it.
#pragma once

#include <algorithm>
#include <cstdint>

namespace tf {

enum class EmitMode { Base, Core };

/// The kinds of particle (theory.md §4.5, §4.7; the Particles output's Kind array holds the
/// value): dust lifted at the base (seeded by "emit"), the condensed moisture that makes the
/// visible funnel, seeded throughout the funnel r <= f(z) along the core, and a fire's hot gas:
/// flame seeded in the burning disk at the base and the smoke it gives off.
enum class ParticleKind : std::uint8_t { Dust = 0, Condensation = 1, Flame = 2, Smoke = 3 };
constexpr int kParticleKinds = 4;
/// The kinds the Density output grids (theory.md §4.5): dust and condensation.
constexpr int kDensityKinds = 2;
enum class DeviceMode { Auto, Cpu, Gpu };

/// "particles": seeding and advection (theory.md §4).
struct ParticleSettings {
  int perStep = 4;               ///< "per_step": dust particles seeded per step, >= 0
  int max = 150000;              ///< "max": dust particle cap, >= 0
  double lifetime = 6.0;         ///< "lifetime" (s) of a dust particle, > 0
  /// "condensation_per_step": condensation particles seeded per step in the funnel, >= 0
  int condensationPerStep = 25;
  int condensationMax = 150000;       ///< "condensation_max": their cap, >= 0
  double condensationLifetime = 20.0; ///< "condensation_lifetime" (s), > 0
  /// "density_resolution": grid points along each axis of the Density output (0: none).
  int densityResolution = 128;
  std::uint64_t seed = 1;        ///< "seed": random seed, >= 0
  EmitMode emit = EmitMode::Base;///< "emit": "base" | "core"
  double emitRadiusFactor = 1.0; ///< "emit_radius_factor": k in r < k f(z), > 0
  DeviceMode device = DeviceMode::Auto; ///< "device": "auto" | "cpu" | "gpu"
  /// "step_interval" (s), > 0: the particles' step, a whole number of core steps (rounded,
  /// at least one), cut at frames (theory.md §4, "Particle steps sized by need").
  double stepInterval = 0.04;
  /// "max_turn" (rad), > 0: within a step, each particle takes the substeps its own angular
  /// speed needs, so that it turns by at most this per substep (theory.md §4).
  double maxTurn = 0.25;
  /// "flame_per_step": flame particles seeded per step in the burning disk (theory.md §4.7), >= 0
  int flamePerStep = 0;
  int flameMax = 100000;         ///< "flame_max": their cap, >= 0
  double flameLifetime = 1.5;    ///< "flame_lifetime" (s), > 0
  /// "smoke_per_step": smoke particles seeded per step where the flame is strongest, >= 0
  int smokePerStep = 0;
  int smokeMax = 100000;         ///< "smoke_max": their cap, >= 0
  double smokeLifetime = 15.0;   ///< "smoke_lifetime" (s), > 0
  double fireRadius = 5.0;       ///< "fire_radius" (m): the burning disk around the base, > 0
  double fireTemperature = 800.0; ///< "fire_temperature" (K): the largest T₀ − T_a, > 0
  double ambientTemperature = 293.15; ///< "ambient_temperature" T_a (K), > 0
  double coolingTime = 2.0;      ///< "cooling_time" τ (s): T − T_a decays as e^{−t/τ}, > 0
  double flameTime = 0.5;        ///< "flame_time" τ_F (s): the flame decays as e^{−t/τ_F}, > 0
  double buoyancy = 0.01;        ///< "buoyancy" b ((m/s)/K): rise speed b (T − T_a), >= 0
  double fireNoiseScale = 2.0;   ///< "fire_noise_scale" (m): the noise's length scale, > 0
  double fireNoiseTime = 1.0;    ///< "fire_noise_time" (s): the noise's time scale, > 0
  /// Not a scene key: > 0 forces this many equal substeps per step instead (the bench's
  /// reference run); 0: sized by max_turn.
  int fixedSubsteps = 0;
};

/// Particles of all kinds seeded per core step: per_step + condensation_per_step +
/// flame_per_step + smoke_per_step.
inline std::int64_t particlesPerStep(const ParticleSettings &s) {
  return std::int64_t(s.perStep) + std::int64_t(s.condensationPerStep) +
         std::int64_t(s.flamePerStep) + std::int64_t(s.smokePerStep);
}

/// The seeds per core step of each kind, in the id layout's order (dust, condensation, flame,
/// smoke).
inline void particlesPerStepOfKinds(const ParticleSettings &s, std::int64_t out[kParticleKinds]) {
  out[0] = s.perStep;
  out[1] = s.condensationPerStep;
  out[2] = s.flamePerStep;
  out[3] = s.smokePerStep;
}

/// The caps of flame and smoke, counted only when the kind is seeded (a scene without fire
/// reserves nothing for them; theory.md §4.7).
inline int flameCap(const ParticleSettings &s) { return s.flamePerStep > 0 ? s.flameMax : 0; }
inline int smokeCap(const ParticleSettings &s) { return s.smokePerStep > 0 ? s.smokeMax : 0; }

/// The caps of the kinds, in the id layout's order (dust, condensation, flame, smoke; a kind
/// that is not seeded has none).
inline void particleCapsOfKinds(const ParticleSettings &s, std::int64_t out[kParticleKinds]) {
  out[0] = std::max(s.max, 0);
  out[1] = std::max(s.condensationMax, 0);
  out[2] = std::max(flameCap(s), 0);
  out[3] = std::max(smokeCap(s), 0);
}

/// The lifetimes of the kinds (s), in the id layout's order.
inline void particleLifetimesOfKinds(const ParticleSettings &s, double out[kParticleKinds]) {
  out[0] = s.lifetime;
  out[1] = s.condensationLifetime;
  out[2] = s.flameLifetime;
  out[3] = s.smokeLifetime;
}

/// Whether the run has a fire (flame or smoke particles): only then do particles carry the
/// fire's scalars (theory.md §4.7), 8 bytes more state each.
inline bool fireEnabled(const ParticleSettings &s) {
  return flameCap(s) > 0 || smokeCap(s) > 0;
}

/// The kind of the index r = id mod P within a core step's P ids: the first per_step are dust,
/// then condensation_per_step condensation, flame_per_step flame and smoke_per_step smoke.
inline ParticleKind particleKindOfIndex(std::int64_t r, const ParticleSettings &s) {
  std::int64_t end = s.perStep;
  if (r < end)
    return ParticleKind::Dust;
  end += s.condensationPerStep;
  if (r < end)
    return ParticleKind::Condensation;
  end += s.flamePerStep;
  return r < end ? ParticleKind::Flame : ParticleKind::Smoke;
}

/// The kind of particle `id` (theory.md §4.5): of the P = particlesPerStep ids of each core
/// step, the first per_step are dust, the next condensation_per_step condensation, then flame
/// and smoke (particleKindOfIndex), so the kind is a function of the id (no state of its own;
/// the same on every thread, rank and device). Without fire, id mod P < per_step is dust.
inline ParticleKind particleKindOfId(std::int64_t id, const ParticleSettings &s) {
  const std::int64_t all = particlesPerStep(s);
  if (all <= 0)
    return ParticleKind::Dust;
  std::int64_t r = id % all;
  r = r < 0 ? r + all : r;
  return particleKindOfIndex(r, s);
}
} // namespace tf
