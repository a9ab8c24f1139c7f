// TwisterForge engine: the particle loops, on host threads or an offload device (theory.md §4, §8).
//
// Two loops run over every particle each step, and both are written once here:
//
//   advection   x_{n+1} = x_n + dt · v(x_n + dt/2 · v(x_n))   (RK2, explicit midpoint)
//   evaluation  Velocity, Speed, StreamFunction Ψ, r, z at x   (the per-particle outputs)
//
// with v the funnel flow of a FlowField snapshot (FunnelFlow.h: flowVelocity). Each loop body
// is an inline function inside `omp declare target`; the loop around it is either
//
//   ParticleExecutor::Host    `#pragma omp parallel for` over host threads (both loops in
//                             SIMD lanes of several particles, rk2SubstepLanes and
//                             evaluateParticleLanes below: the same bits as the
//                             per-particle functions), or
//   ParticleExecutor::Device  `#pragma omp target teams distribute parallel for`, when the
//                             build has offload (TWISTERFORGE_OFFLOAD defined, see
//                             scripts/cmake/TwisterForgeOffload.cmake). In a build without
//                             offload it is the host loop.
//
// Particles are independent and every particle's arithmetic is the same sequence of IEEE
// operations whichever loop runs it, so results are bitwise identical for any thread count
// and between a host-only build and an offload build running its host fallback
// (OMP_TARGET_OFFLOAD=DISABLED, or no device). On a GPU, bitwise agreement with the host also
// needs (1) no FMA contraction: -ffp-contract=off, which twisterforge_enable_offload adds
// (GCC 12 carries it into the nvptx code: these kernels' PTX has 126 fma.rn.f64 without it,
// none with it); (2) device libm functions that round like the host's (sqrt is exact, the
// others are not guaranteed); (3) the same summation order in the Biot–Savart sums. That
// order is fixed by the code for the snapshots makeFlowField builds: the exact sum runs
// soaRangeAdd over the SoA arrays (four fixed lanes, segment j in lane j mod 4, added pairwise
// at the end) and the tree sum (swirlTolerance > 0) walks its nodes in a fixed order
// (SegmentTree.h), neither depending on the vector width, the thread count or the device.
// Only a snapshot without the SoA arrays (made by hand, or bench --no-accel) takes the plain
// per-segment loop of coreBiotSavartPair (FunnelFlow.h), an `omp simd reduction` whose order
// is the compiler's (it may be split differently across GPU lanes than host vector lanes).
// Not yet checked on a GPU (Documentation/performance.md: scripts/gpu-check.sh not run on one).
//
// Mapping strategy (Device):
//  * The FlowField is a struct of numbers and raw pointers. DeviceFlowField maps its arrays
//    (`target enter data map(to: ptr[0:n])` for each) and builds a second snapshot whose
//    pointers are the device addresses (`target data use_device_ptr`); the kernels receive
//    that snapshot by value (firstprivate). One DeviceFlowField per step: the core moves and
//    the profile changes every step, so its arrays are sent once per step (a few kB).
//  * The particle positions are resident: ParticleSystem maps x, y, z to the cap once
//    (ParticlePositionsOnDevice: `target enter data map(alloc: ...)`) and keeps the two copies
//    equal over [0, count) after every step with `target update` (Particles.h says when).
//    The kernels still carry map(tofrom/to: x[0:n]) clauses: on resident arrays they move
//    nothing (the data is present), on arrays that are not resident they copy, so a kernel
//    is correct whichever way it is called.
//  * Outputs are mapped `from` per evaluation call (an output is per frame, not per step).
//
// Flow: a type with `static FlowSample sample(const FlowField &, double x, double y, double z)`
// declared inside `omp declare target`. FunnelFlowSampler (ParticleKernels.cpp) is the real
// one; tests instantiate the same loops with analytic fields.
#pragma once

#include "Funnel/CoreCurve.h"
#include "Funnel/FlowField.h"
#include "Funnel/Turbulence.h"
#include "Particles/ParticleSettings.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace tf {

/// Where the particle loops run.
enum class ParticleExecutor { Host, Device };

/// Whether this build compiled the particle kernels with OpenMP target offload.
bool particleOffloadCompiled();

/// The number of offload devices the OpenMP runtime sees (0 in a build without offload, and
/// under OMP_TARGET_OFFLOAD=DISABLED).
int particleOffloadDeviceCount();

/// Resolves "particles.device" (theory.md §4.3): Auto → Device when the build has offload and a
/// device is present, else Host; Cpu → Host; Gpu → Device, or tf::Error naming
/// "particles.device" when the build has no offload or no device is present.
ParticleExecutor selectParticleExecutor(DeviceMode mode);

/// "host" or "device", for messages.
const char *particleExecutorName(ParticleExecutor executor);

/// How a loop runs: where, and on how many host threads (0: the OpenMP default, i.e.
/// omp_set_num_threads / OMP_NUM_THREADS; ignored on the device).
struct ParticleExecution {
  ParticleExecutor executor = ParticleExecutor::Host;
  int threads = 0;
};

/// Per-particle flow outputs; a null pointer is not written.
struct ParticleFlowOutput {
  double *velocity = nullptr;       ///< 3 n, xyz interleaved (m/s)
  double *speed = nullptr;          ///< n, |velocity|
  double *streamFunction = nullptr; ///< n, Ψ = α (r − f(z))
  double *r = nullptr;              ///< n, distance to the core's local axis
  double *z = nullptr;              ///< n, arc length of the closest core point
};

/// The arrays of a FlowField mapped to the offload device while this object lives, and the
/// snapshot that points at them. Without offload (or on the host fallback) device() is the
/// host snapshot. Every array member of FlowField must be mapped here: when FlowField grows
/// an array, add it to the constructor and the destructor.
class DeviceFlowField {
public:
  DeviceFlowField(const FlowField &host, ParticleExecutor executor);
  ~DeviceFlowField();
  DeviceFlowField(const DeviceFlowField &) = delete;
  DeviceFlowField &operator=(const DeviceFlowField &) = delete;

  /// The snapshot for kernels run with `executor`.
  const FlowField &device() const { return device_; }

private:
  FlowField host_;
  FlowField device_;
  bool mapped_ = false;
};

/// Positions x, y, z of capacity `capacity` held on the offload device while this object
/// lives (map(alloc)); push/pull copy [begin, end) host → device / device → host. All are
/// no-ops unless the executor is Device in an offload build.
class ParticlePositionsOnDevice {
public:
  ParticlePositionsOnDevice() = default;
  ~ParticlePositionsOnDevice() { release(); }
  ParticlePositionsOnDevice(const ParticlePositionsOnDevice &) = delete;
  ParticlePositionsOnDevice &operator=(const ParticlePositionsOnDevice &) = delete;

  /// `hints` (may be null): the persistent hints, resident and copied with the positions.
  void attach(double *x, double *y, double *z, std::size_t capacity, ParticleExecutor executor,
              ParticleHint *hints = nullptr);
  void release();
  void push(std::size_t begin, std::size_t end);
  void pull(std::size_t begin, std::size_t end);
  bool resident() const { return mapped_; }

private:
  double *x_ = nullptr, *y_ = nullptr, *z_ = nullptr;
  ParticleHint *hints_ = nullptr;
  std::size_t capacity_ = 0;
  bool mapped_ = false;
};

/// The bound on the core's motion between particle steps that the persistent hints'
/// certificates need (rk2MidpointStep): every segment's distance to a point changes by at most
/// the largest displacement of its two vertices, so a bound recorded at one step holds at the
/// next less max_i |q_i(new) − q_i(old)|. Keeps a copy of the last snapshot's vertices (its
/// capacity reused: no allocation once the vertex count is steady).
class CoreMotion {
public:
  /// The largest vertex displacement from the previous call's core to `field`'s, plus a
  /// round-off margin; −1 (unknown) on the first call, after reset() or when the vertex
  /// count changed. Then remembers `field`'s core.
  double update(const FlowField &field);
  /// update()'s motion to `field` and, into `bounds`, its local bound (segmentBounds(); empty
  /// when unknown), without remembering `field`: for the outputs' evaluation in the snapshot
  /// after the last step (ParticleSystem::output). `moved`: scratch.
  double peek(const FlowField &field, std::vector<double> &bounds,
              std::vector<double> &moved) const;
  void reset() {
    previous_.clear();
    bounds_.clear();
  }
  /// After update(): the persistent hints' local bound of `field`'s core (FlowField::hintBounds:
  /// per polyline segment j the largest displacement of the segments k, kHintHalfWidth < |k − j| <=
  /// kHintRing, and the least distance from segment j to the segments |k − j| > kHintRing, less
  /// a round-off margin), or null when the motion is unknown.
  const double *segmentBounds() const { return bounds_.empty() ? nullptr : bounds_.data(); }

private:
  double motionTo(const FlowField &field) const;
  void computeSegmentBounds(const FlowField &field, double motion, std::vector<double> &bounds,
                            std::vector<double> &moved) const;
  std::vector<double> previous_, bounds_, moved_;
};

