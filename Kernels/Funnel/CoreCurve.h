// TwisterForge engine: the smooth closest point on the core (theory.md §3.4).
//
// The funnel flow is axisymmetric about the core's LOCAL axis, so a point x needs the closest
// point q̂ on the core, its arc length z from the base and the unit tangent t there. theory.md §3.4
// requires that closest point to be continuous in space, which the polyline's is not (on the
// concave side of a vertex it jumps between the two segments and e_r turns by the kink angle),
// and asks for the closest point on the C¹ curve through the vertices. This file computes it.
//
// The curve (choices where the paper is silent are marked *):
//   * uniform Catmull–Rom through the vertices q_0..q_N, one cubic Hermite span per segment,
//       C_j(u) = h00(u) q_j + h10(u) m_j + h01(u) q_{j+1} + h11(u) m_{j+1},   u ∈ [0, 1],
//     with the vertex derivatives m_i = (q_{i+1} − q_{i−1}) / 2 (uniform parameterization per
//     segment: the core's remeshing keeps its segments within 0.5..1.5 × the target length);
//   * the open ends use quadratically extrapolated phantom points q_{−1} = 3q_0 − 3q_1 + q_2
//     (and q_{N+1} likewise), i.e. m_0 = (−3q_0 + 4q_1 − q_2)/2 and m_N = (3q_N − 4q_{N−1} +
//     q_{N−2})/2, the end derivatives of the parabolas through the last three vertices (the
//     chord q_1 − q_0 for a 2-vertex core). The linear phantom 2q_0 − q_1 (end tangent = first
//     chord) was measured to put an inflection into each end span, with twice the core's
//     curvature at one end of it; the quadratic one keeps the end spans' curvature at the
//     core's (and the end tangent second-order accurate), so the end lines continue the core
//     in the direction it actually has there.
//   The curve is C¹ (position and derivative shared at every vertex) and passes through every
//   vertex. A straight, evenly spaced core gives exactly the straight line, linear in u.
//
// The closest point:
//   1. the nearest polyline segment j*: by the snapshot's segment tree (SegmentTree.h, a
//      branch and bound over padded boxes, O(log N) for a point near the core, returning the
//      same segment as a scan: the lowest index among equal distances), or by the linear scan
//      over all segments for a snapshot built without the tree;
//   2. the closest point on each candidate span j*−1, j*, j*+1 by a safeguarded Newton
//      iteration on g(u) = (C(u) − x)·C'(u) = ½ d/du |C(u) − x|², started from the polyline
//      projection and kept inside a bracket [lo, hi] with g(lo) < 0 < g(hi): a Newton step
//      that leaves the bracket (or meets g' ≤ 0) is replaced by bisection, so it converges to
//      a local minimum of the distance in the span (quadratically near it: it stops after a
//      Newton step shorter than 1e-7, which leaves an error of order 1e-14 in u); a span whose
//      distance grows from u = 0 (g(0) ≥ 0) or falls up to u = 1 (g(1) ≤ 0) has its minimum
//      at that end, the neighbouring span then holding the interior minimum if any;
//   3. beyond the ends the curve is continued by its end tangents' straight lines (theory.md §3.4):
//      "span −1" is q_0 + s t_0, s ≤ 0, and "span N" is q_N + s t_N, s ≥ 0; they are the
//      candidates j*−1 = −1 and j*+1 = N, so z < 0 below the base and z > L above the top.
//      The lines join the curve with its tangent (C¹), so the result stays continuous there;
//   4. the candidate with the smallest distance wins (the first one on an exact tie: tied
//      candidates at a shared vertex give the same point). A neighbouring span is not
//      searched when its chord is farther from x than the nearest span's closest point plus
//      the largest span-to-chord distance (FlowField::curveDeviation; coreSpanCannotWin): it
//      cannot win, so the result is the same as searching it (theory.md §8.2).
//   (*) Only the nearest segment's span and its two neighbours are searched: the curve stays
//   within O(ℓ²κ) of the polyline, so the true closest point is among them for any core whose
//   segments are not folded back on each other.
// The result is continuous wherever the closest point on the continued curve is unique, i.e.
// everywhere inside the tube of radius min(radius of curvature, half the distance to other
// parts of the core) — every funnel point of a sane core; no construction can be continuous
// on the medial axis itself. Measured (TestFunnel, a bent 64-segment 1 km core, lines probed
// every 4 cm at r = 15..60 m across every vertex): the largest jump between neighbouring
// samples is 0.16 % of the speed (halving with the spacing, i.e. smooth variation) against
// 5.5 % with the polyline closest point.
//
// Arc length (*): z = arcLength[j] + u · ℓ_j with ℓ_j = arcLength[j+1] − arcLength[j] the
// polyline's. It is continuous and increasing along the core, exact at the vertices and along
// a straight evenly spaced core; on a curved core it differs from the curve's own arc length
// by O(ℓ²κ²) relative (the curve is slightly longer than its chords, and |C'(u)| varies
// slightly within a span), far below anything visible. The tangent t is the curve's unit
// derivative C'(u)/|C'(u)| (theory.md §3.4), continuous across the vertices.
//
// Device code: everything inside `omp declare target` below is plain arithmetic on the raw
// arrays of FlowField (no exceptions, no STL, no allocation, no recursion), so the particle
// kernels can call it from OpenMP target regions as well as from host threads.
#pragma once

