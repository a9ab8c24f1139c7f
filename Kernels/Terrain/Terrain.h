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

/// The hit at fraction s of the segment a→b inside triangle `tri` of the mesh: the point and
/// the blended smooth normal there (the heightfield's and the series' intersect).
inline void terrainGroundHit(const TerrainMeshView &mesh, int tri, double s, const Vec3 &a,
                             const Vec3 &b, GroundHit &hit) {
  hit.t = s;
  hit.point = a + s * (b - a);
  double lambda[3], n[3];
  terrainBarycentrics(mesh, tri, hit.point.x, hit.point.y, lambda);
  terrainBlendNormal(mesh, tri, lambda, n);
  hit.normal = Vec3(n[0], n[1], n[2]);
}

/// The height over (x, y) in triangle `tri` (barycentrics lambda) and the blended smooth
/// normal there (the heightfield's and the series' heightAt).
inline void terrainSurfaceAt(const TerrainMeshView &mesh, int tri, const double lambda[3],
                             double x, double y, double &z, Vec3 &normal) {
  z = terrainPlaneHeight(mesh, tri, x, y);
  double n[3];
  terrainBlendNormal(mesh, tri, lambda, n);
  normal = Vec3(n[0], n[1], n[2]);
}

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

/// One frame of a terrain series (TerrainSeries.h): the height field at a time.
struct TerrainFrame {
  double time = 0.0;      ///< s
  TerrainSamples samples; ///< a grid (every frame of a series shares frame 0's grid)
  std::string name;       ///< for messages: the file it came from (may be empty)
};

/// The most frames, and samples over all frames, a terrain series holds (72 bytes a sample
/// and frame: its height, vertex normal, two triangles' gradients and its bins' tops).
constexpr std::size_t kMaxTerrainFrames = 10000;
constexpr std::size_t kMaxTerrainFrameSamples = std::size_t(1) << 25;

/// How to build the TIN.
struct TerrainOptions {
  double simplifyError = 0.0; ///< ε (m) of "terrain.simplify_error", >= 0; 0: keep every sample
};

class TerrainSurface final : public GroundSurface {
public:
  /// Triangulates the samples (tf::Error when they span no area in xy: all collinear, or
  /// fewer than three distinct xy positions; a repeated (x, y) keeps its first z).
  explicit TerrainSurface(const TerrainSamples &samples, const TerrainOptions &options = {});
  /// A terrain series (TerrainSeries.h, theory.md §5.11): frame 0's TIN (the surface this
  /// object answers for, as above) and, for more than one frame, every frame's vertex heights,
  /// normals, gradients and bin tops on that one triangulation. tf::Error, prefixed by `what`
  /// and naming the frame, for no frames, more than kMaxTerrainFrames, a time that is not
  /// finite or not after the previous one, a frame that is not frame 0's grid, more than
  /// kMaxTerrainFrameSamples samples over the frames, or terrain.simplify_error > 0.
  TerrainSurface(const std::vector<TerrainFrame> &frames, const TerrainOptions &options,
                 const std::string &what = "terrain series");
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
  /// The largest and smallest vertex z (over every frame of a series).
  double zMin() const { return zMin_; }
  double zMax() const { return zMax_; }

  /// The frames of a series (1 for a single height field; the others below are then empty).
  std::size_t frameCount() const { return frameTimes_.empty() ? 1 : frameTimes_.size(); }
  const std::vector<double> &frameTimes() const { return frameTimes_; }
  /// Frame k's vertex heights (nVertices), unit vertex normals (3 each), triangle gradients
  /// (2 each) and bin tops (as TerrainMeshView), on mesh()'s vertices and triangles.
  const std::vector<double> &frameHeights(std::size_t k) const { return frameZ_[k]; }
  const std::vector<double> &frameNormals(std::size_t k) const { return frameNormals_[k]; }
  const std::vector<double> &frameGradients(std::size_t k) const { return frameGradients_[k]; }
  const std::vector<double> &frameBinZMax(std::size_t k) const { return frameBinZMax_[k]; }

  /// The triangle under (x, y) found through Embree (−1 outside), with its barycentrics.
  int locate(double x, double y, double lambda[3]) const;

private:
  void build(const TerrainSamples &samples, const TerrainOptions &options);
  void buildEmbree();
  /// binZMax (TerrainMeshView) of this TIN's bins for the given vertex positions.
  void binTops(const std::vector<double> &vertices, std::vector<double> &out) const;

  std::vector<double> vertices_, normals_, gradients_, binZMax_;
  std::vector<int> triangles_, neighbours_, binStart_, binTriangles_;
  TerrainMeshView view_;
  std::size_t sampleCount_ = 0;
  double maxSampleError_ = 0.0;
  double bounds_[4] = {0.0, 0.0, 0.0, 0.0};
  double zMin_ = 0.0, zMax_ = 0.0;
  double offset_[3] = {0.0, 0.0, 0.0}; // Embree's vertices are float, relative to this
  std::vector<double> frameTimes_;
  std::vector<std::vector<double>> frameZ_, frameNormals_, frameGradients_, frameBinZMax_;
  struct EmbreeScene;
  std::unique_ptr<EmbreeScene> embree_;
};

} // namespace tf