/// The segments on each side of a hint's segment whose own displacement bounds its certificate
/// (CoreMotion::segmentBounds); those farther are bounded by their distance instead.
constexpr int kHintRing = kHintHalfWidth + 3;

/// The least distance between the segments a0–a1 and b0–b1.
double segmentSegmentDistance(const double a0[3], const double a1[3], const double b0[3],
                              const double b1[3]);

/// The spans on each side of a particle's span that the span walk's curvature argument covers
/// (coreSpanWalkRadius); the core beyond them is bounded by its distance.
constexpr int kSpanWalkRing = 8;
/// The most core segments for which coreSpanWalkRadius is computed (its pairs of segments grow
/// as N²: 32 000 segment distances, ~2 ms a particle step, at this many); a core of more
/// segments gets 0, every midpoint searching.
constexpr int kSpanWalkSegments = 256;

/// The span walk's radius W of `field`'s core (theory.md §4.4, "The midpoint from the span";
/// FlowField::spanWalkRadius): a point x at distance d < W from a point C_j(u), u ∈ [0, 1], of
/// span j has no other local nearest point on the core nearer than d — every part of the core
/// that could hold one is farther. With ρ a lower bound on the curve's radius of curvature
/// (from each span's coefficients: |C''| <= max(|2c₂|, |2c₂ + 6c₃|), |C'| >= (|C'(0)| + |C'(1)|
/// − max |C''|) / 2) and A an upper bound on the arc length of kSpanWalkRing + 1 spans:
/// W = min(ρ / 2, (D − 2 δ) / 2), D the least distance between a segment j and the segments
/// k, |k − j| > kSpanWalkRing, and the end lines beyond them (as long segments), δ the
/// spans' largest deviation from their chords (FlowField::curveDeviation); 0 when A >= ρ, for
/// a core of fewer than four vertices or more than kSpanWalkSegments segments, or without span
/// coefficients. O(N²) in the core's N segments (2000 segment distances at 64), no allocation.
double coreSpanWalkRadius(const FlowField &field);

#pragma omp declare target

/// A flow's two RK2 stages: Flow::sampleHinted(field, x, y, z, hintIn, hintOut) when the flow
/// has one (the funnel flow: the midpoint's closest-point search warm-started from the first
/// stage's, FunnelFlow.h flowVelocityHinted, the same bits), Flow::sample otherwise.
template <class Flow>
inline auto rk2Sample(const FlowField &f, double x, double y, double z, const CoreHint *in,
                      CoreHint *out, int) -> decltype(Flow::sampleHinted(f, x, y, z, in, out)) {
  return Flow::sampleHinted(f, x, y, z, in, out);
}
template <class Flow>
inline FlowSample rk2Sample(const FlowField &f, double x, double y, double z, const CoreHint *,
                            CoreHint *, long) {
  return Flow::sample(f, x, y, z);
}

/// A step's first sample from the span of the particle's last midpoint (theory.md §4.4, "The
/// first stage from the last midpoint's span"): Flow::sampleFromSpan(f, j, x, y, z, out) when
/// the flow has one (the funnel flow: flowVelocityFromSpan), whose false, like a flow without
/// one, leaves the first sample to the full evaluation.
template <class Flow>
inline auto rk2SampleFromSpan(const FlowField &f, int j, double x, double y, double z,
                              FlowSample &out, int)
    -> decltype(Flow::sampleFromSpan(f, j, x, y, z, out)) {
  return Flow::sampleFromSpan(f, j, x, y, z, out);
}
template <class Flow>
inline bool rk2SampleFromSpan(const FlowField &, int, double, double, double, FlowSample &,
                              long) {
  return false;
}

/// A step's midpoint from the particle's span j (theory.md §4.4, "The midpoint from the span"):
/// Flow::sampleMidpointFromSpan(f, j, x, y, z, in, out, s) when the flow has one (the funnel
/// flow: flowVelocityMidpointFromSpan), whose false, like a flow without one, leaves the
/// midpoint to the full evaluation.
template <class Flow>
inline auto rk2MidpointFromSpan(const FlowField &f, int j, double x, double y, double z,
                                const CoreHint *in, CoreHint *out, FlowSample &s, int)
    -> decltype(Flow::sampleMidpointFromSpan(f, j, x, y, z, in, out, s)) {
  return Flow::sampleMidpointFromSpan(f, j, x, y, z, in, out, s);
}
template <class Flow>
inline bool rk2MidpointFromSpan(const FlowField &, int, double, double, double,
                                const CoreHint *, CoreHint *, FlowSample &, long) {
  return false;
}

/// A particle step's first sample a at (x, y, z): from the span of its hint's segment when
/// rk2SampleFromSpan takes it (theory.md §4.4; `first` is then the persistent guess, where the
/// midpoint's search starts), else the full evaluation from the guess (its hint into `first`).
/// Returns whether it came from the span.
template <class Flow>
inline bool rk2FirstSample(const FlowField &sampled, double x, double y, double z,
                           const ParticleHint *hint, const CoreHint &guess, CoreHint &first,
                           FlowSample &a) {
  const bool fromSpan = hint && rk2SampleFromSpan<Flow>(sampled, hint->segment, x, y, z, a, 0);
  if (fromSpan)
    first = guess;
  else
    a = rk2Sample<Flow>(sampled, x, y, z, hint ? &guess : nullptr, &first, 0);
  return fromSpan;
}

/// The first stage's guess from a particle's persistent hint at its position x (theory.md
/// §8.2): the hint's segment j, and, when the core's motion since is known (coreMotion >= 0), a
/// lower bound on the distance from x to every segment outside j's window in the new snapshot,
/// the larger of the hint's bound less the whole core's largest displacement and, with the
/// snapshot's hintBounds, the smaller of the hint's bound less the displacement of the segments
/// near j and the far segments' least distance from segment j less x's distance to it.
inline void persistentGuess(const FlowField &field, const ParticleHint &hint, double coreMotion,
                            double x, double y, double z, CoreHint &guess) {
  guess.segment = hint.segment;
  if (!(coreMotion >= 0.0))
    return;
  double far = double(hint.far) - coreMotion;
  const int j = hint.segment;
  if (field.hintBounds && j >= 0 && j < field.nVertices - 1 && hint.far > 0.0f) {
    const double p[3] = {x, y, z};
    double s;
    const double dj = std::sqrt(corePolylineDistance2(field, j, p, s));
    const double ring = double(hint.far) - field.hintBounds[2 * j];
    const double beyond = field.hintBounds[2 * j + 1] - dj;
    const double local = ring < beyond ? ring : beyond;
    far = local > far ? local : far;
  }
  if (far > 0.0) {
    guess.far = far;
    guess.point[0] = x;
    guess.point[1] = y;
    guess.point[2] = z;
  }
}

/// The persistent hint after a step that ended at (x, y, z): the last midpoint's segment, and
/// its bound (at its sample point mid.point, in the snapshot's frame) less the distance from
/// there to the new position (triangle inequality), as a float no larger than it (float's
/// relative rounding is 6e-8).
/// `start` (may be null): the step's first sample's hint, in the same snapshot; when its
/// segment is the midpoint's, its bound less the step's whole displacement is a bound too, and
/// the larger is kept.
inline void storeParticleHint(ParticleHint *hint, const CoreHint &mid, double x, double y,
                              double z, const CoreHint *start = nullptr) {
  hint->segment = mid.segment;
  const double dx = x - mid.point[0], dy = y - mid.point[1], dz = z - mid.point[2];
  double far = mid.segment >= 0 ? mid.far - std::sqrt(dx * dx + dy * dy + dz * dz) : 0.0;
  if (start && start->segment == mid.segment && mid.segment >= 0) {
    const double ex = x - start->point[0], ey = y - start->point[1], ez = z - start->point[2];
    const double direct = start->far - std::sqrt(ex * ex + ey * ey + ez * ez);
    far = direct > far ? direct : far;
  }
  far = far < 1e30 ? far : 1e30;
  hint->far = far > 0.0 ? float(far * (1.0 - 1e-6)) : 0.0f; // NaN: 0
}

