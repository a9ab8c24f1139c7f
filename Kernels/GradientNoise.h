// TwisterForge engine: a deterministic, seeded gradient-noise field in space and time
// (theory.md §4.6, "Noise").
//
// Perlin's improved gradient noise (Perlin, "Improving noise", SIGGRAPH 2002) in four
// dimensions, p = (x, y, z, t), on the unit lattice: for the cell holding p, with f = p − ⌊p⌋
// the position in the cell, each of its 16 corners c ∈ {0, 1}⁴ contributes g_c · (f − c), g_c
// a pseudo-random gradient of the corner, blended with the quintic fade s(u) = 6u⁵ − 15u⁴ +
// 10u³ along each axis:
//
//     n(p) = Σ_c w_c(f) g_c · (f − c),   w_c(f) = Π_i (c_i ? s(f_i) : 1 − s(f_i)).
//
// Properties (Testing/Cxx/TestGradientNoise.cpp checks each):
//   - n = 0 at every lattice point, and its gradient there is the corner's g (s'(0) = 0);
//   - n is C² (s' and s'' vanish at 0 and 1), so its analytic gradient (returned, exact
//     derivative of the formula above) is continuous across cells;
//   - |n| <= 3 = kGradientNoiseBound: the weights are a convex combination and each |g · d| <=
//     |d₁| + |d₂| + |d₃| <= 3 for the 32 gradients below (one component 0, the others ±1) and
//     |d_i| <= 1;
//   - the field depends only on (seed, channel, p): the corner gradients come from a pure hash
//     of (seed, channel, the corner's lattice coordinates), so any thread, rank or device gets
//     the same number for the same point, in any order. `channel` gives independent fields of
//     one seed (the three components of a vector potential, temperature and flame, ...).
//
// Everything is inline, stateless, allocation-free and inside `omp declare target`: the same
// function runs on the host and in an offloaded region (floor is its only library call).
#pragma once

#include <cmath>
#include <cstdint>

