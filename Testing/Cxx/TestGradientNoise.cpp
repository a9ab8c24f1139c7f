// The gradient-noise field (GradientNoise.h, theory.md §4.6) against its closed-form
// properties: zero with the corner's gradient at lattice points, the exact value along a
// lattice edge, the analytic gradient against finite differences, continuity across cells,
// the proven bound, and determinism (a pure function of seed, channel and point).
#include "GradientNoise.h"
#include "CounterRandom.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

namespace {

constexpr std::uint64_t kSeed = 0x5eed1234abcdULL;

// A uniform point in [-range, range)^4 from the counter-based generator (key i).
void randomPoint(std::uint32_t i, double range, double p[4]) {
  double u[2], v[2];
  tf::counterUniform2(99, 7, i, 0, u);
  tf::counterUniform2(99, 7, i, 1, v);
  p[0] = range * (2.0 * u[0] - 1.0);
  p[1] = range * (2.0 * u[1] - 1.0);
  p[2] = range * (2.0 * v[0] - 1.0);
  p[3] = range * (2.0 * v[1] - 1.0);
}

double fade(double u) { return u * u * u * (u * (u * 6.0 - 15.0) + 10.0); }

void cornerGradient(std::int64_t ix, std::int64_t iy, std::int64_t iz, std::int64_t it,
                    double g[4]) {
  tf::noiseGradient(tf::noiseLatticeHash(kSeed, 0, ix, iy, iz, it), g);
}

} // namespace

TEST(GradientNoise, CornerGradientsHaveOneZeroAndUnitComponents) {
  int seen[4] = {0, 0, 0, 0};
  for (std::int64_t i = -20; i < 20; ++i) {
    double g[4];
    cornerGradient(i, 3 * i, -i, 7, g);
    int zeros = 0;
    for (int k = 0; k < 4; ++k) {
      if (g[k] == 0.0) {
        ++zeros;
        ++seen[k];
      } else {
        EXPECT_EQ(std::fabs(g[k]), 1.0);
      }
    }
    EXPECT_EQ(zeros, 1);
  }
  for (int k = 0; k < 4; ++k)
    EXPECT_GT(seen[k], 0) << "axis " << k << " is never the zero axis in 40 corners";
}

TEST(GradientNoise, ZeroWithTheCornersGradientAtLatticePoints) {
  for (std::int64_t ix = -3; ix <= 3; ++ix)
    for (std::int64_t it = -2; it <= 2; ++it) {
      const std::int64_t iy = 2 * ix - 1, iz = 5 - ix;
      double grad[4];
      const double n = tf::gradientNoise4(kSeed, 0, double(ix), double(iy), double(iz),
                                          double(it), grad);
      EXPECT_EQ(n, 0.0);
      double g[4];
      cornerGradient(ix, iy, iz, it, g);
      for (int k = 0; k < 4; ++k)
        EXPECT_NEAR(grad[k], g[k], 1e-15) << "corner " << ix << "," << it << " axis " << k;
    }
}

TEST(GradientNoise, ExactAlongALatticeEdge) {
  // On the edge from A = (2, -1, 4, 0) to B = A + e_x every corner off the edge has weight 0
  // (s(0) = 0 on the other axes): n(A + u e_x) = (1 − s(u)) g_A,x u + s(u) g_B,x (u − 1).
  double gA[4], gB[4];
  cornerGradient(2, -1, 4, 0, gA);
  cornerGradient(3, -1, 4, 0, gB);
  for (int k = 1; k < 20; ++k) {
    const double u = k / 20.0;
    const double s = fade(u);
    const double expected = (1.0 - s) * gA[0] * u + s * gB[0] * (u - 1.0);
    EXPECT_NEAR(tf::gradientNoise4(kSeed, 0, 2.0 + u, -1.0, 4.0, 0.0), expected, 1e-14); // (2 + u) − 2 rounds
  }
}

TEST(GradientNoise, GradientIsTheDerivative) {
  const double h = 1e-5;
  for (std::uint32_t i = 0; i < 2000; ++i) {
    double p[4];
    randomPoint(i, 50.0, p);
    double grad[4];
    tf::gradientNoise4(kSeed, 3, p[0], p[1], p[2], p[3], grad);
    for (int k = 0; k < 4; ++k) {
      double a[4] = {p[0], p[1], p[2], p[3]}, b[4] = {p[0], p[1], p[2], p[3]};
      a[k] += h;
      b[k] -= h;
      const double fd = (tf::gradientNoise4(kSeed, 3, a[0], a[1], a[2], a[3]) -
                         tf::gradientNoise4(kSeed, 3, b[0], b[1], b[2], b[3])) /
                        (2.0 * h);
      // Central differences: error h²/6 |n'''| with |n'''| bounded by a few hundred here.
      EXPECT_NEAR(grad[k], fd, 1e-6) << "point " << i << " axis " << k;
    }
  }
}

