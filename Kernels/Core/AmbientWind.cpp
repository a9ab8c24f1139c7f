// TwisterForge engine: the ambient wind W(t) (theory.md §3.3), blended like the profiles.
#include "Core/AmbientWind.h"

#include "Funnel/ProfileKeyframes.h"

#include <algorithm>
#include <array>

namespace tf {

Vec3 ambientWind(const Vec3 &constant, const std::vector<WindKeyframe> &keyframes, double t) {
  const std::size_t n = keyframes.size();
  if (n == 0)
    return constant;
  if (!(t > keyframes.front().time)) // also a single keyframe: hold the first
    return keyframes.front().wind;
  if (t >= keyframes.back().time) // hold the last
    return keyframes.back().wind;
  // t_i <= t < t_{i+1}, 0 <= i <= n-2.
  const auto above = std::upper_bound(keyframes.begin(), keyframes.end(), t,
                                      [](double v, const WindKeyframe &k) { return v < k.time; });
  const std::size_t i = std::size_t(above - keyframes.begin()) - 1;
  const double w = (t - keyframes[i].time) / (keyframes[i + 1].time - keyframes[i].time);
  const std::array<double, 4> c = catmullRomWeights(w);
  const std::size_t k[4] = {i > 0 ? i - 1 : i, i, i + 1, std::min(i + 2, n - 1)};
  Vec3 sum(0.0);
  for (int j = 0; j < 4; ++j)
    sum += c[std::size_t(j)] * keyframes[k[j]].wind;
  return sum;
}

} // namespace tf