/// The turbulence (theory.md §3.7) is fixed in the ground frame, while a particle step samples
/// the funnel in its snapshot moved on with the wind or carried with the core: the steps
/// therefore sample the snapshot without it (`calm`: the same snapshot, turbulenceAmplitude 0)
/// and add it at the sample's own position, unmoved and unturned (flowAddTurbulence). The
/// loops make it once (the host's lanes a range, the device a kernel); a step called without
/// one, on a snapshot with turbulence, makes its own.
inline FlowField calmSnapshot(const FlowField &field) {
  FlowField calm = field;
  calm.turbulenceAmplitude = 0.0;
  return calm;
}

/// One RK2 midpoint step of one particle: x ← x + dt · v(x + dt/2 · (v(x) − W)), W the
/// snapshot's wind (the funnel moves on with it by dt/2 at the midpoint; W = 0: the plain
/// midpoint rule).
/// `hint` (may be null): the particle's persistent hint (FlowField.h ParticleHint). Its
/// segment's span gives the first sample (rk2SampleFromSpan, theory.md §4.4; the full
/// evaluation when it does not apply). Its certificate, lowered by `coreMotion` (the largest
/// vertex displacement of the core since the step that recorded it; < 0: unknown, the
/// certificate is not used), gives the midpoint's nearest segment from its window when it
/// holds; otherwise its segment seeds the search. It is replaced by this step's midpoint
/// segment and a lower bound for the new position (the midpoint's, less the distance from the
/// midpoint to the new position, rounded down to float). The bound is a guess with a proof:
/// the result is the same bits with or without it; the segment is the particle's state.
/// `sampled`: `field` without its turbulence (calmSnapshot), or `field` itself when it has none.
template <class Flow>
inline void rk2MidpointStepIn(const FlowField &field, const FlowField &sampled, double dt,
                              double &x, double &y, double &z, ParticleHint *hint,
                              double coreMotion) {
  const double half = 0.5 * dt;
  CoreHint guess; // far = 0: no certificate, the segment seeds the search only
  if (hint)
    persistentGuess(field, *hint, coreMotion, x, y, z, guess);
  CoreHint first, mid;
  first.exactFar = hint ? 1 : 0; // it becomes the persistent bound (through the midpoint)
  FlowSample a;
  const bool fromSpan = rk2FirstSample<Flow>(sampled, x, y, z, hint, guess, first, a);
  mid.exactFar = fromSpan ? 1 : 0; // the midpoint's hint becomes the persistent bound
  flowAddTurbulence(field, x, y, z, a.velocity);
  // The midpoint stage at t + dt/2 sees the snapshot's funnel carried on by the wind W over
  // dt/2 (theory.md §3.3: the wind carries the whole tornado), i.e. the snapshot evaluated at
  // x_m − W dt/2: in the frame moving with W the step is the windless one.
  const double mx = x + half * (a.velocity[0] - field.wind[0]),
               my = y + half * (a.velocity[1] - field.wind[1]),
               mz = z + half * (a.velocity[2] - field.wind[2]);
  FlowSample b = rk2Sample<Flow>(sampled, mx, my, mz, &first, hint ? &mid : nullptr, 0);
  flowAddTurbulence(field, mx + half * field.wind[0], my + half * field.wind[1],
                    mz + half * field.wind[2], b.velocity);
  x = x + dt * b.velocity[0];
  y = y + dt * b.velocity[1];
  z = z + dt * b.velocity[2];
  if (hint)
    storeParticleHint(hint, mid, x, y, z, &first);
}

/// rk2MidpointStepIn; `calm` (may be null): `field` without its turbulence (calmSnapshot).
template <class Flow>
inline void rk2MidpointStep(const FlowField &field, double dt, double &x, double &y, double &z,
                            ParticleHint *hint = nullptr, double coreMotion = -1.0,
                            const FlowField *calm = nullptr) {
  if (field.turbulenceAmplitude != 0.0 && !calm) {
    const FlowField own = calmSnapshot(field);
    rk2MidpointStepIn<Flow>(field, own, dt, x, y, z, hint, coreMotion);
    return;
  }
  rk2MidpointStepIn<Flow>(field, calm ? *calm : field, dt, x, y, z, hint, coreMotion);
}

/// The most RK2 substeps one particle takes in one particle step (rk2SubstepCount).
constexpr int kMaxParticleSubsteps = 256;

/// The substep count of a particle over a step of `interval` (theory.md §4, "Particle steps
/// sized by need"): `fixed` when > 0, else n = ⌈ω · interval / maxTurn⌉ within
/// [1, kMaxParticleSubsteps], ω = |v − W| / r the particle's angular speed about the core's
/// local axis at its start (v − W its velocity in the frame moving with the wind, of which the
/// swirl v_θ is a part, so ω ≥ v_θ / r: the swirl turns it by at most maxTurn a substep). A
/// function of the particle's own sample only, in plain IEEE operations: the same count on
/// every thread, rank and device.
/// `length` > 0 (the turbulence's L, turbulenceSubstepLength): ω = |v − W| / min(r, L), so a
/// particle also moves at most maxTurn · L a substep through the turbulence's eddies; 0: none
/// (ω as above, the same bits).
inline int rk2SubstepCount(const FlowSample &a, const double wind[3], double interval,
                           double maxTurn, int fixed, double length = 0.0) {
  if (fixed > 0)
    return fixed < kMaxParticleSubsteps ? fixed : kMaxParticleSubsteps;
  const double ux = a.velocity[0] - wind[0], uy = a.velocity[1] - wind[1],
               uz = a.velocity[2] - wind[2];
  const double speed = std::sqrt(ux * ux + uy * uy + uz * uz);
  const double r = length > 0.0 && length < a.r ? length : a.r;
  const double turn = speed * interval / (r * maxTurn); // ω · interval / maxTurn
  if (!(turn <= double(kMaxParticleSubsteps))) // large, infinite (r = 0) or NaN
    return kMaxParticleSubsteps;
  const int n = int(std::ceil(turn));
  return n > 1 ? n : 1;
}

/// The doubles per core vertex of a core carry (theory.md §4.4): the velocity u at the step's
/// start, the coefficients c₂ and c₃ of the displacement d(τ) = u τ + c₂ τ² + c₃ τ³, and the
/// angular velocity Ω of the core's tangent over the step (3 each).
constexpr int kCoreCarryStride = 12;

/// The core's carry at arc length s (the vertices' `carry`, kCoreCarryStride per vertex of
/// `field`'s core, interpolated linearly in arc length): the velocity into u, c₂, c₃ and Ω into
/// c, and the snapshot's core point there (its vertices', interpolated alike) into `center`.
/// `guess` (ignored unless in [0, nVertices − 2]): a span to look from, e.g. the nearest
/// segment of the sample whose arc length s is, so that a step or two replace the bisection;
/// the span found is the bisection's whatever the guess.
inline void coreCarryAt(const FlowField &field, const double *carry, double s, double u[3],
                        double c[9], double center[3], int guess = -1) {
  const int nv = field.nVertices;
  const double *arc = field.arcLength;
  int lo = 0, hi = nv - 1; // the largest lo <= nv − 2 with arc[lo] <= s (0 when none)
  if (guess >= 0 && guess <= nv - 2 && s == s) {
    lo = guess;
    while (lo > 0 && arc[lo] > s)
      --lo;
    while (lo < nv - 2 && arc[lo + 1] <= s)
      ++lo;
    hi = lo + 1;
  }
  while (hi - lo > 1) { // by bisection: arc[lo] <= s < arc[hi]
    const int m = (lo + hi) / 2;
    if (arc[m] <= s)
      lo = m;
    else
      hi = m;
  }
  const double span = arc[hi] - arc[lo];
  double t = span > 0.0 ? (s - arc[lo]) / span : 0.0;
  t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
  t = t == t ? t : 0.0; // NaN (a non-finite particle): the first vertex
  const double *a = carry + kCoreCarryStride * lo, *b = carry + kCoreCarryStride * hi;
  for (int k = 0; k < 3; ++k)
    u[k] = (1.0 - t) * a[k] + t * b[k];
  for (int k = 0; k < 9; ++k)
    c[k] = (1.0 - t) * a[3 + k] + t * b[3 + k];
  for (int k = 0; k < 3; ++k)
    center[k] = (1.0 - t) * field.core[3 * lo + k] + t * field.core[3 * hi + k];
}

