// The particles' density grid (theory.md §4.5, ParticleDensity.h): the quadratic B-spline's
// weights against their closed form, conservation of the particle count, bit-for-bit results
// for any thread count, particle order and split over pieces, and the default scene's grid.
#include "CounterRandom.h"
#include "Error.h"
#include "Particles/ParticleDensity.h"
#include "Particles/Particles.h"
#include "Scene/Scene.h"
#include "TornadoSimulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

using namespace tf;

namespace {

struct Cloud {
  std::vector<double> x, y, z;
  std::vector<std::uint8_t> kind;
  std::size_t size() const { return x.size(); }
};

DensityBox unitBox(double size) {
  DensityBox b;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = -size;
    b.hi[a] = size * (1.0 + 0.25 * a); // unequal sides: unequal spacings
  }
  return b;
}

/// n particles in `box`: half uniform, half in a tight cluster (many in one cell), kinds
/// alternating in runs, all from the counter-based generator.
Cloud cloud(std::size_t n, const DensityBox &box) {
  Cloud c;
  for (std::size_t i = 0; i < n; ++i) {
    double u[2], v[2];
    counterUniform2(99, 1, std::uint32_t(i), 0, u);
    counterUniform2(99, 1, std::uint32_t(i), 1, v);
    const double w[3] = {u[0], u[1], v[0]};
    const bool clustered = i % 2 == 1;
    for (int a = 0; a < 3; ++a) {
      const double t = clustered ? 0.3 + 0.01 * w[a] : w[a];
      const double p = box.lo[a] + t * (box.hi[a] - box.lo[a]);
      (a == 0 ? c.x : a == 1 ? c.y : c.z).push_back(p);
    }
    c.kind.push_back(std::uint8_t((i / 7) % 3 == 0 ? 0 : 1));
  }
  return c;
}

struct Grids {
  DensityGrid grid;
  std::vector<float> kind[kDensityKinds];
};

Grids splatCloud(const Cloud &c, const DensityBox &box, int resolution, int threads,
                 const std::function<void(std::int64_t *, int)> &sum = nullptr) {
  Grids g;
  const std::size_t points = std::size_t(resolution) * resolution * resolution;
  g.kind[0].assign(points, -1.0f);
  g.kind[1].assign(points, -1.0f);
  float *const out[kDensityKinds] = {g.kind[0].data(), g.kind[1].data()};
  DensitySplatter splatter;
  splatter.splat(c.x.data(), c.y.data(), c.z.data(), c.kind.data(), c.size(), box, resolution,
                 threads, sum, out, g.grid);
  return g;
}

double integral(const Grids &g, int k) {
  double total = 0.0;
  for (float v : g.kind[k])
    total += double(v);
  return total * g.grid.spacing[0] * g.grid.spacing[1] * g.grid.spacing[2];
}

bool sameBits(const std::vector<float> &a, const std::vector<float> &b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

} // namespace

TEST(Density, QuadraticBSplineWeightsOfOneParticle) {
  // One particle at grid coordinates t = (c_x + 0.25, c_y − 0.4, c_z) from the grid's origin:
  // the value at point c + (l, j, k) is w_l(0.25) w_j(−0.4) w_k(0) / (h_x h_y h_z), with
  // w₋₁(d) = (½ − d)²/2, w₀(d) = ¾ − d², w₊₁(d) = (½ + d)²/2; zero elsewhere.
  const DensityBox box = unitBox(10.0);
  const int n = 16;
  Grids probe = splatCloud(Cloud(), box, n, 1); // the geometry
  const DensityGrid &geo = probe.grid;
  const int c[3] = {6, 9, 4};
  const double d[3] = {0.25, -0.4, 0.0};
  Cloud one;
  one.x = {geo.origin[0] + (c[0] + d[0]) * geo.spacing[0]};
  one.y = {geo.origin[1] + (c[1] + d[1]) * geo.spacing[1]};
  one.z = {geo.origin[2] + (c[2] + d[2]) * geo.spacing[2]};
  one.kind = {1};
  const Grids g = splatCloud(one, box, n, 1);
  EXPECT_EQ(g.grid.splatted[1], 1);
  EXPECT_EQ(g.grid.outside[1], 0);
  auto w = [](int l, double dd) {
    return l < 0 ? 0.5 * (0.5 - dd) * (0.5 - dd) : l == 0 ? 0.75 - dd * dd : 0.5 * (0.5 + dd) * (0.5 + dd);
  };
  const double volume = geo.spacing[0] * geo.spacing[1] * geo.spacing[2];
  double sum = 0.0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int off[3] = {i - c[0], j - c[1], k - c[2]};
        const bool near = std::abs(off[0]) <= 1 && std::abs(off[1]) <= 1 && std::abs(off[2]) <= 1;
        const double expected =
            near ? w(off[0], d[0]) * w(off[1], d[1]) * w(off[2], d[2]) / volume : 0.0;
        const float got = g.kind[1][std::size_t(i + n * (j + n * k))];
        EXPECT_NEAR(got, expected, 1e-6 * (1.0 / volume)) << i << " " << j << " " << k;
        EXPECT_EQ(g.kind[0][std::size_t(i + n * (j + n * k))], 0.0f);
        sum += got;
      }
  EXPECT_NEAR(sum * volume, 1.0, 1e-6);
}

