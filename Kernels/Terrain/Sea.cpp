// TwisterForge engine: the "sea" terrain. The equations are in Sea.h (theory.md §5.10).
#include "Terrain/Sea.h"

#include "Funnel/FlowField.h"

#include <algorithm>
#include <cstdint>

namespace tf {

double seaOmega(double wavelength, double speed) {
  const double k = 2.0 * kPi / wavelength;
  return speed > 0.0 ? k * speed : std::sqrt(kSeaGravity * k);
}

SeaField seaField(const TerrainSettings &terrain) {
  SeaField sea;
  for (const SeaWave &w : terrain.waves) {
    if (!(w.amplitude > 0.0))
      continue;
    SeaWaveTerm &t = sea.waves[sea.nWaves++];
    const double k = 2.0 * kPi / w.wavelength;
    const double theta = w.direction * kPi / 180.0;
    t.amplitude = w.amplitude;
    t.kx = k * std::cos(theta);
    t.ky = k * std::sin(theta);
    t.omega = seaOmega(w.wavelength, w.speed);
    t.phase = w.phase * kPi / 180.0;
  }
  return sea;
}

double seaAmplitudeSum(const SeaField &sea) {
  double s = 0.0;
  for (int k = 0; k < sea.nWaves; ++k)
    s += std::abs(sea.waves[k].amplitude);
  return s;
}

std::size_t liftOntoSea(const SeaField &sea, double t, const double *x, const double *y,
                        double *z, std::size_t n, int threads, ParticleHint *hints) {
  const std::int64_t count = std::int64_t(n);
  const double bound = seaAmplitudeSum(sea);
  std::size_t lifted = 0;
#pragma omp parallel for schedule(static) num_threads(threads) if (count > 4096)             \
    reduction(+ : lifted)
  for (std::int64_t i = 0; i < count; ++i) {
    if (z[i] > bound)
      continue; // above the highest crest: most of the funnel's particles
    double hx = 0.0, hy = 0.0;
    const double h = seaHeight(sea, x[i], y[i], t, hx, hy);
    if (z[i] < h) {
      if (hints)
        lowerParticleHint(hints[i], h - z[i]);
      z[i] = h;
      ++lifted;
    }
  }
  return lifted;
}

bool SeaSurface::intersect(const Vec3 &a, const Vec3 &b, GroundHit &hit) const {
  auto above = [&](double s) {
    const Vec3 p = a + s * (b - a);
    double hx = 0.0, hy = 0.0;
    return p.z - seaHeight(sea_, p.x, p.y, time_, hx, hy);
  };
  const double fa = above(0.0);
  if (!(fa >= 0.0))
    return false;
  double shortest = INFINITY;
  for (int k = 0; k < sea_.nWaves; ++k)
    shortest = std::min(shortest, 2.0 * kPi / std::hypot(sea_.waves[k].kx, sea_.waves[k].ky));
  const double dxy = std::hypot(b.x - a.x, b.y - a.y);
  const int pieces =
      std::isfinite(shortest) ? std::clamp(int(std::ceil(8.0 * dxy / shortest)), 1, 4096) : 1;
  double s0 = 0.0;
  for (int i = 1; i <= pieces; ++i) {
    const double s1 = double(i) / double(pieces);
    if (above(s1) < 0.0) {
      double lo = s0, hi = s1; // above at lo, below at hi
      for (int it = 0; it < 100 && hi - lo > 1e-15; ++it) {
        const double mid = 0.5 * (lo + hi);
        (above(mid) >= 0.0 ? lo : hi) = mid;
      }
      hit.t = lo;
      hit.point = a + lo * (b - a);
      Vec3 n;
      double z = 0.0;
      heightAt(hit.point.x, hit.point.y, z, n);
      hit.point.z = std::max(hit.point.z, z);
      hit.normal = n;
      return true;
    }
    s0 = s1;
  }
  return false;
}

} // namespace tf
