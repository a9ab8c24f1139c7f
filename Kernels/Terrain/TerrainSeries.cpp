// TwisterForge engine: a terrain series. The definitions are in TerrainSeries.h (theory.md §5.11).
#include "Terrain/TerrainSeries.h"

#include "Error.h"
#include "Format.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace tf {

bool isFileSeries(const std::string &path) {
  const std::string tail = ".series";
  if (path.size() < tail.size())
    return false;
  std::string end = path.substr(path.size() - tail.size());
  std::transform(end.begin(), end.end(), end.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return end == tail;
}

std::vector<FileSeriesEntry> readFileSeries(const std::string &path, const std::string &what) {
  std::ifstream in(path);
  if (!in)
    throw Error(what + ": cannot open the series file \"" + path + "\"");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception &e) {
    throw Error(what + ": not a JSON file-series description (" + std::string(e.what()) + ")");
  }
  const std::string form = " (ParaView's {\"file-series-version\": \"1.0\", \"files\": [{\"name\": "
                           "\"a_000.vti\", \"time\": 0}, ...]})";
  if (!j.is_object() || !j.contains("file-series-version") ||
      !j["file-series-version"].is_string() ||
      j["file-series-version"].get<std::string>().rfind("1.", 0) != 0)
    throw Error(what + ": no \"file-series-version\" \"1.0\"; a file-series description is" + form);
  if (!j.contains("files") || !j["files"].is_array())
    throw Error(what + ": no \"files\" list; a file-series description is" + form);
  const nlohmann::json &files = j["files"];
  if (files.empty())
    throw Error(what + ": the \"files\" list is empty; give at least one {\"name\", \"time\"}");
  if (files.size() > kMaxTerrainFrames)
    throw Error(what + ": " + std::to_string(files.size()) + " files; a terrain series holds at "
                "most " + std::to_string(kMaxTerrainFrames) + " frames");
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  std::vector<FileSeriesEntry> out;
  for (std::size_t k = 0; k < files.size(); ++k) {
    const nlohmann::json &e = files[k];
    const std::string entry = what + ", entry " + std::to_string(k);
    if (!e.is_object() || !e.contains("name") || !e["name"].is_string() ||
        e["name"].get<std::string>().empty())
      throw Error(entry + ": no \"name\" (a non-empty file name)");
    FileSeriesEntry f;
    f.name = e["name"].get<std::string>();
    if (!e.contains("time") || !e["time"].is_number())
      throw Error(entry + " \"" + f.name + "\": no \"time\" (a number, s)");
    f.time = e["time"].get<double>();
    if (!std::isfinite(f.time))
      throw Error(entry + " \"" + f.name + "\": its time is not finite");
    if (!out.empty() && !(f.time > out.back().time))
      throw Error(entry + " \"" + f.name + "\": its time " + formatNumber(f.time) +
                  " is not after entry " + std::to_string(k - 1) + " \"" + out.back().name +
                  "\"'s (" + formatNumber(out.back().time) +
                  "); the times of a series must increase strictly");
    const std::filesystem::path p(f.name);
    f.path = p.is_absolute() || folder.empty() ? p.string() : (folder / p).string();
    out.push_back(std::move(f));
  }
  return out;
}

MovingTerrain::MovingTerrain(std::shared_ptr<const TerrainSurface> series)
    : series_(std::move(series)) {
  const TerrainMeshView &m = series_->mesh();
  view_ = m;
  vertices_.assign(m.vertices, m.vertices + 3 * std::size_t(m.nVertices));
  normals_.assign(m.normals, m.normals + 3 * std::size_t(m.nVertices));
  gradients_.assign(m.gradients, m.gradients + 2 * std::size_t(m.nTriangles));
  binZMax_.assign(m.binZMax, m.binZMax + std::size_t(m.nbx) * std::size_t(m.nby));
  view_.vertices = vertices_.data();
  view_.normals = normals_.data();
  view_.gradients = gradients_.data();
  view_.binZMax = binZMax_.data();
  setTime(0.0);
}

void MovingTerrain::frameWeight(const std::vector<double> &times, double t, std::size_t &k,
                                double &w) {
  k = 0;
  w = 0.0;
  if (times.size() < 2 || !(t > times.front()))
    return; // before the first frame (or one frame): the first
  if (t >= times.back()) {
    k = times.size() - 1; // after the last: the last
    return;
  }
  k = std::size_t(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
  w = (t - times[k]) / (times[k + 1] - times[k]);
}

void MovingTerrain::setTime(double t) {
  if (set_ && t == time_)
    return;
  time_ = t;
  set_ = true;
  const TerrainSurface &s = *series_;
  if (s.frameCount() < 2)
    return; // a single frame: the TIN as it is
  std::size_t k = 0;
  double w = 0.0;
  frameWeight(s.frameTimes(), t, k, w);
  const std::size_t k1 = w > 0.0 ? k + 1 : k;
  const double u = 1.0 - w;
  const std::vector<double> &z0 = s.frameHeights(k), &z1 = s.frameHeights(k1);
  const std::vector<double> &n0 = s.frameNormals(k), &n1 = s.frameNormals(k1);
  const std::vector<double> &g0 = s.frameGradients(k), &g1 = s.frameGradients(k1);
  const std::vector<double> &b0 = s.frameBinZMax(k), &b1 = s.frameBinZMax(k1);
  for (std::size_t v = 0; v < z0.size(); ++v) {
    vertices_[3 * v + 2] = u * z0[v] + w * z1[v];
    double n[3];
    for (int c = 0; c < 3; ++c)
      n[c] = u * n0[3 * v + std::size_t(c)] + w * n1[3 * v + std::size_t(c)];
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int c = 0; c < 3; ++c)
      normals_[3 * v + std::size_t(c)] = n[c] / len;
  }
  for (std::size_t q = 0; q < gradients_.size(); ++q)
    gradients_[q] = u * g0[q] + w * g1[q];
  // The bins' tops: max((1 − w) a + w b) <= (1 − w) max a + w max b, +inf kept.
  for (std::size_t q = 0; q < binZMax_.size(); ++q)
    binZMax_[q] = std::isinf(b0[q]) || std::isinf(b1[q]) ? INFINITY : u * b0[q] + w * b1[q];
}

bool MovingTerrain::heightAt(double x, double y, double &z, Vec3 &normal) const {
  double lambda[3];
  // The triangle under (x, y) does not depend on the heights: frame 0's Embree scene finds it.
  const int t = series_->locate(x, y, lambda);
  if (t < 0)
    return false;
  terrainSurfaceAt(view_, t, lambda, x, y, z, normal);
  return true;
}

bool MovingTerrain::intersect(const Vec3 &a, const Vec3 &b, GroundHit &hit) const {
  const double pa[3] = {a.x, a.y, a.z}, pb[3] = {b.x, b.y, b.z};
  double s = 0.0;
  const int t = terrainSegmentEntry(view_, pa, pb, s);
  if (t < 0)
    return false;
  terrainGroundHit(view_, t, s, a, b, hit);
  return true;
}

} // namespace tf