#include "Funnel/FlowField.h"
#include "Funnel/SegmentTree.h"
#include "Vec.h"

#include <cmath>
#include <vector>

namespace tf {

#pragma omp declare target

/// The closest point of x on the core's smooth curve (continued by the end lines).
struct CorePoint {
  double point[3];   ///< q̂
  double tangent[3]; ///< t, the curve's unit derivative at q̂
  double z;          ///< arc length of q̂ from the base (< 0 below the base, > L above the top)
  double u;          ///< span parameter in [0, 1]; on an end line, the signed distance s
  int span;          ///< 0..N−1: a curve span (segment); −1: the base line; N: the top line
};

/// The Catmull–Rom derivative m_i = dC/du at vertex i (theory.md §3.4): (q_{i+1} −
/// q_{i−1})/2 inside, the parabola's end derivative at the ends (see the top of this file).
/// Needs nVertices >= 2.
inline void coreVertexDerivative(const FlowField &ff, int i, double m[3]) {
  const int last = ff.nVertices - 1;
  const double *q = ff.core;
  if (i > 0 && i < last) {
    for (int k = 0; k < 3; ++k)
      m[k] = 0.5 * (q[3 * (i + 1) + k] - q[3 * (i - 1) + k]);
  } else if (last < 2) {
    for (int k = 0; k < 3; ++k)
      m[k] = q[3 + k] - q[k]; // a single segment: its chord
  } else if (i == 0) {
    for (int k = 0; k < 3; ++k)
      m[k] = 0.5 * (-3.0 * q[k] + 4.0 * q[3 + k] - q[6 + k]);
  } else {
    for (int k = 0; k < 3; ++k)
      m[k] = 0.5 * (3.0 * q[3 * last + k] - 4.0 * q[3 * (last - 1) + k] + q[3 * (last - 2) + k]);
  }
}

/// The power-basis coefficients of span j: C(u) = c0 + c1 u + c2 u² + c3 u³ (Hermite form of
/// the top of this file rewritten), for 0 <= j < nVertices − 1.
inline void coreSpanCoefficients(const FlowField &ff, int j, double c0[3], double c1[3],
                                 double c2[3], double c3[3]) {
  if (ff.spanCoefficients) { // precomputed by makeFlowField with the code below: same values
    const double *c = ff.spanCoefficients + 12 * j;
    for (int k = 0; k < 3; ++k) {
      c0[k] = c[k];
      c1[k] = c[3 + k];
      c2[k] = c[6 + k];
      c3[k] = c[9 + k];
    }
    return;
  }
  double m0[3], m1[3];
  coreVertexDerivative(ff, j, m0);
  coreVertexDerivative(ff, j + 1, m1);
  for (int k = 0; k < 3; ++k) {
    const double p0 = ff.core[3 * j + k];
    const double p1 = ff.core[3 * (j + 1) + k];
    c0[k] = p0;
    c1[k] = m0[k];
    c2[k] = 3.0 * (p1 - p0) - 2.0 * m0[k] - m1[k];
    c3[k] = 2.0 * (p0 - p1) + m0[k] + m1[k];
  }
}

/// C(u), C'(u) of span j (0 <= j < nVertices − 1, u ∈ [0, 1]).
inline void coreSpanEval(const FlowField &ff, int j, double u, double c[3], double d1[3]) {
  double c0[3], c1[3], c2[3], c3[3];
  coreSpanCoefficients(ff, j, c0, c1, c2, c3);
  for (int k = 0; k < 3; ++k) {
    c[k] = c0[k] + u * (c1[k] + u * (c2[k] + u * c3[k]));
    d1[k] = c1[k] + u * (2.0 * c2[k] + 3.0 * u * c3[k]);
  }
}

/// Squared distance from (px, py, pz) to the segment from a to b, and the foot's parameter
/// s ∈ [0, 1] (0 for a zero-length segment). Branch-free (the divisor of a zero-length segment
/// is replaced, its quotient unused), so that a loop of it vectorizes.
inline double segmentDistance2(double ax, double ay, double az, double bx, double by, double bz,
                               double px, double py, double pz, double &s) {
  const double e0 = bx - ax, e1 = by - ay, e2 = bz - az;
  const double r0 = px - ax, r1 = py - ay, r2 = pz - az;
  const double ee = e0 * e0 + e1 * e1 + e2 * e2;
  const double q = ee > 0.0 ? ee : 1.0;
  double t = ee > 0.0 ? (r0 * e0 + r1 * e1 + r2 * e2) / q : 0.0;
  t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
  s = t;
  const double d0 = r0 - t * e0, d1 = r1 - t * e1, d2 = r2 - t * e2;
  return d0 * d0 + d1 * d1 + d2 * d2;
}

/// Squared distance from x to the polyline segment j, and the foot's parameter s ∈ [0, 1].
inline double corePolylineDistance2(const FlowField &ff, int j, const double x[3], double &s) {
  const double *a = ff.core + 3 * j;
  return segmentDistance2(a[0], a[1], a[2], a[3], a[4], a[5], x[0], x[1], x[2], s);
}

/// The segments of a hint's window lo..hi (at most kHintWindow of them): corePolylineDistance2
/// of each into d2[k − lo], s[k − lo], the same bits. A whole window (kHintWindow segments from
/// lo) with the SoA vertices (FlowField::coreSoA) in one `omp simd` loop of segmentDistance2.
constexpr int kHintWindow = 2 * kHintHalfWidth + 1;
inline void coreWindowDistances2(const FlowField &ff, int lo, int hi, const double x[3],
                                 double *d2, double *s) {
  const int nv = ff.nVertices;
  if (!ff.coreSoA || lo + kHintWindow > nv - 1) {
    for (int k = lo; k <= hi; ++k)
      d2[k - lo] = corePolylineDistance2(ff, k, x, s[k - lo]);
    return;
  }
  const double *X = ff.coreSoA + lo, *Y = X + nv, *Z = Y + nv;
  const double px = x[0], py = x[1], pz = x[2];
#pragma omp simd
  for (int j = 0; j < kHintWindow; ++j)
    d2[j] = segmentDistance2(X[j], Y[j], Z[j], X[j + 1], Y[j + 1], Z[j + 1], px, py, pz, s[j]);
}

/// The nearest polyline segment of x (absolute) by the segment tree of ff (SegmentTree.h): a
/// depth-first branch and bound that descends to the nearer child at every level (pushing the
/// farther one with its box distance), evaluates the leaf, then pops the pushed subtrees,
/// skipping those whose box is farther than the best squared distance so far. The descent
/// and the updates use selects, not branches: the loop's branches are the descent's depth
/// and the pruning test, which a traversal would otherwise mispredict at every node.
/// Returns the same segment as the linear scan (the lowest index among equal distances: boxes
/// are padded, so a box distance is a strict lower bound, and ties are visited), with its
/// squared distance and foot parameter.
/// `far`, when not null, receives a LOWER BOUND on the squared distance from x to every
/// segment k with |k − best| > kHintHalfWidth, i.e. outside the hint window centred on best
/// (the smallest of those evaluated leaves' distances and of the
/// pruned subtrees' box distances; 1e300 when there is none): the certificate of
/// coreNearestSegmentHinted.
/// `guess` (ignored unless in [0, segments)): a segment to start from (a persistent
/// per-particle hint, Particles.h): its leaf is evaluated first, then the siblings of its
/// path to the root are pushed (the leaf's sibling on top) and popped as usual, so a good
/// guess prunes the tree at once instead of descending it. The result does not depend on the
/// guess (any segment nearer than, or as near as, the best so far lies in a subtree whose box
/// distance is below it, so it is visited, and the tie rule picks the lowest index): it is
/// the scan's, bit for bit; only `far` (another valid lower bound) and the cost change.
/// `exactFar` (with `far`): `far` receives instead the EXACT smallest squared distance to the
/// segments k with |k − best| > kHintHalfWidth, coreTreeFarDistance2's value, from the same
/// traversal: it prunes by U, the least max(d²_a, d²_b) over the evaluated pairs with
/// |a − b| > 2 kHintHalfWidth, i.e. farther apart than a window is wide (one of
/// the two lies outside the final window, whatever the final best, so U bounds the final far
/// distance from above; U >= the best d² so far), so every segment nearer than the far
/// distance is evaluated and the minimum over the evaluated ones is exact. More than
/// kHintLeaves evaluated leaves: the far distance by coreTreeFarDistance2 after all.
constexpr int kHintLeaves = 16;
inline double coreTreeFarDistance2(const FlowField &ff, const double x[3], int best);
inline int coreTreeNearestSegment(const FlowField &ff, const double x[3], double &bestD2,
                                  double &bestS, double *far = nullptr, int guess = -1,
                                  bool exactFar = false) {
  const float *nodes = ff.treeNodes;
  const int leaves = ff.treeLeaves;
  const int segments = ff.nVertices - 1;
  const double px = x[0] - ff.treeOrigin[0], py = x[1] - ff.treeOrigin[1],
               pz = x[2] - ff.treeOrigin[2];
  int best = 0;
  double bd2 = 1e300, bs = 0.0;
  // For `far`: the pruned subtrees' smallest box distance, and the evaluated leaves (the
  // first kHintLeaves of them; later ones go into the lower bound directly: conservative).
  double pruned = 1e300;
  const bool exact = far && exactFar;
  double upper = 1e300; // U (exactFar)
  bool overflow = false;
  int nEval = 0;
  int evalIndex[kHintLeaves];
  double evalD2[kHintLeaves];
  int stackNode[kTreeStack];
  double stackBound[kTreeStack];
  int top = 0;
  int k = 1;
  bool descend = true;
  if (guess >= 0 && guess < segments) {
    int depth = 0;
    while ((1 << depth) < leaves)
      ++depth;
    const int leaf = leaves + guess;
    for (int d = 1; d <= depth && top < kTreeStack - 1; ++d) { // root's children first
      const int sibling = (leaf >> (depth - d)) ^ 1;
      stackNode[top] = sibling;
      stackBound[top] = treeBoxDistance2(nodes + std::size_t(sibling) * kNodeStride, px, py, pz);
      ++top;
    }
    k = leaf;
    descend = false; // evaluate the guessed leaf, then pop
  }
  for (;;) {
    while (descend && k < leaves) { // descend: the nearer child, the farther one pushed
      const int c = 2 * k;
      const float *left = nodes + std::size_t(c) * kNodeStride;
      const double dl = treeBoxDistance2(left, px, py, pz);
      const double dr = treeBoxDistance2(left + kNodeStride, px, py, pz); // empty: huge
      const bool right = dr < dl;
      stackNode[top] = right ? c : c + 1;
      stackBound[top] = right ? dl : dr;
      top += top < kTreeStack - 1 ? 1 : 0; // (never full: the depth is <= log2 P)
      k = right ? c + 1 : c;
    }
    const int j = k - leaves;
    if (j < segments) {
      double s;
      const double d2 = corePolylineDistance2(ff, j, x, s);
      const bool better = d2 < bd2 || (d2 == bd2 && j < best);
      bd2 = better ? d2 : bd2;
      best = better ? j : best;
      bs = better ? s : bs;
      if (far) {
        if (nEval < kHintLeaves) {
          if (exact)
            for (int e = 0; e < nEval; ++e) {
              const int dk = evalIndex[e] - j;
              const double m = evalD2[e] > d2 ? evalD2[e] : d2;
              upper = (dk > 2 * kHintHalfWidth || dk < -2 * kHintHalfWidth) && m < upper ? m : upper;
            }
          evalIndex[nEval] = j;
          evalD2[nEval] = d2;
          ++nEval;
        } else {
          pruned = d2 < pruned ? d2 : pruned;
          overflow = true;
        }
      }
    }
    descend = true;
    // The next subtree that may hold a nearer segment (exactFar: or one nearer than U).
    const double keep = exact ? upper : bd2; // (U >= bd2: U is a max of two evaluated d²)
    while (top > 0 && stackBound[top - 1] > keep) {
      pruned = stackBound[top - 1] < pruned ? stackBound[top - 1] : pruned;
      --top;
    }
    if (top == 0)
      break;
    --top;
    k = stackNode[top];
  }
  bestD2 = bd2;
  bestS = bs;
  if (exact && overflow) {
    *far = coreTreeFarDistance2(ff, x, best);
  } else if (far) {
    double lb = exact ? 1e300 : pruned;
    for (int e = 0; e < nEval; ++e) {
      const int dk = evalIndex[e] - best;
      if ((dk > kHintHalfWidth || dk < -kHintHalfWidth) && evalD2[e] < lb)
        lb = evalD2[e];
    }
    *far = lb;
  }
  return best;
}

/// The smallest squared distance from x to the segments k with |k − best| > kHintHalfWidth (1e300 when
/// there is none), by a branch and bound over the segment tree (nearer child first, subtrees
/// whose box is no nearer than the smallest so far skipped): the exact value the scan would
/// give, for the certificate of a hint (coreNearestSegmentHinted). The search's own `far` is
/// only a lower bound (its pruned boxes), which makes certificates expire sooner.
inline double coreTreeFarDistance2(const FlowField &ff, const double x[3], int best) {
  const float *nodes = ff.treeNodes;
  const int leaves = ff.treeLeaves;
  const int segments = ff.nVertices - 1;
  const double px = x[0] - ff.treeOrigin[0], py = x[1] - ff.treeOrigin[1],
               pz = x[2] - ff.treeOrigin[2];
  double lb = 1e300;
  int stackNode[kTreeStack];
  double stackBound[kTreeStack];
  int top = 0;
  stackNode[top] = 1;
  stackBound[top] = 0.0;
  ++top;
  while (top > 0) {
    --top;
    const int k = stackNode[top];
    if (!(stackBound[top] < lb))
      continue;
    if (k >= leaves) {
      const int j = k - leaves;
      if (j < segments && (j < best - kHintHalfWidth || j > best + kHintHalfWidth)) {
        double s;
        const double d2 = corePolylineDistance2(ff, j, x, s);
        lb = d2 < lb ? d2 : lb;
      }
      continue;
    }
    const int c = 2 * k;
    const float *left = nodes + std::size_t(c) * kNodeStride;
    const double dl = treeBoxDistance2(left, px, py, pz);
    const double dr = treeBoxDistance2(left + kNodeStride, px, py, pz); // empty: huge
    const bool rightFirst = dr < dl;
    // The farther child below the nearer one (popped second); at most two pushes per pop, so
    // the stack holds at most log2 P + 1 entries.
    if (top < kTreeStack - 1) {
      stackNode[top] = rightFirst ? c : c + 1;
      stackBound[top] = rightFirst ? dl : dr;
      ++top;
      stackNode[top] = rightFirst ? c + 1 : c;
      stackBound[top] = rightFirst ? dr : dl;
      ++top;
    }
  }
  return lb;
}

/// The nearest polyline segment of x by the linear scan (the lowest index among equal
/// distances), with its squared distance and foot parameter; `far` as in
/// coreTreeNearestSegment (here exact).
inline int coreScanNearestSegment(const FlowField &ff, const double x[3], double &bestD2,
                                  double &bestS, double *far = nullptr) {
  const int segments = ff.nVertices - 1;
  int best = 0;
  double bd2 = 1e300, bs = 0.0;
  for (int j = 0; j < segments; ++j) {
    double s;
    const double d2 = corePolylineDistance2(ff, j, x, s);
    if (d2 < bd2) {
      bd2 = d2;
      best = j;
      bs = s;
    }
  }
  bestD2 = bd2;
  bestS = bs;
  if (far) {
    double lb = 1e300;
    for (int j = 0; j < segments; ++j) {
      if (j >= best - kHintHalfWidth && j <= best + kHintHalfWidth)
        continue;
      double s;
      const double d2 = corePolylineDistance2(ff, j, x, s);
      lb = d2 < lb ? d2 : lb;
    }
    *far = lb;
  }
  return best;
}

/// The certificate of a hint (FlowField.h CoreHint: window centre j, lower bound D on the
/// distance from the hint's point p to every segment k with |k − j| > kHintHalfWidth) at a point x with
/// δ = |x − p|: every segment's distance moves by at most δ (triangle inequality), so the
/// segments outside the window are at least D − δ from x; when the nearest of the window's
/// (at most kHintWindow) segments, computed exactly at x, is nearer than that, it is the unique global
/// nearest among all but the window, and within the window the exact comparison (lowest
/// index on ties) is the search's own. The margin taken off D when it is recorded
/// (coreHintMargin) covers the distances' round-off (< 1e-12 m at these coordinates).
inline double coreHintMargin(const double x[3], double d) {
  const double ax = x[0] < 0.0 ? -x[0] : x[0], ay = x[1] < 0.0 ? -x[1] : x[1],
               az = x[2] < 0.0 ? -x[2] : x[2];
  const double m = ax > ay ? (ax > az ? ax : az) : (ay > az ? ay : az);
  return 1e-9 + 1e-9 * (m + d);
}
/// δ = |x − hint point|, or a negative number when the hint is unusable.
inline double coreHintMoved(const CoreHint &h, const double x[3], int segments) {
  if (h.segment < 0 || h.segment >= segments || !(h.far > 0.0))
    return -1.0;
  const double dx = x[0] - h.point[0], dy = x[1] - h.point[1], dz = x[2] - h.point[2];
  const double delta = std::sqrt(dx * dx + dy * dy + dz * dz);
  return delta < h.far ? delta : -1.0; // (NaN: −1)
}

/// The nearest of the hint's window segments at x (lowest index on ties), its squared
/// distance and foot; returns whether the certificate holds (then it is the search's result).
/// The window's segment distances as coreHintNearest computed them (segments lo..hi), for the
/// closest point's candidate spans (the same numbers, not computed twice).
struct CoreWindow {
  int lo = 0, hi = -1; // empty
  double d2[kHintWindow], s[kHintWindow];
  /// Segment k's squared distance and foot from the window, if it holds k.
  bool find(int k, double &d2Out, double &sOut) const {
    if (k < lo || k > hi)
      return false;
    d2Out = d2[k - lo];
    sOut = s[k - lo];
    return true;
  }
};
inline bool coreHintNearest(const FlowField &ff, const CoreHint &h, const double x[3],
                            int &best, double &bestD2, double &bestS, double &delta,
                            CoreWindow *window = nullptr) {
  const int segments = ff.nVertices - 1;
  delta = coreHintMoved(h, x, segments);
  if (!(delta >= 0.0))
    return false;
  const int lo = h.segment > kHintHalfWidth ? h.segment - kHintHalfWidth : 0;
  const int hi = h.segment + kHintHalfWidth < segments ? h.segment + kHintHalfWidth : segments - 1;
  CoreWindow local;
  CoreWindow &w = window ? *window : local; // filled in place
  w.lo = lo;
  w.hi = hi;
  coreWindowDistances2(ff, lo, hi, x, w.d2, w.s);
  best = lo;
  bestD2 = w.d2[0];
  bestS = w.s[0];
  for (int k = lo + 1; k <= hi; ++k) {
    if (w.d2[k - lo] < bestD2) {
      bestD2 = w.d2[k - lo];
      best = k;
      bestS = w.s[k - lo];
    }
  }
  const double bound = h.far - delta; // every segment outside the window is at least this far
  return std::sqrt(bestD2) < bound;
}
inline bool coreHintHolds(const FlowField &ff, const CoreHint &h, const double x[3]) {
  int b;
  double d2, s, delta;
  return coreHintNearest(ff, h, x, b, d2, s, delta);
}

/// The nearest polyline segment of x, as the tree (or, without one, the scan) returns it,
/// with its squared distance and foot parameter: from the hint `in` when its certificate
/// holds (at most kHintWindow segment distances instead of a search), else by the search. When
/// `out` is not null it receives the hint that x itself gives, for a point near x later
/// (e.g. the RK2 midpoint).
inline int coreNearestSegmentHinted(const FlowField &ff, const double x[3], double &bestD2,
                                    double &bestS, const CoreHint *in, CoreHint *out,
                                    CoreWindow *window = nullptr) {
  const int segments = ff.nVertices - 1;
  int best = 0;
  double delta = 0.0;
  CoreWindow local;
  CoreWindow &w = window ? *window : local;
  if (in && coreHintNearest(ff, *in, x, best, bestD2, bestS, delta, &w)) {
    if (out) {
      // The window around the nearest segment, as a search would give it (the segment is a
      // function of x alone: the particles keep it as state, theory.md §4.4): its bound is the
      // hint's less the distance moved for the segments outside the hint's window, and the
      // exact distances of those of the hint's window outside the new one.
      double far = in->far - delta, near2 = 1e300;
      for (int k = w.lo; k <= w.hi; ++k)
        if ((k > best ? k - best : best - k) > kHintHalfWidth && w.d2[k - w.lo] < near2)
          near2 = w.d2[k - w.lo];
      if (near2 < 1e300) {
        const double d = std::sqrt(near2);
        const double exact = d - coreHintMargin(x, d);
        far = exact < far ? exact : far;
      }
      out->segment = best;
      out->far = far;
      out->point[0] = x[0];
      out->point[1] = x[1];
      out->point[2] = x[2];
    }
    return best;
  }
  double far = 1e300;
  // A hint whose certificate fails (or one without: far = 0, a persistent per-particle
  // segment index) still seeds the tree search with its segment (the same result).
  if (ff.treeNodes && ff.treeLeaves >= segments) {
    best = coreTreeNearestSegment(ff, x, bestD2, bestS, out ? &far : nullptr,
                                  in ? in->segment : -1, out && out->exactFar);
  } else
    best = coreScanNearestSegment(ff, x, bestD2, bestS, out ? &far : nullptr);
  if (out) {
    out->segment = best;
    out->far = far < 1e299 ? std::sqrt(far) - coreHintMargin(x, std::sqrt(far)) : 1e300;
    out->point[0] = x[0];
    out->point[1] = x[1];
    out->point[2] = x[2];
  }
  return best;
}

/// The predictor's core point of x on span j (theory.md §4.4): one Newton step on
/// g(u) = (C_j(u) − x)·C_j'(u) from x's foot s on segment j's chord, into u. False when the step
/// is not usable: g' <= 0, u outside [−¼, 1¼] (the span's cubic is continued a quarter span
/// past its ends, where it stays within O(ℓ²κ) of its neighbour's), or below the base's or above
/// the top's vertex (the end lines continue the core there).
inline bool coreSpanNewtonPoint(const FlowField &ff, int j, const double x[3], double &u) {
  double s;
  corePolylineDistance2(ff, j, x, s);
  double c0[3], c1[3], c2[3], c3[3];
  coreSpanCoefficients(ff, j, c0, c1, c2, c3);
  double g = 0.0, gp = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double ck = c0[k] + s * (c1[k] + s * (c2[k] + s * c3[k])) - x[k];
    const double dk = c1[k] + s * (2.0 * c2[k] + 3.0 * s * c3[k]);
    const double sk = 2.0 * c2[k] + 6.0 * s * c3[k];
    g += ck * dk;
    gp += dk * dk + ck * sk;
  }
  if (!(gp > 0.0))
    return false;
  u = s - g / gp;
  const int last = ff.nVertices - 2;
  return u >= (j == 0 ? 0.0 : -0.25) && u <= (j == last ? 1.0 : 1.25);
}

