// TwisterForge engine: the "heightfield" terrain (theory.md §5). What it computes is in Terrain.h.
#include "Terrain/Terrain.h"

#include "Error.h"
#include "Format.h"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Projection_traits_xy_3.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/convex_hull_2.h>

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace tf {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Traits = CGAL::Projection_traits_xy_3<Kernel>;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Traits>;
using FaceBase = CGAL::Triangulation_face_base_with_info_2<int, Traits>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Delaunay = CGAL::Delaunay_triangulation_2<Traits, Tds>;
using Point = Kernel::Point_3;

/// The height of the plane through face f's three vertices at (x, y).
double faceHeight(const Delaunay::Face_handle &f, double x, double y) {
  const Point &p0 = f->vertex(0)->point(), &p1 = f->vertex(1)->point(),
              &p2 = f->vertex(2)->point();
  const double area = (p1.x() - p0.x()) * (p2.y() - p0.y()) - (p2.x() - p0.x()) * (p1.y() - p0.y());
  const double l0 = ((p1.x() - x) * (p2.y() - y) - (p2.x() - x) * (p1.y() - y)) / area;
  const double l1 = ((p2.x() - x) * (p0.y() - y) - (p0.x() - x) * (p2.y() - y)) / area;
  const double l2 = 1.0 - l0 - l1;
  return l0 * p0.z() + l1 * p1.z() + l2 * p2.z();
}

/// The finite face holding p, or an empty handle when p is a vertex (its error is 0).
Delaunay::Face_handle finiteFaceOf(const Delaunay &dt, const Point &p, Delaunay::Face_handle &hint,
                                   bool &isVertex) {
  Delaunay::Locate_type lt;
  int li = 0;
  Delaunay::Face_handle f = dt.locate(p, lt, li, hint);
  isVertex = lt == Delaunay::VERTEX;
  if (dt.is_infinite(f) && lt == Delaunay::EDGE)
    f = f->neighbor(li);
  if (dt.is_infinite(f))
    return Delaunay::Face_handle();
  hint = f;
  return f;
}

/// Greedy insertion (Terrain.h): returns the largest vertical error left.
double insertGreedy(Delaunay &dt, const std::vector<Point> &pts, double epsilon) {
  std::vector<Point> hull;
  CGAL::convex_hull_2(pts.begin(), pts.end(), std::back_inserter(hull), Traits());
  dt.insert(hull.begin(), hull.end());
  if (dt.dimension() < 2)
    return 0.0; // reported by the caller
  std::vector<char> inserted(pts.size(), 0);
  for (;;) {
    int nFaces = 0;
    for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f)
      f->info() = nFaces++;
    std::vector<double> worst(std::size_t(nFaces), -1.0);
    std::vector<std::size_t> worstIndex(std::size_t(nFaces), 0);
    Delaunay::Face_handle hint;
    double maxError = 0.0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (inserted[i])
        continue;
      bool isVertex = false;
      const Delaunay::Face_handle f = finiteFaceOf(dt, pts[i], hint, isVertex);
      if (isVertex || f == Delaunay::Face_handle()) {
        inserted[i] = 1; // a repeated (x, y): nothing to insert
        continue;
      }
      const double e = std::abs(pts[i].z() - faceHeight(f, pts[i].x(), pts[i].y()));
      maxError = std::max(maxError, e);
      const std::size_t k = std::size_t(f->info());
      if (e > worst[k]) {
        worst[k] = e;
        worstIndex[k] = i;
      }
    }
    if (maxError <= epsilon)
      return maxError;
    std::vector<Point> batch;
    for (std::size_t k = 0; k < worst.size(); ++k)
      if (worst[k] > epsilon) {
        batch.push_back(pts[worstIndex[k]]);
        inserted[worstIndex[k]] = 1;
      }
    dt.insert(batch.begin(), batch.end());
  }
}

