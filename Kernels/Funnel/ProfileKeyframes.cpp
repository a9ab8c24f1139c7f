// TwisterForge engine: Catmull–Rom blend of profile keyframes (theory.md §3.2).
#include "Funnel/ProfileKeyframes.h"

#include "Error.h"
#include "Format.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace tf {

std::array<double, 4> catmullRomWeights(double w) {
  // Coefficients of P0..P3 in the uniform Catmull–Rom polynomial (theory.md §3.2; paper Eq. 12).
  const double w2 = w * w, w3 = w2 * w;
  return {0.5 * (-w + 2.0 * w2 - w3),
          0.5 * (2.0 - 5.0 * w2 + 3.0 * w3),
          0.5 * (w + 4.0 * w2 - 3.0 * w3),
          0.5 * (-w2 + w3)};
}

ProfileKeyframes::ProfileKeyframes(const std::vector<Keyframe> &keyframes) {
  if (keyframes.empty())
    throw Error("keyframes: at least 1 keyframe is required (got 0)");
  times_.reserve(keyframes.size());
  splines_.reserve(keyframes.size());
  for (std::size_t i = 0; i < keyframes.size(); ++i) {
    const std::string key = "keyframes[" + std::to_string(i) + "]";
    const double t = keyframes[i].time;
    std::ostringstream os;
    if (!std::isfinite(t)) {
      os << key << ".time: must be finite (got " << formatNumber(t) << ")";
      throw Error(os.str());
    }
    if (i > 0 && !(t > times_.back())) {
      os << key << ".time: must be > keyframes[" << i - 1 << "].time = " << formatNumber(times_.back())
         << " (times strictly increasing; got " << formatNumber(t) << ")";
      throw Error(os.str());
    }
    times_.push_back(t);
    splines_.emplace_back(keyframes[i].points, key + ".profile");
  }
}

void ProfileKeyframes::weights(double t, std::size_t k[4], double c[4]) const {
  const std::size_t n = times_.size();
  for (int j = 0; j < 4; ++j) {
    k[j] = 0;
    c[j] = 0.0;
  }
  if (!(t > times_.front())) { // also a single keyframe: hold the first (theory.md §3.2)
    c[1] = 1.0;
    return;
  }
  if (t >= times_.back()) { // hold the last
    k[1] = n - 1;
    c[1] = 1.0;
    return;
  }
  // t_i <= t < t_{i+1}, 0 <= i <= n-2 (binary search).
  const std::size_t i =
      static_cast<std::size_t>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()) - 1;
  const double w = (t - times_[i]) / (times_[i + 1] - times_[i]);
  const std::array<double, 4> cw = catmullRomWeights(w);
  // Neighbours f_{t_{i-1}}, f_{t_i}, f_{t_{i+1}}, f_{t_{i+2}}; a missing end one is duplicated.
  k[0] = i > 0 ? i - 1 : i;
  k[1] = i;
  k[2] = i + 1;
  k[3] = std::min(i + 2, n - 1);
  for (int j = 0; j < 4; ++j)
    c[j] = cw[std::size_t(j)];
}

double ProfileKeyframes::blend(double t, double z, double (ProfileSpline::*eval)(double) const) const {
  std::size_t k[4];
  double c[4];
  weights(t, k, c);
  if (c[0] == 0.0 && c[1] == 1.0 && c[2] == 0.0 && c[3] == 0.0)
    return (splines_[k[1]].*eval)(z); // a held keyframe (or w = 0): its value, no round-off
  double sum = 0.0;
  for (int j = 0; j < 4; ++j)
    if (c[j] != 0.0)
      sum += c[j] * (splines_[k[j]].*eval)(z);
  return sum;
}

int ProfileKeyframes::extension(double t, bool top, double slope[4], double length[4]) const {
  std::size_t k[4];
  double c[4];
  weights(t, k, c);
  const double end = top ? zMax() : zMin();
  int terms = 0;
  for (int j = 0; j < 4; ++j) {
    if (c[j] == 0.0)
      continue;
    // Beyond the common end, keyframe k continues as its own extension from there: its slope
    // at `end` fades with its own length (e^{−(u + d)/h} = e^{−d/h} e^{−u/h}).
    const ProfileSpline &f = splines_[k[j]];
    const double s = c[j] * f.slope(end), h = f.extensionLength(top);
    int m = 0;
    while (m < terms && length[m] != h)
      ++m;
    if (m == terms) {
      slope[terms] = 0.0;
      length[terms] = h;
      ++terms;
    }
    slope[m] += s;
  }
  return terms;
}

double ProfileKeyframes::radius(double t, double z) const {
  return blend(t, z, &ProfileSpline::radius);
}

double ProfileKeyframes::slope(double t, double z) const {
  return blend(t, z, &ProfileSpline::slope);
}

std::vector<Vec2> ProfileKeyframes::sampled(double t, double zMin, double zMax, int n) const {
  if (n < 2)
    throw Error("profile samples: n must be >= 2 (got " + std::to_string(n) + ")");
  if (!std::isfinite(zMin) || !std::isfinite(zMax) || !(zMax > zMin)) {
    std::ostringstream os;
    os << "profile samples: need finite zMin < zMax (got zMin = " << formatNumber(zMin)
       << ", zMax = " << formatNumber(zMax) << ")";
    throw Error(os.str());
  }
  std::vector<Vec2> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double z = (k == n - 1) ? zMax : zMin + (zMax - zMin) * k / (n - 1);
    out.emplace_back(z, radius(t, z));
  }
  return out;
}

double ProfileKeyframes::zMin() const {
  double v = splines_.front().zMin();
  for (const ProfileSpline &s : splines_)
    v = std::min(v, s.zMin());
  return v;
}

double ProfileKeyframes::zMax() const {
  double v = splines_.front().zMax();
  for (const ProfileSpline &s : splines_)
    v = std::max(v, s.zMax());
  return v;
}

} // namespace tf