/// The point where the carried snapshot is sampled at τ into the step (theory.md §4.4): p − u τ
/// (given as q) less c₂ τ² + c₃ τ³, turned back about the snapshot's core point `center` by
/// the core's rotation Ω τ (to first order: q' = q − Ω τ × (q − center)); into q.
inline void coreCarryPoint(const double c[9], const double center[3], double tau, double q[3]) {
  for (int k = 0; k < 3; ++k)
    q[k] -= tau * tau * (c[k] + tau * c[3 + k]);
  const double tx = c[6] * tau, ty = c[7] * tau, tz = c[8] * tau;
  const double rx = q[0] - center[0], ry = q[1] - center[1], rz = q[2] - center[2];
  q[0] -= ty * rz - tz * ry;
  q[1] -= tz * rx - tx * rz;
  q[2] -= tx * ry - ty * rx;
}

/// The carried snapshot's velocity v at τ turned with the core (theory.md §4.4): the funnel's
/// part v − W by Ω τ (to first order), the wind W not.
inline void coreCarryVelocity(const double c[9], const double wind[3], double tau, double v[3]) {
  const double tx = c[6] * tau, ty = c[7] * tau, tz = c[8] * tau;
  const double fx = v[0] - wind[0], fy = v[1] - wind[1], fz = v[2] - wind[2];
  v[0] += ty * fz - tz * fy;
  v[1] += tz * fx - tx * fz;
  v[2] += tx * fy - ty * fx;
}

/// cos φ, 1 − cos φ and sin φ for |φ| <= 1 by their Taylor series (the terms below 1e-17
/// dropped): plain IEEE operations, the same bits on every device. The factors are
/// multiplications by the reciprocals (constants, rounded once by the compiler on every
/// target): fourteen divisions were ~13 ns of a particle step on this project's CPU, the
/// divider shared with the step's other divisions and roots (within 2.3e-16 of libm's sin and
/// cos on |φ| <= 1 either way).
inline void frameCosSin(double phi, double &omc, double &s) {
  const double q = phi * phi;
  s = phi * (1.0 - q * (1.0 / 6.0) * (1.0 - q * (1.0 / 20.0) * (1.0 - q * (1.0 / 42.0) *
        (1.0 - q * (1.0 / 72.0) * (1.0 - q * (1.0 / 110.0) * (1.0 - q * (1.0 / 156.0) *
        (1.0 - q * (1.0 / 210.0) * (1.0 - q * (1.0 / 272.0)))))))));
  omc = q * 0.5 * (1.0 - q * (1.0 / 12.0) * (1.0 - q * (1.0 / 30.0) * (1.0 - q * (1.0 / 56.0) *
        (1.0 - q * (1.0 / 90.0) * (1.0 - q * (1.0 / 132.0) * (1.0 - q * (1.0 / 182.0) *
        (1.0 - q * (1.0 / 240.0))))))));
}

/// y turned about the unit axis t by the angle whose 1 − cos and sin are omc, s (Rodrigues:
/// y cos + (t × y) sin + t (t · y)(1 − cos)), into out.
inline void frameRotate(const double t[3], double omc, double s, const double y[3],
                        double out[3]) {
  const double cx = t[1] * y[2] - t[2] * y[1], cy = t[2] * y[0] - t[0] * y[2],
               cz = t[0] * y[1] - t[1] * y[0];
  const double ty = (t[0] * y[0] + t[1] * y[1] + t[2] * y[2]) * omc;
  out[0] = y[0] - omc * y[0] + s * cx + ty * t[0];
  out[1] = y[1] - omc * y[1] + s * cy + ty * t[1];
  out[2] = y[2] - omc * y[2] + s * cz + ty * t[2];
}

/// The largest turn ω h of a swirl-following substep (frameCosSin's range).
constexpr double kMaxFrameTurn = 1.0;

/// A swirl-following substep in flight (frameBegin, frameEnd).
struct FrameStep {
  double t[3], y0[3], zm[3], am[3], dA2[3], axis[3], pm[3];
  double rate, omc, sn;
};

/// Whether a substep of h from sample a follows its swirl: a turning swirl (rate ≠ 0) within
/// the series' range.
inline bool frameApplies(const FlowSample &a, double h) {
  const double turn = a.swirlRate * h;
  return a.swirlRate != 0.0 && turn <= kMaxFrameTurn && -turn <= kMaxFrameTurn;
}

/// The first half of a swirl-following substep (theory.md §4.4) from x at τ with the sample a
/// there (its velocity carried): RK2 in the frame that turns with the swirl's rate ω = v_θ / r
/// about the tangent through the closest point, that point carried with the core (velocity
/// w + 2 c₂ τ + 3 c₃ τ², c from coreCarryAt or zero). Into F: the midpoint F.pm (world).
inline void frameBegin(const FlowSample &a, const double w[3], const double c[9], double tau,
                       double h, double x, double y, double z, FrameStep &F) {
  const double half = 0.5 * h, t1 = tau + half, t2 = tau + h;
  const double *t = a.tangent;
  const double om = a.swirlRate;
  F.rate = om;
  double ap[3];
  for (int k = 0; k < 3; ++k) {
    F.t[k] = t[k];
    F.y0[k] = a.offset[k];
    ap[k] = w[k] + 2.0 * c[k] * tau + 3.0 * c[3 + k] * tau * tau;
    F.am[k] = w[k] + 2.0 * c[k] * t1 + 3.0 * c[3 + k] * t1 * t1;
    F.dA2[k] = w[k] * (t2 - tau) + c[k] * (t2 * t2 - tau * tau) +
               c[3 + k] * (t2 * t2 * t2 - tau * tau * tau);
  }
  const double *y0 = F.y0;
  const double ty0[3] = {t[1] * y0[2] - t[2] * y0[1], t[2] * y0[0] - t[0] * y0[2],
                         t[0] * y0[1] - t[1] * y0[0]};
  double ym[3];
  for (int k = 0; k < 3; ++k)
    ym[k] = y0[k] + half * (a.velocity[k] - ap[k] - om * ty0[k]);
  frameCosSin(om * half, F.omc, F.sn);
  frameRotate(F.t, F.omc, F.sn, ym, F.zm);
  F.axis[0] = x - y0[0];
  F.axis[1] = y - y0[1];
  F.axis[2] = z - y0[2];
  for (int k = 0; k < 3; ++k) {
    const double dA1 = w[k] * (t1 - tau) + c[k] * (t1 * t1 - tau * tau) +
                       c[3 + k] * (t1 * t1 * t1 - tau * tau * tau);
    F.pm[k] = F.axis[k] + dA1 + F.zm[k];
  }
}

/// The second half: the midpoint's velocity vm (carried) gives the substep's end, into x, y, z.
inline void frameEnd(const FrameStep &F, const double vm[3], double h, double &x, double &y,
                     double &z) {
  const double *t = F.t, *zm = F.zm;
  const double tz[3] = {t[1] * zm[2] - t[2] * zm[1], t[2] * zm[0] - t[0] * zm[2],
                        t[0] * zm[1] - t[1] * zm[0]};
  double g[3], g2[3], y1[3], z1[3];
  for (int k = 0; k < 3; ++k)
    g[k] = vm[k] - F.am[k] - F.rate * tz[k];
  frameRotate(t, F.omc, -F.sn, g, g2); // back by half the turn
  for (int k = 0; k < 3; ++k)
    y1[k] = F.y0[k] + h * g2[k];
  // The whole turn ω h: the double angle of the half turn.
  const double cosHalf = 1.0 - F.omc;
  frameRotate(t, 2.0 * F.sn * F.sn, 2.0 * F.sn * cosHalf, y1, z1);
  x = F.axis[0] + F.dA2[0] + z1[0];
  y = F.axis[1] + F.dA2[1] + z1[1];
  z = F.axis[2] + F.dA2[2] + z1[2];
}