/// Plane gradients of the triangles and the angle-weighted unit vertex normals of a TIN
/// (Terrain.h) with the given vertices (xyz) and triangles.
void surfaceDerivatives(const std::vector<double> &vertices, const std::vector<int> &triangles,
                        std::vector<double> &gradients, std::vector<double> &normals) {
  const std::size_t nt = triangles.size() / 3, nv = vertices.size() / 3;
  gradients.assign(2 * nt, 0.0);
  normals.assign(3 * nv, 0.0);
  auto P = [&](int v) {
    return Vec3(vertices[3 * std::size_t(v)], vertices[3 * std::size_t(v) + 1],
                vertices[3 * std::size_t(v) + 2]);
  };
  for (std::size_t t = 0; t < nt; ++t) {
    const int *tri = &triangles[3 * t];
    const Vec3 p[3] = {P(tri[0]), P(tri[1]), P(tri[2])};
    const Vec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
    const double det = e1.x * e2.y - e2.x * e1.y;
    gradients[2 * t] = (e1.z * e2.y - e2.z * e1.y) / det;
    gradients[2 * t + 1] = (e2.z * e1.x - e1.z * e2.x) / det;
    const Vec3 n = glm::normalize(glm::cross(e1, e2));
    for (int k = 0; k < 3; ++k) {
      const Vec3 u = p[(k + 1) % 3] - p[k], w = p[(k + 2) % 3] - p[k];
      const double angle = std::atan2(glm::length(glm::cross(u, w)), glm::dot(u, w));
      for (int c = 0; c < 3; ++c)
        normals[3 * std::size_t(tri[k]) + std::size_t(c)] += angle * n[c];
    }
  }
  for (std::size_t v = 0; v < nv; ++v) {
    const Vec3 n = glm::normalize(Vec3(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]));
    normals[3 * v] = n.x;
    normals[3 * v + 1] = n.y;
    normals[3 * v + 2] = n.z;
  }
}

} // namespace

// ---------------------------------------------------------------------------------------------
// Samples
// ---------------------------------------------------------------------------------------------

TerrainSamples TerrainSamples::fromGrid(const double origin[2], const double spacing[2], int nx,
                                        int ny, const std::vector<double> &heights,
                                        const std::string &what) {
  if (nx < 2 || ny < 2)
    throw Error(what + ": the height field is a " + std::to_string(nx) + " x " +
                std::to_string(ny) + " grid; at least 2 x 2 samples are needed (a 2D image)");
  for (int k = 0; k < 2; ++k) {
    if (!std::isfinite(origin[k]))
      throw Error(what + ": the grid origin must be finite");
    if (!(spacing[k] > 0.0) || !std::isfinite(spacing[k]))
      throw Error(what + ": the grid spacing " + formatNumber(spacing[k]) +
                  " must be a finite number > 0");
  }
  if (heights.size() != std::size_t(nx) * std::size_t(ny))
    throw Error(what + ": " + std::to_string(heights.size()) + " elevations for a " +
                std::to_string(nx) + " x " + std::to_string(ny) + " grid");
  TerrainSamples s;
  s.nx = nx;
  s.ny = ny;
  s.origin[0] = origin[0];
  s.origin[1] = origin[1];
  s.spacing[0] = spacing[0];
  s.spacing[1] = spacing[1];
  s.points.reserve(heights.size());
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double z = heights[std::size_t(j) * std::size_t(nx) + std::size_t(i)];
      const double x = origin[0] + i * spacing[0], y = origin[1] + j * spacing[1];
      if (!std::isfinite(z))
        throw Error(what + ": the elevation at grid sample (" + std::to_string(i) + ", " +
                    std::to_string(j) + ") (x = " + formatNumber(x) + ", y = " +
                    formatNumber(y) + ") is " + formatNumber(z) + "; elevations must be finite");
      s.points.emplace_back(x, y, z);
    }
  return s;
}

