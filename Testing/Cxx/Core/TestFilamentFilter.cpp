// The grid-scale filter (FilamentFilter.h) against its closed-form response: a wave of
// wavenumber k is multiplied by 1 − ε sin⁴(kℓ/2).
#include "Core/BiotSavart.h"
#include "Core/FilamentFilter.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace tf;

namespace {

// A closed polyline along x (periodic in index) with a transverse wave y = A cos(k i).
Filament wave(int n, int period, double amplitude) {
  Filament f;
  f.closed = true;
  for (int i = 0; i < n; ++i)
    f.points.emplace_back(double(i), amplitude * std::cos(2.0 * kPi * i / period), 0.0);
  return f;
}

} // namespace

TEST(FilamentFilter, DampsEachWaveByItsClosedFormFactor) {
  const double epsilon = 0.02;
  std::vector<Vec3> scratch;
  for (int period : {2, 4, 8, 16, 64}) {
    Filament f = wave(64, period, 1.0);
    dampGridScaleWaves(f, epsilon, scratch);
    const double s = std::sin(kPi / period); // sin(kℓ/2) with k = 2π/period, ℓ = 1
    const double factor = 1.0 - epsilon * s * s * s * s;
    for (int i = 0; i < 64; ++i) {
      EXPECT_NEAR(f.points[std::size_t(i)].y, factor * std::cos(2.0 * kPi * i / period), 1e-12)
        << "period " << period << " vertex " << i;
      // x is linear in i (its fourth difference vanishes) except across the closing segment.
      if (i >= 2 && i <= 61) {
        EXPECT_NEAR(f.points[std::size_t(i)].x, double(i), 1e-12);
      }
    }
  }
}

TEST(FilamentFilter, ZigZagDecaysGeometrically) {
  Filament f = wave(32, 2, 0.5);
  std::vector<Vec3> scratch;
  for (int s = 0; s < 50; ++s)
    dampGridScaleWaves(f, 0.02, scratch);
  EXPECT_NEAR(std::abs(f.points[3].y), 0.5 * std::pow(0.98, 50), 1e-12);
}

TEST(FilamentFilter, OpenEndsAndTheirNeighboursStay) {
  Filament f;
  for (int i = 0; i < 10; ++i)
    f.points.emplace_back(double(i), (i % 2) ? 1.0 : -1.0, 0.0);
  const Filament before = f;
  std::vector<Vec3> scratch;
  dampGridScaleWaves(f, 0.5, scratch);
  for (std::size_t i : {std::size_t(0), std::size_t(1), std::size_t(8), std::size_t(9)})
    EXPECT_EQ(f.points[i], before.points[i]);
  EXPECT_NE(f.points[4], before.points[4]);
}

TEST(FilamentFilter, ZeroStrengthChangesNothing) {
  Filament f = wave(16, 2, 1.0);
  const Filament before = f;
  std::vector<Vec3> scratch;
  dampGridScaleWaves(f, 0.0, scratch);
  for (std::size_t i = 0; i < f.points.size(); ++i)
    EXPECT_EQ(f.points[i], before.points[i]);
}
