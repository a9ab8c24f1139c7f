// TwisterForge engine: particles against a terrain TIN (theory.md §4, §5).
//
// After the particle kernel's RK2 step each particle has moved from a (its position before
// the step) to b. The pass below looks at every such step on the flat TIN (TerrainMesh.h,
// the same double-precision answers as the Embree queries of Terrain.h):
//
//   * no crossing and b above the surface: kept;
//   * the step enters the ground (the first t where a → b goes from above the TIN to below
//     it, terrainSegmentEntry), or b lies below the surface without a detected crossing
//     (round-off on an edge), or b left the TIN's xy extent:
//       "remove" (default): the particle is removed;
//       "slide": it goes on from the crossing point p along the tangent plane there,
//                b' = p + d − (d·n) n with d = b − p and n the smooth normal at p, and is
//                lifted onto the surface when the tangent step left it below (a concave
//                fold); a particle whose slid position leaves the TIN is removed.
//
// On a ground that moves (a terrain series, TerrainSeries.h) the TIN is the surface at the
// step's end; a particle whose start a lies below it (the ground rose over it during the
// step) is lifted onto it at b's (x, y) in either mode (removed when b left the TIN), the
// others follow the rules above.
//
// So no particle is ever below the terrain after a step. The pass runs on host threads over
// the positions the kernel returned (the kernel may have run on the offload device; the
// positions are pulled to the host after it, Particles.h). Each particle's answer depends on
// its own a and b only, so the result does not depend on the thread count.
#pragma once

#include "Terrain/TerrainSettings.h"
#include "Terrain/TerrainMesh.h"

#include <cstddef>

namespace tf {

struct TerrainCollisionCounts {
  std::size_t removed = 0; ///< particles removed by the terrain (crossing, or off the TIN)
  std::size_t slid = 0;    ///< particles put back on the surface ("slide")
};

/// The pass above over particles [0, n) (`moving`: the ground-rose rule): a = (x0, y0, z0), b = (x, y, z). b is updated for
/// sliding particles; a removed particle is flagged by x0[i] = NaN (its slot in the scratch
/// arrays), for the caller's compaction.
TerrainCollisionCounts collideWithTerrain(const TerrainMeshView &mesh, TerrainCollision mode,
                                          bool moving, double *x0, const double *y0, const double *z0,
                                          double *x, double *y, double *z, std::size_t n,
                                          int threads);

} // namespace tf