TerrainSamples TerrainSamples::fromPoints(std::vector<Vec3> points, const std::string &what) {
  if (points.size() < 3)
    throw Error(what + ": " + std::to_string(points.size()) +
                " points given; at least 3 points (not all on one line in xy) are needed");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3 &p = points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw Error(what + ": point " + std::to_string(i) + " (" + formatNumber(p.x) + ", " +
                  formatNumber(p.y) + ", " + formatNumber(p.z) +
                  ") is not finite; elevations and coordinates must be finite");
  }
  TerrainSamples s;
  s.points = std::move(points);
  return s;
}

TerrainSamples readTerrainCsv(const std::string &path, const std::string &what) {
  std::ifstream in(path);
  if (!in)
    throw Error(what + ": cannot open \"" + path + "\"");
  std::vector<Vec3> pts;
  std::string line;
  int lineNo = 0;
  bool first = true;
  while (std::getline(in, line)) {
    ++lineNo;
    const auto start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos || line[start] == '#')
      continue;
    std::string row = line;
    std::replace(row.begin(), row.end(), ',', ' ');
    std::istringstream fields(row);
    double v[3];
    std::string extra;
    const bool ok = bool(fields >> v[0] >> v[1] >> v[2]) && !(fields >> extra);
    if (!ok) {
      if (first) { // a header line of column names
        first = false;
        continue;
      }
      throw Error(what + ": line " + std::to_string(lineNo) + " of \"" + path +
                  "\" is not three numbers x,y,z: \"" + line + "\"");
    }
    first = false;
    pts.emplace_back(v[0], v[1], v[2]);
  }
  return TerrainSamples::fromPoints(std::move(pts), what + " \"" + path + "\"");
}

// ---------------------------------------------------------------------------------------------
// The TIN
// ---------------------------------------------------------------------------------------------

struct TerrainSurface::EmbreeScene {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~EmbreeScene() {
    if (scene)
      rtcReleaseScene(scene);
    if (device)
      rtcReleaseDevice(device);
  }
};

TerrainSurface::TerrainSurface(const TerrainSamples &samples, const TerrainOptions &options) {
  build(samples, options);
}

