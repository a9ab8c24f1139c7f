#include "Core/Filament.h"

#include "Core/BiotSavart.h"
#include "Core/CoreSmoothing.h"
#include "Error.h"
#include "Format.h"
#include "Core/LocalInduction.h"
#include "Funnel/SegmentTree.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace tf {

namespace {

// Vertex counts from which the velocity loop is spread over threads, in chunks of 8 vertices:
// a 64-segment core with its ground image costs tens of microseconds a stage, and two
// threads took the frame bench's core from 0.71–0.78 to 0.49–0.52 ms a frame
// (performance.md); below 32 vertices waking the team costs more than the work.
constexpr long kParallelVertexThreshold = 32;

// The Biot–Savart sums (theory.md §2, §8). Every vertex sums all segments of the core and of its
// image: structure-of-arrays copies of both polylines (a ring stored open, its first vertex
// repeated at the end) feed soaRangeAdd (SegmentTree.h), which computes each vertex distance
// once for its two segments and runs the per-segment arithmetic in a vectorized loop, with a
// fixed summation order. Incident segments are left out exactly as polylineVelocity does
// (weight 0). From kTreeVertexThreshold vertices on, the sums go through segment trees of the
// two polylines (double precision): near segments exact, far chains by their chords, with a
// per-vertex error bound of kTreeTolerance · |Γ|/(4π ℓ̄) (ℓ̄ the mean segment length, the
// velocity scale of one segment at one segment's distance; SegmentTree.h derives the bound),
// checked against the exact sums by Testing/Cxx/TestAcceleration.cpp.
constexpr long kTreeVertexThreshold = 384;
constexpr double kTreeTolerance = 1e-4;
constexpr int kTreeBucket = 16;

// Scratch of the sums, per calling thread (FilamentDynamics' declared members are the public
// interface of Filament.h; kept here, their capacity is reused: no allocation once the vertex
// count is steady).
struct BiotSavartScratch {
  std::vector<double> core, coreTangent, image, imageTangent, interleaved;
  SegmentTree<double> coreTree, imageTree;
};

BiotSavartScratch &biotSavartScratch() {
  thread_local BiotSavartScratch scratch;
  return scratch;
}

// SoA vertices (n, or n + 1 for a ring) and unit tangents of the polyline q(0..n−1), each
// vertex mapped by `map`; returns the vertex count stored.
template <class Map>
int fillPolyline(const std::vector<Vec3> &pts, bool closed, Map map, std::vector<double> &v,
                 std::vector<double> &t) {
  const int n = int(pts.size());
  const int nv = closed ? n + 1 : n, ns = nv - 1;
  v.resize(3 * std::size_t(nv));
  t.resize(3 * std::size_t(ns > 0 ? ns : 0));
  for (int i = 0; i < nv; ++i) {
    const Vec3 q = map(pts[std::size_t(i % n)]);
    v[i] = q.x;
    v[nv + i] = q.y;
    v[2 * nv + i] = q.z;
  }
  for (int j = 0; j < ns; ++j) {
    const double e[3] = {v[j + 1] - v[j], v[nv + j + 1] - v[nv + j],
                         v[2 * nv + j + 1] - v[2 * nv + j]};
    const double l2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    const double il = l2 > 0.0 ? 1.0 / std::sqrt(l2) : 0.0;
    for (int k = 0; k < 3; ++k)
      t[std::size_t(k) * ns + j] = e[k] * il;
  }
  return nv;
}

void buildTree(const std::vector<double> &soa, int nv, std::vector<double> &interleaved,
               SegmentTree<double> &tree) {
  interleaved.resize(3 * std::size_t(nv));
  for (int i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k)
      interleaved[3 * std::size_t(i) + k] = soa[std::size_t(k) * nv + i];
  tree.build(interleaved.data(), nv);
}

bool isFinite(const Vec3 &v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// The uniform Catmull–Rom point halfway between p1 and p2.
Vec3 catmullRomMidpoint(const Vec3 &p0, const Vec3 &p1, const Vec3 &p2, const Vec3 &p3) {
  return (-p0 + 9.0 * p1 + 9.0 * p2 - p3) / 16.0;
}

} // namespace

double FilamentParams::delta2() const { return std::exp(-1.5) * coreRadius * coreRadius; }

FilamentDynamics::FilamentDynamics(const FilamentParams &params) : params_(params) {
  if (params_.hasGround) {
    const double n = glm::length(params_.ground.normal);
    if (!(n > 0.0))
      throw Error("\"terrain.normal\" = " + formatVector(params_.ground.normal) +
                      " must be a nonzero vector",
                  "terrain.normal", formatVector(params_.ground.normal));
    params_.ground.normal /= n;
  }
  if (!(params_.coreRadius > 0.0))
    throw Error("core radius a must be > 0");
}

void FilamentDynamics::setGround(const GroundPlane &ground) {
  const double n = glm::length(ground.normal);
  if (!(n > 0.0) || !std::isfinite(n))
    throw Error("terrain: the ground normal must be a finite nonzero vector");
  params_.ground.point = ground.point;
  params_.ground.normal = ground.normal / n;
}

void FilamentDynamics::anchorEnds(Filament &f, double tolerance) const {
  f.baseAnchored = f.topAnchored = false;
  if (f.closed || !params_.hasGround || f.points.size() < 2)
    return;
  f.baseAnchored = std::abs(params_.ground.height(f.points.front())) <= tolerance;
  f.topAnchored = std::abs(params_.ground.height(f.points.back())) <= tolerance;
}

bool FilamentDynamics::neighbours(const Filament &f, const std::vector<Vec3> &pts,
                                  std::size_t i, Vec3 &prev, Vec3 &next) const {
  const std::size_t n = pts.size();
  if (n < 2)
    return false;
  if (f.closed) {
    prev = pts[(i + n - 1) % n];
    next = pts[(i + 1) % n];
    return true;
  }
  if (i > 0 && i + 1 < n) {
    prev = pts[i - 1];
    next = pts[i + 1];
    return true;
  }
  const GroundPlane &g = params_.ground;
  if (i == 0 && f.baseAnchored) {
    prev = g.reflect(pts[1]);
    next = pts[1];
    return true;
  }
  if (i + 1 == n && f.topAnchored) {
    prev = pts[n - 2];
    next = g.reflect(pts[n - 2]);
    return true;
  }
  return false; // a free end: one-sided LIA, zero curvature
}

void FilamentDynamics::velocity(const Filament &f, const std::vector<Vec3> &pts,
                                std::vector<Vec3> &out, double t) {
  const std::size_t n = pts.size();
  out.resize(n);
  const FilamentParams &p = params_;
  const Vec3 wind = p.windAt(t); // the ambient wind at this stage's time (theory.md §3.3)
  const std::size_t top = n - 1;
  const bool tetheredTop = !f.closed && !f.topAnchored && p.top == TopMode::Tethered;
  auto anchored = [&](std::size_t i) {
    return !f.closed && ((i == 0 && f.baseAnchored) || (i == top && f.topAnchored));
  };

  if (!p.selfAdvection) {
    for (std::size_t i = 0; i < n; ++i)
      out[i] = anchored(i) ? p.ground.tangential(wind) : wind;
    return;
  }

  const double gamma = p.circulation;
  const double delta2 = p.delta2();
  if (n < 2) {
    for (std::size_t i = 0; i < n; ++i)
      out[i] = wind;
    return;
  }

  // The two polylines as SoA (and, for a long core, their trees).
  BiotSavartScratch &bs = biotSavartScratch();
  const int nv = fillPolyline(pts, f.closed, [](const Vec3 &q) { return q; }, bs.core,
                              bs.coreTangent);
  const int ns = nv - 1;
  if (p.hasGround)
    fillPolyline(pts, f.closed, [&](const Vec3 &q) { return p.ground.reflect(q); }, bs.image,
                 bs.imageTangent);
  const bool useTree = long(n) >= kTreeVertexThreshold;
  double openScale = 0.0;
  SegmentTreeView<double> coreTree, imageTree;
  if (useTree) {
    buildTree(bs.core, nv, bs.interleaved, bs.coreTree);
    coreTree = bs.coreTree.view();
    if (p.hasGround) {
      buildTree(bs.image, nv, bs.interleaved, bs.imageTree);
      imageTree = bs.imageTree.view();
    }
    double length = 0.0;
    for (int j = 0; j < ns; ++j)
      length += glm::length(pts[std::size_t((j + 1) % int(n))] - pts[std::size_t(j)]);
    const double meanSegment = length / double(ns);
    openScale = (2.0 * meanSegment / kTreeTolerance) * (2.0 * meanSegment / kTreeTolerance);
  }
  const double *core = bs.core.data(), *coreT = bs.coreTangent.data();
  const double *image = p.hasGround ? bs.image.data() : nullptr;
  const double *imageT = p.hasGround ? bs.imageTangent.data() : nullptr;
  const double scale = -gamma / (4.0 * kPi);

  // Dynamic chunks: vertices near the ground (their image is near) cost more than the others;
  // each vertex's sum is computed by one thread in a fixed order, so the result does not
  // depend on the schedule.
#pragma omp parallel for schedule(dynamic, 8) if (long(n) >= kParallelVertexThreshold)
  for (long li = 0; li < long(n); ++li) {
    const std::size_t i = std::size_t(li);
    if (tetheredTop && i == top) {
      out[i] = wind;
      continue;
    }
    const bool onGround = anchored(i);
    const Vec3 &q = pts[i];
    const double x[3] = {q.x, q.y, q.z};
    // The segments incident on vertex i (on a ring also the closing one, ending at vertex n
    // = vertex 0) belong to LIA.
    const int skip = int(i), skipEnd = f.closed ? int(i) + int(n) : -1;
    double s[3] = {0.0, 0.0, 0.0};
    if (useTree)
      treeBiotSavart(coreTree, x, delta2, openScale, kTreeBucket, skip, skipEnd, s, nullptr);
    else
      soaRangeAdd(core, nv, coreT, ns, 0, ns, x[0], x[1], x[2], delta2, 1.0, skip, skipEnd, s);
    Vec3 v = wind + scale * Vec3(s[0], s[1], s[2]);
    if (p.hasGround) {
      // The reversed image polyline: B'→A' with Γ is A'→B' with −Γ. An anchored vertex is
      // its own image, so its incident image segments belong to LIA, not to Biot–Savart.
      const int iskip = onGround ? skip : -1, iskipEnd = onGround ? skipEnd : -1;
      double m[3] = {0.0, 0.0, 0.0};
      if (useTree)
        treeBiotSavart(imageTree, x, delta2, openScale, kTreeBucket, iskip, iskipEnd, m, nullptr);
      else
        soaRangeAdd(image, nv, imageT, ns, 0, ns, x[0], x[1], x[2], delta2, 1.0, iskip, iskipEnd,
                    m);
      v -= scale * Vec3(m[0], m[1], m[2]);
    }
    Vec3 prev, next;
    if (neighbours(f, pts, i, prev, next))
      v += localInductionVelocity(prev, pts[i], next, gamma, p.coreRadius);
    else if (n >= 3) // a free end: the one-sided LIA of its incident segment
      v += i == 0 ? endLocalInductionVelocity(pts[0], pts[1], pts[2], true, gamma, p.coreRadius)
                  : endLocalInductionVelocity(pts[top], pts[top - 1], pts[top - 2], false, gamma,
                                              p.coreRadius);
    out[i] = onGround ? p.ground.tangential(v) : v;
  }
}

void FilamentDynamics::addSmoothing(const Filament &f, const std::vector<Vec3> &pts,
                                    std::vector<Vec3> &out) {
  if (!(params_.smoothingRate > 0.0))
    return;
  const SmoothingEnd base = f.baseAnchored ? SmoothingEnd::Mirror : SmoothingEnd::Free;
  const SmoothingEnd top = f.topAnchored ? SmoothingEnd::Mirror
                           : params_.top == TopMode::Tethered ? SmoothingEnd::Held
                                                              : SmoothingEnd::Free;
  addSmoothingVelocity(pts, f.closed, base, top, params_.ground, params_.smoothingRate, d2_, out);
}

void FilamentDynamics::step(Filament &f, double dt, double t) {
  std::vector<Vec3> &q = f.points;
  const std::size_t n = q.size();
  stage_.resize(n);

  velocity(f, q, k1_, t);
  addSmoothing(f, q, k1_);
  for (std::size_t i = 0; i < n; ++i)
    stage_[i] = q[i] + 0.5 * dt * k1_[i];
  velocity(f, stage_, k2_, t + 0.5 * dt);
  addSmoothing(f, stage_, k2_);
  for (std::size_t i = 0; i < n; ++i)
    stage_[i] = q[i] + 0.5 * dt * k2_[i];
  velocity(f, stage_, k3_, t + 0.5 * dt);
  addSmoothing(f, stage_, k3_);
  for (std::size_t i = 0; i < n; ++i)
    stage_[i] = q[i] + dt * k3_[i];
  velocity(f, stage_, k4_, t + dt);
  addSmoothing(f, stage_, k4_);
  for (std::size_t i = 0; i < n; ++i)
    q[i] += (dt / 6.0) * (k1_[i] + 2.0 * k2_[i] + 2.0 * k3_[i] + k4_[i]);
  finishStep(f, dt, t);
}

void FilamentDynamics::rate(const Filament &f, const std::vector<Vec3> &pts,
                            std::vector<Vec3> &out, double t) {
  velocity(f, pts, out, t);
  addSmoothing(f, pts, out);
}

double FilamentDynamics::stableStep(const Filament &f) const {
  const FilamentParams &p = params_;
  double step = std::numeric_limits<double>::infinity();
  if (p.smoothingRate > 0.0)
    step = 0.5 / p.smoothingRate;
  const std::size_t n = f.points.size();
  if (!p.selfAdvection || n < 3)
    return step;
  // ω_i = (|Γ|/4π) · 4Λ_i/(ℓ₋ℓ₊): the Gershgorin row sum of the LIA's linearization at vertex
  // i (its own coefficient 2/(ℓ₋ℓ₊) and its neighbours' 2/(ℓ±(ℓ₋+ℓ₊))), reached by the zig-zag.
  const double scale = std::abs(p.circulation) / kPi;
  const double cutoff = std::exp(0.25) * p.coreRadius;
  double fastest = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 prev, next;
    if (!neighbours(f, f.points, i, prev, next))
      continue; // a free end (one-sided LIA, half the rate: below its neighbour's)
    const double lm = glm::length(f.points[i] - prev), lp = glm::length(next - f.points[i]);
    const double l2 = lm * lp;
    if (!(l2 > 0.0))
      continue;
    const double lambda = std::max(1.0, std::log(2.0 * std::sqrt(l2) / cutoff));
    fastest = std::max(fastest, scale * lambda / l2);
  }
  return fastest > 0.0 ? std::min(step, kKelvinStepConstant / fastest) : step;
}

