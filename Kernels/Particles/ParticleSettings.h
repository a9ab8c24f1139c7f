// TwisterForge engine: the settings of the particles (the scene's "particles" section).
//
// A section of the scene file (Scene/SceneKeys.h holds its keys' descriptors: key path,
// default, range, unit, help, ParaView property). Each member's default is its initializer;
// the JSON key it comes from is named beside it.
#pragma once

#include <cstdint>

namespace tf {

enum class EmitMode { Base, Core };
enum class DeviceMode { Auto, Cpu, Gpu };

/// "particles": seeding and advection (theory.md §4).
struct ParticleSettings {
  int perStep = 4;               ///< "per_step": particles seeded per step, >= 0
  int max = 150000;              ///< "max": particle cap, >= 0
  double lifetime = 6.0;         ///< "lifetime" (s), > 0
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
} // namespace tf
