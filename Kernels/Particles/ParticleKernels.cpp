// TwisterForge engine: device selection, device mappings and the funnel-flow instance of the
// particle loops (theory.md §4, §8). See ParticleKernels.h for the design.
#include "Particles/ParticleKernels.h"

#include "Error.h"
#include "Funnel/FunnelFlow.h"
#include "Funnel/FunnelFlowBatch.h"
#include "Funnel/SegmentTree.h"

#ifdef _OPENMP
#include <omp.h>
#endif

#include <algorithm>
#include <cmath>
#include <string>

namespace tf {

bool particleOffloadCompiled() {
#ifdef TWISTERFORGE_OFFLOAD
  return true;
#else
  return false;
#endif
}

int particleOffloadDeviceCount() {
#if defined(TWISTERFORGE_OFFLOAD) && defined(_OPENMP)
  return omp_get_num_devices();
#else
  return 0;
#endif
}

ParticleExecutor selectParticleExecutor(DeviceMode mode) {
  switch (mode) {
  case DeviceMode::Cpu:
    return ParticleExecutor::Host;
  case DeviceMode::Auto:
    return particleOffloadCompiled() && particleOffloadDeviceCount() > 0 ? ParticleExecutor::Device
                                                                         : ParticleExecutor::Host;
  case DeviceMode::Gpu:
    break;
  }
  if (!particleOffloadCompiled())
    throw Error("\"particles.device\" = \"gpu\": this build has no OpenMP target offload "
                "(configure with TWISTERFORGE_OFFLOAD=ON); allowed here: \"auto\", \"cpu\"",
                "particles.device", "\"gpu\"");
  const int devices = particleOffloadDeviceCount();
  if (devices <= 0)
    throw Error("\"particles.device\" = \"gpu\": no offload device is available "
                "(omp_get_num_devices() = " + std::to_string(devices) +
                    ", or OMP_TARGET_OFFLOAD=DISABLED); allowed here: \"auto\", \"cpu\"",
                "particles.device", "\"gpu\"");
  return ParticleExecutor::Device;
}

const char *particleExecutorName(ParticleExecutor executor) {
  return executor == ParticleExecutor::Device ? "device" : "host";
}

int particleThreadCount(const ParticleExecution &exec) {
  if (exec.threads > 0)
    return exec.threads;
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

// ---------------------------------------------------------------------------------------
// DeviceFlowField: the FlowField's arrays on the device, and a snapshot pointing at them.

namespace {

struct FlowArrays {
  const double *core, *arcLength, *tangent, *radius, *slope;
  std::size_t nCore, nArc, nTangent, nProfile;
  // The acceleration arrays (FlowField.h, theory.md §8.2).
  const double *spans, *coreSoA, *segmentTangent;
  const float *treeNodes, *treeVertices, *treeTangents;
  std::size_t nSpans, nCoreSoA, nSegmentTangent, nTree, nTreeVertices, nTreeTangents;
  // The suction vortices (theory.md §2.8).
  const double *suctionVertices;
  const int *suctionStart;
  std::size_t nSuctionVertices, nSuctionStart;
  // The persistent hints' local bound.
  const double *hintBounds;
  std::size_t nHintBounds;

  explicit FlowArrays(const FlowField &f)
      : core(f.core), arcLength(f.arcLength), tangent(f.tangent), radius(f.profileRadius),
        slope(f.profileSlope), spans(f.spanCoefficients), coreSoA(f.coreSoA),
        segmentTangent(f.segmentTangentSoA), treeNodes(f.treeNodes),
        treeVertices(f.treeVertices), treeTangents(f.treeTangents),
        suctionVertices(f.suctionVertices), suctionStart(f.suctionStart),
        hintBounds(f.hintBounds) {
    const bool suction = f.nSuction > 0 && f.suctionVertices && f.suctionStart;
    nSuctionStart = suction ? std::size_t(f.nSuction) + 1 : 0;
    nSuctionVertices = suction ? 3 * std::size_t(f.suctionStart[f.nSuction]) : 0;
    const std::size_t nv = f.nVertices > 0 ? std::size_t(f.nVertices) : 0;
    const std::size_t np = f.nProfile > 0 ? std::size_t(f.nProfile) : 0;
    const std::size_t ns = nv > 0 ? nv - 1 : 0;
    nCore = core ? 3 * nv : 0;
    nArc = arcLength ? nv : 0;
    nTangent = tangent ? 3 * nv : 0;
    nProfile = radius ? np : 0;
    if (!slope)
      nProfile = 0;
    nSpans = spans ? 12 * ns : 0;
    nCoreSoA = coreSoA ? 3 * nv : 0;
    nSegmentTangent = segmentTangent ? 3 * ns : 0;
    nTree = treeNodes && f.treeLeaves > 0 ? std::size_t(2 * f.treeLeaves) * kNodeStride : 0;
    nTreeVertices = treeVertices ? 3 * nv : 0;
    nTreeTangents = treeTangents ? 3 * ns : 0;
    nHintBounds = hintBounds ? 2 * ns : 0;
  }
};

} // namespace

DeviceFlowField::DeviceFlowField(const FlowField &host, ParticleExecutor executor)
    : host_(host), device_(host) {
#ifdef TWISTERFORGE_OFFLOAD
  if (executor != ParticleExecutor::Device)
    return;
  FlowArrays a(host);
  const double *core = a.core, *arc = a.arcLength, *tangent = a.tangent, *radius = a.radius,
               *slope = a.slope;
  const std::size_t nCore = a.nCore, nArc = a.nArc, nTangent = a.nTangent, nProfile = a.nProfile;
  const double *spans = a.spans, *coreSoA = a.coreSoA, *segTangent = a.segmentTangent;
  const float *tree = a.treeNodes, *treeV = a.treeVertices, *treeT = a.treeTangents;
  const std::size_t nSpans = a.nSpans, nCoreSoA = a.nCoreSoA, nSegTangent = a.nSegmentTangent,
                    nTree = a.nTree, nTreeV = a.nTreeVertices, nTreeT = a.nTreeTangents;
  const double *suctionV = a.suctionVertices;
  const int *suctionS = a.suctionStart;
  const std::size_t nSuctionV = a.nSuctionVertices, nSuctionS = a.nSuctionStart;
  const double *bounds = a.hintBounds;
  const std::size_t nBounds = a.nHintBounds;
#pragma omp target enter data map(to : core[0 : nCore], arc[0 : nArc], tangent[0 : nTangent],  \
                                      radius[0 : nProfile], slope[0 : nProfile],               \
                                      spans[0 : nSpans], coreSoA[0 : nCoreSoA],                \
                                      segTangent[0 : nSegTangent], tree[0 : nTree],            \
                                      treeV[0 : nTreeV], treeT[0 : nTreeT],                    \
                                      suctionV[0 : nSuctionV], suctionS[0 : nSuctionS],        \
                                      bounds[0 : nBounds])
#pragma omp target data use_device_ptr(core, arc, tangent, radius, slope, spans, coreSoA,      \
                                       segTangent, tree, treeV, treeT, suctionV, suctionS,     \
                                       bounds)
  {
    device_.hintBounds = nBounds > 0 ? bounds : nullptr;
    device_.suctionVertices = nSuctionV > 0 ? suctionV : nullptr;
    device_.suctionStart = nSuctionS > 0 ? suctionS : nullptr;
    device_.core = core;
    device_.arcLength = arc;
    device_.tangent = tangent;
    device_.profileRadius = radius;
    device_.profileSlope = slope;
    // A null host array stays null on the device (the kernels then take the plain loops).
    device_.spanCoefficients = host.spanCoefficients ? spans : nullptr;
    device_.coreSoA = host.coreSoA ? coreSoA : nullptr;
    device_.segmentTangentSoA = host.segmentTangentSoA ? segTangent : nullptr;
    device_.treeNodes = host.treeNodes ? tree : nullptr;
    device_.treeVertices = host.treeVertices ? treeV : nullptr;
    device_.treeTangents = host.treeTangents ? treeT : nullptr;
  }
  mapped_ = true;
#else
  (void)executor;
#endif
}