/// The local minimum of |C_j(u) − x|² in span j found from the start u0 (step 2 of the top of
/// this file). Returns u and the squared distance.
inline double coreSpanClosest(const FlowField &ff, int j, const double x[3], double u0,
                              double &dist2) {
  double c0[3], c1[3], c2[3], c3[3];
  coreSpanCoefficients(ff, j, c0, c1, c2, c3);
  // g(u) = (C(u) − x)·C'(u) at the ends: C(0) = q_j, C'(0) = m_j; C(1) = q_{j+1}, C'(1) = m_{j+1}.
  double g0 = 0.0, g1 = 0.0, p1[3], d1e[3];
  for (int k = 0; k < 3; ++k) {
    p1[k] = c0[k] + c1[k] + c2[k] + c3[k];
    d1e[k] = c1[k] + 2.0 * c2[k] + 3.0 * c3[k];
    g0 += (c0[k] - x[k]) * c1[k];
    g1 += (p1[k] - x[k]) * d1e[k];
  }
  double u;
  if (g0 >= 0.0) {
    u = 0.0; // the distance grows from the start of the span
  } else if (g1 <= 0.0) {
    u = 1.0; // the distance falls all the way to the end of the span
  } else {
    // g(lo) < 0 < g(hi): a sign change from − to +, i.e. a minimum, lies inside.
    double lo = 0.0, hi = 1.0;
    u = (u0 > 0.0 && u0 < 1.0) ? u0 : 0.5;
    for (int it = 0; it < 40; ++it) {
      double g = 0.0, gp = 0.0;
      for (int k = 0; k < 3; ++k) {
        const double ck = c0[k] + u * (c1[k] + u * (c2[k] + u * c3[k])) - x[k];
        const double dk = c1[k] + u * (2.0 * c2[k] + 3.0 * u * c3[k]);
        const double sk = 2.0 * c2[k] + 6.0 * u * c3[k];
        g += ck * dk;            // (C − x)·C'
        gp += dk * dk + ck * sk; // |C'|² + (C − x)·C''
      }
      if (g == 0.0)
        break;
      if (g < 0.0)
        lo = u;
      else
        hi = u;
      double next = gp > 0.0 ? u - g / gp : -1.0; // Newton, where the distance is convex
      if (!(next > lo && next < hi))
        next = 0.5 * (lo + hi); // the safeguard: bisection of the bracket
      const double step = next - u;
      u = next;
      // Quadratic convergence: after a Newton step of size e the error is O(e²), so a step
      // below 1e-7 leaves ~1e-14. (A bisection step is never that short before the bracket
      // itself is below 1e-7 wide.)
      if (step < 1e-7 && step > -1e-7 && next != 0.5 * (lo + hi))
        break;
      if (step < 1e-14 && step > -1e-14)
        break;
      if (hi - lo < 1e-15)
        break;
    }
  }
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double dk = c0[k] + u * (c1[k] + u * (c2[k] + u * c3[k])) - x[k];
    d2 += dk * dk;
  }
  dist2 = d2;
  return u;
}

