// TwisterForge engine: the settings of the funnel flow (the scene's "funnel" section).
//
// A section of the scene file (Scene/SceneKeys.h holds its keys' descriptors: key path,
// default, range, unit, help, ParaView property). Each member's default is its initializer;
// the JSON key it comes from is named beside it.
#pragma once

#include "Vec.h"

#include <cstdint>
#include <vector>

namespace tf {

enum class SwirlMode { BiotSavart, Local };

/// "core_model": the vortex-core law of the swirl (theory.md §3.3, "Core of maximum wind").
enum class CoreModel { Filament, Rankine, BurgersRott, Vatistas };

/// One profile keyframe: r = f(z) at a time.
struct ProfileKeyframe {
  double time = 0.0;            ///< "time" (s), keyframes strictly increasing in time
  std::vector<Vec2> profile;    ///< "profile": (z, r) pairs, z strictly increasing, r > 0, >= 2 pairs
};

/// "funnel": the stream-function flow around the core (theory.md §3).
struct FunnelSettings {
  double alpha = 600.0;                    ///< "alpha": stream function strength (m²/s), nonzero: > 0 updraft, < 0 downdraft
  SwirlMode swirl = SwirlMode::Local;      ///< "swirl": "biot_savart" | "local"
  CoreModel coreModel = CoreModel::Vatistas; ///< "core_model": "filament" | "rankine" | "burgers_rott" | "vatistas"
  double maxWindRadius = 1.0;              ///< "max_wind_radius": κ, r_c(z) = κ f(z), (0, 10]
  std::vector<ProfileKeyframe> keyframes;  ///< "keyframes": at least one (default: one cone-like profile)
  // The divergence-free turbulence added to the air's velocity (theory.md §3.7, Turbulence.h).
  double turbulenceAmplitude = 0.0;        ///< "turbulence_amplitude": A (m/s), the RMS of |u_turb|, [0, 100]; 0 = off
  double turbulenceLength = 10.0;          ///< "turbulence_length": L (m), the eddies' size, (0, 10000]
  double turbulenceTime = 2.0;             ///< "turbulence_time": T (s), the time the pattern takes to change, (0, 1e6]
  std::uint64_t turbulenceSeed = 0;        ///< "turbulence_seed": the noise's seed
};
} // namespace tf