TEST(Density, ConservesTheParticleCount) {
  // 30 000 particles (half of them in one small cluster), two kinds, three resolutions: the
  // grid's integral Σ value · h_x h_y h_z of each kind is its particle count within 1 % (the
  // integer sums make it exact to float rounding: 1e-5 is asked), and the counts are reported.
  const DensityBox box = unitBox(500.0);
  const Cloud c = cloud(30000, box);
  std::size_t count[2] = {0, 0};
  for (std::uint8_t k : c.kind)
    ++count[k];
  for (int n : {8, 33, 128}) {
    const Grids g = splatCloud(c, box, n, 2);
    for (int k = 0; k < kDensityKinds; ++k) {
      EXPECT_EQ(g.grid.splatted[k], std::int64_t(count[k])) << n;
      EXPECT_EQ(g.grid.outside[k], 0) << n;
      EXPECT_NEAR(integral(g, k), double(count[k]), 1e-2 * double(count[k])) << n;
      EXPECT_NEAR(integral(g, k), double(count[k]), 1e-5 * double(count[k])) << n;
      for (float v : g.kind[k])
        ASSERT_GE(v, 0.0f);
    }
    // The two outer layers stay empty (the box spans points 2 … n − 3, the stencil one more).
    for (int k = 0; k < kDensityKinds; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          ASSERT_EQ(g.kind[k][std::size_t(i + n * j)], 0.0f);
          ASSERT_EQ(g.kind[k][std::size_t(i + n * (j + n * (n - 1)))], 0.0f);
        }
  }
  // Particles outside the box by more than its margin are counted, not splatted.
  Cloud far = c;
  far.x[0] = 1e6;
  far.y[1] = std::nan("");
  const Grids g = splatCloud(far, box, 33, 1);
  EXPECT_EQ(g.grid.outside[0] + g.grid.outside[1], 2);
  EXPECT_EQ(g.grid.splatted[0] + g.grid.splatted[1], std::int64_t(c.size()) - 2);
}

