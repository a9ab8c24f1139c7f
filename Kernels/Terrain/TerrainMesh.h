// TwisterForge engine: the flat, device-usable form of a terrain TIN (theory.md §5).
//
// Embree runs on the host only. The particle collision pass (TerrainCollision.h) and any
// offloaded kernel query the same triangulation through this plain view instead: raw arrays
// (no STL, no virtuals) that can be mapped into an OpenMP target region, and inline functions
// declared for the device. The triangles are binned in a uniform xy grid (each triangle in
// every bin its xy bounding box overlaps, CSR layout), so a query visits the few triangles of
// one bin (a point) or of the bins a short segment's bounding box covers.
//
// Every answer is computed in double precision from the triangle's vertices, the same
// arithmetic the Embree path (Terrain.cpp) uses once Embree has located the triangle:
//
//   height   z = z0 + gx (x − x0) + gy (y − y0)   the triangle's plane (gx, gy its gradient,
//            stored per triangle; exactly z0 on a flat triangle)
//   normal   n = normalize(λ0 n0 + λ1 n1 + λ2 n2)  vertex normals (Terrain.h) blended by the
//            xy barycentrics λ of the point
//   segment  a → b enters the ground in triangle T at t = ga / (ga − gb), ga, gb the heights
//            of a, b above T's plane, when it goes down through that plane within the segment
//            (ga >= 0, to a round-off allowance, and gb < 0) at a point whose xy lies in T;
//            the smallest such t over the candidate triangles is the first entry.
//
// A point on an edge shared by two triangles may be answered by either; both give the same
// height and normal to round-off (the TIN and the blended normals are continuous).
#pragma once

#include <cmath>
#include <cstdint>

namespace tf {

/// Raw arrays of a TIN and its bins. All pointers are owned elsewhere (TerrainSurface).
struct TerrainMeshView {
  int nVertices = 0;
  int nTriangles = 0;
  const double *vertices = nullptr;  ///< 3 per vertex, xyz
  const double *normals = nullptr;   ///< 3 per vertex, unit, n_z > 0
  const int *triangles = nullptr;    ///< 3 per triangle, counter-clockwise in xy
  const double *gradients = nullptr; ///< 2 per triangle: (gx, gy) of its plane
  // Bins: nbx × nby cells of size (bx, by) from (x0, y0); bin (i, j) holds the triangles
  // binTriangles[binStart[k] .. binStart[k + 1]), k = j nbx + i.
  double x0 = 0.0, y0 = 0.0, bx = 1.0, by = 1.0;
  int nbx = 0, nby = 0;
  const int *binStart = nullptr;     ///< nbx·nby + 1 offsets
  const int *binTriangles = nullptr; ///< binStart[nbx·nby] triangle indices
  /// Per bin, the highest vertex z of its triangles: nothing above it can touch the TIN
  /// there. +inf for a bin without triangles or with a triangle on the TIN's boundary (where
  /// a point may lie outside the TIN), so that those always take the full test.
  const double *binZMax = nullptr;
};

#pragma omp declare target

/// Relative tolerance of the point-in-triangle test (barycentrics >= −kTerrainInsideEps).
constexpr double kTerrainInsideEps = 1e-12;

/// The xy barycentrics of (x, y) in triangle t. Returns the smallest of the three.
inline double terrainBarycentrics(const TerrainMeshView &m, int t, double x, double y,
                                  double lambda[3]) {
  const int *tri = m.triangles + 3 * t;
  const double *p0 = m.vertices + 3 * tri[0];
  const double *p1 = m.vertices + 3 * tri[1];
  const double *p2 = m.vertices + 3 * tri[2];
  const double area = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1]);
  const double l0 = ((p1[0] - x) * (p2[1] - y) - (p2[0] - x) * (p1[1] - y)) / area;
  const double l1 = ((p2[0] - x) * (p0[1] - y) - (p0[0] - x) * (p2[1] - y)) / area;
  const double l2 = 1.0 - l0 - l1;
  lambda[0] = l0;
  lambda[1] = l1;
  lambda[2] = l2;
  const double m01 = l0 < l1 ? l0 : l1;
  return m01 < l2 ? m01 : l2;
}

/// The height of triangle t's plane at (x, y).
inline double terrainPlaneHeight(const TerrainMeshView &m, int t, double x, double y) {
  const double *p0 = m.vertices + 3 * m.triangles[3 * t];
  const double *g = m.gradients + 2 * t;
  return p0[2] + g[0] * (x - p0[0]) + g[1] * (y - p0[1]);
}

/// The smooth unit normal at barycentrics lambda of triangle t.
inline void terrainBlendNormal(const TerrainMeshView &m, int t, const double lambda[3],
                               double n[3]) {
  const int *tri = m.triangles + 3 * t;
  double s[3] = {0.0, 0.0, 0.0};
  for (int k = 0; k < 3; ++k) {
    const double *nk = m.normals + 3 * tri[k];
    s[0] += lambda[k] * nk[0];
    s[1] += lambda[k] * nk[1];
    s[2] += lambda[k] * nk[2];
  }
  const double len = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  n[0] = s[0] / len;
  n[1] = s[1] / len;
  n[2] = s[2] / len;
}

/// The bin holding (x, y), or −1 outside the bins.
inline int terrainBin(const TerrainMeshView &m, double x, double y) {
  const double fx = (x - m.x0) / m.bx, fy = (y - m.y0) / m.by;
  if (!(fx >= 0.0 && fy >= 0.0))
    return -1;
  int i = int(fx), j = int(fy);
  if (i == m.nbx && fx <= double(m.nbx) * (1.0 + 1e-12))
    i = m.nbx - 1; // the far edge belongs to the last bin
  if (j == m.nby && fy <= double(m.nby) * (1.0 + 1e-12))
    j = m.nby - 1;
  if (i >= m.nbx || j >= m.nby)
    return -1;
  return j * m.nbx + i;
}

