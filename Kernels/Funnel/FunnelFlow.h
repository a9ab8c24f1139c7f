// TwisterForge engine: the funnel flow around the (curved) core (theory.md §3.3).
//
// For a point x, with the smooth closest point q̂ on the core, its arc length z and the unit
// tangent t there (CoreCurve.h, theory.md §3.4), the flow of theory.md §3.3:
//
//   r = |x − q̂|,  e_r = (x − q̂)/r ⟂ t,  e_θ = t × e_r   (right-hand rule: Γ > 0 turns
//                                                       counter-clockwise about t)
//   Ψ(r, z) = α (r − f(z))                              (stream function)
//   r_c = κ f(z)                                        (radius of maximum wind)
//   r̃_f = √(r² + δ_f² + (λ r_c)²)                       (regularized radius; λ r_c only for a
//                                                        core law other than "filament")
//   v_r = α f'(z) / r̃_f,   v_z = α / r̃_f                (−(1/r̃)∂Ψ/∂z, (1/r̃)∂Ψ/∂r)
//   v_θ = Γ/(2π) · r q(r)                               ("local")
//   v_θ = sign(Γ) |v_BS(x) + v_image(x)| · (r² + δ²) q(r) ("biot_savart")
//   v   = v_r e_r + v_θ e_θ + v_z t + W  (+ u_turb)   (W the ambient wind, FlowField::wind;
//                                          u_turb the curl-noise turbulence, Turbulence.h),
// with the core law (theory.md §3.3, "Core of maximum wind"), v_θ = Γ/(2π) r q(r) locally:
//   "filament"      r q = 1/√(r² + δ_f²)   (the paper's; in "biot_savart" |v_BS| itself)
//   "rankine"       q = 1/r_c² inside r_c, 1/r² outside      (peak Γ/(2π r_c) at r_c)
//   "burgers_rott"  q = (1 − e^{−r²/r₀²})/r², r₀ = r_c/1.1209064  (peak 0.7153 Γ/(2π r_c))
//   "vatistas"      q = 1/√(r_c⁴ + r⁴)      (n = 2; peak Γ/(2π r_c √2) at r_c)
// q is finite at the axis. In "biot_savart" the magnitude of the core's velocity is scaled by
// the law's ratio to the regularized line vortex Γ r/(2π (r² + δ²)) — the straight-line value
// of the same kernel, Γ/(2π r) for r ≫ δ — so that on a straight core with its image the
// two modes agree (to the core's finite length) and a bent core's pattern still shows.
//
// Along a trajectory dr/dz = v_r / v_z = f'(z) (v_r and v_z share r̃_f, whatever it depends
// on), so the surfaces r = f(z) + c are stream surfaces of a straight core and particles
// released on the profile stay on it, for any law, δ_f, κ, λ and either sign of α (α < 0: a
// downdraft, the air sinks along the core and follows the same surfaces downward).
//
// f is the profile blended at the snapshot's time, tabulated on FlowField's uniform grid and
// evaluated by cubic Hermite interpolation of (f, f') at the nodes; f' is the derivative of
// that interpolant (not an independent interpolation), so the stream surfaces are exact for
// the interpolated f. Outside [zMin, zMax] f continues C¹ with the blended keyframes' own
// extensions (theory.md §3.1: f_e + f'_e h (1 − e^{−u/h}), u the distance past the end; the
// snapshot keeps their terms, FlowField.h), so f and f' are continuous at the table's ends and
// f' is the derivative of f there too; the node slopes at zMin / zMax are the blended spline's.
//
// v_BS is the regularized Biot–Savart velocity of every core segment (theory.md §2.3, closed form
// of BiotSavart.h, the core's δ²) and v_image that of the image filament under the ground plane
// (theory.md §2.3: mirrored vertices, reversed segments, same Γ). The image is evaluated by
// mirroring x instead of the vertices: with the reflection M (q' = M q), the image
// polyline's velocity is
//   v_image(x) = M v_BS(M x),
// because the image is the mirror of the core with reversed orientation (vorticity is a
// pseudovector: ω_image(x) = −M ω(M x), whose velocity field is M v(M x)); the regularized
// kernel is invariant under the isometry, so this is exact, not an approximation.
//
// Evaluation (theory.md §8.2; figures in Documentation/performance.md):
//   * swirlTolerance = 0 (makeFlowField's default): the exact sum over all segments, from the
//     snapshot's SoA arrays in double (soaRangeAdd: one root per vertex, vectorized per-segment
//     arithmetic, fixed summation order), or the plain per-segment loop for a snapshot made by
//     hand without them;
//   * swirlTolerance = η > 0: the segment tree (SegmentTree.h) in float: near segments exact,
//     far chains by their chords, |error of v_BS + v_image| <= 2 η |Γ|/(2π ρ), ρ = r̃ (or,
//     beyond an end, the distance to the end vertex), continuous in x (blended switching).
//     Measured (TestAcceleration): v_θ within 6e-4 of the exact swirl for η = 5e-4 over
//     random points around a rope core and an arch, 64 to 1024 segments. For cores of up to
//     kSwirlTreeMinSegments segments the core's own sum is taken whole (in float) and only
//     the image goes through the tree.
// The closest point's nearest segment always comes from the tree when the snapshot has one
// (the same segment as a scan, CoreCurve.h).
//
// Choices where the paper is silent:
//   * on the axis itself (r = 0) e_r and e_θ are undefined; the radial and azimuthal terms are
//     dropped there and v = v_z t (their average over the directions around the axis);
//   * with δ_f = 0 (the unregularized field, for validation) r̃ is floored at 1e-9 m so that the
//     axis gives large finite values instead of inf / NaN; so is r_c (a profile of radius 0);
//   * Ψ, r and z are returned with the velocity (the particles' StreamFunction, r, z outputs).
#pragma once

