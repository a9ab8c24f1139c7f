// TwisterForge engine: a segment tree over the core's polyline, for the nearest segment of the
// smooth closest point (theory.md §3.4) and the Biot–Savart far field (theory.md §2.3, §8.2).
//
// Layout. The N segments of an open polyline q_0..q_N are the leaves of a complete binary tree
// stored level by level ("heap order", no pointers, no recursion): P = the smallest power of two
// >= N leaves, node 1 the root, the children of node k are 2k and 2k+1, leaf P + j is segment j
// (leaves j >= N are empty). Node k covers the contiguous chain of segments [lo_k, hi_k). Each
// node is one record of kNodeStride numbers of type Real (float for the funnel flow, double for
// the core's self-induction), relative to an origin o (double) so that float keeps ~1e-7 of the
// tree's extent:
//
//   [0..2]   box lo   ┐ axis-aligned bounding box of the chain's vertices, rounded outward
//   [3..5]   box hi   ┘ (empty node: lo = +huge, hi = −huge)
//   [6..8]   A        the chain's first vertex q_lo − o
//   [9..11]  t        the unit chord (q_hi − q_lo)/ℓ_c (0 for a zero-length chord)
//   [12]     ℓ_c      the chord length |q_hi − q_lo|
//   [13]     S        the area of a surface spanning the closed loop "chain, then chord back"
//   [14]     H        (S L / s)², s the chain's length, L the whole polyline's (see below)
//   [15]     s        the chain's length
//
// One record is 16 floats = one 64-byte cache line: a traversal reads whole nodes, so the
// record (array of structures) is the layout that loads least; the exact loops over all
// segments use separate SoA arrays instead (FlowField.h).
//
// Far field: the chain replaced by its chord. A chain of segments from q_lo to q_hi and the
// straight segment q_lo → q_hi differ by the closed loop L_k = chain − chord. With the
// Rosenhead–Moore kernel K(r) = r/(|r|²+δ²)^{3/2} = −∇φ, φ = (|r|²+δ²)^{-1/2}, Stokes' theorem
// turns the loop's velocity into an integral over any surface Σ spanning it,
//   v_loop(x) = −Γ/(4π) ∮ ∇φ × dq = −Γ/(4π) ∫_Σ (n ∇²φ − ∇∇φ n) dA,
// and |n ∇²φ − ∇∇φ n| <= 2 (d² + 2δ²)/(d² + δ²)^{5/2} <= 2/d³, d the distance from x to Σ.
// Σ = the union of the children's surfaces and the triangle (q_lo, q_mid, q_hi) (q_mid where the
// children meet) spans the parent's loop and lies in the convex hull of the chain's vertices,
// hence inside the node's box; so S_k = S_left + S_right + area(q_lo, q_mid, q_hi) (0 for a
// leaf) and, with d_k the distance from x to the node's box,
//
//   |v_chain(x) − v_chord(x)| <= B_k(x) = |Γ|/(4π) · 2 S_k / d_k³        (rigorous, δ >= 0).
//
// A straight chain has S_k = 0: its chord is its exact sum (collinear segments telescope).
//
// Opening criterion: a node is used as its chord when B_k <= τ · s_k/L, the node's share (by
// length) of a tolerance τ on the whole polyline; since the used nodes are disjoint chains, the
// total error is then <= τ. Written without roots: d_k⁶ >= H_k · σ with H_k = (S_k L/s_k)² and
// σ = (|Γ|/(2πτ))²·... chosen by the caller (treeBiotSavart's `openScale`): for the funnel's
// swirl, τ = η |Γ|/(2π r̃) (η relative to the local swirl Γ/(2π r̃), r̃ the regularized distance
// to the core) gives σ = r̃²/η². Nodes are opened (children visited) otherwise; leaves are
// exact. The per-node bound is also returned (summed) for tests.
//
// Continuity: switching a node from "opened" to "chord" as x moves would make the field jump by
// up to the node's bound. Instead each node blends over a band: with q = d_k⁶/(H_k σ),
// w = 0 for q <= 1 (open), w = 1 for q >= 1 + kBlendBand (chord), w = smoothstep between, and the
// node contributes w · chord + (1 − w) · (its children, recursively). The result is C¹ in x
// (where the leaves are) and the error bound still holds (a convex combination of bounded
// errors; the chord is only used, weighted, where q > 1).
//
// Device code: the queries below are inside `omp declare target`, use a fixed-size explicit
// stack (kTreeStack entries: the depth of a DFS with both children pushed is at most
// log2(P) + 1), raw arrays and no recursion, and the summation order depends only on x and the
// tree (not on threads or devices).
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