DeviceFlowField::~DeviceFlowField() {
#ifdef TWISTERFORGE_OFFLOAD
  if (!mapped_)
    return;
  // [[maybe_unused]]: GCC 12 does not count a use in a standalone directive's clauses.
  FlowArrays a(host_);
  [[maybe_unused]] const double *core = a.core, *arc = a.arcLength, *tangent = a.tangent,
                                *radius = a.radius, *slope = a.slope;
  const std::size_t nCore = a.nCore, nArc = a.nArc, nTangent = a.nTangent, nProfile = a.nProfile;
  [[maybe_unused]] const double *spans = a.spans, *coreSoA = a.coreSoA,
                                *segTangent = a.segmentTangent;
  [[maybe_unused]] const float *tree = a.treeNodes, *treeV = a.treeVertices,
                               *treeT = a.treeTangents;
  const std::size_t nSpans = a.nSpans, nCoreSoA = a.nCoreSoA, nSegTangent = a.nSegmentTangent,
                    nTree = a.nTree, nTreeV = a.nTreeVertices, nTreeT = a.nTreeTangents;
  [[maybe_unused]] const double *suctionV = a.suctionVertices;
  [[maybe_unused]] const int *suctionS = a.suctionStart;
  const std::size_t nSuctionV = a.nSuctionVertices, nSuctionS = a.nSuctionStart;
  [[maybe_unused]] const double *bounds = a.hintBounds;
  const std::size_t nBounds = a.nHintBounds;
#pragma omp target exit data map(release : core[0 : nCore], arc[0 : nArc],                    \
                                     tangent[0 : nTangent], radius[0 : nProfile],             \
                                     slope[0 : nProfile], spans[0 : nSpans],                  \
                                     coreSoA[0 : nCoreSoA], segTangent[0 : nSegTangent],      \
                                     tree[0 : nTree], treeV[0 : nTreeV], treeT[0 : nTreeT],   \
                                     suctionV[0 : nSuctionV], suctionS[0 : nSuctionS],        \
                                     bounds[0 : nBounds])