/// Whether a span whose chord (polyline segment) is sqrt(chord2) from x certainly has no point
/// as near x as `bestDistance` (the nearest span's closest point): every point of a span lies
/// within ff.curveDeviation of its chord (CoreCurveStorage::fill), so the span is at least
/// sqrt(chord2) − curveDeviation from x. The margin (coreHintMargin) covers the round-off of
/// the distances, so a span skipped here would have lost to the nearest span in the
/// comparison of step 4 as well, ties included. A negative curveDeviation (a snapshot made by
/// hand): unknown, no span is skipped.
/// coreSpanCannotWin(ff, x, chord2, bestDistance) is chord2 > coreSpanSkipThreshold2(ff, x,
/// bestDistance) (+inf when curveDeviation is unknown).
inline double coreSpanSkipThreshold2(const FlowField &ff, const double x[3], double bestDistance) {
  if (!(ff.curveDeviation >= 0.0))
    return __builtin_huge_val(); // +inf: nothing is skipped
  const double reach = bestDistance + ff.curveDeviation;
  const double threshold = reach + coreHintMargin(x, reach);
  return threshold * threshold;
}
inline bool coreSpanCannotWin(const FlowField &ff, const double x[3], double chord2,
                              double bestDistance) {
  return chord2 > coreSpanSkipThreshold2(ff, x, bestDistance);
}

