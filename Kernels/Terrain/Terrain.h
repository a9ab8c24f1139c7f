// TwisterForge engine: the "heightfield" terrain, a triangulated irregular network (theory.md §5).
//
// Samples — a regular grid of heights, or scattered (x, y, z) points — become a TIN by CGAL's
// 2D Delaunay triangulation with xy projection traits (the triangulation of the points'
// (x, y), each vertex keeping its z). Optionally the TIN is simplified to a stated vertical
// error ε ("terrain.simplify_error"): greedy insertion (Garland & Heckbert's "Fast polygonal
// approximation of terrains and height fields", 1995) starting from the convex hull's
// corners, each round inserting, in every triangle, the sample farthest above or below it,
// until no sample is more than ε away vertically from the TIN. ε = 0 keeps every sample.
//
// Vertex normals are smooth: the angle-weighted mean of the unit normals of the triangles
// around a vertex (Thürmer & Wüthrich, "Computing vertex normals from polygonal facets",
// 1998), which does not depend on how a flat region is split into triangles. At a point the
// normal blends the three vertex normals with the point's barycentrics (TerrainMesh.h), so
// the tangent plane turns continuously as the core's base moves over the surface.
//
// Queries (GroundSurface.h) run through an Embree scene of the TIN: a vertical ray locates
// the triangle under (x, y), a ray along a segment finds the first triangle it enters. The
// answer itself — height, normal, crossing parameter — is then computed in double precision
// from that triangle (TerrainMesh.h), walking to the neighbouring triangle when Embree's
// single-precision hit lies outside it by more than round-off. The flat view mesh() gives the
// same answers without Embree (for device kernels and the particle collision pass).
#pragma once

#include "Terrain/GroundSurface.h"
#include "Terrain/TerrainMesh.h"
#include "Vec.h"

#include <memory>
#include <string>
#include <vector>

namespace tf {

/// The terrain's samples as the engine takes them: a grid or scattered points.
struct TerrainSamples {
  /// Scattered points (x, y, z); for a grid, filled by fromGrid.
  std::vector<Vec3> points;
  /// Grid layout when the samples came from one (dims 0 otherwise).
  int nx = 0, ny = 0;
  double origin[2] = {0.0, 0.0};
  double spacing[2] = {0.0, 0.0};

  /// A regular grid: heights[j nx + i] at (origin + (i, j) · spacing). tf::Error naming the
  /// problem for fewer than 2 × 2 samples, a non-positive or non-finite spacing, a wrong
  /// number of heights or a non-finite height. `what` prefixes the messages.
  static TerrainSamples fromGrid(const double origin[2], const double spacing[2], int nx,
                                 int ny, const std::vector<double> &heights,
                                 const std::string &what = "terrain");
  /// Scattered points. tf::Error for fewer than 3 points or a non-finite coordinate.
  static TerrainSamples fromPoints(std::vector<Vec3> points,
                                   const std::string &what = "terrain");
};

/// Reads scattered samples from a CSV file of x,y,z rows (a header line of names is allowed,
/// and '#' starts a comment line). tf::Error naming the file and the line on bad input.
TerrainSamples readTerrainCsv(const std::string &path, const std::string &what = "terrain.file");

/// How to build the TIN.
struct TerrainOptions {
  double simplifyError = 0.0; ///< ε (m) of "terrain.simplify_error", >= 0; 0: keep every sample
};

class TerrainSurface final : public GroundSurface {
public:
  /// Triangulates the samples (tf::Error when they span no area in xy: all collinear, or
  /// fewer than three distinct xy positions; a repeated (x, y) keeps its first z).
  explicit TerrainSurface(const TerrainSamples &samples, const TerrainOptions &options = {});
  ~TerrainSurface() override;
  TerrainSurface(const TerrainSurface &) = delete;
  TerrainSurface &operator=(const TerrainSurface &) = delete;

  bool heightAt(double x, double y, double &z, Vec3 &normal) const override;
  bool intersect(const Vec3 &a, const Vec3 &b, GroundHit &hit) const override;
  /// The TIN's vertices and triangles (the solids' static collider, Solids.cpp).
  bool meshTriangles(std::vector<Vec3> &vertices,
                     std::vector<std::array<int, 3>> &triangles) const override;

  /// The flat view (TerrainMesh.h), valid while this object lives.
  const TerrainMeshView &mesh() const { return view_; }
  std::size_t vertexCount() const { return std::size_t(view_.nVertices); }
  std::size_t triangleCount() const { return std::size_t(view_.nTriangles); }
  std::size_t sampleCount() const { return sampleCount_; }
  /// The largest vertical distance of a sample from the TIN (0 without simplification).
  double maxSampleError() const { return maxSampleError_; }
  /// The xy bounding box of the TIN: xmin, xmax, ymin, ymax.
  const double *bounds() const { return bounds_; }
  /// The largest and smallest vertex z.
  double zMin() const { return zMin_; }
  double zMax() const { return zMax_; }

  /// The triangle under (x, y) found through Embree (−1 outside), with its barycentrics.
  int locate(double x, double y, double lambda[3]) const;

private:
  void buildEmbree();

  std::vector<double> vertices_, normals_, gradients_, binZMax_;
  std::vector<int> triangles_, neighbours_, binStart_, binTriangles_;
  TerrainMeshView view_;
  std::size_t sampleCount_ = 0;
  double maxSampleError_ = 0.0;
  double bounds_[4] = {0.0, 0.0, 0.0, 0.0};
  double zMin_ = 0.0, zMax_ = 0.0;
  double offset_[3] = {0.0, 0.0, 0.0}; // Embree's vertices are float, relative to this
  struct EmbreeScene;
  std::unique_ptr<EmbreeScene> embree_;
};

} // namespace tf