/// One particle step of `interval` by n RK2 midpoint substeps of h = interval / n, n from
/// rk2SubstepCount (its first sample is the first substep's first stage). The snapshot is
/// held over the step, carried on by the wind W: substep j (at τ = j h into the step) samples
/// it at x − W τ (theory.md §3.3; for n = 1 the step is rk2MidpointStep's, bit for bit).
/// `hint`/`coreMotion` as rk2MidpointStep: the first sample comes from the persistent hint's
/// span (or its search uses the hint), each later stage's search the previous stage's hint, and
/// the last midpoint's becomes the new persistent hint. `coreCarry` (may be null): the core's
/// motion over the step, kCoreCarryStride doubles per core vertex (coreCarryAt, at the particle's first sample's arc length); then the
/// snapshot is carried with the core's local motion instead of the wind: substep j samples it
/// at x − d(τ), d(τ) = u τ + c₂ τ² + c₃ τ³ the displacement of the closest core point, turned
/// back by the core's rotation Ω τ about that point, and turns the velocity found there with it
/// (coreCarryPoint, coreCarryVelocity; theory.md §4.4): exact for a translating core, and
/// c₂ = c₃ = Ω = 0 is the first-order carry with the core's velocity u. Returns n.
/// `sampled`: `field` without its turbulence (calmSnapshot), or `field` itself when it has none.
template <class Flow>
inline int rk2SubstepStepIn(const FlowField &field, const FlowField &sampled, double interval,
                            double maxTurn, int fixed, double &x, double &y, double &z,
                            ParticleHint *hint, double coreMotion, const double *coreCarry,
                            bool swirlFrame) {
  CoreHint guess;
  if (hint)
    persistentGuess(field, *hint, coreMotion, x, y, z, guess);
  CoreHint first, mid;
  first.exactFar = hint ? 1 : 0;
  FlowSample a;
  const bool fromSpan = rk2FirstSample<Flow>(sampled, x, y, z, hint, guess, first, a);
  flowAddTurbulence(field, x, y, z, a.velocity);
  const CoreHint start = first; // the step's first sample's hint (storeParticleHint)
  // The velocity the snapshot's funnel is carried with over the step: the wind W, or the
  // core's own motion at the particle's closest core point (its arc length a.z), which holds
  // the wind and the core's self-induced motion.
  double w[3] = {field.wind[0], field.wind[1], field.wind[2]};
  double c[9] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, center[3] = {0.0, 0.0, 0.0};
  const bool carried = coreCarry && field.nVertices >= 2 && field.arcLength;
  if (carried)
    coreCarryAt(field, coreCarry, a.z, w, c, center, first.segment);
  const int n = rk2SubstepCount(a, w, interval, maxTurn, fixed, turbulenceSubstepLength(field));
  const double h = interval / double(n);
  const double half = 0.5 * h;
  const double wx = w[0], wy = w[1], wz = w[2];
  for (int j = 0; j < n; ++j) {
    const double tau = double(j) * h; // the snapshot's funnel has moved by d(τ)
    const double sx = wx * tau, sy = wy * tau, sz = wz * tau;
    if (j > 0) {
      CoreHint in = mid; // the previous midpoint's search seeds this one
      first = CoreHint();
      double q[3] = {x - sx, y - sy, z - sz};
      if (carried)
        coreCarryPoint(c, center, tau, q);
      a = rk2Sample<Flow>(sampled, q[0], q[1], q[2], &in, &first, 0);
      if (carried)
        coreCarryVelocity(c, field.wind, tau, a.velocity);
      flowAddTurbulence(field, x, y, z, a.velocity);
    }
    // The midpoint: of the swirl-following substep (theory.md §4.4) or the plain one.
    const bool framed = swirlFrame && frameApplies(a, h);
    FrameStep F;
    double q[3], pm[3]; // the midpoint in the snapshot, and where it is (world)
    if (framed) {
      frameBegin(a, w, c, tau, h, x, y, z, F);
      for (int k = 0; k < 3; ++k)
        pm[k] = F.pm[k];
      q[0] = F.pm[0] - wx * (tau + half);
      q[1] = F.pm[1] - wy * (tau + half);
      q[2] = F.pm[2] - wz * (tau + half);
    } else {
      const double mx = x + half * (a.velocity[0] - wx), my = y + half * (a.velocity[1] - wy),
                   mz = z + half * (a.velocity[2] - wz);
      pm[0] = mx + half * wx;
      pm[1] = my + half * wy;
      pm[2] = mz + half * wz;
      q[0] = mx - sx;
      q[1] = my - sy;
      q[2] = mz - sz;
    }
    if (carried)
      coreCarryPoint(c, center, tau + half, q);
    mid = CoreHint();
    mid.exactFar = fromSpan ? 1 : 0; // it becomes the persistent bound
    // The first substep's midpoint from the span of the first sample (theory.md §4.4, "The
    // midpoint from the span"), when it takes it; else the full evaluation.
    FlowSample b;
    const bool spanMid = hint && fromSpan && j == 0 &&
                         rk2MidpointFromSpan<Flow>(sampled, first.segment, q[0], q[1], q[2],
                                                   &first, &mid, b, 0);
    if (!spanMid)
      b = rk2Sample<Flow>(sampled, q[0], q[1], q[2], &first, hint || n > 1 ? &mid : nullptr, 0);
    if (carried)
      coreCarryVelocity(c, field.wind, tau + half, b.velocity);
    flowAddTurbulence(field, pm[0], pm[1], pm[2], b.velocity);
    if (framed) {
      frameEnd(F, b.velocity, h, x, y, z);
    } else {
      x = x + h * b.velocity[0];
      y = y + h * b.velocity[1];
      z = z + h * b.velocity[2];
    }
  }
  if (hint)
    storeParticleHint(hint, mid, x, y, z, &start);
  return n;
}

/// rk2SubstepStepIn; `calm` (may be null): `field` without its turbulence (calmSnapshot).
template <class Flow>
inline int rk2SubstepStep(const FlowField &field, double interval, double maxTurn, int fixed,
                          double &x, double &y, double &z, ParticleHint *hint = nullptr,
                          double coreMotion = -1.0, const double *coreCarry = nullptr,
                          bool swirlFrame = false, const FlowField *calm = nullptr) {
  if (field.turbulenceAmplitude != 0.0 && !calm) {
    const FlowField own = calmSnapshot(field);
    return rk2SubstepStepIn<Flow>(field, own, interval, maxTurn, fixed, x, y, z, hint,
                                  coreMotion, coreCarry, swirlFrame);
  }
  return rk2SubstepStepIn<Flow>(field, calm ? *calm : field, interval, maxTurn, fixed, x, y, z,
                                hint, coreMotion, coreCarry, swirlFrame);
}

/// The outputs of particle i from its sample s; null arrays are skipped.
inline void storeParticleOutputs(const FlowSample &s, std::int64_t i, double *velocity,
                                 double *speed, double *psi, double *rOut, double *zOut) {
  if (velocity) {
    velocity[3 * i + 0] = s.velocity[0];
    velocity[3 * i + 1] = s.velocity[1];
    velocity[3 * i + 2] = s.velocity[2];
  }
  if (speed)
    speed[i] = std::sqrt(s.velocity[0] * s.velocity[0] + s.velocity[1] * s.velocity[1] +
                         s.velocity[2] * s.velocity[2]);
  if (psi)
    psi[i] = s.psi;
  if (rOut)
    rOut[i] = s.r;
  if (zOut)
    zOut[i] = s.z;
}

/// The outputs of particle i at (x, y, z); null arrays are skipped.
/// `hint` (may be null): the particle's persistent hint, `coreMotion` the core's motion since
/// it was recorded (CoreMotion::peek; < 0: unknown): the nearest segment's search starts from
/// it as a step's first stage does (persistentGuess), a guess with a proof: the same bits.
template <class Flow>
inline void evaluateParticle(const FlowField &field, std::int64_t i, double x, double y,
                             double z, double *velocity, double *speed, double *psi,
                             double *rOut, double *zOut, const ParticleHint *hint = nullptr,
                             double coreMotion = -1.0) {
  CoreHint guess;
  if (hint)
    persistentGuess(field, *hint, coreMotion, x, y, z, guess);
  storeParticleOutputs(rk2Sample<Flow>(field, x, y, z, hint ? &guess : nullptr, nullptr, 0), i,
                       velocity, speed, psi, rOut, zOut);
}

#pragma omp end declare target

/// The host thread count of a loop run with `exec` (exec.threads, or the OpenMP default).
int particleThreadCount(const ParticleExecution &exec);