double FilamentDynamics::stableStepCoupled(const FilamentDynamics *const *dynamics,
                                           const Filament *const *filaments, std::size_t count) {
  double step = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < count; ++j) {
    step = std::min(step, dynamics[j]->stableStep(*filaments[j]));
    if (!dynamics[j]->params_.selfAdvection)
      continue;
    for (std::size_t k = 0; k < count; ++k) {
      if (k == j)
        continue;
      double d2 = std::numeric_limits<double>::infinity();
      for (const Vec3 &a : filaments[j]->points)
        for (const Vec3 &b : filaments[k]->points)
          d2 = std::min(d2, glm::dot(a - b, a - b));
      const FilamentParams &pk = dynamics[k]->params_;
      const double strain = std::abs(pk.circulation) / (2.0 * kPi * (d2 + pk.delta2()));
      if (strain > 0.0)
        step = std::min(step, kKelvinStepConstant / strain);
    }
  }
  return step;
}

void FilamentDynamics::finishStep(Filament &f, double dt, double t, bool remeshAfter) {
  std::vector<Vec3> &q = f.points;
  const std::size_t n = q.size();
  if (!f.closed && params_.hasGround) {
    if (f.baseAnchored)
      q.front() = params_.ground.project(q.front());
    if (f.topAnchored)
      q.back() = params_.ground.project(q.back());
  }

  for (std::size_t i = 0; i < n; ++i) {
    if (!isFinite(q[i])) {
      std::ostringstream msg;
      msg << "core: the filament blew up at t = " << formatRounded(t + dt, 6) << " s (vertex " << i << " of " << n
          << " is not finite)";
      throw FilamentBlowUp(msg.str());
    }
  }
  if (remeshAfter)
    remesh(f);
}

