// TwisterForge engine: funnel profiles keyframed over time (theory.md §3.2).
//
// Profiles f_{t_i} at times t_i (strictly increasing) are blended with uniform Catmull–Rom
// (theory.md §3.2; paper §5.3 Eq. 12). For t_i <= t < t_{i+1}, with
// w = (t - t_i) / (t_{i+1} - t_i),
//     f_t(z) = c0(w) f_{t_{i-1}}(z) + c1(w) f_{t_i}(z) + c2(w) f_{t_{i+1}}(z) + c3(w) f_{t_{i+2}}(z),
// where a missing f_{t_{i-1}} is f_{t_i} and a missing f_{t_{i+2}} is f_{t_{i+1}}. Before the
// first keyframe and after the last, that keyframe is held. The FUNCTIONS are blended (each
// keyframe's spline evaluated at z), not their control points, so keyframes may have different
// point counts and z ranges (each keyframe continues beyond its ends with its own C¹ extension,
// ProfileSpline.h, so the blend is C¹ in z everywhere).
//
// Catmull–Rom overshoots (c0, c3 < 0), so for very different neighbouring keyframes the blended
// radius can be smaller than every keyframe's radius, even <= 0; nothing is clamped, callers
// can check sampled().
#pragma once

#include "Funnel/ProfileSpline.h"
#include "Vec.h"

#include <array>
#include <vector>

namespace tf {

/// Uniform Catmull–Rom weights (c0, c1, c2, c3) at w in [0, 1] (theory.md §3.2; paper §5.3 Eq. 12):
///     p(w) = ½[2P1 + (−P0 + P2) w + (2P0 − 5P1 + 4P2 − P3) w² + (−P0 + 3P1 − 3P2 + P3) w³]
///          = c0 P0 + c1 P1 + c2 P2 + c3 P3.
/// They sum to 1 for every w, and (c0, c1, c2, c3) = (0, 1, 0, 0) at w = 0, (0, 0, 1, 0) at w = 1.
std::array<double, 4> catmullRomWeights(double w);

class ProfileKeyframes {
public:
  struct Keyframe {
    double time = 0.0;         ///< t_i (s)
    std::vector<Vec2> points;  ///< control points (z, r) of f_{t_i}, see ProfileSpline
  };

  /// At least one keyframe, times finite and strictly increasing, each profile valid for
  /// ProfileSpline. tf::Error names "keyframes", "keyframes[i].time" or "keyframes[i].profile".
  explicit ProfileKeyframes(const std::vector<Keyframe> &keyframes);

  /// Blended radius f_t(z).
  double radius(double t, double z) const;
  /// Blended slope ∂f_t/∂z (the same blend of the keyframes' analytic slopes).
  double slope(double t, double z) const;

  /// The blended profile beyond zMax() (top = true) or below zMin(), as at most 4 terms of
  /// the keyframes' extensions (ProfileSpline.h): with u >= 0 the distance beyond that end,
  ///     f_t = f_t(end) ± Σ_k slope[k] length[k] (1 − e^{−u/length[k]}),
  ///     ∂f_t/∂z = Σ_k slope[k] e^{−u/length[k]}   (+ above the top, − below the base),
  /// exactly radius(t, z) and slope(t, z) there; terms of equal length are merged. Returns the
  /// number of terms (1 to 4).
  int extension(double t, bool top, double slope[4], double length[4]) const;

  /// n >= 2 samples (z, f_t(z)), z evenly spaced from zMin to zMax (finite, zMax > zMin):
  /// the blended profile at time t, e.g. for the Profile output table.
  std::vector<Vec2> sampled(double t, double zMin, double zMax, int n) const;

  /// Smallest / largest control-point z over all keyframes.
  double zMin() const;
  double zMax() const;

  std::size_t size() const { return splines_.size(); }
  const std::vector<double> &times() const { return times_; }
  const ProfileSpline &keyframe(std::size_t i) const { return splines_.at(i); }

private:
  /// The keyframes k[j] and their weights c[j] at t (j < 4; c = 1 for a held end keyframe).
  void weights(double t, std::size_t k[4], double c[4]) const;
  /// Σ_k c_k(w) eval(f_k, z) over the four keyframes around t (or the held end keyframe).
  double blend(double t, double z, double (ProfileSpline::*eval)(double) const) const;

  std::vector<double> times_;
  std::vector<ProfileSpline> splines_;
};

} // namespace tf
