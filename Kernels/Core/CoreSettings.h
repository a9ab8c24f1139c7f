// TwisterForge engine: the settings of the vortex-filament core (the scene's "core" section).
//
// A section of the scene file (Scene/SceneKeys.h holds its keys' descriptors: key path,
// default, range, unit, help, ParaView property). Each member's default is its initializer;
// the JSON key it comes from is named beside it.
#pragma once

#include "Core/AmbientWind.h"
#include "Vec.h"

#include <vector>

namespace tf {

/// How the control points of "core.points" are turned into a curve.
enum class CurveInterpolation { Spline, Polyline };

/// Where the core's base (its first point) is: on the ground (anchored there, whatever the
/// height the sketch gave it), or aloft (a funnel cloud that has not touched down: free).
enum class CoreBase { Ground, Aloft };

/// What the top end of the core does (when it is not on the ground).
enum class TopMode { Tethered, Free };

/// "core": the vortex filament (theory.md §2).
struct CoreSettings {
  std::vector<Vec3> points;              ///< "points": control points, base first (>= 2, no two consecutive coincident)
  CurveInterpolation interpolation = CurveInterpolation::Spline; ///< "interpolation": "spline" | "polyline"
  bool closed = false;                   ///< "closed": a closed filament (ring); validation cases
  int segments = 64;                     ///< "segments": segments after arc-length resampling
  double circulation = 20000.0;          ///< "circulation": Gamma (m^2/s), nonzero, sign = sense of rotation
  double coreRadiusFraction = 5e-4;      ///< "core_radius_fraction": a / L (L = initial length)
  bool selfAdvection = true;             ///< "self_advection": false = static core (wind only)
  Vec3 wind{8.0, 3.0, 0.0};              ///< "wind": constant wind velocity (m/s), the vector form
  std::vector<WindKeyframe> windKeyframes; ///< "wind" as a list of {time, wind}; empty: the constant `wind`
  CoreBase base = CoreBase::Ground;      ///< "base": "ground" | "aloft"
  TopMode top = TopMode::Tethered;       ///< "top": "tethered" | "free"
  double smoothing = 4.0;                ///< "smoothing": σ (1/s), the zig-zag's damping rate (theory.md §2.6); 0 = off
  // The suction vortices (theory.md §2.8): secondary filaments orbiting inside the core of
  // maximum wind.
  int suctionVortices = 0;               ///< "suction_vortices": how many, 0..6 (0: none)
  double suctionCirculationFraction = 0.15; ///< "suction_circulation_fraction": Γ_s / Γ, (0, 1]
  double suctionRadius = 0.6;            ///< "suction_radius": their orbit radius R as a fraction of r_c(z) = κ f(z), (0, 1]
  double suctionCoreRadius = 5.0;        ///< "suction_core_radius": r_s (m), where a suction vortex's own wind peaks
};
} // namespace tf
