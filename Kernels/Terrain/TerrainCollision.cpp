// TwisterForge engine: particles against a terrain TIN. The rules are in TerrainCollision.h.
#include "Terrain/TerrainCollision.h"

#include <cmath>
#include <cstdint>
#include <limits>

namespace tf {

namespace {

enum Outcome : int { Kept = 0, Removed = 1, Slid = 2 };

/// One particle's step a → b against the TIN; b is updated when it slides.
Outcome collideOne(const TerrainMeshView &m, TerrainCollision mode, bool moving,
                   const double a[3], double b[3]) {
  if (terrainSegmentClear(m, a, b))
    return Kept; // high above the ground there: most of the funnel's particles
  double zb = 0.0, nb[3];
  if (moving) {
    // A ground that rose over the particle's start: it is lifted onto the surface, whatever
    // the collision mode (the ground moved into it; it did not fly into the ground).
    double za = 0.0, na[3];
    if (terrainHeightAt(m, a[0], a[1], za, na) && a[2] < za) {
      if (!terrainHeightAt(m, b[0], b[1], zb, nb))
        return Removed;
      if (b[2] >= zb)
        return Kept;
      b[2] = zb;
      return Slid;
    }
  }
  double t = 0.0;
  const int tri = terrainSegmentEntry(m, a, b, t);
  if (tri < 0) {
    if (!terrainHeightAt(m, b[0], b[1], zb, nb))
      return Removed; // off the TIN's xy extent
    if (b[2] >= zb)
      return Kept;
    if (mode == TerrainCollision::Remove)
      return Removed;
    b[2] = zb; // below by round-off on an edge: back onto the surface
    return Slid;
  }
  if (mode == TerrainCollision::Remove)
    return Removed;
  // Slide: from the crossing point along the tangent plane there.
  const double p[3] = {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]),
                       a[2] + t * (b[2] - a[2])};
  double lambda[3], n[3];
  terrainBarycentrics(m, tri, p[0], p[1], lambda);
  terrainBlendNormal(m, tri, lambda, n);
  const double d[3] = {b[0] - p[0], b[1] - p[1], b[2] - p[2]};
  const double dn = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
  for (int k = 0; k < 3; ++k)
    b[k] = p[k] + d[k] - dn * n[k];
  if (!terrainHeightAt(m, b[0], b[1], zb, nb))
    return Removed;
  if (b[2] < zb)
    b[2] = zb;
  return Slid;
}

} // namespace

TerrainCollisionCounts collideWithTerrain(const TerrainMeshView &mesh, TerrainCollision mode,
                                          bool moving, double *x0, const double *y0, const double *z0,
                                          double *x, double *y, double *z, std::size_t n,
                                          int threads) {
  const std::int64_t count = std::int64_t(n);
  std::size_t removed = 0, slid = 0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
#pragma omp parallel for schedule(static) num_threads(threads) if (count > 4096)             \
    reduction(+ : removed, slid)
  for (std::int64_t i = 0; i < count; ++i) {
    const double a[3] = {x0[i], y0[i], z0[i]};
    double b[3] = {x[i], y[i], z[i]};
    switch (collideOne(mesh, mode, moving, a, b)) {
    case Kept:
      break;
    case Removed:
      x0[i] = nan;
      ++removed;
      break;
    case Slid:
      x[i] = b[0];
      y[i] = b[1];
      z[i] = b[2];
      ++slid;
      break;
    }
  }
  TerrainCollisionCounts c;
  c.removed = removed;
  c.slid = slid;
  return c;
}

} // namespace tf