#endif
}

// ---------------------------------------------------------------------------------------
// ParticlePositionsOnDevice: resident particle positions.

void ParticlePositionsOnDevice::attach(double *x, double *y, double *z, std::size_t capacity,
                                       ParticleExecutor executor, ParticleHint *hints) {
  release();
  x_ = x;
  y_ = y;
  z_ = z;
  hints_ = hints;
  capacity_ = capacity;
#ifdef TWISTERFORGE_OFFLOAD
  if (executor != ParticleExecutor::Device || capacity == 0)
    return;
  const std::size_t nHints = hints ? capacity : 0;
#pragma omp target enter data map(alloc : x[0 : capacity], y[0 : capacity], z[0 : capacity],   \
                                      hints[0 : nHints])
  mapped_ = true;
#else
  (void)executor;
#endif
}

void ParticlePositionsOnDevice::release() {
#ifdef TWISTERFORGE_OFFLOAD
  if (mapped_) {
    [[maybe_unused]] double *x = x_, *y = y_, *z = z_;
    [[maybe_unused]] ParticleHint *hints = hints_;
    const std::size_t capacity = capacity_, nHints = hints_ ? capacity_ : 0;
#pragma omp target exit data map(delete : x[0 : capacity], y[0 : capacity], z[0 : capacity],   \
                                     hints[0 : nHints])
  }
#endif
  mapped_ = false;
  x_ = y_ = z_ = nullptr;
  hints_ = nullptr;
  capacity_ = 0;
}

void ParticlePositionsOnDevice::push(std::size_t begin, std::size_t end) {
#ifdef TWISTERFORGE_OFFLOAD
  if (!mapped_ || end <= begin)
    return;
  [[maybe_unused]] double *x = x_, *y = y_, *z = z_;
  [[maybe_unused]] ParticleHint *hints = hints_;
  const std::size_t length = end - begin, nHints = hints_ ? length : 0;
  const std::size_t hintsBegin = hints_ ? begin : 0;
#pragma omp target update to(x[begin : length], y[begin : length], z[begin : length],        \
                              hints[hintsBegin : nHints])
#else
  (void)begin;
  (void)end;
#endif
}

void ParticlePositionsOnDevice::pull(std::size_t begin, std::size_t end) {
#ifdef TWISTERFORGE_OFFLOAD
  if (!mapped_ || end <= begin)
    return;
  [[maybe_unused]] double *x = x_, *y = y_, *z = z_;
  [[maybe_unused]] ParticleHint *hints = hints_;
  const std::size_t length = end - begin, nHints = hints_ ? length : 0;
  const std::size_t hintsBegin = hints_ ? begin : 0;
#pragma omp target update from(x[begin : length], y[begin : length], z[begin : length],        \
                              hints[hintsBegin : nHints])
#else
  (void)begin;
  (void)end;
#endif
}