// ---- Host: particles in SIMD lanes ---------------------------------------------------------
//
// On host threads the particle steps run kParticleLanes particles at a time: each lane steps
// its own particle through rk2SubstepStep's stages (first sample, substep count, midpoints,
// the later substeps' first stages) and every round evaluates the flow at all lanes' current
// points at once, Flow::sampleBatch (FunnelFlowBatch.h: the same bits as sampleHinted for
// each point, whatever the other points). A lane whose particle is done takes the next one of
// its range. Each particle's arithmetic is rk2SubstepStep's, so the results are the same bits
// for any lane assignment, range split, thread count or executor (theory.md §8.2).

/// The lanes of the host particle loops.
constexpr int kParticleLanes = 8;
/// The particles of one range of a host loop (a unit of the dynamic schedule).
constexpr std::int64_t kParticleRange = 256;

/// Flow::sampleBatch when the flow has one, else Flow's scalar samples one by one. `span[l]`
/// >= 0: point l is a step's first sample, from that span when rk2SampleFromSpan takes it
/// (fromSpan[l] true, out[l] not written); <= −2 (midpointSpanCode): a step's midpoint, from
/// span −2 − span[l] when rk2MidpointFromSpan takes it (fromSpan[l] true); the same bits
/// either way.
template <class Flow>
inline auto rk2SampleBatch(const FlowField &f, int m, const double *x, const double *y,
                           const double *z, const CoreHint *const *in, CoreHint *const *out,
                           FlowSample *res, const int *span, bool *fromSpan, int)
    -> decltype(Flow::sampleBatch(f, m, x, y, z, in, out, res, span, fromSpan)) {
  return Flow::sampleBatch(f, m, x, y, z, in, out, res, span, fromSpan);
}
template <class Flow>
inline void rk2SampleBatch(const FlowField &f, int m, const double *x, const double *y,
                           const double *z, const CoreHint *const *in, CoreHint *const *out,
                           FlowSample *res, const int *span, bool *fromSpan, long) {
  for (int l = 0; l < m; ++l) {
    const bool spanned =
        span && (span[l] <= -2 ? rk2MidpointFromSpan<Flow>(f, -2 - span[l], x[l], y[l], z[l],
                                                            in[l], out[l], res[l], 0)
                               : span[l] >= 0 &&
                                     rk2SampleFromSpan<Flow>(f, span[l], x[l], y[l], z[l], res[l], 0));
    if (fromSpan)
      fromSpan[l] = spanned;
    if (!spanned)
      res[l] = rk2Sample<Flow>(f, x[l], y[l], z[l], in[l], out[l], 0);
  }
}

/// rk2SubstepStep of particles [begin, end) in kParticleLanes lanes (see above): the same
/// positions, hints and counts, bit for bit. Returns the substeps taken, summed.
template <class Flow>
std::int64_t rk2SubstepLanes(const FlowField &field, double interval, double maxTurn,
                             int fixed, double *X, double *Y, double *Z, ParticleHint *hints,
                             double coreMotion, const double *coreCarry, bool swirlFrame,
                             std::int64_t begin, std::int64_t end) {
  constexpr int W = kParticleLanes;
  struct Lane {
    std::int64_t i; // the particle; < 0: idle
    int stage;      // 0: the step's first sample, 1: a later substep's first stage, 2: a midpoint
    int n, j;
    double x, y, z, h, half, w[3], sx, sy, sz, c[9], center[3];
    bool framed;   // this substep follows the swirl (frameBegin/frameEnd, F)
    bool fromSpan; // the first sample came from the last midpoint's span
    FrameStep F;
    CoreHint guess, first, mid, in, start;
    FlowSample a;
  };
  Lane lane[W];
  double px[W], py[W], pz[W];
  double gx[W], gy[W], gz[W]; // where the samples are (world): the turbulence's points
  const bool turbulent = field.turbulenceAmplitude != 0.0;
  const FlowField calm = turbulent ? calmSnapshot(field) : FlowField();
  const FlowField &sampled = turbulent ? calm : field; // (calmSnapshot)
  const CoreHint *hin[W];
  CoreHint *hout[W];
  FlowSample res[W];
  int slot[W], span[W]; // span: a first sample's from the last midpoint's span, or −1
  bool fromSpan[W];
  std::int64_t next = begin, total = 0;
  const bool carried = coreCarry && field.nVertices >= 2 && field.arcLength;
  // A lane starts particle i: the first stage at its position (rk2SubstepStep's guess/first).
  auto start = [&](Lane &L, std::int64_t i) {
    L.i = i;
    L.stage = 0;
    L.x = X[i];
    L.y = Y[i];
    L.z = Z[i];
    L.guess = CoreHint();
    ParticleHint *hint = hints ? hints + i : nullptr;
    if (hint)
      persistentGuess(field, *hint, coreMotion, L.x, L.y, L.z, L.guess);
    L.first = CoreHint();
    L.mid = CoreHint();
    L.first.exactFar = hint ? 1 : 0;
    L.fromSpan = false;
  };
  for (int l = 0; l < W; ++l) {
    lane[l].i = -1;
    if (next < end)
      start(lane[l], next++);
  }
  for (;;) {
    int m = 0;
    for (int l = 0; l < W; ++l) {
      Lane &L = lane[l];
      if (L.i < 0)
        continue;
      const bool hinted = hints != nullptr;
      gx[m] = L.x; // (stages 0 and 1; a midpoint's below)
      gy[m] = L.y;
      gz[m] = L.z;
      span[m] = -1;
      if (L.stage == 0) {
        px[m] = L.x;
        py[m] = L.y;
        pz[m] = L.z;
        hin[m] = hinted ? &L.guess : nullptr;
        hout[m] = &L.first;
        span[m] = hinted ? hints[L.i].segment : -1;
      } else if (L.stage == 1) {
        L.in = L.mid; // the previous midpoint's search seeds this one
        L.first = CoreHint();
        double q[3] = {L.x - L.sx, L.y - L.sy, L.z - L.sz};
        if (carried)
          coreCarryPoint(L.c, L.center, double(L.j) * L.h, q);
        px[m] = q[0];
        py[m] = q[1];
        pz[m] = q[2];
        hin[m] = &L.in;
        hout[m] = &L.first;
      } else {
        const double tau = double(L.j) * L.h;
        L.framed = swirlFrame && frameApplies(L.a, L.h);
        double q[3];
        if (L.framed) {
          frameBegin(L.a, L.w, L.c, tau, L.h, L.x, L.y, L.z, L.F);
          gx[m] = L.F.pm[0];
          gy[m] = L.F.pm[1];
          gz[m] = L.F.pm[2];
          q[0] = L.F.pm[0] - L.w[0] * (tau + L.half);
          q[1] = L.F.pm[1] - L.w[1] * (tau + L.half);
          q[2] = L.F.pm[2] - L.w[2] * (tau + L.half);
        } else {
          const double mx = L.x + L.half * (L.a.velocity[0] - L.w[0]),
                       my = L.y + L.half * (L.a.velocity[1] - L.w[1]),
                       mz = L.z + L.half * (L.a.velocity[2] - L.w[2]);
          gx[m] = mx + L.half * L.w[0];
          gy[m] = my + L.half * L.w[1];
          gz[m] = mz + L.half * L.w[2];
          q[0] = mx - L.sx;
          q[1] = my - L.sy;
          q[2] = mz - L.sz;
        }
        if (carried)
          coreCarryPoint(L.c, L.center, tau + L.half, q);
        L.mid = CoreHint();
        L.mid.exactFar = L.fromSpan ? 1 : 0;
        if (hinted && L.fromSpan && L.j == 0) // rk2SubstepStepIn's midpoint from the span
          span[m] = midpointSpanCode(L.first.segment);
        px[m] = q[0];
        py[m] = q[1];
        pz[m] = q[2];
        hin[m] = &L.first;
        hout[m] = hinted || L.n > 1 ? &L.mid : nullptr;
      }
      slot[m++] = l;
    }
    if (m == 0)
      break;
    rk2SampleBatch<Flow>(sampled, m, px, py, pz, hin, hout, res, span, fromSpan, 0);
    for (int e = 0; e < m; ++e) {
      Lane &L = lane[slot[e]];
      if (L.stage != 2) {
        L.a = res[e];
        if (L.stage == 0 && fromSpan[e]) { // the midpoint's search starts from the hint
          L.fromSpan = true;
          L.first = L.guess;
        }
        if (L.stage == 1 && carried)
          coreCarryVelocity(L.c, field.wind, double(L.j) * L.h, L.a.velocity);
        if (turbulent)
          flowAddTurbulence(field, gx[e], gy[e], gz[e], L.a.velocity);
        if (L.stage == 0) { // the substep count from the first sample
          L.start = L.first;
          L.w[0] = field.wind[0];
          L.w[1] = field.wind[1];
          L.w[2] = field.wind[2];
          for (int k = 0; k < 9; ++k)
            L.c[k] = 0.0;
          if (carried)
            coreCarryAt(field, coreCarry, L.a.z, L.w, L.c, L.center, L.first.segment);
          L.n = rk2SubstepCount(L.a, L.w, interval, maxTurn, fixed,
                                turbulenceSubstepLength(field));
          L.h = interval / double(L.n);
          L.half = 0.5 * L.h;
          L.j = 0;
          const double tau = double(0) * L.h;
          L.sx = L.w[0] * tau;
          L.sy = L.w[1] * tau;
          L.sz = L.w[2] * tau;
        }
        L.stage = 2;
        continue;
      }
      FlowSample b = res[e];
      if (carried)
        coreCarryVelocity(L.c, field.wind, double(L.j) * L.h + L.half, b.velocity);
      if (turbulent)
        flowAddTurbulence(field, gx[e], gy[e], gz[e], b.velocity);
      if (L.framed) {
        frameEnd(L.F, b.velocity, L.h, L.x, L.y, L.z);
      } else {
        L.x = L.x + L.h * b.velocity[0];
        L.y = L.y + L.h * b.velocity[1];
        L.z = L.z + L.h * b.velocity[2];
      }
      if (++L.j < L.n) {
        const double tau = double(L.j) * L.h; // the snapshot's funnel has moved by d(τ)
        L.sx = L.w[0] * tau;
        L.sy = L.w[1] * tau;
        L.sz = L.w[2] * tau;
        L.stage = 1;
        continue;
      }
      X[L.i] = L.x;
      Y[L.i] = L.y;
      Z[L.i] = L.z;
      if (hints)
        storeParticleHint(hints + L.i, L.mid, L.x, L.y, L.z, &L.start);
      total += L.n;
      L.i = -1;
      if (next < end)
        start(L, next++);
    }
  }
  return total;
}