void FilamentDynamics::addInducedVelocity(const Filament &f, const std::vector<Vec3> &pts,
                                          const std::vector<Vec3> &source, bool sourceClosed,
                                          double gamma, double delta2, std::vector<Vec3> &out) {
  const FilamentParams &p = params_;
  const std::size_t n = pts.size(), m = source.size();
  if (!p.selfAdvection || n == 0 || m < 2)
    return;
  // The image of the source: mirrored vertices, reversed segments with Γ, i.e. the mirrored
  // polyline in its own order with −Γ (GroundPlane.h).
  if (p.hasGround) {
    sourceImage_.resize(m);
    for (std::size_t j = 0; j < m; ++j)
      sourceImage_[j] = p.ground.reflect(source[j]);
  }
  const std::size_t top = n - 1;
  const bool tetheredTop = !f.closed && !f.topAnchored && p.top == TopMode::Tethered;
  const Vec3 *src = source.data(), *img = sourceImage_.data();
  const bool ground = p.hasGround;
  // Each vertex's sum by one thread in a fixed order: the same result for any schedule.
#pragma omp parallel for schedule(static) if (long(n) * long(m) >= 32768)
  for (long li = 0; li < long(n); ++li) {
    const std::size_t i = std::size_t(li);
    if (tetheredTop && i == top)
      continue;
    Vec3 v = polylineVelocity(pts[i], src, m, sourceClosed, gamma, delta2, m);
    if (ground)
      v += polylineVelocity(pts[i], img, m, sourceClosed, -gamma, delta2, m);
    const bool onGround = !f.closed && ((i == 0 && f.baseAnchored) || (i == top && f.topAnchored));
    out[i] += onGround ? p.ground.tangential(v) : v;
  }
}