/// The candidate "span" c = −1 (the base line) or c = N (the top line) of step 3: the end line
/// q_e + s t_e, t_e = m_e/|m_e|, s = (x − q_e)·t_e kept on the outer side. Returns s and the
/// squared distance d2.
inline double coreEndLineClosest(const FlowField &ff, int c, const double x[3], double &d2) {
  const int n = ff.nVertices;
  const int e = c < 0 ? 0 : n - 1; // vertex 0 or vertex N
  double m[3];
  coreVertexDerivative(ff, e, m);
  const double len = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
  const double inv = len > 0.0 ? 1.0 / len : 0.0;
  const double *q = ff.core + 3 * e;
  double s = 0.0;
  for (int k = 0; k < 3; ++k)
    s += (x[k] - q[k]) * m[k] * inv;
  s = c < 0 ? (s < 0.0 ? s : 0.0) : (s > 0.0 ? s : 0.0);
  d2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double dk = x[k] - q[k] - s * m[k] * inv;
    d2 += dk * dk;
  }
  return s;
}

inline void coreClosestPointAt(const FlowField &ff, int winSpan, double winU, CorePoint &cp);

/// The smooth closest point of (x, y, z) on the core of ff (theory.md §3.4, algorithm at
/// the top of this file). A core of fewer than 2 vertices is taken as the vertical line
/// through its vertex (or through the origin when it has none).
inline CorePoint coreClosestPointHinted(const FlowField &ff, double px, double py, double pz,
                                        const CoreHint *hintIn, CoreHint *hintOut);