void TerrainSurface::build(const TerrainSamples &samples, const TerrainOptions &options) {
  if (!(options.simplifyError >= 0.0) || !std::isfinite(options.simplifyError))
    throw Error("\"terrain.simplify_error\" = " + formatNumber(options.simplifyError) +
                    " must be a finite number >= 0 (m)",
                "terrain.simplify_error", formatNumber(options.simplifyError));
  if (samples.points.size() < 3)
    throw Error("terrain: " + std::to_string(samples.points.size()) +
                " samples; at least 3 points (not all on one line in xy) are needed");
  sampleCount_ = samples.points.size();
  std::vector<Point> pts;
  pts.reserve(samples.points.size());
  for (const Vec3 &p : samples.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw Error("terrain: a sample is not finite (" + formatNumber(p.x) + ", " +
                  formatNumber(p.y) + ", " + formatNumber(p.z) + ")");
    pts.emplace_back(p.x, p.y, p.z);
  }

  Delaunay dt;
  if (options.simplifyError > 0.0)
    maxSampleError_ = insertGreedy(dt, pts, options.simplifyError);
  else
    dt.insert(pts.begin(), pts.end());
  if (dt.dimension() < 2)
    throw Error("terrain: the " + std::to_string(pts.size()) +
                " samples span no area in xy (all on one line, or fewer than 3 distinct "
                "(x, y)); a terrain needs a 2D set of points");

  // Vertices and triangles, counter-clockwise in xy.
  int nv = 0;
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) {
    v->info() = nv++;
    const Point &p = v->point();
    vertices_.insert(vertices_.end(), {p.x(), p.y(), p.z()});
  }
  int nt = 0;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f)
    f->info() = nt++;
  triangles_.reserve(3 * std::size_t(nt));
  neighbours_.reserve(3 * std::size_t(nt));
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f)
    for (int k = 0; k < 3; ++k) {
      triangles_.push_back(f->vertex(k)->info());
      const Delaunay::Face_handle g = f->neighbor(k);
      neighbours_.push_back(dt.is_infinite(g) ? -1 : g->info());
    }

  // Plane gradients, face normals and angle-weighted vertex normals.
  surfaceDerivatives(vertices_, triangles_, gradients_, normals_);

  // Bounds and bins (about two triangles a bin).
  bounds_[0] = bounds_[2] = std::numeric_limits<double>::infinity();
  bounds_[1] = bounds_[3] = -std::numeric_limits<double>::infinity();
  zMin_ = std::numeric_limits<double>::infinity();
  zMax_ = -zMin_;
  for (int v = 0; v < nv; ++v) {
    bounds_[0] = std::min(bounds_[0], vertices_[3 * v]);
    bounds_[1] = std::max(bounds_[1], vertices_[3 * v]);
    bounds_[2] = std::min(bounds_[2], vertices_[3 * v + 1]);
    bounds_[3] = std::max(bounds_[3], vertices_[3 * v + 1]);
    zMin_ = std::min(zMin_, vertices_[3 * v + 2]);
    zMax_ = std::max(zMax_, vertices_[3 * v + 2]);
  }
  const double w = bounds_[1] - bounds_[0], h = bounds_[3] - bounds_[2];
  const double bins = std::max(1.0, 0.5 * nt);
  int nbx = std::max(1, int(std::lround(std::sqrt(bins * w / h))));
  int nby = std::max(1, int(std::lround(bins / nbx)));
  nbx = std::min(nbx, 4096);
  nby = std::min(nby, 4096);
  view_.x0 = bounds_[0];
  view_.y0 = bounds_[2];
  view_.bx = w / nbx;
  view_.by = h / nby;
  view_.nbx = nbx;
  view_.nby = nby;
  auto binRange = [&](int t, int &i0, int &i1, int &j0, int &j1) {
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 2; ++c) {
        const double v = vertices_[3 * std::size_t(triangles_[3 * t + k]) + std::size_t(c)];
        lo[c] = std::min(lo[c], v);
        hi[c] = std::max(hi[c], v);
      }
    // A margin of round-off so that a point on a bin edge finds the triangles of both bins.
    const double mx = 1e-9 * view_.bx, my = 1e-9 * view_.by;
    i0 = std::clamp(int((lo[0] - mx - view_.x0) / view_.bx), 0, nbx - 1);
    i1 = std::clamp(int((hi[0] + mx - view_.x0) / view_.bx), 0, nbx - 1);
    j0 = std::clamp(int((lo[1] - my - view_.y0) / view_.by), 0, nby - 1);
    j1 = std::clamp(int((hi[1] + my - view_.y0) / view_.by), 0, nby - 1);
  };
  binStart_.assign(std::size_t(nbx) * std::size_t(nby) + 1, 0);
  for (int t = 0; t < nt; ++t) {
    int i0, i1, j0, j1;
    binRange(t, i0, i1, j0, j1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        ++binStart_[std::size_t(j) * std::size_t(nbx) + std::size_t(i) + 1];
  }
  for (std::size_t k = 1; k < binStart_.size(); ++k)
    binStart_[k] += binStart_[k - 1];
  binTriangles_.assign(std::size_t(binStart_.back()), 0);
  std::vector<int> fill(binStart_.begin(), binStart_.end() - 1);
  for (int t = 0; t < nt; ++t) {
    int i0, i1, j0, j1;
    binRange(t, i0, i1, j0, j1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        binTriangles_[std::size_t(fill[std::size_t(j) * std::size_t(nbx) + std::size_t(i)]++)] = t;
  }

  binTops(vertices_, binZMax_);
  view_.nVertices = nv;
  view_.nTriangles = nt;
  view_.vertices = vertices_.data();
  view_.normals = normals_.data();
  view_.triangles = triangles_.data();
  view_.gradients = gradients_.data();
  view_.binStart = binStart_.data();
  view_.binTriangles = binTriangles_.data();
  view_.binZMax = binZMax_.data();
  buildEmbree();
}

void TerrainSurface::binTops(const std::vector<double> &vertices, std::vector<double> &out) const {
  out.assign(std::size_t(view_.nbx) * std::size_t(view_.nby), -INFINITY);
  for (std::size_t k = 0; k + 1 < binStart_.size(); ++k) {
    if (binStart_[k] == binStart_[k + 1])
      out[k] = INFINITY; // no triangle: outside the TIN
    for (int q = binStart_[k]; q < binStart_[k + 1]; ++q) {
      const int t = binTriangles_[std::size_t(q)];
      for (int c = 0; c < 3; ++c) {
        out[k] = std::max(out[k], vertices[3 * std::size_t(triangles_[3 * t + c]) + 2]);
        if (neighbours_[3 * std::size_t(t) + std::size_t(c)] < 0)
          out[k] = INFINITY; // on the boundary: a point here may be outside
      }
    }
  }
}

TerrainSurface::TerrainSurface(const std::vector<TerrainFrame> &frames,
                               const TerrainOptions &options, const std::string &what) {
  if (frames.empty())
    throw Error(what + ": the series lists no frames; give at least one (time, height field)");
  if (frames.size() > kMaxTerrainFrames)
    throw Error(what + ": " + std::to_string(frames.size()) + " frames; a terrain series holds at "
                "most " + std::to_string(kMaxTerrainFrames) + " frames");
  const TerrainSamples &first = frames.front().samples;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const TerrainFrame &f = frames[k];
    const std::string entry = what + ", frame " + std::to_string(k) +
                              (f.name.empty() ? std::string() : " \"" + f.name + "\"");
    if (!std::isfinite(f.time))
      throw Error(entry + ": its time " + formatNumber(f.time) + " is not finite");
    if (k > 0 && !(f.time > frames[k - 1].time))
      throw Error(entry + ": its time " + formatNumber(f.time) + " is not after frame " +
                  std::to_string(k - 1) + "'s (" + formatNumber(frames[k - 1].time) +
                  "); the times of a series must increase strictly");
    if (frames.size() == 1)
      break;
    if (f.samples.nx < 2 || f.samples.ny < 2)
      throw Error(entry + ": not a grid; every frame of a series is a 2D image (.vti)");
    if (f.samples.nx != first.nx || f.samples.ny != first.ny ||
        f.samples.origin[0] != first.origin[0] || f.samples.origin[1] != first.origin[1] ||
        f.samples.spacing[0] != first.spacing[0] || f.samples.spacing[1] != first.spacing[1])
      throw Error(entry + ": a " + std::to_string(f.samples.nx) + " x " +
                  std::to_string(f.samples.ny) + " grid from (" + formatNumber(f.samples.origin[0]) +
                  ", " + formatNumber(f.samples.origin[1]) + ") spaced (" +
                  formatNumber(f.samples.spacing[0]) + ", " + formatNumber(f.samples.spacing[1]) +
                  "); frame 0 is a " + std::to_string(first.nx) + " x " + std::to_string(first.ny) +
                  " grid from (" + formatNumber(first.origin[0]) + ", " +
                  formatNumber(first.origin[1]) + ") spaced (" + formatNumber(first.spacing[0]) +
                  ", " + formatNumber(first.spacing[1]) +
                  "); every frame of a series must have the same grid");
  }
  if (frames.size() > 1) {
    if (options.simplifyError != 0.0)
      throw Error("\"terrain.simplify_error\" = " + formatNumber(options.simplifyError) +
                      " with a terrain series (" + what +
                      "): the frames share one triangulation of every sample; allowed: 0",
                  "terrain.simplify_error", formatNumber(options.simplifyError));
    const double total = double(first.points.size()) * double(frames.size());
    if (total > double(kMaxTerrainFrameSamples))
      throw Error(what + ": " + std::to_string(frames.size()) + " frames of " +
                  std::to_string(first.points.size()) + " samples (" + formatNumber(total) +
                  " in all); a terrain series holds at most " +
                  std::to_string(kMaxTerrainFrameSamples) +
                  " samples over its frames (about 72 bytes each); use fewer or coarser frames");
  }
  build(first, options);
  if (frames.size() == 1)
    return;
  // Every frame on frame 0's triangulation: vertex v is grid sample (i, j) of its (x, y).
  const int nv = view_.nVertices;
  std::vector<std::size_t> sampleOf(static_cast<std::size_t>(nv));
  for (int v = 0; v < nv; ++v) {
    const long i = std::lround((vertices_[3 * std::size_t(v)] - first.origin[0]) / first.spacing[0]);
    const long j = std::lround((vertices_[3 * std::size_t(v) + 1] - first.origin[1]) / first.spacing[1]);
    sampleOf[std::size_t(v)] = std::size_t(j) * std::size_t(first.nx) + std::size_t(i);
  }
  frameTimes_.resize(frames.size());
  frameZ_.resize(frames.size());
  frameNormals_.resize(frames.size());
  frameGradients_.resize(frames.size());
  frameBinZMax_.resize(frames.size());
  std::vector<double> vertices = vertices_;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    frameTimes_[k] = frames[k].time;
    std::vector<double> &z = frameZ_[k];
    z.resize(std::size_t(nv));
    for (int v = 0; v < nv; ++v) {
      z[std::size_t(v)] = frames[k].samples.points[sampleOf[std::size_t(v)]].z;
      vertices[3 * std::size_t(v) + 2] = z[std::size_t(v)];
      zMin_ = std::min(zMin_, z[std::size_t(v)]);
      zMax_ = std::max(zMax_, z[std::size_t(v)]);
    }
    surfaceDerivatives(vertices, triangles_, frameGradients_[k], frameNormals_[k]);
    binTops(vertices, frameBinZMax_[k]);
  }
}