namespace tf {

constexpr int kNodeStride = 16;
constexpr int kTreeStack = 64;
constexpr double kBlendBand = 1.0; // the chord's weight rises from 0 to 1 while d⁶ doubles

#pragma omp declare target

/// A segment tree as raw arrays (the host object SegmentTree<Real> owns them).
template <class Real> struct SegmentTreeView {
  int leaves = 0;   ///< P (0: no tree)
  int segments = 0; ///< N
  double origin[3] = {0.0, 0.0, 0.0};
  const Real *nodes = nullptr; ///< kNodeStride × 2P (record 0 unused)
  const Real *vertices = nullptr; ///< SoA vertices relative to the origin (3 × (N + 1))
  const Real *tangents = nullptr; ///< SoA unit segment tangents (3 × N)
};

/// Squared distance from p (relative to the origin) to node k's box.
/// (Branch-free: max(lo − p, p − hi, 0) per axis, which the compiler turns into max
/// instructions; a branch per axis would be mispredicted half of the time in a traversal.)
inline double treeMax(double a, double b) { return a > b ? a : b; }
template <class Real>
inline double treeBoxDistance2(const Real *node, double px, double py, double pz) {
  const double ex = treeMax(treeMax(double(node[0]) - px, px - double(node[3])), 0.0);
  const double ey = treeMax(treeMax(double(node[1]) - py, py - double(node[4])), 0.0);
  const double ez = treeMax(treeMax(double(node[2]) - pz, pz - double(node[5])), 0.0);
  return ex * ex + ey * ey + ez * ez;
}
/// The same in the records' own precision (the Biot–Savart criterion needs no exact bound).
template <class Real> inline Real treeMaxR(Real a, Real b) { return a > b ? a : b; }
template <class Real>
inline Real treeBoxDistance2R(const Real *node, Real px, Real py, Real pz) {
  const Real ex = treeMaxR(treeMaxR(node[0] - px, px - node[3]), Real(0));
  const Real ey = treeMaxR(treeMaxR(node[1] - py, py - node[4]), Real(0));
  const Real ez = treeMaxR(treeMaxR(node[2] - pz, pz - node[5]), Real(0));
  return ex * ex + ey * ey + ez * ez;
}

/// The regularized Biot–Savart sum of the straight segment (A, t, ℓ) of record `node` at p
/// (relative to the origin), times w, into v (without the factor −Γ/(4π)): theory.md §2.3's closed
/// form with r1 = r0 − ℓ t, c = r0 × t (= r1 × t), bracket (r0·t)/s0 − (r1·t)/s1 over h².
template <class Real>
inline void treeChordAdd(const Real *node, Real px, Real py, Real pz, Real delta2, Real w,
                         Real &vx, Real &vy, Real &vz) {
  const Real tx = node[9], ty = node[10], tz = node[11], len = node[12];
  const Real r0x = px - node[6], r0y = py - node[7], r0z = pz - node[8];
  const Real r1x = r0x - len * tx, r1y = r0y - len * ty, r1z = r0z - len * tz;
  const Real cx = r0y * tz - r0z * ty, cy = r0z * tx - r0x * tz, cz = r0x * ty - r0y * tx;
  const Real h2 = cx * cx + cy * cy + cz * cz + delta2;
  const Real s0 = std::sqrt(r0x * r0x + r0y * r0y + r0z * r0z + delta2);
  const Real s1 = std::sqrt(r1x * r1x + r1y * r1y + r1z * r1z + delta2);
  const Real a0 = r0x * tx + r0y * ty + r0z * tz;
  const Real a1 = r1x * tx + r1y * ty + r1z * tz;
  // (+ a tiny number: no 0/0 on a zero-length record or, with δ = 0, on the segment's line,
  // where c = 0 makes the term vanish; no branch.)
  const Real k = w * (a0 * s1 - a1 * s0) / (s0 * s1 * h2 + Real(1e-30));
  vx += k * cx;
  vy += k * cy;
  vz += k * cz;
}

/// The exact regularized Biot–Savart kernel sum (WITHOUT −Γ/(4π)) of the polyline segments
/// [lo, hi) at p, from structure-of-arrays vertices (x of all vertices, then y, then z: X, Y =
/// X + nv, Z = Y + nv) and unit segment tangents (TX, TY = TX + ns, TZ = TY + ns), times w,
/// added to acc[3]. Per chunk of kRangeChunk segments: first s_k = √(|p − q_k|² + δ²) for the
/// chunk's vertices (each shared by its two segments: one root per segment instead of two),
/// then, in a branch-free loop the compiler vectorizes,
///   k_j = (a0 s_{j+1} − a1 s_j) / (s_j s_{j+1} h² + tiny),  a0 = r0·t, a1 = r1·t, c = r0 × t
/// (theory.md §2.3's closed form; "+ tiny" only avoids 0/0 with δ = 0 at a vertex, where c = 0);
/// the terms are summed in four fixed lanes (segment j into lane j mod 4, lanes added pairwise
/// at the end), so the order of the additions is set by this code, not by the vector width,
/// the thread count or the device. Segments incident on vertex `skip` (j == skip or
/// j + 1 == skip) get weight 0 (the core's self-induction, whose local part is LIA), and so
/// does the segment ending at vertex `skipEnd` (j + 1 == skipEnd: the closing segment of a ring
/// stored as an open polyline with its first vertex repeated at the end); negative values leave
/// none out.
constexpr int kRangeChunk = 32;
/// The terms k_j c_j of one chunk of soaRangeAdd (below), into kx, ky, kz; with LeavesOut,
/// segments incident on vertex `skip` and the one ending at `skipEnd` get weight 0.
template <class Real, bool LeavesOut>
inline void soaChunkTerms(const Real *x, const Real *y, const Real *z, const Real *tx,
                          const Real *ty, const Real *tz, const Real *sv, int m, int base,
                          Real px, Real py, Real pz, Real delta2, Real w, int skip, int skipEnd,
                          Real tiny, Real *kx, Real *ky, Real *kz) {
  for (int j = 0; j < m; ++j) {
    const Real r0x = px - x[j], r0y = py - y[j], r0z = pz - z[j];
    const Real r1x = px - x[j + 1], r1y = py - y[j + 1], r1z = pz - z[j + 1];
    const Real cx = r0y * tz[j] - r0z * ty[j], cy = r0z * tx[j] - r0x * tz[j],
               cz = r0x * ty[j] - r0y * tx[j];
    const Real h2 = cx * cx + cy * cy + cz * cz + delta2;
    const Real a0 = r0x * tx[j] + r0y * ty[j] + r0z * tz[j];
    const Real a1 = r1x * tx[j] + r1y * ty[j] + r1z * tz[j];
    Real wj = w;
    if (LeavesOut) {
      const int g = base + j;
      wj = (g == skip || g + 1 == skip || g + 1 == skipEnd) ? Real(0) : w;
    }
    const Real k = wj * (a0 * sv[j + 1] - a1 * sv[j]) / (sv[j] * sv[j + 1] * h2 + tiny);
    kx[j] = k * cx;
    ky[j] = k * cy;
    kz[j] = k * cz;
  }
}
template <class Real>
inline void soaRangeAdd(const Real *X, int nv, const Real *TX, int ns, int lo, int hi, Real px,
                        Real py, Real pz, Real delta2, Real w, int skip, int skipEnd,
                        Real acc[3]) {
  const Real *Y = X + nv, *Z = Y + nv;
  const Real *TY = TX + ns, *TZ = TY + ns;
  const Real tiny = sizeof(Real) == sizeof(float) ? Real(1e-30) : Real(1e-300);
  Real ax[4] = {0, 0, 0, 0}, ay[4] = {0, 0, 0, 0}, az[4] = {0, 0, 0, 0};
  for (int base = lo; base < hi; base += kRangeChunk) {
    const int m = hi - base < kRangeChunk ? hi - base : kRangeChunk;
    const Real *x = X + base, *y = Y + base, *z = Z + base;
    const Real *tx = TX + base, *ty = TY + base, *tz = TZ + base;
    Real sv[kRangeChunk + 1];
    for (int k = 0; k <= m; ++k) {
      const Real dx = px - x[k], dy = py - y[k], dz = pz - z[k];
      sv[k] = std::sqrt(dx * dx + dy * dy + dz * dz + delta2);
    }
    Real kx[kRangeChunk + 4], ky[kRangeChunk + 4], kz[kRangeChunk + 4];
    // The per-segment weight test only in a chunk that holds a left-out segment (the same
    // weights: w everywhere else); the funnel's swirl has none.
    const bool leavesOut = (skip >= base && skip <= base + m) ||
                           (skipEnd > base && skipEnd <= base + m);
    if (leavesOut)
      soaChunkTerms<Real, true>(x, y, z, tx, ty, tz, sv, m, base, px, py, pz, delta2, w, skip,
                                skipEnd, tiny, kx, ky, kz);
    else
      soaChunkTerms<Real, false>(x, y, z, tx, ty, tz, sv, m, base, px, py, pz, delta2, w, skip,
                                 skipEnd, tiny, kx, ky, kz);
    const int m4 = (m + 3) & ~3;
    for (int j = m; j < m4; ++j)
      kx[j] = ky[j] = kz[j] = Real(0);
    for (int j = 0; j < m4; j += 4) {
      // Lane l adds only to ax[l] (no reduction across lanes: the order stays this code's).
#pragma omp simd
      for (int l = 0; l < 4; ++l) {
        ax[l] += kx[j + l];
        ay[l] += ky[j + l];
        az[l] += kz[j + l];
      }
    }
  }
  acc[0] += (ax[0] + ax[1]) + (ax[2] + ax[3]);
  acc[1] += (ay[0] + ay[1]) + (ay[2] + ay[3]);
  acc[2] += (az[0] + az[1]) + (az[2] + az[3]);
}

/// Σ of the regularized Biot–Savart kernel of the tree's segments at x (absolute), near nodes
/// exact and far ones by their chords (criterion and blending at the top of this file), into
/// s[3] WITHOUT the factor −Γ/(4π). `openScale` is σ of d⁶ >= H σ (<= 0: every node is opened,
/// i.e. the exact sum). A node of at most `bucket` segments that has to be opened is summed
/// exactly over its segments at once (soaRangeAdd) instead of being descended. `skip` and
/// `skipEnd` as in soaRangeAdd (x = vertex `skip` lies in every node holding it, at box
/// distance 0, so such a node is never replaced by its chord). When `bound` is not null, Σ w · 2 S_k/d_k³ over the chords used is
/// added to it (the error bound, also without |Γ|/(4π)).
template <class Real>
inline void treeBiotSavart(const SegmentTreeView<Real> &tree, const double x[3], double delta2,
                           double openScale, int bucket, int skip, int skipEnd, double s[3],
                           double *bound) {
  const Real *nodes = tree.nodes;
  const int leaves = tree.leaves, segments = tree.segments;
  const Real px = Real(x[0] - tree.origin[0]), py = Real(x[1] - tree.origin[1]),
             pz = Real(x[2] - tree.origin[2]), d2r = Real(delta2);
  Real vx = 0, vy = 0, vz = 0;
  int stackNode[kTreeStack], stackSize[kTreeStack];
  Real stackWeight[kTreeStack];
  int top = 0;
  stackNode[0] = 1;
  stackSize[0] = leaves;
  stackWeight[0] = Real(1);
  top = 1;
  while (top > 0) {
    --top;
    const int k = stackNode[top], size = stackSize[top];
    Real w = stackWeight[top];
    const Real *node = nodes + std::size_t(k) * kNodeStride;
    if (openScale > 0.0 && size > 1) {
      const double d2 = double(treeBoxDistance2R(node, px, py, pz));
      const double need = double(node[14]) * openScale; // H σ
      const double d6 = d2 * d2 * d2;
      if (d6 > need) {
        double a = 1.0;
        if (d6 < need * (1.0 + kBlendBand)) {
          const double q = (d6 - need) / (need * kBlendBand);
          a = q * q * (3.0 - 2.0 * q);
        }
        treeChordAdd(node, px, py, pz, d2r, Real(a) * w, vx, vy, vz);
        if (bound && node[13] > Real(0))
          *bound += double(w) * a * 2.0 * double(node[13]) / (d2 * std::sqrt(d2));
        if (a >= 1.0)
          continue;
        w = w * Real(1.0 - a);
      }
    }
    if (size <= bucket || size == 1) { // exact over the node's segments
      const int lo = (k - leaves / size) * size;
      const int hi = lo + size < segments ? lo + size : segments;
      Real acc[3] = {vx, vy, vz};
      soaRangeAdd(tree.vertices, segments + 1, tree.tangents, segments, lo, hi, px, py, pz, d2r,
                  w, skip, skipEnd, acc);
      vx = acc[0];
      vy = acc[1];
      vz = acc[2];
      continue;
    }
    // Open: push the non-empty children (right first, so the left chain is summed first).
    const int c = 2 * k, half = size / 2;
    const Real *right = nodes + std::size_t(c + 1) * kNodeStride;
    if (right[0] <= right[3] && top < kTreeStack) {
      stackNode[top] = c + 1;
      stackSize[top] = half;
      stackWeight[top] = w;
      ++top;
    }
    if (top < kTreeStack) {
      stackNode[top] = c;
      stackSize[top] = half;
      stackWeight[top] = w;
      ++top;
    }
  }
  s[0] = double(vx);
  s[1] = double(vy);
  s[2] = double(vz);
}

#pragma omp end declare target

// ---- Host side ------------------------------------------------------------------------------

/// The owner of a segment tree's records, rebuilt in O(N) from a polyline (reusing its
/// capacity: no allocation once the segment count is steady).
template <class Real> class SegmentTree {
public:
  /// Builds the tree of the open polyline of `nVertices` points, xyz interleaved (>= 2; fewer
  /// gives an empty tree). The origin is the centre of the vertices' bounding box.
  void build(const double *xyz, int nVertices);
  /// The same from three coordinate arrays (SoA).
  void build(const double *x, const double *y, const double *z, int nVertices);

  SegmentTreeView<Real> view() const;
  const std::vector<Real> &records() const { return nodes_; }
  int leaves() const { return leaves_; }

private:
  std::vector<Real> nodes_, vertices_, tangents_;
  std::vector<double> boxD_, area_, length_, scratch_; // build scratch, kept for its capacity
  std::vector<int> first_, last_;
  int leaves_ = 0, segments_ = 0;
  double origin_[3] = {0.0, 0.0, 0.0};
};

extern template class SegmentTree<float>;
extern template class SegmentTree<double>;

} // namespace tf