void FilamentDynamics::addFlowVelocity(const Filament &f, const std::vector<Vec3> &pts,
                                       const CoupledCoreFlow &flow,
                                       std::vector<Vec3> &out) const {
  const FilamentParams &p = params_;
  const std::size_t n = pts.size();
  if (!p.selfAdvection || n == 0)
    return;
  const std::size_t top = n - 1;
  const bool tetheredTop = !f.closed && !f.topAnchored && p.top == TopMode::Tethered;
  for (std::size_t i = 0; i < n; ++i) {
    if (tetheredTop && i == top)
      continue;
    const Vec3 v = flow.velocityAt(pts[i]);
    const bool onGround = !f.closed && ((i == 0 && f.baseAnchored) || (i == top && f.topAnchored));
    out[i] += onGround ? p.ground.tangential(v) : v;
  }
}

void FilamentDynamics::ownVelocity(const Filament &f, const std::vector<Vec3> &rate, double t,
                                   std::vector<Vec3> &own) const {
  const std::size_t n = rate.size();
  const Vec3 wind = params_.windAt(t);
  const Vec3 along = params_.ground.tangential(wind);
  own.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const bool onGround =
        !f.closed && ((i == 0 && f.baseAnchored) || (i + 1 == n && f.topAnchored));
    own[i] = rate[i] - (onGround ? along : wind);
  }
}