#include "Funnel/CoreCurve.h"
#include "Funnel/FlowField.h"
#include "Funnel/FunnelSettings.h"
#include "Funnel/SegmentTree.h"
#include "Funnel/Turbulence.h"

#include <cmath>
#include <vector>

namespace tf {

#pragma omp declare target

/// The extension terms of the tabulated profile beyond one end (FlowField.h), at u >= 0 past
/// it: e = Σ_k slope_k h_k (1 − e^{−u/h_k}) (the change of f) and fp = Σ_k slope_k e^{−u/h_k}.
inline void profileExtension(int terms, const double *slope, const double *length, double u,
                             double &e, double &fp) {
  e = 0.0;
  fp = 0.0;
  for (int k = 0; k < terms; ++k) {
    const double g = std::exp(-u / length[k]);
    e -= slope[k] * length[k] * std::expm1(-u / length[k]);
    fp += slope[k] * g;
  }
}

/// The tabulated profile f(z) and f'(z) of ff: cubic Hermite on the uniform table (the
/// derivative of the same interpolant), continued C¹ beyond [zMin, zMax] by the snapshot's
/// extension terms (FlowField.h, theory.md §3.1), whose f' is again the exact derivative of f.
inline void profileTableAt(const FlowField &ff, double s, double &f, double &fp);
inline void profileAt(const FlowField &ff, double z, double &f, double &fp) {
  const int n = ff.nProfile;
  if (n < 2) {
    f = n == 1 ? ff.profileRadius[0] : 0.0;
    fp = 0.0;
    return;
  }
  const double s = (z - ff.zMin) / ff.dz;
  if (!(s >= 0.0)) { // below the table; a NaN z lands here too and stays NaN
    double e;
    profileExtension(ff.nBottom, ff.bottomSlope, ff.bottomLength, -s * ff.dz, e, fp);
    f = ff.profileRadius[0] - e;
    fp += 0.0 * s;
    return;
  }
  if (s > double(n - 1)) {
    double e;
    profileExtension(ff.nTop, ff.topSlope, ff.topLength, (s - double(n - 1)) * ff.dz, e, fp);
    f = ff.profileRadius[n - 1] + e;
    return;
  }
  profileTableAt(ff, s, f, fp);
}

/// The table part of profileAt: f, f' at the table coordinate s = (z − zMin)/dz, 0 <= s <=
/// nProfile − 1 (nProfile >= 2).
inline void profileTableAt(const FlowField &ff, double s, double &f, double &fp) {
  const int n = ff.nProfile;
  int k = int(s);
  if (k > n - 2)
    k = n - 2;
  const double w = s - double(k);
  const double w2 = w * w, w3 = w2 * w;
  const double r0 = ff.profileRadius[k], r1 = ff.profileRadius[k + 1];
  const double m0 = ff.profileSlope[k] * ff.dz, m1 = ff.profileSlope[k + 1] * ff.dz;
  // Hermite basis h00 = 2w³ − 3w² + 1, h10 = w³ − 2w² + w, h01 = −2w³ + 3w², h11 = w³ − w².
  f = (2.0 * w3 - 3.0 * w2 + 1.0) * r0 + (w3 - 2.0 * w2 + w) * m0 + (-2.0 * w3 + 3.0 * w2) * r1 +
      (w3 - w2) * m1;
  fp = ((6.0 * w2 - 6.0 * w) * r0 + (3.0 * w2 - 4.0 * w + 1.0) * m0 + (-6.0 * w2 + 6.0 * w) * r1 +
        (3.0 * w2 - 2.0 * w) * m1) /
       ff.dz;
}

/// Burgers–Rott: Γ/(2π r)(1 − e^{−x}), x = r²/r₀², peaks where e^x = 1 + 2x, x = 1.2564312,
/// i.e. at r = 1.1209064 r₀, with 1 − e^{−x} = 0.7153: r₀ = r_c / kBurgersRottPeak puts the
/// peak at r_c (Burgers 1948, Rott 1958; theory.md §3.3).
constexpr double kBurgersRottPeak = 1.1209064227785341;

/// q(r) of a core law other than "filament" (theory.md §3.3): v_θ = Γ/(2π) · r · q(r), q finite
/// at the axis (solid-body rotation there). rc > 0.
/// coreLawSolidBody for the laws without a transcendental function ("rankine"; any other
/// model is taken as "vatistas"): selects only, so a loop over points vectorizes.
inline double coreLawAlgebraic(int model, double r, double rc) {
  // Every value computed, then selected (no floating-point operation under a condition: so
  // GCC if-converts the selects under -ftrapping-math, and a loop over points vectorizes).
  const double r2 = r * r, rc2 = rc * rc;
  const double inside = 1.0 / rc2, outside = 1.0 / r2;
  const double rankine = r2 < rc2 ? inside : outside;
  const double vatistas = 1.0 / std::sqrt(rc2 * rc2 + r2 * r2); // n = 2
  return model == kCoreRankine ? rankine : vatistas;
}
inline double coreLawSolidBody(int model, double r, double rc) {
  const double r2 = r * r, rc2 = rc * rc;
  if (model == kCoreRankine)
    return r2 < rc2 ? 1.0 / rc2 : 1.0 / r2;
  if (model == kCoreBurgersRott) {
    const double r02 = rc2 / (kBurgersRottPeak * kBurgersRottPeak);
    const double x = r2 / r02;
    // (1 − e^{−x})/x = 1 − x/2 + x²/6 − …: the series below 1e-8 (error < 2e-17).
    return x > 1e-8 ? -std::expm1(-x) / r2 : (1.0 - 0.5 * x) / r02;
  }
  return 1.0 / std::sqrt(rc2 * rc2 + r2 * r2); // Vatistas, n = 2
}

/// One straight segment A → B (unit tangent t) of the regularized Biot–Savart sum at p, without
/// the factor −Γ/(4π), added to (sx, sy, sz): r0 = p − A, r1 = p − B, c = r0 × t, h² = |c|² + δ²,
/// c/h² [ (r0·t)/√(|r0|²+δ²) − (r1·t)/√(|r1|²+δ²) ]   (theory.md §2.3). No branches (selects
/// only): the loops that call it vectorize. 0 on the segment's line with δ = 0 (c = 0).
inline void segmentBiotSavartAdd(const double p[3], double ax, double ay, double az, double bx,
                                 double by, double bz, double tx, double ty, double tz,
                                 double delta2, double &sx, double &sy, double &sz) {
  const double r0x = p[0] - ax, r0y = p[1] - ay, r0z = p[2] - az;
  const double r1x = p[0] - bx, r1y = p[1] - by, r1z = p[2] - bz;
  const double cx = r0y * tz - r0z * ty, cy = r0z * tx - r0x * tz, cz = r0x * ty - r0y * tx;
  const double h2 = cx * cx + cy * cy + cz * cz + delta2;
  const double br =
      (r0x * tx + r0y * ty + r0z * tz) / std::sqrt(r0x * r0x + r0y * r0y + r0z * r0z + delta2 + 1e-300) -
      (r1x * tx + r1y * ty + r1z * tz) / std::sqrt(r1x * r1x + r1y * r1y + r1z * r1z + delta2 + 1e-300);
  const double k = h2 > 0.0 ? br / h2 : 0.0;
  sx += k * cx;
  sy += k * cy;
  sz += k * cz;
}

/// Σ over the core's segments of the regularized Biot–Savart velocity (theory.md §2.3) at the two
/// points p and pm (x and its mirror image), accumulated into v and vm. A plain loop over the
/// segments with no branches (selects only), so the compiler can vectorize it.
inline void coreBiotSavartPair(const FlowField &ff, const double p[3], const double pm[3],
                               double v[3], double vm[3]) {
  const int segments = ff.nVertices - 1;
  const double delta2 = ff.delta2;
  const double *q = ff.core;
  double vx = 0.0, vy = 0.0, vz = 0.0, wx = 0.0, wy = 0.0, wz = 0.0;
#pragma omp simd reduction(+ : vx, vy, vz, wx, wy, wz)
  for (int j = 0; j < segments; ++j) {
    const double ax = q[3 * j], ay = q[3 * j + 1], az = q[3 * j + 2];
    const double bx = q[3 * j + 3], by = q[3 * j + 4], bz = q[3 * j + 5];
    const double ex = bx - ax, ey = by - ay, ez = bz - az;
    const double l2 = ex * ex + ey * ey + ez * ez;
    const double il = l2 > 0.0 ? 1.0 / std::sqrt(l2) : 0.0; // a zero-length segment adds 0
    const double tx = ex * il, ty = ey * il, tz = ez * il;
    segmentBiotSavartAdd(p, ax, ay, az, bx, by, bz, tx, ty, tz, delta2, vx, vy, vz);
    segmentBiotSavartAdd(pm, ax, ay, az, bx, by, bz, tx, ty, tz, delta2, wx, wy, wz);
  }
  const double scale = -ff.circulation / (4.0 * kPi);
  v[0] = scale * vx;
  v[1] = scale * vy;
  v[2] = scale * vz;
  vm[0] = scale * wx;
  vm[1] = scale * wy;
  vm[2] = scale * wz;
}

/// The kernel sum Σ_j c_j/h_j² [(r0·t)/s0 − (r1·t)/s1] over all segments at p, WITHOUT the
/// factor −Γ/(4π), in double from the snapshot's SoA arrays (coreSoA, segmentTangentSoA) by
/// soaRangeAdd (SegmentTree.h: one root per vertex, a vectorized loop per chunk of segments,
/// fixed summation order).
inline void coreBiotSavartSumSoA(const FlowField &ff, const double p[3], double out[3]) {
  const int nv = ff.nVertices;
  out[0] = out[1] = out[2] = 0.0;
  soaRangeAdd(ff.coreSoA, nv, ff.segmentTangentSoA, nv - 1, 0, nv - 1, p[0], p[1], p[2],
              ff.delta2, 1.0, -1, -1, out);
}

/// The mirror image M x of x in the ground plane of ff, and the height h of x above it.
inline void groundMirror(const FlowField &ff, const double x[3], double xm[3]) {
  const double *n = ff.groundNormal;
  const double h = (x[0] - ff.groundPoint[0]) * n[0] + (x[1] - ff.groundPoint[1]) * n[1] +
                   (x[2] - ff.groundPoint[2]) * n[2];
  for (int k = 0; k < 3; ++k)
    xm[k] = x[k] - 2.0 * h * n[k];
}

/// v + M w (M the reflection in the ground plane: M w = w − 2 (w·n) n), times `scale`.
inline void addMirrored(const FlowField &ff, const double s[3], const double sm[3], double scale,
                        double v[3]) {
  const double *n = ff.groundNormal;
  const double wn = sm[0] * n[0] + sm[1] * n[1] + sm[2] * n[2];
  for (int k = 0; k < 3; ++k)
    v[k] = scale * s[k] + scale * (sm[k] - 2.0 * wn * n[k]);
}

/// The Biot–Savart velocity of the core at x, plus that of its image filament when ff has a
/// ground plane (v_image(x) = M v_BS(M x), see the top of this file). Exact: the sum over all
/// segments (vectorized from the SoA arrays when the snapshot has them).
inline void coreBiotSavartVelocity(const FlowField &ff, const double x[3], double v[3]) {
  const double scale = -ff.circulation / (4.0 * kPi);
  if (ff.coreSoA && ff.segmentTangentSoA && ff.nVertices >= 2) {
    double s[3];
    coreBiotSavartSumSoA(ff, x, s);
    if (!ff.hasGround) {
      for (int k = 0; k < 3; ++k)
        v[k] = scale * s[k];
      return;
    }
    double xm[3], sm[3];
    groundMirror(ff, x, xm);
    coreBiotSavartSumSoA(ff, xm, sm);
    addMirrored(ff, s, sm, scale, v);
    return;
  }
  double xm[3], vm[3];
  groundMirror(ff, x, xm);
  coreBiotSavartPair(ff, x, xm, v, vm);
  if (ff.hasGround) {
    // M w = w − 2 (w·n) n.
    const double *n = ff.groundNormal;
    const double vn = vm[0] * n[0] + vm[1] * n[1] + vm[2] * n[2];
    for (int k = 0; k < 3; ++k)
      v[k] += vm[k] - 2.0 * vn * n[k];
  }
}

/// η of the simulation's particle step (TornadoSimulation::flow()): the "biot_savart" swirl
/// by the segment tree, |error of v_BS + v_image| <= 2 η |Γ|/(2π ρ); v_θ measured within
/// 6e-4 of the exact swirl (TestAcceleration, SegmentTree.SwirlErrorIsWithinTheBoundAndBelow1e3).
/// makeFlowField itself leaves swirlTolerance 0 (the exact sum: Tornado Velocity, tests).
constexpr double kSimulationSwirlTolerance = 5e-4;

/// Nodes of at most this many segments are summed exactly at once rather than descended, and
/// a core of at most kSwirlTreeMinSegments segments is summed exactly (in float) without the
/// tree: at 64 segments a traversal costs more than the whole sum (Documentation/performance.md).
constexpr int kSwirlBucket = 8;
constexpr int kSwirlTreeMinSegments = 96;

/// The tree's view of the snapshot (SegmentTree.h; float records).
inline SegmentTreeView<float> flowTreeView(const FlowField &ff) {
  SegmentTreeView<float> t;
  t.leaves = ff.treeLeaves;
  t.segments = ff.nVertices - 1;
  for (int k = 0; k < 3; ++k)
    t.origin[k] = ff.treeOrigin[k];
  t.nodes = ff.treeNodes;
  t.vertices = ff.treeVertices;
  t.tangents = ff.treeTangents;
  return t;
}

/// The Biot–Savart velocity of the core and its image at x by the segment tree with tolerance
/// η = ff.swirlTolerance > 0 relative to Γ/(2π r̃) (SegmentTree.h): near segments exact, far
/// chains by their chords, |error| <= η |Γ|/(2π r̃) for the core and as much for the image.
/// `rt` is x's regularized distance r̃ to the core (flowVelocity passes √(r̃² + b²), b the
/// distance beyond the core's end along the end line). When `bound` is not null it receives the
/// error bound of this evaluation (Σ of the per-node bounds used, core and image, in m/s).
inline void coreBiotSavartVelocityTree(const FlowField &ff, const double x[3], double rt,
                                       double v[3], double *bound = nullptr) {
  const SegmentTreeView<float> tree = flowTreeView(ff);
  // A small core: the whole sum at once for x (one exact float sum, cheaper than any
  // traversal); its image, usually far, still by the tree.
  const int bucket = tree.segments <= kSwirlTreeMinSegments ? tree.leaves : kSwirlBucket;
  const double eta = ff.swirlTolerance;
  const double openScale = (rt * rt) / (eta * eta);
  const double scale = -ff.circulation / (4.0 * kPi);
  double b = 0.0;
  double s[3];
  treeBiotSavart(tree, x, ff.delta2, openScale, bucket, -1, -1, s, bound ? &b : nullptr);
  if (!ff.hasGround) {
    for (int k = 0; k < 3; ++k)
      v[k] = scale * s[k];
  } else {
    double xm[3], sm[3];
    groundMirror(ff, x, xm);
    treeBiotSavart(tree, xm, ff.delta2, openScale, kSwirlBucket, -1, -1, sm, bound ? &b : nullptr);
    addMirrored(ff, s, sm, scale, v);
  }
  if (bound)
    *bound = std::abs(scale) * b;
}

/// The kernel sum Σ_j c_j/h_j² [(r0·t)/s0 − (r1·t)/s1] (without −Γ_s/(4π)) of the segments of
/// every suction vortex of ff at p (theory.md §2.8; the closed form of BiotSavart.h with δ_s²).
/// A plain loop in a fixed order (no `omp simd` reduction): the same bits in the scalar
/// evaluation, the batched one (FunnelFlowBatch.h) and on the device.
inline void suctionBiotSavartSum(const FlowField &ff, const double p[3], double out[3]) {
  const double delta2 = ff.suctionDelta2;
  const double *q = ff.suctionVertices;
  double vx = 0.0, vy = 0.0, vz = 0.0;
  for (int k = 0; k < ff.nSuction; ++k) {
    for (int j = ff.suctionStart[k]; j + 1 < ff.suctionStart[k + 1]; ++j) {
      const double ax = q[3 * j], ay = q[3 * j + 1], az = q[3 * j + 2];
      const double bx = q[3 * j + 3], by = q[3 * j + 4], bz = q[3 * j + 5];
      const double ex = bx - ax, ey = by - ay, ez = bz - az;
      const double l2 = ex * ex + ey * ey + ez * ez;
      const double il = l2 > 0.0 ? 1.0 / std::sqrt(l2) : 0.0; // a zero-length segment adds 0
      const double tx = ex * il, ty = ey * il, tz = ez * il;
      segmentBiotSavartAdd(p, ax, ay, az, bx, by, bz, tx, ty, tz, delta2, vx, vy, vz);
    }
  }
  out[0] = vx;
  out[1] = vy;
  out[2] = vz;
}

/// The Biot–Savart velocity of the suction vortices and of their images (v_image(x) = M v(M x),
/// as for the core) at x, added to v (theory.md §2.8). Nothing without suction vortices.
inline void addSuctionVelocity(const FlowField &ff, const double x[3], double v[3]) {
  if (ff.nSuction <= 0 || !ff.suctionVertices || !ff.suctionStart)
    return;
  const double scale = -ff.suctionCirculation / (4.0 * kPi);
  double s[3], w[3];
  suctionBiotSavartSum(ff, x, s);
  if (ff.hasGround) {
    double xm[3], sm[3];
    groundMirror(ff, x, xm);
    suctionBiotSavartSum(ff, xm, sm);
    addMirrored(ff, s, sm, scale, w);
  } else {
    for (int k = 0; k < 3; ++k)
      w[k] = scale * s[k];
  }
  for (int k = 0; k < 3; ++k)
    v[k] += w[k];
}

/// The funnel velocity at (x, y, z) (theory.md §3.3, equations at the top of this file), with Ψ, r
/// and the arc length z of the closest point.
inline FlowSample flowVelocityHinted(const FlowField &ff, double px, double py, double pz,
                                     const CoreHint *hintIn, CoreHint *hintOut);
inline FlowSample flowVelocity(const FlowField &ff, double px, double py, double pz) {
  return flowVelocityHinted(ff, px, py, pz, nullptr, nullptr);
}

/// The terms of the flow at a point from its closest core point (flowVelocityHinted, theory.md
/// §3.3), in the order it computes them; the batched evaluation (FunnelFlowBatch.h) runs the
/// same functions over several points.
struct FlowTerms {
  double d[3]; ///< x − q̂ without its component along t (e_r ⟂ t exactly)
  double r;    ///< |d|
  double f, fp; ///< the profile at the closest point's arc length
  double q;    ///< the core law's q(r) (1 for "filament", unused)
  double rt;   ///< r̃ = √(r² + δ_f²), floored at 1e-9
  double vr, vz; ///< α f'/r̃_f, α/r̃_f
};

/// d and r of the terms: x − q̂ without its (round-off) component along t.
inline void flowRadialTerms(const CorePoint &cp, double px, double py, double pz,
                            FlowTerms &ft) {
  const double *t = cp.tangent;
  double d[3] = {px - cp.point[0], py - cp.point[1], pz - cp.point[2]};
  const double along = d[0] * t[0] + d[1] * t[1] + d[2] * t[2];
  for (int k = 0; k < 3; ++k)
    d[k] -= along * t[k];
  ft.d[0] = d[0];
  ft.d[1] = d[1];
  ft.d[2] = d[2];
  ft.r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

/// q, r̃, v_r and v_z of the terms from r, f and f'. Algebraic: the law by coreLawAlgebraic
/// (the same numbers for every law but "burgers_rott", which it must not be given).
template <bool Algebraic>
inline void flowLawValues(const FlowField &ff, double r, double f, double fp, double &q,
                          double &rtOut, double &vr, double &vz) {
  // Selects only (both sides computed, one kept: the same numbers as branches; no
  // floating-point operation under a condition), so that a loop over points vectorizes
  // (FunnelFlowBatch.h).
  // The core of maximum wind: r_c = κ f(z); the law's q(r) (1 for "filament", unused).
  const int model = ff.coreModel;
  const bool filament = model == kCoreFilament;
  double rc = ff.maxWindRadius * f;
  rc = rc >= 1e-9 ? rc : 1e-9; // (NaN too)
  const double law = Algebraic ? coreLawAlgebraic(model, r, rc) : coreLawSolidBody(model, r, rc);
  q = filament ? 1.0 : law;
  const double lcLaw = ff.updraftCoreFactor * rc;
  const double lc = filament ? 0.0 : lcLaw;
  // r̃ = √(r² + δ_f²): the filament law's swirl and the tree's length scale; r̃_f: v_r and v_z.
  double rt = std::sqrt(r * r + ff.deltaF2);
  rt = rt >= 1e-9 ? rt : 1e-9; // δ_f = 0 on the axis: finite, not inf
  const double rtfLaw = std::sqrt(r * r + ff.deltaF2 + lc * lc);
  double rtf = filament ? rt : rtfLaw;
  rtf = rtf >= 1e-9 ? rtf : 1e-9;
  rtOut = rt;
  vr = ff.alpha * fp / rtf;
  vz = ff.alpha / rtf;
}
template <bool Algebraic>
inline void flowLawTerms(const FlowField &ff, FlowTerms &ft) {
  flowLawValues<Algebraic>(ff, ft.r, ft.f, ft.fp, ft.q, ft.rt, ft.vr, ft.vz);
}

/// v_θ of the "local" swirl.
inline double flowLocalSwirlValue(const FlowField &ff, double r, double q, double rt) {
  const double line = ff.circulation / (2.0 * kPi * rt);
  const double law = ff.circulation / (2.0 * kPi) * r * q;
  return ff.coreModel == kCoreFilament ? line : law;
}
inline double flowLocalSwirl(const FlowField &ff, const FlowTerms &ft) {
  return flowLocalSwirlValue(ff, ft.r, ft.q, ft.rt);
}

/// v_θ of the "biot_savart" swirl at x, whose closest point has arc length cpz.
inline double flowBiotSavartSwirl(const FlowField &ff, double px, double py, double pz,
                                  double cpz, const FlowTerms &ft) {
  const double r = ft.r, rt = ft.rt;
  const double x[3] = {px, py, pz};
  double vb[3];
  if (ff.swirlTolerance > 0.0 && ff.treeNodes && ff.treeVertices && ff.treeTangents &&
      ff.treeLeaves >= ff.nVertices - 1) {
    // The tolerance's length scale: the distance to the core itself, i.e. r̃ inside the
    // arc-length range and the distance to the end vertex beyond it (beyond the ends the
    // swirl falls off faster than Γ/(2π r̃) with r̃ measured to the end lines).
    const double length = ff.arcLength[ff.nVertices - 1];
    const double beyond = cpz < 0.0 ? -cpz : (cpz > length ? cpz - length : 0.0);
    coreBiotSavartVelocityTree(ff, x, std::sqrt(rt * rt + beyond * beyond), vb);
  } else {
    coreBiotSavartVelocity(ff, x, vb);
  }
  double mag = std::sqrt(vb[0] * vb[0] + vb[1] * vb[1] + vb[2] * vb[2]);
  if (ff.coreModel != kCoreFilament) // the law's ratio to the regularized line vortex
    mag *= (r * r + ff.delta2) * ft.q;
  return ff.circulation < 0.0 ? -mag : mag;
}

/// The velocity from the terms (d, r, v_r, v_z), the swirl v_θ and the closest point's tangent
/// t: v = v_r e_r + v_θ e_θ + v_z t + W (on the axis, r = 0: v_z t + W). Selects only.
inline void flowVelocityValues(const FlowField &ff, double t0, double t1, double t2, double d0,
                               double d1, double d2, double r, double vr, double vt, double vz,
                               double &o0, double &o1, double &o2) {
  const bool off = r > 0.0;
  const double er0 = d0 / r, er1 = d1 / r, er2 = d2 / r;
  const double et0 = t1 * er2 - t2 * er1, et1 = t2 * er0 - t0 * er2, et2 = t0 * er1 - t1 * er0;
  const double a0 = vr * er0 + vt * et0 + vz * t0, b0 = vz * t0;
  const double a1 = vr * er1 + vt * et1 + vz * t1, b1 = vz * t1;
  const double a2 = vr * er2 + vt * et2 + vz * t2, b2 = vz * t2;
  const double v0 = off ? a0 : b0, v1 = off ? a1 : b1, v2 = off ? a2 : b2;
  // The ambient wind carries the whole tornado (theory.md §3.3).
  o0 = v0 + ff.wind[0];
  o1 = v1 + ff.wind[1];
  o2 = v2 + ff.wind[2];
}

/// The swirl's frame of a sample (FlowSample): the tangent t, the offset d from the closest
/// point, and v_θ / r (0 at r = 0).
inline void flowSwirlFrame(double t0, double t1, double t2, double d0, double d1, double d2,
                           double r, double vt, FlowSample &out) {
  out.tangent[0] = t0;
  out.tangent[1] = t1;
  out.tangent[2] = t2;
  out.offset[0] = d0;
  out.offset[1] = d1;
  out.offset[2] = d2;
  out.swirlRate = r > 0.0 ? vt / r : 0.0;
}

/// The sample from the terms, the swirl v_θ, the closest point's tangent t and arc length z.
inline void flowAssemble(const FlowField &ff, const double t[3], double cpz,
                         const FlowTerms &ft, double vt, FlowSample &out) {
  out.psi = ff.alpha * (ft.r - ft.f);
  out.r = ft.r;
  out.z = cpz;
  flowSwirlFrame(t[0], t[1], t[2], ft.d[0], ft.d[1], ft.d[2], ft.r, vt, out);
  flowVelocityValues(ff, t[0], t[1], t[2], ft.d[0], ft.d[1], ft.d[2], ft.r, ft.vr, vt, ft.vz,
                     out.velocity[0], out.velocity[1], out.velocity[2]);
}

/// The same with a warm start for the closest point's nearest-segment search (CoreHint,
/// CoreCurve.h): bit for bit flowVelocity's result; hintOut (may be null) receives the hint of
/// this point, hintIn (may be null) is the hint of a nearby point (the RK2 step's first stage).
inline FlowSample flowVelocityAtPoint(const FlowField &ff, const CorePoint &cp, double px,
                                      double py, double pz);
inline FlowSample flowVelocityHinted(const FlowField &ff, double px, double py, double pz,
                                     const CoreHint *hintIn, CoreHint *hintOut) {
  return flowVelocityAtPoint(ff, coreClosestPointHinted(ff, px, py, pz, hintIn, hintOut), px, py,
                             pz);
}

/// The flow at (px, py, pz) from a point cp of the core near its closest point (theory.md §3.3):
/// flowVelocityHinted's evaluation once it has its closest point.
inline FlowSample flowVelocityAtPoint(const FlowField &ff, const CorePoint &cp, double px,
                                      double py, double pz) {
  FlowTerms ft;
  flowRadialTerms(cp, px, py, pz, ft);
  profileAt(ff, cp.z, ft.f, ft.fp);
  flowLawTerms<false>(ff, ft);
  const double vt = ff.swirl == kSwirlLocal ? flowLocalSwirl(ff, ft)
                                            : flowBiotSavartSwirl(ff, px, py, pz, cp.z, ft);
  FlowSample out;
  flowAssemble(ff, cp.tangent, cp.z, ft, vt, out);
  flowAddTurbulence(ff, px, py, pz, out.velocity);
  if (ff.nSuction > 0) { // the suction vortices' own velocity (theory.md §2.8)
    const double x[3] = {px, py, pz};
    addSuctionVelocity(ff, x, out.velocity);
  }
  return out;
}

/// A particle step's first-stage sample from the span of its last midpoint (theory.md §4.4,
/// "The first stage from the last midpoint's span"): the core point of span j one Newton step
/// from x's foot on segment j's chord (coreSpanNewtonPoint), instead of the closest point's
/// search. False (out untouched) when that point is not for this span: j not a span of the core,
/// the step leaving [−¼, 1¼], or leaving the core's base or top (its end lines).
inline bool flowSpanPoint(const FlowField &ff, int j, double px, double py, double pz,
                          CorePoint &cp);
inline bool flowVelocityFromSpan(const FlowField &ff, int j, double px, double py, double pz,
                                 FlowSample &out) {
  CorePoint cp;
  if (!flowSpanPoint(ff, j, px, py, pz, cp))
    return false;
  out = flowVelocityAtPoint(ff, cp, px, py, pz);
  return true;
}

/// flowVelocityFromSpan's core point (the batched lanes take it too, FunnelFlowBatch.h):
/// false when it does not take span j.
inline bool flowSpanPoint(const FlowField &ff, int j, double px, double py, double pz,
                          CorePoint &cp) {
  if (ff.nVertices < 3 || ff.nProfile < 2 || j < 0 || j > ff.nVertices - 2)
    return false;
  const double x[3] = {px, py, pz};
  double u;
  if (!coreSpanNewtonPoint(ff, j, x, u))
    return false;
  coreClosestPointAt(ff, j, u, cp);
  return true;
}

/// A particle step's midpoint from the particle's span j (theory.md §4.4, "The midpoint from
/// the span"): the core point C_j(u) one Newton step from x's foot on segment j's chord
/// (coreSpanNewtonPoint) when the step stays in the span (u ∈ [0, 1]) and that point is nearer
/// to x than the snapshot's span-walk radius (FlowField::spanWalkRadius, less the distances'
/// round-off margin): no other part of the core then holds a point as near
/// (ParticleKernels.h coreSpanWalkRadius). False otherwise (cp, out untouched): the closest
/// point's search. A function of the snapshot, x and j only.
/// `out` (may be null): x's hint, span j with `in`'s bound less the distance moved when `in`
/// (may be null) is a hint of span j, else none (the persistent bound of the next search).
inline bool flowSpanMidpointPoint(const FlowField &ff, int j, double px, double py, double pz,
                                  const CoreHint *in, CoreHint *out, CorePoint &cp) {
  if (!(ff.spanWalkRadius > 0.0) || ff.nVertices < 3 || ff.nProfile < 2 || j < 0 ||
      j > ff.nVertices - 2)
    return false;
  const double x[3] = {px, py, pz};
  double u;
  if (!coreSpanNewtonPoint(ff, j, x, u) || !(u >= 0.0 && u <= 1.0))
    return false;
  CorePoint c;
  coreClosestPointAt(ff, j, u, c);
  const double dx = px - c.point[0], dy = py - c.point[1], dz = pz - c.point[2];
  const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (!(d < ff.spanWalkRadius - coreHintMargin(x, d)))
    return false;
  cp = c;
  if (out) {
    double far = 0.0;
    if (in && in->segment == j) {
      const double delta = coreHintMoved(*in, x, ff.nVertices - 1); // < 0: no usable bound
      far = delta >= 0.0 ? in->far - delta : 0.0;
    }
    out->segment = j;
    out->far = far > 0.0 ? far : 0.0;
    out->point[0] = px;
    out->point[1] = py;
    out->point[2] = pz;
  }
  return true;
}

/// flowSpanMidpointPoint's sample: the flow at that core point (flowVelocityAtPoint).
inline bool flowVelocityMidpointFromSpan(const FlowField &ff, int j, double px, double py,
                                         double pz, const CoreHint *in, CoreHint *out,
                                         FlowSample &sample) {
  CorePoint cp;
  if (!flowSpanMidpointPoint(ff, j, px, py, pz, in, out, cp))
    return false;
  sample = flowVelocityAtPoint(ff, cp, px, py, pz);
  return true;
}

/// The funnel flow's scalar samples in the form the particle kernels take a flow
/// (ParticleKernels.h: rk2Sample, rk2SampleFromSpan, rk2MidpointFromSpan): the device's
/// kernels, the host lanes' point-by-point functions, and the tests' reference.
struct FunnelFlowSampler {
  static FlowSample sample(const FlowField &field, double x, double y, double z) {
    return flowVelocity(field, x, y, z);
  }
  static FlowSample sampleHinted(const FlowField &field, double x, double y, double z,
                                 const CoreHint *in, CoreHint *out) {
    return flowVelocityHinted(field, x, y, z, in, out);
  }
  static bool sampleFromSpan(const FlowField &field, int j, double x, double y, double z,
                             FlowSample &out) {
    return flowVelocityFromSpan(field, j, x, y, z, out);
  }
  static bool sampleMidpointFromSpan(const FlowField &field, int j, double x, double y,
                                     double z, const CoreHint *in, CoreHint *out,
                                     FlowSample &sample) {
    return flowVelocityMidpointFromSpan(field, j, x, y, z, in, out, sample);
  }
};

#pragma omp end declare target

// ---- Host side ------------------------------------------------------------------------------

struct FilamentParams;

class ProfileKeyframes;

/// Owns the arrays a FlowField snapshot points into. Keep it alive (and unmodified) while the
/// snapshot is in use; rebuilding into the same storage reuses its capacity, so a steady core
/// size and table size allocate nothing per step.
class FlowFieldStorage {
public:
  CoreCurveStorage curve;             ///< core xyz, arc length, curve tangent
  std::vector<double> profileRadius;  ///< f at the table nodes
  std::vector<double> profileSlope;   ///< f' at the table nodes
  std::vector<double> suctionVertices; ///< the suction vortices' vertices (FlowField.h)
  std::vector<int> suctionStart;       ///< their offsets
};

/// The snapshot of the funnel flow at `time` (theory.md §3): the core from `core` (open, >= 2
/// vertices; CoreCurveStorage::fill), Γ and δ² from `params` (δ_f² = δ² by default: set
/// ff.deltaF2 afterwards to change it), α and the swirl mode from `funnel`, the ground plane
/// (normal normalized) from `params`, and the profile f_t of `profile` tabulated on
/// `tableSize` >= 2 uniform nodes from profile.zMin() to profile.zMax() with f and f' (the
/// blended spline's analytic slope) at each node, with its C¹ extension terms beyond the ends
/// (ProfileKeyframes::extension), and the ambient wind params.windAt(time) (added to the
/// velocity). Throws tf::Error on a bad core or table size.
FlowField makeFlowField(FlowFieldStorage &storage, const Filament &core,
                        const FilamentParams &params, const FunnelSettings &funnel,
                        const ProfileKeyframes &profile, double time, int tableSize = 1024);

/// Adds the suction vortices (theory.md §2.8) to a snapshot: the filaments `suction` (open, each
/// of >= 2 vertices), of circulation `circulation` and Biot–Savart regularization δ² = `delta2`,
/// copied into `storage`. An empty list leaves ff as it is (no suction vortices).
void attachSuctionVortices(FlowField &ff, FlowFieldStorage &storage,
                           const std::vector<Filament> &suction, double circulation,
                           double delta2);

} // namespace tf