inline CorePoint coreClosestPoint(const FlowField &ff, double px, double py, double pz) {
  return coreClosestPointHinted(ff, px, py, pz, nullptr, nullptr);
}

/// coreClosestPoint with a warm start for its nearest-segment search (CoreHint: the same
/// result, bit for bit, whenever the hint's certificate holds, the search otherwise); hintOut
/// (may be null) receives the hint of this point.
inline CorePoint coreClosestPointHinted(const FlowField &ff, double px, double py, double pz,
                                        const CoreHint *hintIn, CoreHint *hintOut) {
  CorePoint cp;
  const double x[3] = {px, py, pz};
  const int n = ff.nVertices;
  if (n < 2) {
    const double o[3] = {n == 1 ? ff.core[0] : 0.0, n == 1 ? ff.core[1] : 0.0,
                         n == 1 ? ff.core[2] : 0.0};
    cp.point[0] = o[0];
    cp.point[1] = o[1];
    cp.point[2] = pz;
    cp.tangent[0] = 0.0;
    cp.tangent[1] = 0.0;
    cp.tangent[2] = 1.0;
    cp.z = pz - o[2];
    cp.u = cp.z;
    cp.span = n == 1 ? 0 : -1;
    if (hintOut)
      hintOut->segment = -1;
    return cp;
  }
  const int segments = n - 1;

  // 1. The nearest polyline segment (by the segment tree when the snapshot has one; from the
  // hint when its certificate holds).
  double bestD2 = 1e300, bestS = 0.0;
  CoreWindow window; // the distances the hint's window check computed (empty without one)
  const int best = coreNearestSegmentHinted(ff, x, bestD2, bestS, hintIn, hintOut, &window);

  // 2./3. The candidates best−1, best, best+1 (−1 and `segments` being the end lines), the
  // nearest span's first. A neighbouring span is skipped when its chord is farther than the
  // nearest span's closest point by more than the curve's deviation from its chords
  // (coreSpanCannotWin): it could not win, so the result is the same bits as searching it.
  double candD2[3], candU[3];
  bool searched[3] = {true, true, true};
  candU[1] = coreSpanClosest(ff, best, x, bestS, candD2[1]);
  const double skip2 = coreSpanSkipThreshold2(ff, x, std::sqrt(candD2[1]));
  for (int i = 0; i < 3; i += 2) {
    const int c = best - 1 + i;
    double u, d2;
    if (c < 0 || c >= segments) {
      u = coreEndLineClosest(ff, c, x, d2);
    } else {
      double s, chord2;
      if (!window.find(c, chord2, s))
        chord2 = corePolylineDistance2(ff, c, x, s);
      if (chord2 > skip2) { // coreSpanCannotWin
        searched[i] = false;
        continue;
      }
      u = coreSpanClosest(ff, c, x, s, d2);
    }
    candD2[i] = d2;
    candU[i] = u;
  }
  // The first of the smallest, in the order best−1, best, best+1.
  double winD2 = 1e300, winU = 0.0;
  int winSpan = best;
  for (int i = 0; i < 3; ++i) {
    if (searched[i] && candD2[i] < winD2) {
      winD2 = candD2[i];
      winU = candU[i];
      winSpan = best - 1 + i;
    }
  }

  // 4. The winner's point, unit tangent and arc length.
  coreClosestPointAt(ff, winSpan, winU, cp);
  return cp;
}

