// TwisterForge engine: the settings of the particles (the scene's "particles" section).
//
// A section of the scene file (Scene/SceneKeys.h holds its keys' descriptors: key path,
// default, range, unit, help, ParaView property). Each member's default is its initializer;
// the JSON key it comes from is named beside it.
#pragma once

#include <cstdint>

namespace tf {

enum class EmitMode { Base, Core };

/// The kinds of particle (theory.md §4.5; the Particles output's Kind array holds the value):
/// dust lifted at the base (seeded by "emit"), and the condensed moisture that makes the
/// visible funnel, seeded throughout the funnel r <= f(z) along the core.
enum class ParticleKind : std::uint8_t { Dust = 0, Condensation = 1 };
constexpr int kParticleKinds = 2;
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
  double stepInterval = 0.02;
  /// "max_turn" (rad), > 0: within a step, each particle takes the RK2 substeps its own
  /// angular speed needs, so that it turns by at most this per substep (theory.md §4).
  double maxTurn = 0.05;
  /// Not a scene key: > 0 forces this many equal substeps per step instead (the bench's
  /// reference run); 0: sized by max_turn.
  int fixedSubsteps = 0;
};

/// Particles of all kinds seeded per core step: per_step + condensation_per_step.
inline std::int64_t particlesPerStep(const ParticleSettings &s) {
  return std::int64_t(s.perStep) + std::int64_t(s.condensationPerStep);
}

/// The kind of particle `id` (theory.md §4.5): of the P = particlesPerStep ids of each core
/// step, the first per_step are dust and the others condensation, so the kind is a function of
/// the id, id mod P < per_step (no state of its own; the same on every thread, rank and device).
inline ParticleKind particleKindOfId(std::int64_t id, const ParticleSettings &s) {
  const std::int64_t all = particlesPerStep(s);
  if (all <= 0)
    return ParticleKind::Dust;
  std::int64_t r = id % all;
  r = r < 0 ? r + all : r;
  return r < s.perStep ? ParticleKind::Dust : ParticleKind::Condensation;
}
} // namespace tf