/// The triangle holding (x, y) (the one with the largest smallest barycentric in its bin),
/// or −1 outside the TIN. lambda receives its barycentrics.
inline int terrainLocate(const TerrainMeshView &m, double x, double y, double lambda[3]) {
  const int bin = terrainBin(m, x, y);
  if (bin < 0)
    return -1;
  int best = -1;
  double bestMin = -kTerrainInsideEps;
  for (int k = m.binStart[bin]; k < m.binStart[bin + 1]; ++k) {
    const int t = m.binTriangles[k];
    double l[3];
    const double lo = terrainBarycentrics(m, t, x, y, l);
    if (lo >= bestMin) {
      if (best >= 0 && lo == bestMin && t > best)
        continue; // ties go to the lower index, whatever the bin order
      best = t;
      bestMin = lo;
      lambda[0] = l[0];
      lambda[1] = l[1];
      lambda[2] = l[2];
    }
  }
  return best;
}

/// Height and smooth normal of the TIN above (x, y); false outside it.
inline bool terrainHeightAt(const TerrainMeshView &m, double x, double y, double &z,
                            double n[3]) {
  double lambda[3];
  const int t = terrainLocate(m, x, y, lambda);
  if (t < 0)
    return false;
  z = terrainPlaneHeight(m, t, x, y);
  terrainBlendNormal(m, t, lambda, n);
  return true;
}

/// Where segment a → b first enters triangle t from above (t in [0, 1]); false otherwise.
inline bool terrainTriangleEntry(const TerrainMeshView &m, int t, const double a[3],
                                 const double b[3], double &tHit) {
  const double ga = a[2] - terrainPlaneHeight(m, t, a[0], a[1]);
  const double gb = b[2] - terrainPlaneHeight(m, t, b[0], b[1]);
  if (!(ga > gb) || gb >= 0.0 || ga < -1e-9 * (1.0 + std::fabs(a[2])))
    return false; // not going down through the plane within the segment
  double s = ga / (ga - gb);
  s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
  const double x = a[0] + s * (b[0] - a[0]), y = a[1] + s * (b[1] - a[1]);
  double l[3];
  if (terrainBarycentrics(m, t, x, y, l) < -kTerrainInsideEps)
    return false;
  tHit = s;
  return true;
}

/// True when segment a → b lies above every triangle of every bin under its xy bounding box
/// (binZMax): it cannot meet the TIN, and b is above the surface and inside the TIN. The same
/// answer as the full tests, at the cost of one or a few loads.
inline bool terrainSegmentClear(const TerrainMeshView &m, const double a[3], const double b[3]) {
  const double zlo = a[2] < b[2] ? a[2] : b[2];
  const double xlo = a[0] < b[0] ? a[0] : b[0], xhi = a[0] < b[0] ? b[0] : a[0];
  const double ylo = a[1] < b[1] ? a[1] : b[1], yhi = a[1] < b[1] ? b[1] : a[1];
  const double fx0 = (xlo - m.x0) / m.bx, fx1 = (xhi - m.x0) / m.bx;
  const double fy0 = (ylo - m.y0) / m.by, fy1 = (yhi - m.y0) / m.by;
  if (!(fx0 >= 0.0 && fy0 >= 0.0 && fx1 < double(m.nbx) && fy1 < double(m.nby)))
    return false;
  for (int j = int(fy0); j <= int(fy1); ++j)
    for (int i = int(fx0); i <= int(fx1); ++i)
      if (!(zlo > m.binZMax[j * m.nbx + i]))
        return false;
  return true;
}

/// The first point where segment a → b goes from above the TIN to below it: the smallest
/// entry t over the triangles of the bins under the segment's xy bounding box. Returns the
/// triangle (−1: no crossing).
inline int terrainSegmentEntry(const TerrainMeshView &m, const double a[3], const double b[3],
                               double &tHit) {
  const double xlo = a[0] < b[0] ? a[0] : b[0], xhi = a[0] < b[0] ? b[0] : a[0];
  const double ylo = a[1] < b[1] ? a[1] : b[1], yhi = a[1] < b[1] ? b[1] : a[1];
  const double fx0 = (xlo - m.x0) / m.bx, fx1 = (xhi - m.x0) / m.bx;
  const double fy0 = (ylo - m.y0) / m.by, fy1 = (yhi - m.y0) / m.by;
  if (!(fx1 >= 0.0 && fy1 >= 0.0 && fx0 <= double(m.nbx) && fy0 <= double(m.nby)))
    return -1;
  const int i0 = fx0 < 0.0 ? 0 : int(fx0), j0 = fy0 < 0.0 ? 0 : int(fy0);
  const int i1 = int(fx1) >= m.nbx ? m.nbx - 1 : int(fx1);
  const int j1 = int(fy1) >= m.nby ? m.nby - 1 : int(fy1);
  int best = -1;
  double bestT = 2.0;
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const int bin = j * m.nbx + i;
      for (int k = m.binStart[bin]; k < m.binStart[bin + 1]; ++k) {
        const int t = m.binTriangles[k];
        double s;
        if (terrainTriangleEntry(m, t, a, b, s) && (s < bestT || (s == bestT && t < best))) {
          bestT = s;
          best = t;
        }
      }
    }
  if (best >= 0)
    tHit = bestT;
  return best;
}

#pragma omp end declare target

} // namespace tf