void FilamentDynamics::stepCoupled(FilamentDynamics *const *dynamics, Filament *const *filaments,
                                   std::size_t count, double dt, double t,
                                   CoupledCoreFlow *coreFlow, bool remeshAfter) {
  // The stage points of filament k: its points at the first stage, then its stage_.
  auto stagePoints = [&](std::size_t k, int stage) -> const std::vector<Vec3> & {
    return stage == 0 ? filaments[k]->points : dynamics[k]->stage_;
  };
  auto rates = [&](std::size_t k, int stage) -> std::vector<Vec3> & {
    FilamentDynamics &d = *dynamics[k];
    return stage == 0 ? d.k1_ : stage == 1 ? d.k2_ : stage == 2 ? d.k3_ : d.k4_;
  };
  const double stageTime[4] = {t, t + 0.5 * dt, t + 0.5 * dt, t + dt};
  const double stageStep[3] = {0.5 * dt, 0.5 * dt, dt};
  for (std::size_t k = 0; k < count; ++k)
    dynamics[k]->stage_.resize(filaments[k]->points.size());
  for (int stage = 0; stage < 4; ++stage) {
    // Every filament's rate at this stage, from every filament's stage points.
    for (std::size_t k = 0; k < count; ++k) {
      FilamentDynamics &d = *dynamics[k];
      const std::vector<Vec3> &pts = stagePoints(k, stage);
      std::vector<Vec3> &rate = rates(k, stage);
      d.velocity(*filaments[k], pts, rate, stageTime[stage]);
      if (k == 0 && coreFlow && count > 1) {
        // The core's flow at this stage, from its stage points and its own velocity there.
        d.ownVelocity(*filaments[0], rate, stageTime[stage], d.own_);
        coreFlow->prepare(*filaments[0], pts, d.params_, d.own_, stageTime[stage]);
      }
      d.addSmoothing(*filaments[k], pts, rate);
      for (std::size_t j = 0; j < count; ++j) {
        if (j == k)
          continue;
        if (j == 0 && coreFlow)
          d.addFlowVelocity(*filaments[k], pts, *coreFlow, rate);
        else
          d.addInducedVelocity(*filaments[k], pts, stagePoints(j, stage), filaments[j]->closed,
                               dynamics[j]->params_.circulation, dynamics[j]->params_.delta2(),
                               rate);
      }
    }
    if (stage == 3)
      break;
    // Then the next stage's points (after all rates: the stage points are their input).
    for (std::size_t k = 0; k < count; ++k) {
      FilamentDynamics &d = *dynamics[k];
      const std::vector<Vec3> &q = filaments[k]->points;
      const std::vector<Vec3> &rate = rates(k, stage);
      for (std::size_t i = 0; i < q.size(); ++i)
        d.stage_[i] = q[i] + stageStep[stage] * rate[i];
    }
  }
  for (std::size_t k = 0; k < count; ++k) {
    FilamentDynamics &d = *dynamics[k];
    std::vector<Vec3> &q = filaments[k]->points;
    for (std::size_t i = 0; i < q.size(); ++i)
      q[i] += (dt / 6.0) * (d.k1_[i] + 2.0 * d.k2_[i] + 2.0 * d.k3_[i] + d.k4_[i]);
  }
  for (std::size_t k = 0; k < count; ++k)
    dynamics[k]->finishStep(*filaments[k], dt, t, remeshAfter);
}

