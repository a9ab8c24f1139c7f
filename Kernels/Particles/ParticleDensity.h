// TwisterForge engine: the particles' number density on a grid (theory.md §4.5), the Density
// output of the Tornado source.
//
// The grid has n points along each axis (n = "particles.density_resolution") over a box (the
// particles' domain, densityBoxOfDomain): the box spans points 2 … n − 3, so that two layers of
// points lie outside it on each side; spacing h_a = (hi_a − lo_a) / (n − 5) per axis.
//
// Splatting: each particle, at grid coordinates t = (p − origin) / h, is spread over the 3 × 3 × 3
// points around its nearest point c = ⌊t + ½⌋ by the quadratic B-spline (a C¹ kernel of support
// 3h; d = t − c ∈ [−½, ½]):
//
//   w₋₁ = ½ (½ − d)²,  w₀ = ¾ − d²,  w₊₁ = ½ (½ + d)²       (w₋₁ + w₀ + w₊₁ = 1)
//
// per axis, the product of the three axes' weights at each point. The weights are summed as
// integers: each of the 26 outer products is rounded to a multiple of 2⁻³² and the centre gets
// the rest, so that every particle adds exactly 2³² units. Integer sums do not depend on their
// order, so the grid is the same bits for any thread count, any number of MPI ranks (the pieces'
// grids summed by the partition's global sum) and any order of the particles; and the grid's
// total is exactly the number of particles splatted. The point value is units · 2⁻³² / (h_x h_y
// h_z): particles per m³, whose integral over the grid (Σ value · h_x h_y h_z, the trapezoid rule,
// the outer layer being empty) is the particle count to float rounding. A particle whose
// stencil would leave the inner points (1 … n − 2) is not splatted (counted in `outside`); the
// box holds the domain, out of which the particles are removed, so that happens only with a
// terrain's relief or a particle that left during the last step.
#pragma once

#include "Core/GroundPlane.h"
#include "Particles/ParticleSettings.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace tf {

class ParticleSystem;
struct FlowField;
struct ParticleDomain;

/// The smallest density_resolution other than 0 (two empty layers each side and a point).
constexpr int kMinDensityResolution = 8;
/// The largest (512³ points: 24 bytes a point, 3 GiB).
constexpr int kMaxDensityResolution = 512;

/// An axis-aligned box (m).
struct DensityBox {
  double lo[3] = {0.0, 0.0, 0.0};
  double hi[3] = {0.0, 0.0, 0.0};
};

/// The axis-aligned bounds of the particles' domain (Particles.h: the cylinder of radius
/// domain.radius standing on the ground plane at the core's ground point, domain.top high),
/// its foot lowered by `below` (m, >= 0) along the ground's normal (a terrain's relief).
DensityBox densityBoxOfDomain(const FlowField &flow, const GroundPlane &ground,
                              const ParticleDomain &domain, double below = 0.0);

/// The grid's geometry and what was splatted.
struct DensityGrid {
  int dims[3] = {0, 0, 0};
  double origin[3] = {0.0, 0.0, 0.0};
  double spacing[3] = {1.0, 1.0, 1.0};
  std::int64_t splatted[kDensityKinds] = {0, 0}; ///< particles splatted, per kind (all pieces)
  std::int64_t outside[kDensityKinds] = {0, 0};  ///< particles left out, per kind (all pieces)
  float minimum[kDensityKinds] = {0.0f, 0.0f}; ///< the least value written to out[k] (if written)
  float maximum[kDensityKinds] = {0.0f, 0.0f}; ///< the largest value written to out[k]
  std::size_t points() const { return std::size_t(dims[0]) * dims[1] * dims[2]; }
};

/// Splats particles; keeps its integer accumulator between calls (no allocation once the
/// resolution is steady).
class DensitySplatter {
public:
  /// Splats `particles` (their positions and kinds) on the grid of `resolution` points an axis
  /// (>= kMinDensityResolution) over `box`. `out[k]` (may be null: not written): the points'
  /// number density of kind k (ParticleKind; flame and smoke are not gridded), grid.points()
  /// floats, x fastest. `threads`: host
  /// threads (0: the OpenMP default). `sum` (may be null: one piece): the global element-wise
  /// sum over the pieces (ParticlePartition::sum); every piece then calls this together.
  void splat(const ParticleSystem &particles, const DensityBox &box, int resolution,
             int threads, const std::function<void(std::int64_t *, int)> &sum,
             float *const out[kDensityKinds], DensityGrid &grid);

  /// The same for raw arrays: n particles at x, y, z of kinds `kind` (ParticleKind values).
  void splat(const double *x, const double *y, const double *z, const std::uint8_t *kind,
             std::size_t n, const DensityBox &box, int resolution, int threads,
             const std::function<void(std::int64_t *, int)> &sum,
             float *const out[kDensityKinds], DensityGrid &grid);

private:
  std::vector<std::int64_t> units_;  // kinds × points, then the counts (integer sums)
  std::vector<std::uint8_t> kinds_;  // the particles' kinds (scratch)
};

} // namespace tf
