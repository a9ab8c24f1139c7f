// TwisterForge engine: the funnel flow of several points at once, on host threads
// (theory.md §8.2, "Particles in SIMD lanes"; figures in Documentation/performance.md).
//
// flowVelocityBatch(ff, m, x, y, z, in, out, samples) is flowVelocityHinted (FunnelFlow.h) of
// m <= kFlowBatch points, the same bits for every point whatever the other points of the batch
// are: the work is split into the stages of the scalar evaluation, and the stages that are
// straight-line arithmetic run over the batch in `omp simd` loops whose lanes are independent
// (no sum or other operation across lanes; a lane's arithmetic is the scalar code's, the same
// IEEE operations in the same order, -ffp-contract=off):
//
//   1. the nearest segment (hint window, tree search): per point, scalar (branch and bound);
//   2. the safeguarded Newton iteration on the nearest span (coreSpanClosest) of every point:
//      in lanes of four, each lane with its own bracket and its own stop: a lane that has
//      stopped is frozen (its values are selected, not updated) while the others go on, so its
//      result is the one the scalar loop would have stopped at; the iterations go on while any
//      lane of the four is active, at most the scalar loop's 40;
//   3. the neighbour spans that the skip test cannot rule out (coreSpanCannotWin): collected
//      from all points and searched by the same masked Newton in lanes; the end lines and the
//      winner per point;
//   4. the point, tangent and arc length of the winner (coreClosestPointAt), per point;
//   5. r, the profile table (Hermite), the core law, v_r, v_z, the "local" swirl and the
//      assembly of v: in lanes (a point outside the profile table, and the "burgers_rott" law,
//      whose e^x is a library call, per point with the scalar functions); the "biot_savart"
//      swirl per point (its sum is itself vectorized over the segments, SegmentTree.h);
//   6. the turbulence (Turbulence.h), when the snapshot has it: per point, scalar.
//   7. the suction vortices' velocity (theory.md §2.8), per point by the scalar function.
// A point given a span (a particle step's first sample, theory.md §4.4) takes its core point
// from that span (flowSpanPoint) instead of steps 1–4 when flowVelocityFromSpan would,
// and joins the others from step 5 on: flowVelocityFromSpan's bits.
//
// Host only (not in `omp declare target`): the device keeps the scalar kernels.
#pragma once

#include "Funnel/CoreCurve.h"
#include "Funnel/FlowField.h"
#include "Funnel/FunnelFlow.h"

#include <cmath>