double CoreMotion::motionTo(const FlowField &field) const {
  const std::size_t n = field.nVertices > 0 ? 3 * std::size_t(field.nVertices) : 0;
  double motion = -1.0;
  if (n > 0 && previous_.size() == n) {
    double most = 0.0, extent = 0.0;
    for (std::size_t i = 0; i < n; i += 3) {
      const double dx = field.core[i] - previous_[i], dy = field.core[i + 1] - previous_[i + 1],
                   dz = field.core[i + 2] - previous_[i + 2];
      most = std::max(most, dx * dx + dy * dy + dz * dz);
      for (int k = 0; k < 3; ++k)
        extent = std::max(extent, std::abs(field.core[i + k]));
    }
    // The root's and the coordinates' round-off, far below any motion that matters; a
    // non-finite vertex leaves the motion unknown.
    motion = std::sqrt(most) + 1e-9 * (1.0 + extent);
    if (!std::isfinite(motion))
      motion = -1.0;
  }
  return motion;
}

double CoreMotion::update(const FlowField &field) {
  const double motion = motionTo(field);
  computeSegmentBounds(field, motion, bounds_, moved_);
  const std::size_t n = field.nVertices > 0 ? 3 * std::size_t(field.nVertices) : 0;
  previous_.assign(field.core, field.core + n);
  return motion;
}

double CoreMotion::peek(const FlowField &field, std::vector<double> &bounds,
                        std::vector<double> &moved) const {
  const double motion = motionTo(field);
  computeSegmentBounds(field, motion, bounds, moved);
  return motion;
}

double segmentSegmentDistance(const double a0[3], const double a1[3], const double b0[3],
                              const double b1[3]) {
  // The closest points of two segments (the clamped minimum of |a(s) − b(t)|², s, t ∈ [0, 1]).
  double d1[3], d2[3], r[3];
  for (int k = 0; k < 3; ++k) {
    d1[k] = a1[k] - a0[k];
    d2[k] = b1[k] - b0[k];
    r[k] = a0[k] - b0[k];
  }
  auto dot = [](const double *u, const double *v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; };
  const double a = dot(d1, d1), e = dot(d2, d2), f = dot(d2, r);
  double s = 0.0, t = 0.0;
  if (a <= 0.0 && e <= 0.0) {
    s = t = 0.0;
  } else if (a <= 0.0) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = dot(d1, r);
    if (e <= 0.0) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = dot(d1, d2), denom = a * e - b * b;
      s = denom > 0.0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  double d = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double q = (a0[k] + s * d1[k]) - (b0[k] + t * d2[k]);
    d += q * q;
  }
  return std::sqrt(d);
}