TEST(Density, BitwiseIdenticalForThreadsOrderAndPieces) {
  // The same grid, bit for bit, on 1, 2 and 3 threads, with the particles in reverse order,
  // and split over 3 pieces whose grids are summed (the MPI ranks' global sum).
  const DensityBox box = unitBox(300.0);
  Cloud c = cloud(60000, box);
  // And particles outside the grid: above it, beside it at every height, NaN (counted once).
  for (int i = 0; i < 300; ++i) {
    const double h = box.lo[2] + (box.hi[2] - box.lo[2]) * (double(i) + 0.5) / 300.0;
    const double p[3][3] = {{0.0, 0.0, box.hi[2] + 50.0 + i}, {box.hi[0] + 40.0, 0.0, h},
                            {std::nan(""), 0.0, h}};
    for (const auto &q : p) {
      c.x.push_back(q[0]);
      c.y.push_back(q[1]);
      c.z.push_back(q[2]);
      c.kind.push_back(std::uint8_t(i % 2));
    }
  }
  const Grids one = splatCloud(c, box, 48, 1);
  EXPECT_EQ(one.grid.outside[0] + one.grid.outside[1], 900);
  for (int threads : {2, 3}) {
    const Grids g = splatCloud(c, box, 48, threads);
    EXPECT_TRUE(sameBits(g.kind[0], one.kind[0])) << threads << " threads";
    EXPECT_TRUE(sameBits(g.kind[1], one.kind[1])) << threads << " threads";
    for (int k = 0; k < kDensityKinds; ++k) {
      EXPECT_EQ(g.grid.splatted[k], one.grid.splatted[k]) << threads << " threads";
      EXPECT_EQ(g.grid.outside[k], one.grid.outside[k]) << threads << " threads";
    }
  }
  Cloud reversed;
  for (std::size_t i = c.size(); i-- > 0;) {
    reversed.x.push_back(c.x[i]);
    reversed.y.push_back(c.y[i]);
    reversed.z.push_back(c.z[i]);
    reversed.kind.push_back(c.kind[i]);
  }
  const Grids back = splatCloud(reversed, box, 48, 2);
  EXPECT_TRUE(sameBits(back.kind[0], one.kind[0]));
  EXPECT_TRUE(sameBits(back.kind[1], one.kind[1]));
  // Pieces: particle i on piece i mod 3. Pieces 1 and 2 record their integer grids (their
  // "sum" keeps a copy); piece 0's sum adds them: its output is the whole run's.
  std::vector<Cloud> pieces(3);
  for (std::size_t i = 0; i < c.size(); ++i) {
    Cloud &p = pieces[i % 3];
    p.x.push_back(c.x[i]);
    p.y.push_back(c.y[i]);
    p.z.push_back(c.z[i]);
    p.kind.push_back(c.kind[i]);
  }
  std::vector<std::vector<std::int64_t>> recorded;
  for (int p : {1, 2})
    splatCloud(pieces[std::size_t(p)], box, 48, 1, [&](std::int64_t *v, int n) {
      recorded.emplace_back(v, v + n);
    });
  const Grids merged = splatCloud(pieces[0], box, 48, 2, [&](std::int64_t *v, int n) {
    for (const auto &r : recorded)
      for (int i = 0; i < n; ++i)
        v[i] += r[std::size_t(i)];
  });
  EXPECT_TRUE(sameBits(merged.kind[0], one.kind[0]));
  EXPECT_TRUE(sameBits(merged.kind[1], one.kind[1]));
  EXPECT_EQ(merged.grid.splatted[0] + merged.grid.splatted[1], std::int64_t(c.size()) - 900);
}

TEST(Density, TheDefaultScenesGridHoldsAllItsParticles) {
  // The default scene at frame 4: its grid over the particles' domain holds every particle
  // (none outside), each kind's integral is its count within 1 %, condensation and dust both
  // present; 1 and 2 threads give the same bits.
  Scene scene = defaultScene();
  scene.time.frames = 5;
  TornadoSimulation sim(scene);
  sim.advanceTo(4);
  const ParticleSystem &ps = *sim.particles();
  const std::size_t counts[2] = {ps.count(ParticleKind::Dust),
                                 ps.count(ParticleKind::Condensation)};
  ASSERT_GT(counts[0], 0u);
  ASSERT_GT(counts[1], 0u);
  const int n = 64;
  std::vector<float> a[2], b[2];
  DensityGrid grid;
  DensitySplatter splatter;
  for (int threads : {1, 2}) {
    std::vector<float> *g = threads == 1 ? a : b;
    for (auto *v = g; v != g + 2; ++v)
      v->assign(std::size_t(n) * n * n, 0.0f);
    float *const out[kDensityKinds] = {g[0].data(), g[1].data()};
    splatter.splat(ps, sim.densityBox(), n, threads, nullptr, out, grid);
  }
  const double volume = grid.spacing[0] * grid.spacing[1] * grid.spacing[2];
  for (int k = 0; k < kDensityKinds; ++k) {
    EXPECT_EQ(grid.outside[k], 0);
    EXPECT_EQ(grid.splatted[k], std::int64_t(counts[k]));
    double total = 0.0;
    for (float v : a[k])
      total += double(v);
    EXPECT_NEAR(total * volume, double(counts[k]), 1e-2 * double(counts[k]));
    EXPECT_TRUE(sameBits(a[k], b[k]));
  }
  EXPECT_THROW(splatter.splat(ps, sim.densityBox(), 7, 1, nullptr, nullptr, grid), Error);
}