namespace tf {

#pragma omp declare target

/// |gradientNoise4(...)| never exceeds this (see above).
constexpr double kGradientNoiseBound = 3.0;

/// A 32-bit integer hash with full avalanche (Wellons' "lowbias32": two xorshift-multiply
/// rounds): the lattice hash's mixing step.
inline std::uint32_t noiseMix32(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

/// The part of the lattice hash that depends on the field (seed, channel) only.
inline std::uint32_t noiseFieldHash(std::uint64_t seed, std::uint32_t channel) {
  std::uint32_t h = noiseMix32(std::uint32_t(seed) ^ 0x9e3779b9u);
  h = noiseMix32(h ^ std::uint32_t(seed >> 32));
  return noiseMix32(h ^ channel);
}

/// The hash of a lattice corner (ix, iy, iz, it) of field (seed, channel).
inline std::uint32_t noiseLatticeHash(std::uint64_t seed, std::uint32_t channel, std::int64_t ix,
                                      std::int64_t iy, std::int64_t iz, std::int64_t it) {
  std::uint32_t h = noiseFieldHash(seed, channel);
  h = noiseMix32(h ^ std::uint32_t(ix));
  h = noiseMix32(h ^ std::uint32_t(iy));
  h = noiseMix32(h ^ std::uint32_t(iz));
  h = noiseMix32(h ^ std::uint32_t(it));
  return h;
}

/// The corner gradient of hash h: one of the 32 vectors with one component 0 (axis h mod 4)
/// and the other three ±1 (signs from the next three bits).
inline void noiseGradient(std::uint32_t h, double g[4]) {
  const int zero = int(h & 3u);
  int k = 0;
  for (int i = 0; i < 4; ++i) {
    if (i == zero) {
      g[i] = 0.0;
    } else {
      g[i] = ((h >> (2 + k)) & 1u) ? -1.0 : 1.0;
      ++k;
    }
  }
}

/// The lattice cell holding (x, y, z, t), the position f in it, the fade s(f) and its
/// derivative s'(f) along each axis.
inline void noiseCell(double x, double y, double z, double t, std::int64_t cell[4], double f[4],
                      double s[4], double ds[4]) {
  const double p[4] = {x, y, z, t};
  for (int i = 0; i < 4; ++i) {
    const double fl = std::floor(p[i]);
    cell[i] = std::int64_t(fl);
    f[i] = p[i] - fl;
    const double u = f[i];
    s[i] = u * u * u * (u * (u * 6.0 - 15.0) + 10.0);
    ds[i] = 30.0 * u * u * (u * (u - 2.0) + 1.0);
  }
}

/// The gradient noise n(x, y, z, t) of field (seed, channel), in [−kGradientNoiseBound,
/// kGradientNoiseBound]; when `gradient` is not null it receives (∂n/∂x, ∂n/∂y, ∂n/∂z, ∂n/∂t).
/// Coordinates are in lattice units (divide metres by the length scale first). Non-finite
/// input gives a non-finite or meaningless value (the caller validates).
inline double gradientNoise4(std::uint64_t seed, std::uint32_t channel, double x, double y,
                             double z, double t, double *gradient = nullptr) {
  std::int64_t cell[4];
  double f[4], s[4], ds[4];
  noiseCell(x, y, z, t, cell, f, s, ds);
  double value = 0.0;
  double grad[4] = {0.0, 0.0, 0.0, 0.0};
  for (int corner = 0; corner < 16; ++corner) {
    int c[4];
    double w = 1.0;
    double wi[4]; // the corner's weight factor along each axis
    double dwi[4];
    for (int i = 0; i < 4; ++i) {
      c[i] = (corner >> i) & 1;
      wi[i] = c[i] ? s[i] : 1.0 - s[i];
      dwi[i] = c[i] ? ds[i] : -ds[i];
      w *= wi[i];
    }
    double g[4];
    noiseGradient(noiseLatticeHash(seed, channel, cell[0] + c[0], cell[1] + c[1],
                                   cell[2] + c[2], cell[3] + c[3]),
                  g);
    double dot = 0.0;
    for (int i = 0; i < 4; ++i)
      dot += g[i] * (f[i] - double(c[i]));
    value += w * dot;
    if (gradient) {
      for (int i = 0; i < 4; ++i) {
        // ∂w/∂p_i: the product with axis i's factor replaced by its derivative.
        double dw = dwi[i];
        for (int j = 0; j < 4; ++j)
          if (j != i)
            dw *= wi[j];
        grad[i] += dw * dot + w * g[i];
      }
    }
  }
  if (gradient)
    for (int i = 0; i < 4; ++i)
      gradient[i] = grad[i];
  return value;
}

/// Channels 0, 1 and 2 of field `seed` at one point, with their gradients: the same numbers,
/// bit for bit, as three calls of gradientNoise4 (the same operations in the same order), at
/// about a third of the cost — the fade weights and their products are computed once for the
/// three channels, and the corners' hashes share their prefixes (the field's, then x's, y's and
/// z's: 30 mixing rounds a channel instead of 64). The curl noise's vector potential
/// (Funnel/Turbulence.h).
inline void gradientNoise4Channels3(std::uint64_t seed, double x, double y, double z, double t,
                                    double value[3], double gradient[3][4]) {
  std::int64_t cell[4];
  double f[4], s[4], ds[4];
  noiseCell(x, y, z, t, cell, f, s, ds);
  // The 16 corners' hashes of each channel; corner bit i is axis i.
  std::uint32_t hash[3][16];
  for (int c = 0; c < 3; ++c) {
    const std::uint32_t field = noiseFieldHash(seed, std::uint32_t(c));
    for (int a = 0; a < 2; ++a) {
      const std::uint32_t ha = noiseMix32(field ^ std::uint32_t(cell[0] + a));
      for (int b = 0; b < 2; ++b) {
        const std::uint32_t hb = noiseMix32(ha ^ std::uint32_t(cell[1] + b));
        for (int d = 0; d < 2; ++d) {
          const std::uint32_t hd = noiseMix32(hb ^ std::uint32_t(cell[2] + d));
          for (int e = 0; e < 2; ++e)
            hash[c][a | (b << 1) | (d << 2) | (e << 3)] =
              noiseMix32(hd ^ std::uint32_t(cell[3] + e));
        }
      }
    }
  }
  for (int c = 0; c < 3; ++c) {
    value[c] = 0.0;
    for (int i = 0; i < 4; ++i)
      gradient[c][i] = 0.0;
  }
  for (int corner = 0; corner < 16; ++corner) {
    int cb[4];
    double w = 1.0;
    double wi[4], dwi[4];
    for (int i = 0; i < 4; ++i) {
      cb[i] = (corner >> i) & 1;
      wi[i] = cb[i] ? s[i] : 1.0 - s[i];
      dwi[i] = cb[i] ? ds[i] : -ds[i];
      w *= wi[i];
    }
    double dw[4];
    for (int i = 0; i < 4; ++i) {
      dw[i] = dwi[i];
      for (int j = 0; j < 4; ++j)
        if (j != i)
          dw[i] *= wi[j];
    }
    for (int c = 0; c < 3; ++c) {
      double g[4];
      noiseGradient(hash[c][corner], g);
      double dot = 0.0;
      for (int i = 0; i < 4; ++i)
        dot += g[i] * (f[i] - double(cb[i]));
      value[c] += w * dot;
      for (int i = 0; i < 4; ++i)
        gradient[c][i] += dw[i] * dot + w * g[i];
    }
  }
}

#pragma omp end declare target

} // namespace tf