/// Flow::substepLanes (a compiled copy of rk2SubstepLanes<Flow>, e.g. one per instruction
/// set) when the flow has one, else rk2SubstepLanes<Flow>.
template <class Flow>
inline auto rk2SubstepRange(const FlowField &field, double interval, double maxTurn, int fixed,
                            double *x, double *y, double *z, ParticleHint *hints,
                            double coreMotion, const double *coreCarry, bool swirlFrame,
                            std::int64_t begin, std::int64_t end, int)
    -> decltype(Flow::substepLanes(field, interval, maxTurn, fixed, x, y, z, hints, coreMotion,
                                   coreCarry, swirlFrame, begin, end)) {
  return Flow::substepLanes(field, interval, maxTurn, fixed, x, y, z, hints, coreMotion,
                            coreCarry, swirlFrame, begin, end);
}
template <class Flow>
inline std::int64_t rk2SubstepRange(const FlowField &field, double interval, double maxTurn,
                                    int fixed, double *x, double *y, double *z,
                                    ParticleHint *hints, double coreMotion,
                                    const double *coreCarry, bool swirlFrame,
                                    std::int64_t begin, std::int64_t end, long) {
  return rk2SubstepLanes<Flow>(field, interval, maxTurn, fixed, x, y, z, hints, coreMotion,
                               coreCarry, swirlFrame, begin, end);
}

/// rk2SubstepLanes over [0, n) on host threads: ranges of kParticleRange, dynamic schedule.
template <class Flow>
std::int64_t rk2SubstepHost(const FlowField &field, double interval, double maxTurn, int fixed,
                            double *x, double *y, double *z, ParticleHint *hints,
                            double coreMotion, const double *coreCarry, bool swirlFrame,
                            std::int64_t count, int threads) {
  const std::int64_t ranges = (count + kParticleRange - 1) / kParticleRange;
  std::int64_t total = 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (ranges > 1)           \
    reduction(+ : total)
  for (std::int64_t r = 0; r < ranges; ++r) {
    const std::int64_t b = r * kParticleRange;
    const std::int64_t e = b + kParticleRange < count ? b + kParticleRange : count;
    total += rk2SubstepRange<Flow>(field, interval, maxTurn, fixed, x, y, z, hints, coreMotion,
                                   coreCarry, swirlFrame, b, e, 0);
  }
  return total;
}

/// evaluateParticle of particles [begin, end) with their samples taken kParticleLanes at a
/// time (rk2SampleBatch: Flow::sampleBatch, e.g. FunnelFlowBatch.h's, or Flow's samples one by
/// one), from the persistent hints when given (may be null; coreMotion as evaluateParticle's):
/// the same bits, particle by particle.
template <class Flow>
void evaluateParticleLanes(const FlowField &field, const double *x, const double *y,
                           const double *z, const ParticleHint *hints, double coreMotion,
                           std::int64_t begin, std::int64_t end, const ParticleFlowOutput &out) {
  constexpr int W = kParticleLanes;
  const CoreHint *hin[W] = {};
  CoreHint *hout[W] = {};
  CoreHint guess[W];
  FlowSample res[W];
  for (std::int64_t b = begin; b < end; b += W) {
    const int m = end - b < W ? int(end - b) : W;
    if (hints)
      for (int l = 0; l < m; ++l) {
        guess[l] = CoreHint();
        persistentGuess(field, hints[b + l], coreMotion, x[b + l], y[b + l], z[b + l],
                        guess[l]);
        hin[l] = &guess[l];
      }
    rk2SampleBatch<Flow>(field, m, x + b, y + b, z + b, hin, hout, res, nullptr, nullptr, 0);
    for (int l = 0; l < m; ++l)
      storeParticleOutputs(res[l], b + l, out.velocity, out.speed, out.streamFunction, out.r,
                           out.z);
  }
}

/// Flow::evaluateLanes (a compiled copy of evaluateParticleLanes<Flow>, e.g. one per
/// instruction set) when the flow has one, else evaluateParticleLanes<Flow>.
template <class Flow>
inline auto evaluateParticleRange(const FlowField &field, const double *x, const double *y,
                                  const double *z, const ParticleHint *hints,
                                  double coreMotion, std::int64_t begin, std::int64_t end,
                                  const ParticleFlowOutput &out, int)
    -> decltype(Flow::evaluateLanes(field, x, y, z, hints, coreMotion, begin, end, out)) {
  return Flow::evaluateLanes(field, x, y, z, hints, coreMotion, begin, end, out);
}
template <class Flow>
inline void evaluateParticleRange(const FlowField &field, const double *x, const double *y,
                                  const double *z, const ParticleHint *hints,
                                  double coreMotion, std::int64_t begin, std::int64_t end,
                                  const ParticleFlowOutput &out, long) {
  evaluateParticleLanes<Flow>(field, x, y, z, hints, coreMotion, begin, end, out);
}

/// Advects particles [0, n) of x, y, z by one RK2 midpoint step of dt through `field` (a
/// snapshot for `exec`: DeviceFlowField::device() when exec is Device).
/// `hints` (may be null): the particles' persistent hints (rk2MidpointStep), n of them, and
/// `coreMotion` the core's displacement since they were recorded (CoreMotion; < 0: unknown).
template <class Flow>
void advectParticlesRK2Hinted(const FlowField &field, double dt, double *x, double *y,
                              double *z, ParticleHint *hints, double coreMotion, std::size_t n,
                              const ParticleExecution &exec) {
  const std::int64_t count = std::int64_t(n);
  if (count == 0)
    return;
#ifdef TWISTERFORGE_OFFLOAD
  if (exec.executor == ParticleExecutor::Device) {
    const FlowField f = field;
    const FlowField calm = calmSnapshot(field);
    // A null hint array is mapped with length 0 and flagged (as evaluateParticleFlow's
    // outputs), so the device never dereferences it.
    const std::size_t nHints = hints ? n : 0;
    const bool hinted = hints != nullptr;
#pragma omp target teams distribute parallel for firstprivate(f, calm, dt, coreMotion)        \
    map(tofrom : x[0 : n], y[0 : n], z[0 : n], hints[0 : nHints])
    for (std::int64_t i = 0; i < count; ++i)
      rk2MidpointStep<Flow>(f, dt, x[i], y[i], z[i], hinted ? hints + i : nullptr, coreMotion,
                            &calm);
    return;
  }
#endif
  // One RK2 midpoint step is rk2SubstepStep's single substep (fixed = 1, carried by the
  // wind): the same bits, in lanes.
  rk2SubstepHost<Flow>(field, dt, 0.0, 1, x, y, z, hints, coreMotion, nullptr, false, count,
                       particleThreadCount(exec));
}
template <class Flow>
void advectParticlesRK2(const FlowField &field, double dt, double *x, double *y, double *z,
                        std::size_t n, const ParticleExecution &exec) {
  advectParticlesRK2Hinted<Flow>(field, dt, x, y, z, nullptr, -1.0, n, exec);
}

