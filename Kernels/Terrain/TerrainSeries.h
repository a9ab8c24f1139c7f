// TwisterForge engine: a height field that moves, a time series of frames (theory.md §5.11).
//
// The frames (t_k, h_k), k = 0 … K − 1, t_k strictly increasing, share one grid and so one
// triangulation (TerrainSurface's frames constructor, Terrain.h). Between two frames the
// surface is the linear interpolation in time of their heights,
//
//     h(x, y, t) = (1 − w) h_k(x, y) + w h_{k+1}(x, y),   w = (t − t_k) / (t_{k+1} − t_k),
//
// held at the first frame before t_0 and at the last after t_{K−1}. On the shared triangles
// the interpolated surface is itself the TIN of the interpolated vertex heights, so its
// height and triangle gradients are exact interpolations, and the query, the segment test
// and the particles' pass are those of a static TIN (TerrainMesh.h) on the surface at one
// time. The vertex normals are the frames' normals interpolated the same way and
// renormalized, n = normalize((1 − w) n_k + w n_{k+1}) (a normal that turns continuously in
// time; its angle to the exact normal of the interpolated TIN is below
// w (1 − w) |∇h_{k+1} − ∇h_k|² for slopes up to 1).
//
// MovingTerrain is the GroundSurface of a series at one time (setTime), like SeaSurface: each
// simulation owns one over the shared, immutable frames. Its mesh() is a TerrainMeshView
// whose arrays keep their addresses and change their values with setTime, so a particle
// system handed the view once sees the surface at the time last set.
//
// The series file: ParaView's file-series description, "NAME.vti.series", JSON
//
//     {"file-series-version": "1.0",
//      "files": [{"name": "a_000.vti", "time": 0.0}, {"name": "a_001.vti", "time": 0.5}, …]}
//
// names relative to the series file's folder (ParaView opens the same file as a time
// series). readFileSeries parses and checks it; reading the images is the VTK layer's.
#pragma once

#include "Terrain/GroundSurface.h"
#include "Terrain/Terrain.h"

#include <memory>
#include <string>
#include <vector>

namespace tf {

/// One entry of a file-series description.
struct FileSeriesEntry {
  std::string name; ///< as written in the file
  std::string path; ///< resolved against the series file's folder
  double time = 0.0;
};

/// True when `path` names a file-series description (ends with ".series", any case).
bool isFileSeries(const std::string &path);

/// The entries of a file-series description. tf::Error prefixed by `what` for a file that
/// cannot be opened or is not JSON, a missing or non-"1.x" "file-series-version", no "files"
/// list or an empty one, an entry without a non-empty "name" or a finite "time", times that
/// do not increase strictly (naming both entries), more than kMaxTerrainFrames entries.
std::vector<FileSeriesEntry> readFileSeries(const std::string &path, const std::string &what);

/// The surface of a terrain series at one time (setTime).
class MovingTerrain final : public GroundSurface {
public:
  /// `series` must hold at least one frame; it is shared, never changed.
  explicit MovingTerrain(std::shared_ptr<const TerrainSurface> series);
  MovingTerrain(const MovingTerrain &) = delete;
  MovingTerrain &operator=(const MovingTerrain &) = delete;

  const TerrainSurface &series() const { return *series_; }
  double time() const { return time_; }
  /// The surface at time t (held at the first / last frame outside the series' times).
  void setTime(double t);
  /// The frame k and weight w of time t: h = (1 − w) h_k + w h_{k+1} (w = 0 at the ends).
  static void frameWeight(const std::vector<double> &times, double t, std::size_t &k, double &w);

  bool heightAt(double x, double y, double &z, Vec3 &normal) const override;
  /// The first point where a → b goes from above the surface at the current time to below
  /// it (exact on the interpolated TIN, TerrainMesh.h terrainSegmentEntry).
  bool intersect(const Vec3 &a, const Vec3 &b, GroundHit &hit) const override;

  /// The surface at the current time as a flat view (addresses fixed, values per setTime).
  const TerrainMeshView &mesh() const { return view_; }

private:
  std::shared_ptr<const TerrainSurface> series_;
  std::vector<double> vertices_, normals_, gradients_, binZMax_;
  TerrainMeshView view_;
  double time_ = 0.0;
  bool set_ = false;
};

} // namespace tf