/// Step 4 of coreClosestPointHinted: the point, unit tangent and arc length of the winning
/// candidate `winSpan` (−1 / N: an end line) at its parameter `winU`, into cp.
inline void coreClosestPointAt(const FlowField &ff, int winSpan, double winU, CorePoint &cp) {
  const int n = ff.nVertices;
  const int segments = n - 1;
  cp.span = winSpan;
  cp.u = winU;
  const double length = ff.arcLength[n - 1];
  if (winSpan < 0 || winSpan >= segments) {
    const int e = winSpan < 0 ? 0 : n - 1;
    double m[3];
    coreVertexDerivative(ff, e, m);
    const double len = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    for (int k = 0; k < 3; ++k) {
      cp.tangent[k] = len > 0.0 ? m[k] / len : (k == 2 ? 1.0 : 0.0);
      cp.point[k] = ff.core[3 * e + k] + winU * cp.tangent[k];
    }
    cp.z = (winSpan < 0 ? 0.0 : length) + winU;
  } else {
    double d1[3];
    coreSpanEval(ff, winSpan, winU, cp.point, d1);
    double len = std::sqrt(d1[0] * d1[0] + d1[1] * d1[1] + d1[2] * d1[2]);
    if (!(len > 0.0)) {
      // A degenerate span (coincident vertices): fall back to the chord, then to +z.
      for (int k = 0; k < 3; ++k)
        d1[k] = ff.core[3 * (winSpan + 1) + k] - ff.core[3 * winSpan + k];
      len = std::sqrt(d1[0] * d1[0] + d1[1] * d1[1] + d1[2] * d1[2]);
    }
    for (int k = 0; k < 3; ++k)
      cp.tangent[k] = len > 0.0 ? d1[k] / len : (k == 2 ? 1.0 : 0.0);
    const double a0 = ff.arcLength[winSpan];
    cp.z = a0 + winU * (ff.arcLength[winSpan + 1] - a0);
  }
}