/// Advects particles [0, n) by one particle step of `interval` each, with the substeps of
/// rk2SubstepStep (`maxTurn`, `fixed`); hints and coreMotion as advectParticlesRK2Hinted.
/// `coreCarry` (may be null: the wind): the core's motion over the step, kCoreCarryStride
/// doubles per vertex of `field`'s core (host memory; mapped here), rk2SubstepStep. Returns the substeps taken,
/// summed over the particles (an integer sum: the same for any thread count).
template <class Flow>
std::int64_t advectParticlesSubstepped(const FlowField &field, double interval,
                                       double maxTurn, int fixed, double *x, double *y,
                                       double *z, ParticleHint *hints, double coreMotion,
                                       std::size_t n, const ParticleExecution &exec,
                                       const double *coreCarry, bool swirlFrame) {
  const std::int64_t count = std::int64_t(n);
  std::int64_t total = 0;
  if (count == 0)
    return total;
#ifdef TWISTERFORGE_OFFLOAD
  if (exec.executor == ParticleExecutor::Device) {
    const FlowField f = field;
    const FlowField calm = calmSnapshot(field);
    const std::size_t nHints = hints ? n : 0;
    const std::size_t nCarry =
      coreCarry && f.nVertices > 0 ? kCoreCarryStride * std::size_t(f.nVertices) : 0;
    const bool hinted = hints != nullptr, carried = nCarry > 0;
#pragma omp target teams distribute parallel for firstprivate(f, calm, interval, maxTurn,      \
                                                              fixed, coreMotion, swirlFrame)   \
    map(tofrom : x[0 : n], y[0 : n], z[0 : n], hints[0 : nHints])                            \
    map(to : coreCarry[0 : nCarry]) reduction(+ : total)
    for (std::int64_t i = 0; i < count; ++i)
      total += rk2SubstepStep<Flow>(f, interval, maxTurn, fixed, x[i], y[i], z[i],
                                    hinted ? hints + i : nullptr, coreMotion,
                                    carried ? coreCarry : nullptr, swirlFrame, &calm);
    return total;
  }
#endif
  // Dynamic ranges in lanes: the substep counts differ from particle to particle (the result
  // does not depend on the schedule or the lanes: each particle's arithmetic is its own).
  return rk2SubstepHost<Flow>(field, interval, maxTurn, fixed, x, y, z, hints, coreMotion,
                              coreCarry, swirlFrame, count, particleThreadCount(exec));
}

/// Evaluates the flow outputs of particles [0, n) at x, y, z into `out`. `hints` (may be
/// null): the particles' persistent hints, n of them, and `coreMotion` the core's motion from
/// the snapshot they were recorded in to `field` (CoreMotion::peek; < 0: unknown; `field`'s
/// hintBounds from the same call): the searches start from them (the same bits).
template <class Flow>
void evaluateParticleFlow(const FlowField &field, const double *x, const double *y,
                          const double *z, std::size_t n, const ParticleFlowOutput &out,
                          const ParticleExecution &exec, const ParticleHint *hints,
                          double coreMotion) {
  const std::int64_t count = std::int64_t(n);
  if (count == 0)
    return;
#ifdef TWISTERFORGE_OFFLOAD
  if (exec.executor == ParticleExecutor::Device) {
    double *velocity = out.velocity;
    double *speed = out.speed;
    double *psi = out.streamFunction;
    double *rOut = out.r;
    double *zOut = out.z;
    // A null output is mapped with length 0 and flagged, so the device never dereferences it
    // (an unmapped zero-length section may keep its host address there).
    const std::size_t nVelocity = velocity ? 3 * n : 0, nSpeed = speed ? n : 0,
                      nPsi = psi ? n : 0, nR = rOut ? n : 0, nZ = zOut ? n : 0;
    const bool wantVelocity = velocity != nullptr, wantSpeed = speed != nullptr,
               wantPsi = psi != nullptr, wantR = rOut != nullptr, wantZ = zOut != nullptr;
    const FlowField f = field;
    const std::size_t nHints = hints ? n : 0;
    const bool hinted = hints != nullptr;
#pragma omp target teams distribute parallel for firstprivate(f, coreMotion)                  \
    map(to : x[0 : n], y[0 : n], z[0 : n], hints[0 : nHints])                                \
    map(from : velocity[0 : nVelocity], speed[0 : nSpeed], psi[0 : nPsi], rOut[0 : nR],     \
        zOut[0 : nZ])
    for (std::int64_t i = 0; i < count; ++i)
      evaluateParticle<Flow>(f, i, x[i], y[i], z[i], wantVelocity ? velocity : nullptr,
                             wantSpeed ? speed : nullptr, wantPsi ? psi : nullptr,
                             wantR ? rOut : nullptr, wantZ ? zOut : nullptr,
                             hinted ? hints + i : nullptr, coreMotion);
    return;
  }
#endif
  // On host threads: ranges of kParticleRange (dynamic schedule), each in lanes
  // (evaluateParticleRange: the same bits as evaluateParticle).
  const int threads = particleThreadCount(exec);
  const std::int64_t ranges = (count + kParticleRange - 1) / kParticleRange;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (ranges > 1)
  for (std::int64_t r = 0; r < ranges; ++r) {
    const std::int64_t b = r * kParticleRange;
    const std::int64_t e = b + kParticleRange < count ? b + kParticleRange : count;
    evaluateParticleRange<Flow>(field, x, y, z, hints, coreMotion, b, e, out, 0);
  }
}

/// The two loops of one velocity function, instantiated in one translation unit (the one
/// compiled with the offload flags), as plain function pointers.
struct ParticleFlowKernels {
  void (*advect)(const FlowField &, double dt, double *x, double *y, double *z, std::size_t n,
                 const ParticleExecution &) = nullptr;
  /// advect with the particles' persistent hints and the core's motion since they were
  /// recorded (may be null: then advect).
  void (*advectHinted)(const FlowField &, double dt, double *x, double *y, double *z,
                       ParticleHint *hints, double coreMotion, std::size_t n,
                       const ParticleExecution &) = nullptr;
  /// The outputs' evaluation, from the persistent hints when given (may be null).
  void (*evaluate)(const FlowField &, const double *x, const double *y, const double *z,
                   std::size_t n, const ParticleFlowOutput &, const ParticleExecution &,
                   const ParticleHint *hints, double coreMotion) = nullptr;
  /// The particle step sized by need (advectParticlesSubstepped; may be null: then advect,
  /// one substep).
  std::int64_t (*advectSubstepped)(const FlowField &, double interval, double maxTurn,
                                   int fixed, double *x, double *y, double *z,
                                   ParticleHint *hints, double coreMotion, std::size_t n,
                                   const ParticleExecution &, const double *coreCarry,
                                   bool swirlFrame) = nullptr;
};

/// The loops of `Flow`, instantiated where this is called.
template <class Flow> ParticleFlowKernels makeParticleFlowKernels() {
  ParticleFlowKernels k;
  k.advect = &advectParticlesRK2<Flow>;
  k.advectHinted = &advectParticlesRK2Hinted<Flow>;
  k.evaluate = &evaluateParticleFlow<Flow>;
  k.advectSubstepped = &advectParticlesSubstepped<Flow>;
  return k;
}

/// The loops of the funnel flow, tf::flowVelocity (FunnelFlow.h), compiled in
/// ParticleKernels.cpp.
ParticleFlowKernels funnelFlowKernels();

} // namespace tf
