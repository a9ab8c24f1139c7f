// TwisterForge engine: the particles' number density on a grid (theory.md §4.5; ParticleDensity.h).
#include "Particles/ParticleDensity.h"

#include "Error.h"
#include "Particles/ParticleKernels.h"
#include "Particles/Particles.h"

#include <algorithm>
#include <cmath>
#ifdef _OPENMP
#include <omp.h>
#endif
#include <string>

namespace tf {

namespace {

/// 2³²: the integer units of one particle.
constexpr double kUnit = 4294967296.0;
constexpr std::int64_t kUnitInt = std::int64_t(1) << 32;

/// The quadratic B-spline's weights at offset d ∈ [−½, ½] from the nearest point.
inline void bspline2(double d, double w[3]) {
  const double a = 0.5 - d, b = 0.5 + d;
  w[0] = 0.5 * a * a;
  w[1] = 0.75 - d * d;
  w[2] = 0.5 * b * b;
}

} // namespace

DensityBox densityBoxOfDomain(const FlowField &flow, const GroundPlane &ground,
                              const ParticleDomain &domain, double below) {
  if (flow.nVertices < 1 || !flow.core)
    throw Error("density: the flow snapshot has no core to place the grid around");
  const Vec3 n = ground.normal;
  const Vec3 g0 = ground.project(Vec3(flow.core[0], flow.core[1], flow.core[2]));
  const Vec3 foot = g0 - below * n, top = g0 + domain.top * n;
  DensityBox box;
  for (int a = 0; a < 3; ++a) {
    // A disk of radius R perpendicular to n reaches R √(1 − n_a²) along axis a.
    const double reach = domain.radius * std::sqrt(std::max(0.0, 1.0 - n[a] * n[a]));
    box.lo[a] = std::min(foot[a], top[a]) - reach;
    box.hi[a] = std::max(foot[a], top[a]) + reach;
  }
  return box;
}

void DensitySplatter::splat(const ParticleSystem &particles, const DensityBox &box,
                            int resolution, int threads,
                            const std::function<void(std::int64_t *, int)> &sum,
                            float *const out[kDensityKinds], DensityGrid &grid) {
  const std::size_t n = particles.count();
  kinds_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    kinds_[i] = std::uint8_t(particles.kind(i));
  splat(particles.x(), particles.y(), particles.z(), kinds_.data(), n, box, resolution, threads,
        sum, out, grid);
}

void DensitySplatter::splat(const double *x, const double *y, const double *z,
                            const std::uint8_t *kind, std::size_t n, const DensityBox &box,
                            int resolution, int threads,
                            const std::function<void(std::int64_t *, int)> &sum,
                            float *const out[kDensityKinds], DensityGrid &grid) {
  if (resolution < kMinDensityResolution || resolution > kMaxDensityResolution)
    throw Error("density: the resolution " + std::to_string(resolution) + " must be in [" +
                    std::to_string(kMinDensityResolution) + ", " +
                    std::to_string(kMaxDensityResolution) + "]",
                "particles.density_resolution", std::to_string(resolution));
  const int N = resolution;
  for (int a = 0; a < 3; ++a) {
    double extent = box.hi[a] - box.lo[a];
    if (!(extent > 0.0) || !std::isfinite(extent))
      extent = 1.0; // a flat or broken box: a metre
    grid.dims[a] = N;
    grid.spacing[a] = extent / double(N - 5);
    grid.origin[a] = box.lo[a] - 2.0 * grid.spacing[a];
  }
  const std::size_t points = grid.points();
  const std::size_t nx = std::size_t(N), nxy = nx * nx;
  // Units per kind, then splatted[2] and outside[2]: one global sum for all. The accumulator
  // is all zeros between calls (the conversion below clears what it reads): no pass to clear.
  const std::size_t total = kDensityKinds * points + 2 * kDensityKinds;
  if (units_.size() != total)
    units_.assign(total, 0);
  std::int64_t *units = units_.data();
  const int nThreads = threads > 0 ? threads : particleThreadCount(ParticleExecution());

  const double inv[3] = {1.0 / grid.spacing[0], 1.0 / grid.spacing[1], 1.0 / grid.spacing[2]};
  const double o[3] = {grid.origin[0], grid.origin[1], grid.origin[2]};
  const std::int64_t count = std::int64_t(n);
  std::int64_t splatted0 = 0, splatted1 = 0, outside0 = 0, outside1 = 0;
  // Each particle's 27 integer weights, added to the points it covers. Integer additions
  // commute: the result is the same for any thread count and order (when threads share the
  // grid, each adds to its own slab of it, below).
  auto particleWeights = [&](std::int64_t i, std::size_t &base, std::int64_t q[27]) {
    const double p[3] = {x[i], y[i], z[i]};
    std::int64_t c[3];
    double w[3][3];
    for (int a = 0; a < 3; ++a) {
      const double t = (p[a] - o[a]) * inv[a];
      if (!(t >= 2.0 - 0.5 && t < double(N - 3) + 0.5)) // c in [2, N − 3], NaN out
        return false;
      c[a] = std::int64_t(std::floor(t + 0.5));
      c[a] = std::min<std::int64_t>(std::max<std::int64_t>(c[a], 2), N - 3);
      bspline2(t - double(c[a]), w[a]);
    }
    base = std::size_t(c[0] - 1) + nx * std::size_t(c[1] - 1) + nxy * std::size_t(c[2] - 1);
    std::int64_t rest = kUnitInt;
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        for (int l = 0; l < 3; ++l) {
          const int m = l + 3 * j + 9 * k;
          if (m == 13)
            continue; // the centre takes the rest
          q[m] = std::int64_t(w[0][l] * w[1][j] * w[2][k] * kUnit + 0.5); // round, w >= 0
          rest -= q[m];
        }
    q[13] = rest;
    return true;
  };
  // Adds particle i's weights (particleWeights: base, q) to the grid layers [zLo, zHi) of
  // kind k (the whole grid: [0, N)).
  auto add = [&](int k, std::size_t base, const std::int64_t q[27], std::int64_t zLo,
                 std::int64_t zHi) {
    const std::int64_t z0 = std::int64_t(base / nxy); // the stencil's lowest layer
    std::int64_t *g = units + std::size_t(k) * points + base;
    for (int kz = 0; kz < 3; ++kz) {
      if (z0 + kz < zLo || z0 + kz >= zHi)
        continue;
      for (int jy = 0; jy < 3; ++jy) {
        std::int64_t *row = g + nxy * std::size_t(kz) + nx * std::size_t(jy);
        const std::int64_t *qr = q + 3 * jy + 9 * kz;
        for (int lx = 0; lx < 3; ++lx)
          row[lx] += qr[lx];
      }
    }
  };
  const bool shared = nThreads > 1 && count > 4096;
  // Threads sharing the grid own slabs of its layers (z): each adds, of every particle whose
  // stencil reaches its slab, the stencil's layers in it, and counts the particles whose
  // centre layer is in it (a particle out of the grid in z: thread 0). No two threads write
  // the same point, so no atomics; the sums are the same integers.
#pragma omp parallel num_threads(nThreads) if (shared)                                        \
    reduction(+ : splatted0, splatted1, outside0, outside1)
  {
#ifdef _OPENMP
    const std::int64_t T = omp_get_num_threads(), t = omp_get_thread_num();
#else
    const std::int64_t T = 1, t = 0;
#endif
    const std::int64_t zLo = std::int64_t(N) * t / T, zHi = std::int64_t(N) * (t + 1) / T;
    for (std::int64_t i = 0; i < count; ++i) {
      if (kind[i] >= std::uint8_t(kDensityKinds))
        continue; // flame and smoke are not gridded (theory.md §4.7)
      const int k = kind[i] == std::uint8_t(ParticleKind::Condensation) ? 1 : 0;
      // The centre layer as particleWeights finds it.
      const double tz = (z[i] - o[2]) * inv[2];
      const bool inZ = tz >= 2.0 - 0.5 && tz < double(N - 3) + 0.5;
      std::int64_t cz = 0;
      if (inZ) {
        cz = std::int64_t(std::floor(tz + 0.5));
        cz = std::min<std::int64_t>(std::max<std::int64_t>(cz, 2), N - 3);
      }
      const bool owner = inZ ? cz >= zLo && cz < zHi : t == 0;
      if (!owner && !(inZ && cz + 1 >= zLo && cz - 1 < zHi))
        continue; // neither counted here nor reaching this slab
      std::size_t base = 0;
      std::int64_t q[27];
      if (!particleWeights(i, base, q)) {
        if (owner)
          (k == 0 ? outside0 : outside1) += 1;
        continue;
      }
      if (owner)
        (k == 0 ? splatted0 : splatted1) += 1;
      add(k, base, q, zLo, zHi);
    }
  }
  std::int64_t *counts = units + kDensityKinds * points;
  counts[0] = splatted0;
  counts[1] = splatted1;
  counts[2] = outside0;
  counts[3] = outside1;
  if (sum)
    sum(units, int(units_.size()));
  for (int k = 0; k < kDensityKinds; ++k) {
    grid.splatted[k] = counts[k];
    grid.outside[k] = counts[kDensityKinds + k];
  }
  // Units to particles per m³, leaving the accumulator cleared for the next call.
  const double scale = 1.0 / (kUnit * grid.spacing[0] * grid.spacing[1] * grid.spacing[2]);
  const std::int64_t np = std::int64_t(points);
  for (int k = 0; k < kDensityKinds; ++k) {
    float *dst = out ? out[k] : nullptr;
    std::int64_t *src = units + std::size_t(k) * points;
    if (dst) {
      // The least and largest count as well: the values' range (the map is monotonic).
      std::int64_t lo = np > 0 ? src[0] : 0, hi = lo;
#pragma omp parallel for simd schedule(static) num_threads(nThreads) if (np > 65536)          \
    reduction(min : lo) reduction(max : hi)
      for (std::int64_t i = 0; i < np; ++i) {
        lo = src[i] < lo ? src[i] : lo;
        hi = src[i] > hi ? src[i] : hi;
        dst[i] = float(double(src[i]) * scale);
        src[i] = 0;
      }
      grid.minimum[k] = float(double(lo) * scale);
      grid.maximum[k] = float(double(hi) * scale);
    } else {
      std::fill(src, src + points, std::int64_t(0));
    }
  }
  std::fill(counts, counts + 2 * kDensityKinds, std::int64_t(0));
}

} // namespace tf