TerrainSurface::~TerrainSurface() = default;

void TerrainSurface::buildEmbree() {
  embree_ = std::make_unique<EmbreeScene>();
  embree_->device = rtcNewDevice("threads=1");
  if (!embree_->device)
    throw Error("terrain: Embree could not create a device (error " +
                std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
  offset_[0] = 0.5 * (bounds_[0] + bounds_[1]);
  offset_[1] = 0.5 * (bounds_[2] + bounds_[3]);
  offset_[2] = 0.5 * (zMin_ + zMax_);
  embree_->scene = rtcNewScene(embree_->device);
  rtcSetSceneFlags(embree_->scene, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry geom = rtcNewGeometry(embree_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  float *v = static_cast<float *>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
      std::size_t(view_.nVertices)));
  for (std::size_t k = 0; k < vertices_.size(); ++k)
    v[k] = float(vertices_[k] - offset_[k % 3]);
  unsigned *idx = static_cast<unsigned *>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
      std::size_t(view_.nTriangles)));
  for (std::size_t k = 0; k < triangles_.size(); ++k)
    idx[k] = unsigned(triangles_[k]);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(embree_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(embree_->scene);
}

namespace {

RTCRayHit makeRay(const double org[3], const double dir[3], float tfar) {
  RTCRayHit rh;
  rh.ray.org_x = float(org[0]);
  rh.ray.org_y = float(org[1]);
  rh.ray.org_z = float(org[2]);
  rh.ray.dir_x = float(dir[0]);
  rh.ray.dir_y = float(dir[1]);
  rh.ray.dir_z = float(dir[2]);
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = tfar;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.flags = 0;
  rh.ray.time = 0.0f;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

} // namespace

bool TerrainSurface::meshTriangles(std::vector<Vec3> &vertices,
                                   std::vector<std::array<int, 3>> &triangles) const {
  vertices.resize(vertices_.size() / 3);
  for (std::size_t v = 0; v < vertices.size(); ++v)
    vertices[v] = Vec3(vertices_[3 * v], vertices_[3 * v + 1], vertices_[3 * v + 2]);
  triangles.resize(triangles_.size() / 3);
  for (std::size_t t = 0; t < triangles.size(); ++t)
    triangles[t] = {triangles_[3 * t], triangles_[3 * t + 1], triangles_[3 * t + 2]};
  return !triangles.empty();
}

int TerrainSurface::locate(double x, double y, double lambda[3]) const {
  if (!(x >= bounds_[0] && x <= bounds_[1] && y >= bounds_[2] && y <= bounds_[3]))
    return -1;
  const double org[3] = {x - offset_[0], y - offset_[1], zMax_ - offset_[2] + 1.0 +
                                                              0.01 * (zMax_ - zMin_)};
  const double dir[3] = {0.0, 0.0, -1.0};
  RTCRayHit rh = makeRay(org, dir, std::numeric_limits<float>::infinity());
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcIntersect1(embree_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
    return terrainLocate(view_, x, y, lambda); // a float miss on an edge: the bins decide
  // Walk from Embree's triangle to the one that holds (x, y) in double precision.
  int t = int(rh.hit.primID);
  for (int steps = 0; steps < 64; ++steps) {
    const double lo = terrainBarycentrics(view_, t, x, y, lambda);
    if (lo >= -kTerrainInsideEps)
      return t;
    int worst = 0;
    for (int k = 1; k < 3; ++k)
      if (lambda[k] < lambda[worst])
        worst = k;
    const int next = neighbours_[3 * std::size_t(t) + std::size_t(worst)];
    if (next < 0)
      return -1; // beyond the TIN's boundary (its convex hull)
    t = next;
  }
  return terrainLocate(view_, x, y, lambda);
}

bool TerrainSurface::heightAt(double x, double y, double &z, Vec3 &normal) const {
  double lambda[3];
  const int t = locate(x, y, lambda);
  if (t < 0)
    return false;
  terrainSurfaceAt(view_, t, lambda, x, y, z, normal);
  return true;
}

bool TerrainSurface::intersect(const Vec3 &a, const Vec3 &b, GroundHit &hit) const {
  const double pa[3] = {a.x, a.y, a.z}, pb[3] = {b.x, b.y, b.z};
  const double org[3] = {a.x - offset_[0], a.y - offset_[1], a.z - offset_[2]};
  const double dir[3] = {b.x - a.x, b.y - a.y, b.z - a.z};
  int t = -1;
  double s = 0.0;
  if (dir[0] != 0.0 || dir[1] != 0.0 || dir[2] != 0.0) {
    RTCRayHit rh = makeRay(org, dir, 1.0f + 1e-4f);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcIntersect1(embree_->scene, &context, &rh);
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID &&
        terrainTriangleEntry(view_, int(rh.hit.primID), pa, pb, s))
      t = int(rh.hit.primID);
  }
  if (t < 0) {
    // Embree missed (single precision on a short step) or hit a neighbour of the entry
    // triangle: decide in double precision. The bins only need a look when the segment ends
    // below the surface or Embree saw something.
    double zb = 0.0;
    Vec3 nb;
    const bool endsBelow = heightAt(b.x, b.y, zb, nb) && b.z < zb;
    if (!endsBelow)
      return false;
    t = terrainSegmentEntry(view_, pa, pb, s);
    if (t < 0)
      return false;
  }
  terrainGroundHit(view_, t, s, a, b, hit);
  return true;
}

} // namespace tf