#pragma omp end declare target

// ---- Host side ------------------------------------------------------------------------------

struct Filament;
struct FilamentGeometry;

/// The core's arrays of a FlowField, owned: vertices (xyz interleaved), arc length along the
/// polyline from the base, and the unit curve tangent m_i/|m_i| at each vertex (the same
/// derivative coreClosestPoint uses; the kernel recomputes it from the vertices, the array is
/// for callers and outputs). fill() reuses the vectors' capacity: no allocation once sized.
struct CoreCurveStorage {
  std::vector<double> core, arcLength, tangent;
  /// The acceleration arrays of FlowField (theory.md §8.2), rebuilt by fill() in O(N): the span
  /// coefficients, the SoA copies of the vertices and segment tangents, the segment tree.
  std::vector<double> spanCoefficients, coreSoA, segmentTangentSoA;
  SegmentTree<float> tree;
  /// FlowField::curveDeviation of these spans (−1 before fill()).
  double curveDeviation = -1.0;

  /// Copies an OPEN filament's vertices (tf::Error for a closed core, fewer than 2 vertices
  /// or a non-finite vertex: the funnel flow needs a base and a top) and builds the
  /// acceleration arrays.
  void fill(const Filament &f);
  /// Points ff's core arrays (nVertices, core, arcLength, tangent) and acceleration arrays
  /// (spanCoefficients, coreSoA, segmentTangentSoA, the tree) at this storage.
  void attach(FlowField &ff) const;
};

/// A point of the smooth core curve and a frame there.
struct CurveFrame {
  Vec3 point, tangent, normal, binormal;
  double z = 0.0; ///< arc length, as coreClosestPoint() measures it
};

/// The curve point C_j(u) of span j (0 <= j < nVertices − 1, u ∈ [0, 1]) with the frame of
/// FilamentFrames.h interpolated in log space at w = u (interpolateFrame(g, j, u)), turned by
/// the minimal rotation that takes its tangent onto the curve's unit derivative (a correction
/// of O(ℓκ) at most, zero at the vertices when the segments are equal). Sweeping the profile,
/// x = point + f(z) (cos φ normal + sin φ binormal), therefore gives the surface on which
/// coreClosestPoint() returns this point back and Ψ = α (r − f(z)) = 0 (theory.md §3.3), without
/// twist. `g` must be the geometry of the same core (filamentGeometry()).
CurveFrame coreCurveFrame(const FlowField &ff, const FilamentGeometry &g, int span, double u);

} // namespace tf