namespace tf {

/// The largest batch of flowVelocityBatch (the lanes of its loops).
constexpr int kFlowBatch = 8;

/// The lanes of one Newton iteration loop (coreSpanClosestLanes): a vector of four doubles
/// (AVX2; two vectors of SSE2). The loop iterates while any of its lanes is active.
constexpr int kNewtonLanes = 4;

#if defined(__GNUC__) && !defined(__clang__)
#define TWISTERFORGE_VECTOR_LANES 1
/// Four doubles and four 64-bit masks (GCC vector extensions: one AVX2 register, two SSE2).
typedef double LaneD __attribute__((vector_size(32)));
typedef long long LaneM __attribute__((vector_size(32)));
inline bool anyLane(LaneM m) { return (m[0] | m[1] | m[2] | m[3]) != 0; }
#endif

/// coreSpanClosest (CoreCurve.h) of kNewtonLanes (span, point, start) triples, m <= kNewtonLanes
/// of them real: u[l] and dist2[l] are coreSpanClosest(ff, span[l], x_l, u0[l], dist2[l]), the
/// same bits: each lane runs the scalar loop's operations on its own values, a lane that has
/// stopped is frozen (selects) while the others go on. Lanes from m on repeat lane 0 and are
/// not written. Without GCC's vector extensions: coreSpanClosest lane by lane.
inline void coreSpanClosestLanes(const FlowField &ff, int m, const int *span, const double *px,
                                 const double *py, const double *pz, const double *u0,
                                 double *uOut, double *dist2Out) {
#ifdef TWISTERFORGE_VECTOR_LANES
  constexpr int W = kNewtonLanes;
  static_assert(W == 4, "LaneD holds four lanes");
  // The span's power-basis coefficients and the point, lane by lane.
  LaneD c0[3], c1[3], c2[3], c3[3], x[3], start;
  for (int l = 0; l < W; ++l) {
    const int s = l < m ? l : 0;
    double a0[3], a1[3], a2[3], a3[3];
    coreSpanCoefficients(ff, span[s], a0, a1, a2, a3);
    for (int k = 0; k < 3; ++k) {
      c0[k][l] = a0[k];
      c1[k][l] = a1[k];
      c2[k][l] = a2[k];
      c3[k][l] = a3[k];
    }
    x[0][l] = px[s];
    x[1][l] = py[s];
    x[2][l] = pz[s];
    start[l] = u0[s];
  }
  const LaneD zero = {0.0, 0.0, 0.0, 0.0}, one = {1.0, 1.0, 1.0, 1.0},
              half = {0.5, 0.5, 0.5, 0.5}, minusOne = {-1.0, -1.0, -1.0, -1.0};
  // g(u) = (C(u) − x)·C'(u) at the ends (coreSpanClosest).
  LaneD g0 = zero, g1 = zero;
  for (int k = 0; k < 3; ++k) {
    const LaneD p1 = c0[k] + c1[k] + c2[k] + c3[k];
    const LaneD d1e = c1[k] + 2.0 * c2[k] + 3.0 * c3[k];
    g0 += (c0[k] - x[k]) * c1[k];
    g1 += (p1 - x[k]) * d1e;
  }
  const LaneD inner = (start > 0.0 && start < 1.0) ? start : half;
  LaneD u = g0 >= 0.0 ? zero : (g1 <= 0.0 ? one : inner);
  LaneD lo = zero, hi = one;
  LaneM active = !(g0 >= 0.0) && !(g1 <= 0.0);
  for (int it = 0; it < 40 && anyLane(active); ++it) {
    LaneD g = zero, gp = zero;
    for (int k = 0; k < 3; ++k) {
      const LaneD ck = c0[k] + u * (c1[k] + u * (c2[k] + u * c3[k])) - x[k];
      const LaneD dk = c1[k] + u * (2.0 * c2[k] + 3.0 * u * c3[k]);
      const LaneD sk = 2.0 * c2[k] + 6.0 * u * c3[k];
      g += ck * dk;            // (C − x)·C'
      gp += dk * dk + ck * sk; // |C'|² + (C − x)·C''
    }
    // The scalar loop: stop at g = 0; else shrink the bracket, a Newton step (bisection when
    // it leaves the bracket or g' <= 0), and stop after a short Newton step.
    const LaneM move = active && !(g == 0.0);
    const LaneM below = g < 0.0;
    const LaneD lo2 = below ? u : lo;
    const LaneD hi2 = below ? hi : u;
    LaneD next = gp > 0.0 ? u - g / gp : minusOne;
    const LaneD mid = 0.5 * (lo2 + hi2);
    next = (next > lo2 && next < hi2) ? next : mid;
    const LaneD step = next - u;
    const LaneM stop = (step < 1e-7 && step > -1e-7 && next != mid) ||
                       (step < 1e-14 && step > -1e-14) || (hi2 - lo2 < 1e-15);
    lo = move ? lo2 : lo;
    hi = move ? hi2 : hi;
    u = move ? next : u;
    active = move && !stop;
  }
  LaneD d2 = zero;
  for (int k = 0; k < 3; ++k) {
    const LaneD dk = c0[k] + u * (c1[k] + u * (c2[k] + u * c3[k])) - x[k];
    d2 += dk * dk;
  }
  for (int l = 0; l < m; ++l) {
    uOut[l] = u[l];
    dist2Out[l] = d2[l];
  }
#else
  for (int l = 0; l < m; ++l) {
    const double x[3] = {px[l], py[l], pz[l]};
    uOut[l] = coreSpanClosest(ff, span[l], x, u0[l], dist2Out[l]);
  }
#endif
}

/// coreSpanClosestLanes of any number m of triples, kNewtonLanes at a time.
inline void coreSpanClosestBatch(const FlowField &ff, int m, const int *span, const double *px,
                                 const double *py, const double *pz, const double *u0,
                                 double *uOut, double *dist2Out) {
  for (int b = 0; b < m; b += kNewtonLanes)
    coreSpanClosestLanes(ff, m - b < kNewtonLanes ? m - b : kNewtonLanes, span + b, px + b,
                         py + b, pz + b, u0 + b, uOut + b, dist2Out + b);
}

/// coreClosestPointHinted (CoreCurve.h) of m <= kFlowBatch points: cp[l] and the hint out[l]
/// (may be null) as coreClosestPointHinted(ff, x_l, in[l], out[l]) gives them, the same bits.
inline void coreClosestPointBatchSearched(const FlowField &ff, int m, const double *px,
                                          const double *py, const double *pz,
                                          const CoreHint *const *in, CoreHint *const *out,
                                          CorePoint *cp) {
  const int n = ff.nVertices;
  if (n < 2) {
    for (int l = 0; l < m; ++l)
      cp[l] = coreClosestPointHinted(ff, px[l], py[l], pz[l], in[l], out[l]);
    return;
  }
  const int segments = n - 1;
  constexpr int W = kFlowBatch;
  // 1. The nearest segment of every point.
  int best[W] = {};
  double bestS[W] = {};
  CoreWindow window[W];
  for (int l = 0; l < m; ++l) {
    const double x[3] = {px[l], py[l], pz[l]};
    double bestD2 = 1e300;
    bestS[l] = 0.0;
    best[l] = coreNearestSegmentHinted(ff, x, bestD2, bestS[l], in[l], out[l], &window[l]);
  }
  // 2. The nearest span of every point, in lanes.
  double candD2[3][W], candU[3][W];
  bool searched[3][W];
  coreSpanClosestBatch(ff, m, best, px, py, pz, bestS, candU[1], candD2[1]);
  // 3. The neighbours: end lines here, the spans the skip test keeps in lanes below.
  int qSpan[2 * W], qLane[2 * W], qSide[2 * W];
  double qx[2 * W], qy[2 * W], qz[2 * W], qS[2 * W];
  int queued = 0;
  for (int l = 0; l < m; ++l) {
    const double x[3] = {px[l], py[l], pz[l]};
    searched[1][l] = true;
    const double skip2 = coreSpanSkipThreshold2(ff, x, std::sqrt(candD2[1][l]));
    for (int i = 0; i < 3; i += 2) {
      const int c = best[l] - 1 + i;
      searched[i][l] = true;
      if (c < 0 || c >= segments) {
        candU[i][l] = coreEndLineClosest(ff, c, x, candD2[i][l]);
        continue;
      }
      double s, chord2;
      if (!window[l].find(c, chord2, s))
        chord2 = corePolylineDistance2(ff, c, x, s);
      if (chord2 > skip2) { // coreSpanCannotWin
        searched[i][l] = false;
        continue;
      }
      qSpan[queued] = c;
      qLane[queued] = l;
      qSide[queued] = i;
      qx[queued] = x[0];
      qy[queued] = x[1];
      qz[queued] = x[2];
      qS[queued] = s;
      ++queued;
    }
  }
  double qU[2 * W], qD2[2 * W];
  coreSpanClosestBatch(ff, queued, qSpan, qx, qy, qz, qS, qU, qD2);
  for (int e = 0; e < queued; ++e) {
    candU[qSide[e]][qLane[e]] = qU[e];
    candD2[qSide[e]][qLane[e]] = qD2[e];
  }
  // The first of the smallest, in the order best−1, best, best+1; 4. its point.
  for (int l = 0; l < m; ++l) {
    double winD2 = 1e300, winU = 0.0;
    int winSpan = best[l];
    for (int i = 0; i < 3; ++i) {
      if (searched[i][l] && candD2[i][l] < winD2) {
        winD2 = candD2[i][l];
        winU = candU[i][l];
        winSpan = best[l] - 1 + i;
      }
    }
    coreClosestPointAt(ff, winSpan, winU, cp[l]);
  }
}

/// coreClosestPointBatchSearched, with points whose core point comes from a span instead
/// (a particle step's first sample, theory.md §4.4; flowVelocityFromSpan): `span` (may be
/// null) gives point l's span, or −1; when flowVelocityFromSpan takes it (flowSpanPoint),
/// cp[l] is that point, out[l] is not written and
/// fromSpan[l] is true; the other points are searched. A code <= −2 (midpointSpanCode) is a
/// step's midpoint from span −2 − code: flowSpanMidpointPoint's point and hint out[l] when
/// it takes it (fromSpan[l] true), else the search.
inline void coreClosestPointBatch(const FlowField &ff, int m, const double *px,
                                  const double *py, const double *pz,
                                  const CoreHint *const *in, CoreHint *const *out,
                                  CorePoint *cp, const int *span = nullptr,
                                  bool *fromSpan = nullptr) {
  if (!span) {
    coreClosestPointBatchSearched(ff, m, px, py, pz, in, out, cp);
    return;
  }
  constexpr int W = kFlowBatch;
  double sx[W], sy[W], sz[W];
  const CoreHint *sin[W];
  CoreHint *sout[W];
  CorePoint scp[W];
  int searched[W];
  int k = 0;
  for (int l = 0; l < m; ++l) {
    fromSpan[l] = span[l] <= -2 ? flowSpanMidpointPoint(ff, -2 - span[l], px[l], py[l], pz[l],
                                                        in[l], out[l], cp[l])
                                : flowSpanPoint(ff, span[l], px[l], py[l], pz[l], cp[l]);
    if (fromSpan[l])
      continue;
    sx[k] = px[l];
    sy[k] = py[l];
    sz[k] = pz[l];
    sin[k] = in[l];
    sout[k] = out[l];
    searched[k++] = l;
  }
  if (k == 0)
    return;
  coreClosestPointBatchSearched(ff, k, sx, sy, sz, sin, sout, scp);
  for (int e = 0; e < k; ++e)
    cp[searched[e]] = scp[e];
}

/// flowBiotSavartSwirl out of line, compiled for the baseline instruction set: for a snapshot
/// without the SoA arrays (made by hand) the swirl is coreBiotSavartPair's `omp simd`
/// reduction, whose summation order follows the vector width, so it must not be inlined into
/// a copy of the lanes compiled for wider vectors (ParticleKernels.cpp: the AVX2 copy): called
/// here it adds in the scalar path's order. (The SoA and tree sums fix their order in the code:
/// those are inlined.)
__attribute__((noinline)) inline double flowBiotSavartSwirlBaseline(const FlowField &ff, double px,
                                                                    double py, double pz,
                                                                    double cpz,
                                                                    const FlowTerms &ft) {
  return flowBiotSavartSwirl(ff, px, py, pz, cpz, ft);
}

/// flowVelocityHinted (FunnelFlow.h) of m <= kFlowBatch points (x_l = px[l], py[l], pz[l]; the
/// hints in[l], out[l] may be null): samples[l] is flowVelocityHinted(ff, x_l, in[l], out[l]),
/// the same bits, whatever the other points (see the top of this file).
/// `span` (may be null): a span per point, or −1; a point with a span is
/// flowVelocityFromSpan's sample when that takes it (fromSpan[l] true, out[l] not written),
/// the same bits, else flowVelocityHinted's.
inline void flowVelocityBatch(const FlowField &ff, int m, const double *px, const double *py,
                              const double *pz, const CoreHint *const *in,
                              CoreHint *const *out, FlowSample *samples,
                              const int *span = nullptr, bool *fromSpan = nullptr) {
  if (ff.nVertices < 2 || ff.nProfile < 2) { // a degenerate core or profile: point by point
    for (int l = 0; l < m; ++l) {
      const bool spanned =
          span && (span[l] <= -2 ? flowVelocityMidpointFromSpan(ff, -2 - span[l], px[l], py[l],
                                                                pz[l], in[l], out[l], samples[l])
                                 : flowVelocityFromSpan(ff, span[l], px[l], py[l], pz[l],
                                                        samples[l]));
      if (fromSpan)
        fromSpan[l] = spanned;
      if (!spanned)
        samples[l] = flowVelocityHinted(ff, px[l], py[l], pz[l], in[l], out[l]);
    }
    return;
  }
  constexpr int W = kFlowBatch;
  CorePoint cp[W];
  coreClosestPointBatch(ff, m, px, py, pz, in, out, cp, span, fromSpan);
  // Structure of arrays for the lanes; lanes from m on repeat lane 0.
  double tx[W], ty[W], tz[W], qx[W], qy[W], qz[W], cz[W], x[W], y[W], z[W];
  for (int l = 0; l < W; ++l) {
    const int s = l < m ? l : 0;
    tx[l] = cp[s].tangent[0];
    ty[l] = cp[s].tangent[1];
    tz[l] = cp[s].tangent[2];
    qx[l] = cp[s].point[0];
    qy[l] = cp[s].point[1];
    qz[l] = cp[s].point[2];
    cz[l] = cp[s].z;
    x[l] = px[s];
    y[l] = py[s];
    z[l] = pz[s];
  }
  // The terms (FlowTerms) by field, lane by lane.
  double d0[W], d1[W], d2[W], r[W], f[W], fp[W], q[W], rt[W], vr[W], vz[W], vt[W];
  const double last = double(ff.nProfile - 1); // nProfile >= 2: the table holds [0, last]
  int outside[W];
  int anyOutside = 0;
#pragma omp simd reduction(| : anyOutside)
  for (int l = 0; l < W; ++l) {
    CorePoint c;
    c.tangent[0] = tx[l];
    c.tangent[1] = ty[l];
    c.tangent[2] = tz[l];
    c.point[0] = qx[l];
    c.point[1] = qy[l];
    c.point[2] = qz[l];
    FlowTerms t;
    flowRadialTerms(c, x[l], y[l], z[l], t);
    // profileAt inside the table; a point beyond it (or a NaN) is redone below.
    const double s = (cz[l] - ff.zMin) / ff.dz;
    const bool inTable = s >= 0.0 && !(s > last);
    profileTableAt(ff, inTable ? s : 0.0, t.f, t.fp);
    d0[l] = t.d[0];
    d1[l] = t.d[1];
    d2[l] = t.d[2];
    r[l] = t.r;
    f[l] = t.f;
    fp[l] = t.fp;
    outside[l] = inTable ? 0 : 1;
    anyOutside |= outside[l];
  }
  if (anyOutside)
    for (int l = 0; l < m; ++l)
      if (outside[l])
        profileAt(ff, cz[l], f[l], fp[l]);
  const bool local = ff.swirl == kSwirlLocal;
  if (ff.coreModel == kCoreBurgersRott) {
    for (int l = 0; l < W; ++l) {
      flowLawValues<false>(ff, r[l], f[l], fp[l], q[l], rt[l], vr[l], vz[l]);
      const double v = flowLocalSwirlValue(ff, r[l], q[l], rt[l]);
      vt[l] = local ? v : 0.0;
    }
  } else {
#pragma omp simd
    for (int l = 0; l < W; ++l) {
      double ql, rtl, vrl, vzl; // stored once each below: no conditional store
      flowLawValues<true>(ff, r[l], f[l], fp[l], ql, rtl, vrl, vzl);
      const double v = flowLocalSwirlValue(ff, r[l], ql, rtl);
      q[l] = ql;
      rt[l] = rtl;
      vr[l] = vrl;
      vz[l] = vzl;
      vt[l] = local ? v : 0.0;
    }
  }
  if (!local) {
    // The order-fixed sums (SoA exact, tree) inline; the plain per-segment loop out of line.
    const bool tree = ff.swirlTolerance > 0.0 && ff.treeNodes && ff.treeVertices &&
                      ff.treeTangents && ff.treeLeaves >= ff.nVertices - 1;
    const bool soa = ff.coreSoA && ff.segmentTangentSoA && ff.nVertices >= 2;
    for (int l = 0; l < m; ++l) {
      FlowTerms t;
      t.r = r[l];
      t.q = q[l];
      t.rt = rt[l];
      vt[l] = tree || soa ? flowBiotSavartSwirl(ff, x[l], y[l], z[l], cz[l], t)
                          : flowBiotSavartSwirlBaseline(ff, x[l], y[l], z[l], cz[l], t);
    }
  }
  double ox[W], oy[W], oz[W], psi[W];
  const double alpha = ff.alpha;
#pragma omp simd
  for (int l = 0; l < W; ++l) {
    flowVelocityValues(ff, tx[l], ty[l], tz[l], d0[l], d1[l], d2[l], r[l], vr[l], vt[l], vz[l],
                       ox[l], oy[l], oz[l]);
    psi[l] = alpha * (r[l] - f[l]);
  }
  // The turbulence (Turbulence.h) point by point, as flowVelocityHinted adds it.
  if (ff.turbulenceAmplitude != 0.0) {
    for (int l = 0; l < m; ++l) {
      double v[3] = {ox[l], oy[l], oz[l]};
      flowAddTurbulence(ff, x[l], y[l], z[l], v);
      ox[l] = v[0];
      oy[l] = v[1];
      oz[l] = v[2];
    }
  }
  for (int l = 0; l < m; ++l) {
    samples[l].velocity[0] = ox[l];
    samples[l].velocity[1] = oy[l];
    samples[l].velocity[2] = oz[l];
    samples[l].psi = psi[l];
    samples[l].r = r[l];
    samples[l].z = cz[l];
    flowSwirlFrame(tx[l], ty[l], tz[l], d0[l], d1[l], d2[l], r[l], vt[l], samples[l]);
  }
  // The suction vortices' velocity, point by point: flowVelocityHinted's addition, the same bits.
  if (ff.nSuction > 0)
    for (int l = 0; l < m; ++l) {
      const double p[3] = {px[l], py[l], pz[l]};
      addSuctionVelocity(ff, p, samples[l].velocity);
    }
}

} // namespace tf
