// TwisterForge engine: the ambient wind W(t) (theory.md §3.3, "Ambient wind").
//
// The wind carries the whole tornado (the paper's v_global): it is added to the velocity of the
// core, the air (particles), debris, solids and Tornado Velocity. It is either one constant
// vector or keyframes (t_i, W_i), t_i strictly increasing, blended in time exactly like the
// profile keyframes (theory.md §3.2, uniform Catmull–Rom; ProfileKeyframes.h catmullRomWeights):
// for t_i <= t < t_{i+1}, with w = (t − t_i) / (t_{i+1} − t_i),
//     W(t) = c0(w) W_{i−1} + c1(w) W_i + c2(w) W_{i+1} + c3(w) W_{i+2},
// a missing W_{i−1} is W_i and a missing W_{i+2} is W_{i+1}; before the first keyframe and after
// the last, that keyframe is held. W is continuous in time (C¹ where the keyframes are evenly
// spaced, as the profiles' blend).
#pragma once

#include "Vec.h"

#include <vector>

namespace tf {

/// One keyframe of "core.wind" in its list form: {"time": t, "wind": [x, y, z]}.
struct WindKeyframe {
  double time = 0.0; ///< t_i (s)
  Vec3 wind{0.0};    ///< W_i (m/s)
};

/// W(t): `constant` when `keyframes` is empty, their blend otherwise (top of this file). The
/// keyframes' times must be strictly increasing (the scene validator checks them).
Vec3 ambientWind(const Vec3 &constant, const std::vector<WindKeyframe> &keyframes, double t);

} // namespace tf