bool FilamentDynamics::remesh(Filament &f) const {
  const double target = params_.targetSegmentLength;
  if (!(target > 0.0) || f.points.size() < 2)
    return false;
  const double longest = params_.splitAbove * target;
  const double shortest = params_.mergeBelow * target;
  std::vector<Vec3> &q = f.points;

  auto outOfBand = [&]() {
    const std::size_t segments = f.segmentCount();
    for (std::size_t j = 0; j < segments; ++j) {
      const double l = glm::length(q[(j + 1) % q.size()] - q[j]);
      if (l > longest || l < shortest)
        return true;
    }
    return false;
  };
  if (!outOfBand())
    return false;

  // The end neighbours a Catmull–Rom midpoint needs beyond an open end: the image vertex for
  // an anchored end, the linear extrapolation otherwise.
  auto before = [&](const std::vector<Vec3> &pts, std::size_t i) -> Vec3 {
    if (f.closed)
      return pts[(i + pts.size() - 1) % pts.size()];
    if (i > 0)
      return pts[i - 1];
    return f.baseAnchored ? params_.ground.reflect(pts[1]) : 2.0 * pts[0] - pts[1];
  };
  auto after = [&](const std::vector<Vec3> &pts, std::size_t i) -> Vec3 {
    const std::size_t n = pts.size();
    if (f.closed)
      return pts[(i + 1) % n];
    if (i + 1 < n)
      return pts[i + 1];
    return f.topAnchored ? params_.ground.reflect(pts[n - 2]) : 2.0 * pts[n - 1] - pts[n - 2];
  };

  // Merge: a segment shorter than the band loses an interior vertex (never an open end).
  const std::size_t minimum = f.closed ? 3 : 2;
  for (std::size_t j = 0; q.size() > minimum && j < f.segmentCount();) {
    const std::size_t k = (j + 1) % q.size();
    if (glm::length(q[k] - q[j]) >= shortest) {
      ++j;
      continue;
    }
    const bool kIsEnd = !f.closed && k + 1 == q.size();
    const bool jIsEnd = !f.closed && j == 0;
    if (!kIsEnd)
      q.erase(q.begin() + long(k));
    else if (!jIsEnd)
      q.erase(q.begin() + long(j));
    else
      break; // a two-point filament shorter than the band: nothing to merge
  }

  // Split: every segment longer than the band gets Catmull–Rom midpoints until it fits.
  for (int pass = 0; pass < 8; ++pass) {
    bool split = false;
    std::vector<Vec3> next;
    next.reserve(q.size() * 2);
    const std::size_t n = q.size();
    const std::size_t segments = f.closed ? n : n - 1;
    for (std::size_t j = 0; j < n; ++j) {
      next.push_back(q[j]);
      if (j >= segments)
        continue;
      const std::size_t k = (j + 1) % n;
      if (glm::length(q[k] - q[j]) > longest) {
        next.push_back(catmullRomMidpoint(before(q, j), q[j], q[k], after(q, k)));
        split = true;
      }
    }
    q.swap(next);
    if (!split)
      break;
  }
  return true;
}

} // namespace tf
