// TwisterForge engine: preset funnel profiles for the shapes of real tornadoes (theory.md §3.1).
//
// Every preset returns control points (z, r) for ProfileSpline, with z running from 0 (the
// ground) to `height` (the cloud base) and r = baseRadius at z = 0. A shape is a fixed function
// g(s) of the normalized height s = z / height, r = baseRadius * g(s), g(0) = 1:
//
//   cone      g = 1 + 2 s                     narrow at the ground, widening to 3x at the cloud
//   v         g = 1 + 8 s                     strongly widening, 9x at the cloud
//   wedge     g = 1 + 0.5 s²                  wide and squat: meant for baseRadius ~ 0.4 height,
//                                             so the funnel is nearly as wide as it is tall
//   cylinder  g = 1                           rope / stovepipe, constant radius
//   hourglass g = 1 + 0.5 s - 0.65 sin(π s)   wide at ground and cloud, waist 0.58x at s = 0.42
//   c_shape   g = 1 + 0.5 s + 0.8 sin(π s)    bulging outward in the middle (axisymmetric C)
//   shtern    zero level set of Shtern's stream function, see presetProfileShtern()
//
// The analytic shapes are sampled at 9 evenly spaced heights; cone, v and cylinder are straight
// lines, which the natural spline reproduces exactly.
#pragma once

#include "Vec.h"

#include <string>
#include <vector>

namespace tf {

enum class ProfilePreset { Cone, V, Wedge, Cylinder, HourGlass, CShape, Shtern };

/// All presets, in declaration order.
const std::vector<ProfilePreset> &allProfilePresets();
/// "cone", "v", "wedge", "cylinder", "hourglass", "c_shape", "shtern".
std::string profilePresetName(ProfilePreset preset);
/// Inverse of profilePresetName(); throws tf::Error listing the allowed names for any other name.
ProfilePreset profilePresetFromName(const std::string &name);

/// Control points (z, r), z from 0 to height, r(0) = baseRadius. height > 0 and baseRadius > 0
/// (finite), else tf::Error naming "preset.height" / "preset.base_radius".
std::vector<Vec2> presetProfile(ProfilePreset preset, double height, double baseRadius);

/// Default coefficients of the "shtern" preset. With them z(r) rises steeply at small r and
/// flattens as r approaches the root of dz/dr at r = 1.197, so r(z) is a funnel that is narrow
/// at the ground and flares into the cloud (top radius rMax / rMin = 3.14 base radii).
struct ShternDefaults {
  static constexpr double Wc = 1.0;   ///< W_c, the r² (solid-body core) term
  static constexpr double Wp = 0.5;   ///< W_p, the r⁴ term
  static constexpr double Wr = -1.0;  ///< W_r, the r^{Re+2} term
  static constexpr double Re = 3.0;   ///< Reynolds number
  static constexpr double rMin = 0.35;
  static constexpr double rMax = 1.1;
  static constexpr int samples = 12;
};

/// Samples of the zero level set of Shtern's stream function (theory.md §3.1; paper §5.1 Eq. 7):
///     z(r) = (W_c r²/2 + W_p r⁴/4 + W_r r^{Re+2}/(Re+2)) / Re,
/// at `samples` values of r evenly spaced in [rMin, rMax], returned as (z(r), r), unscaled.
/// Requires finite coefficients, Re finite and nonzero (Re > 0: Shtern's updraft; Re < 0: a
/// vortex sink, for a downdraft α < 0; at Re = −2 the r^{Re+2}/(Re+2) term is its limit ln r),
/// 0 < rMin < rMax, samples >= 2, and z strictly increasing in r over the samples (so
/// r = f(z) is a function); tf::Error otherwise.
///
/// The "shtern" preset uses ShternDefaults and scales the samples (z_k, r_k) to
///     z = (z_k - z_0) / (z_{last} - z_0) * height,    r = r_k / rMin * baseRadius,
/// i.e. the ground is the level of r = rMin and the cloud base that of r = rMax.
std::vector<Vec2> presetProfileShtern(double Wc, double Wp, double Wr, double Re, double rMin,
                                      double rMax, int samples);

} // namespace tf