double coreSpanWalkRadius(const FlowField &field) {
  const int nv = field.nVertices, ns = nv - 1;
  if (nv < 4 || ns > kSpanWalkSegments || !field.spanCoefficients || !field.core ||
      !(field.curveDeviation >= 0.0))
    return 0.0;
  // The curvature's and the arc lengths' bounds, span by span.
  double rho = 1e300, arcMax = 0.0;
  for (int j = 0; j < ns; ++j) {
    const double *c = field.spanCoefficients + 12 * j; // c0, c1, c2, c3
    double d0 = 0.0, d1 = 0.0, a0 = 0.0, a1 = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double s0 = c[3 + k], s1 = c[3 + k] + 2.0 * c[6 + k] + 3.0 * c[9 + k]; // C'(0), C'(1)
      const double e0 = 2.0 * c[6 + k], e1 = 2.0 * c[6 + k] + 6.0 * c[9 + k];    // C''(0), C''(1)
      d0 += s0 * s0;
      d1 += s1 * s1;
      a0 += e0 * e0;
      a1 += e1 * e1;
    }
    const double m = std::sqrt(std::max(a0, a1)); // max |C''| (linear in u)
    const double low = 0.5 * (std::sqrt(d0) + std::sqrt(d1) - m);
    if (!(low > 0.0))
      return 0.0;
    if (m > 0.0) // (a straight span: no curvature)
      rho = std::min(rho, low * low / m); // κ <= |C''| / |C'|²
    arcMax = std::max(arcMax, 0.5 * (std::sqrt(d0) + std::sqrt(d1) + m));
  }
  if (!(double(kSpanWalkRing + 1) * arcMax < rho))
    return 0.0;
  // The least distance between a segment and the core beyond its ring: the segments, and the
  // end lines (straight, so only as near as their start) as segments of a length no particle
  // domain reaches.
  const double *q = field.core;
  double lineLength = 1e5;
  for (int i = 0; i < 3 * nv; ++i)
    lineLength = std::max(lineLength, 10.0 * std::abs(q[i]));
  double base[2][3], top[2][3], db[3], dt[3]; // the lines' ends and their differences
  {
    double m[3], t[3];
    coreVertexDerivative(field, 0, m);
    double len = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    coreVertexDerivative(field, nv - 1, t);
    double lenTop = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    if (!(len > 0.0) || !(lenTop > 0.0))
      return 0.0;
    for (int k = 0; k < 3; ++k) {
      base[0][k] = q[k];
      base[1][k] = q[k] - lineLength * m[k] / len;
      top[0][k] = q[3 * (nv - 1) + k];
      top[1][k] = q[3 * (nv - 1) + k] + lineLength * t[k] / lenTop;
      db[k] = base[1][k] - base[0][k];
      dt[k] = top[1][k] - top[0][k];
    }
  }
  double reachD = 1e300;
  for (int j = 0; j < ns; ++j) {
    const double *a0 = q + 3 * j, *a1 = q + 3 * (j + 1);
    for (int k = j + kSpanWalkRing + 1; k < ns; ++k) // (symmetric: each pair once)
      reachD = std::min(reachD, segmentSegmentDistance(a0, a1, q + 3 * k, q + 3 * (k + 1)));
    // An end line counts from where the ring of segment j ends on its side: its part within
    // the ring (straight, a tangent continuation) is covered by the curvature argument.
    const int toBase = j - kSpanWalkRing; // segments of the ring below j that the core lacks
    const int toTop = (ns - 1) - (j + kSpanWalkRing);
    // (Its part within the ring: as long as the segments the ring lacks, at most arcMax each,
    // so that all of it lies within A of span j.)
    const double sb = toBase >= 0 ? 0.0 : double(-toBase) * arcMax;
    const double st = toTop >= 0 ? 0.0 : double(-toTop) * arcMax;
    double from[3], to[3];
    for (int k = 0; k < 3; ++k) {
      from[k] = base[0][k] + sb * db[k] / lineLength;
      to[k] = base[1][k];
    }
    reachD = std::min(reachD, segmentSegmentDistance(a0, a1, from, to));
    for (int k = 0; k < 3; ++k) {
      from[k] = top[0][k] + st * dt[k] / lineLength;
      to[k] = top[1][k];
    }
    reachD = std::min(reachD, segmentSegmentDistance(a0, a1, from, to));
  }
  const double w = std::min(0.5 * rho, 0.5 * (reachD - 2.0 * field.curveDeviation));
  return w > 0.0 ? w : 0.0;
}

void CoreMotion::computeSegmentBounds(const FlowField &field, double motion,
                                      std::vector<double> &bounds,
                                      std::vector<double> &moved) const {
  const int nv = field.nVertices, ns = nv - 1;
  if (!(motion >= 0.0) || ns < 1) {
    bounds.clear();
    return;
  }
  const double *q = field.core;
  // Each vertex's displacement, each segment's (its two vertices': a point of a segment moves
  // by a convex combination of theirs), the margin of update()'s.
  double extent = 0.0;
  for (int i = 0; i < 3 * nv; ++i)
    extent = std::max(extent, std::abs(q[i]));
  const double margin = 1e-9 * (1.0 + extent);
  moved.resize(std::size_t(ns));
  double previousVertex = 0.0;
  for (int i = 0; i < nv; ++i) {
    const double dx = q[3 * i] - previous_[3 * i], dy = q[3 * i + 1] - previous_[3 * i + 1],
                 dz = q[3 * i + 2] - previous_[3 * i + 2];
    const double m = std::sqrt(dx * dx + dy * dy + dz * dz) + margin;
    if (i > 0)
      moved[std::size_t(i - 1)] = std::max(previousVertex, m);
    previousVertex = m;
  }
  bounds.assign(2 * std::size_t(ns), 0.0);
  for (int j = 0; j < ns; ++j) {
    double ring = 0.0, far = 1e300;
    for (int k = 0; k < ns; ++k) {
      const int d = k > j ? k - j : j - k;
      if (d <= kHintHalfWidth)
        continue;
      if (d <= kHintRing) {
        ring = std::max(ring, moved[std::size_t(k)]);
      } else {
        const double s = segmentSegmentDistance(q + 3 * j, q + 3 * j + 3, q + 3 * k, q + 3 * k + 3);
        far = std::min(far, s);
      }
    }
    bounds[2 * std::size_t(j)] = ring;
    bounds[2 * std::size_t(j) + 1] = far < 1e299 ? far - margin : 1e300;
    if (!std::isfinite(ring) || !(bounds[2 * std::size_t(j) + 1] == bounds[2 * std::size_t(j) + 1])) {
      bounds.clear(); // a non-finite core: no local bound
      return;
    }
  }
}