TEST(GradientNoise, ContinuousAcrossCellFaces) {
  const double eps = 1e-9;
  for (std::uint32_t i = 0; i < 500; ++i) {
    double p[4];
    randomPoint(i, 20.0, p);
    const int axis = int(i % 4);
    p[axis] = std::round(p[axis]); // on a cell face
    double a[4] = {p[0], p[1], p[2], p[3]}, b[4] = {p[0], p[1], p[2], p[3]};
    a[axis] -= eps;
    b[axis] += eps;
    double ga[4], gb[4];
    const double na = tf::gradientNoise4(kSeed, 1, a[0], a[1], a[2], a[3], ga);
    const double nb = tf::gradientNoise4(kSeed, 1, b[0], b[1], b[2], b[3], gb);
    EXPECT_NEAR(na, nb, 10 * eps);
    for (int k = 0; k < 4; ++k)
      EXPECT_NEAR(ga[k], gb[k], 1e-6); // C²: the gradient's jump is O(eps)
  }
}

TEST(GradientNoise, BoundedZeroMeanAndNotDegenerate) {
  const int n = 200000;
  double sum = 0.0, sum2 = 0.0, largest = 0.0;
  for (int i = 0; i < n; ++i) {
    double p[4];
    randomPoint(std::uint32_t(i), 1000.0, p); // far-apart points: nearly independent samples
    const double v = tf::gradientNoise4(kSeed, 2, p[0], p[1], p[2], p[3]);
    ASSERT_LE(std::fabs(v), tf::kGradientNoiseBound) << "sample " << i;
    sum += v;
    sum2 += v * v;
    largest = std::max(largest, std::fabs(v));
  }
  const double mean = sum / n, rms = std::sqrt(sum2 / n);
  // The gradients' signs are symmetric, so the mean is 0: with rms < 1 and 2e5 independent
  // samples its standard error is below 0.0023; 0.01 is over four of them.
  EXPECT_LT(std::fabs(mean), 0.01);
  // A working hash spreads values: a constant or lattice-aligned hash would give rms ≈ 0.
  EXPECT_GT(rms, 0.1);
  EXPECT_GT(largest, 0.8);
}

TEST(GradientNoise, DeterministicAndKeyedBySeedAndChannel) {
  int differSeed = 0, differChannel = 0;
  for (std::uint32_t i = 0; i < 100; ++i) {
    double p[4];
    randomPoint(i, 30.0, p);
    const double a = tf::gradientNoise4(kSeed, 0, p[0], p[1], p[2], p[3]);
    const double b = tf::gradientNoise4(kSeed, 0, p[0], p[1], p[2], p[3]);
    EXPECT_EQ(a, b);
    differSeed += a != tf::gradientNoise4(kSeed + 1, 0, p[0], p[1], p[2], p[3]);
    differChannel += a != tf::gradientNoise4(kSeed, 1, p[0], p[1], p[2], p[3]);
  }
  EXPECT_EQ(differSeed, 100);
  EXPECT_EQ(differChannel, 100);
}

// The curl noise's three channels at once (Turbulence.h) are three single calls, bit for bit,
// also across cell faces, at negative coordinates and at large ones.
TEST(GradientNoise, ThreeChannelsAtOnceAreThreeSingleCallsBitForBit) {
  for (std::uint32_t i = 0; i < 4000; ++i) {
    double p[4];
    randomPoint(i, i < 2000 ? 4.0 : 3.0e4, p);
    if (i % 10 == 0)
      p[i % 4] = std::floor(p[i % 4]); // on a cell face
    for (const std::uint64_t seed : {kSeed, std::uint64_t(7), ~std::uint64_t(0)}) {
      double value[3], gradient[3][4];
      tf::gradientNoise4Channels3(seed, p[0], p[1], p[2], p[3], value, gradient);
      for (std::uint32_t c = 0; c < 3; ++c) {
        double g[4];
        const double n = tf::gradientNoise4(seed, c, p[0], p[1], p[2], p[3], g);
        ASSERT_EQ(value[c], n) << "channel " << c << ", point " << i;
        for (int k = 0; k < 4; ++k)
          ASSERT_EQ(gradient[c][k], g[k]) << "channel " << c << ", axis " << k;
      }
    }
  }
}