// ---------------------------------------------------------------------------------------
// The funnel flow.

namespace {


// The host loops' batched evaluation (FunnelFlowBatch.h: host only, the same bits as
// sampleHinted point by point); the device's kernels use FunnelFlowSampler's.
struct FunnelFlowLanes : FunnelFlowSampler {
  static void sampleBatch(const FlowField &field, int m, const double *x, const double *y,
                          const double *z, const CoreHint *const *in, CoreHint *const *out,
                          FlowSample *res, const int *span, bool *fromSpan) {
    static_assert(kParticleLanes <= kFlowBatch, "a round of lanes is one batch");
    flowVelocityBatch(field, m, x, y, z, in, out, res, span, fromSpan);
  }
  static std::int64_t substepLanes(const FlowField &field, double interval, double maxTurn,
                                   int fixed, double *x, double *y, double *z,
                                   ParticleHint *hints, double coreMotion,
                                   const double *coreCarry, bool swirlFrame,
                                   std::int64_t begin, std::int64_t end);
  static void evaluateLanes(const FlowField &field, const double *x, const double *y,
                            const double *z, const ParticleHint *hints, double coreMotion,
                            std::int64_t begin, std::int64_t end, const ParticleFlowOutput &out);
};

// The lanes compiled twice, for the portable x86-64 baseline (SSE2: two doubles a vector) and
// for x86-64-v3 (AVX2: four), chosen at load time by the CPU (GCC function multiversioning:
// an ifunc). Everything the lanes call is inlined into each copy (flatten), so the AVX2 copy
// is AVX2 throughout. The same IEEE operations either way (no FMA: -ffp-contract=off; sqrt and
// division are correctly rounded at any width): the same bits on every CPU.
// TWISTERFORGE_NO_CLONES (or another compiler or CPU family): the baseline only.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) &&                       \
    !defined(TWISTERFORGE_NO_CLONES) && !defined(__AVX2__)
#define TWISTERFORGE_LANE_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define TWISTERFORGE_LANE_CLONES
#endif
TWISTERFORGE_LANE_CLONES __attribute__((flatten)) std::int64_t
funnelSubstepLanes(const FlowField &field, double interval, double maxTurn, int fixed, double *x,
                   double *y, double *z, ParticleHint *hints, double coreMotion,
                   const double *coreCarry, bool swirlFrame, std::int64_t begin,
                   std::int64_t end) {
  return rk2SubstepLanes<FunnelFlowLanes>(field, interval, maxTurn, fixed, x, y, z, hints,
                                          coreMotion, coreCarry, swirlFrame, begin, end);
}

std::int64_t FunnelFlowLanes::substepLanes(const FlowField &field, double interval,
                                           double maxTurn, int fixed, double *x, double *y,
                                           double *z, ParticleHint *hints, double coreMotion,
                                           const double *coreCarry, bool swirlFrame,
                                           std::int64_t begin, std::int64_t end) {
  return funnelSubstepLanes(field, interval, maxTurn, fixed, x, y, z, hints, coreMotion,
                            coreCarry, swirlFrame, begin, end);
}

// The outputs' evaluation in lanes, compiled the same two ways.
TWISTERFORGE_LANE_CLONES __attribute__((flatten)) void
funnelEvaluateLanes(const FlowField &field, const double *x, const double *y, const double *z,
                    const ParticleHint *hints, double coreMotion, std::int64_t begin,
                    std::int64_t end, const ParticleFlowOutput &out) {
  evaluateParticleLanes<FunnelFlowLanes>(field, x, y, z, hints, coreMotion, begin, end, out);
}

void FunnelFlowLanes::evaluateLanes(const FlowField &field, const double *x, const double *y,
                                    const double *z, const ParticleHint *hints,
                                    double coreMotion, std::int64_t begin, std::int64_t end,
                                    const ParticleFlowOutput &out) {
  funnelEvaluateLanes(field, x, y, z, hints, coreMotion, begin, end, out);
}

} // namespace

ParticleFlowKernels funnelFlowKernels() { return makeParticleFlowKernels<FunnelFlowLanes>(); }

} // namespace tf
