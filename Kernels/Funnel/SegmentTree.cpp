// TwisterForge engine: host-side build of the segment tree (layout and error bound in
// SegmentTree.h). O(N) per build: one pass over the leaves, one over the internal nodes.
#include "Funnel/SegmentTree.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tf {

namespace {

template <class Real> Real roundDown(double v) {
  Real r = Real(v);
  if (double(r) > v)
    r = std::nextafter(r, -std::numeric_limits<Real>::infinity());
  return r;
}

template <class Real> Real roundUp(double v) {
  Real r = Real(v);
  if (double(r) < v)
    r = std::nextafter(r, std::numeric_limits<Real>::infinity());
  return r;
}

double triangleArea(const double *a, const double *b, const double *c) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double w[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                       u[0] * v[1] - u[1] * v[0]};
  return 0.5 * std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
}

} // namespace

template <class Real> void SegmentTree<Real>::build(const double *xyz, int nVertices) {
  if (nVertices < 2) {
    nodes_.clear();
    leaves_ = segments_ = 0;
    return;
  }
  const int n = nVertices - 1;
  int p = 1;
  while (p < n)
    p *= 2;
  leaves_ = p;
  segments_ = n;
  nodes_.assign(std::size_t(2 * p) * kNodeStride, Real(0));

  double lo[3] = {xyz[0], xyz[1], xyz[2]}, hi[3] = {xyz[0], xyz[1], xyz[2]};
  for (int i = 1; i <= n; ++i)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], xyz[3 * i + k]);
      hi[k] = std::max(hi[k], xyz[3 * i + k]);
    }
  double extent = 0.0;
  for (int k = 0; k < 3; ++k) {
    origin_[k] = 0.5 * (lo[k] + hi[k]);
    extent = std::max(extent, hi[k] - lo[k]);
  }
  // Boxes are padded by this much (beyond the outward rounding to Real) so that a box
  // distance is a strict lower bound of the distance to the segments computed in absolute
  // double coordinates (CoreCurve.h's nearest-segment search relies on it).
  const double pad = 1e-7 * extent + 1e-9;
  const Real huge = std::numeric_limits<Real>::max() / Real(4);

  // Per node, in double while building: box, first/last vertex index, area, length.
  // (Member scratch, resized without shrinking: no allocation once the size is steady.)
  std::vector<double> &boxD = boxD_, &area = area_, &length = length_;
  std::vector<int> &first = first_, &last = last_;
  boxD.resize(std::size_t(2 * p) * 6);
  area.assign(std::size_t(2 * p), 0.0);
  length.assign(std::size_t(2 * p), 0.0);
  first.assign(std::size_t(2 * p), 0);
  last.assign(std::size_t(2 * p), 0);
  auto vertex = [&](int i) { return xyz + 3 * i; };

  for (int j = 0; j < p; ++j) {
    const int k = p + j;
    double *b = &boxD[std::size_t(k) * 6];
    if (j >= n) {
      first[k] = -1;
      continue;
    }
    const double *a = vertex(j), *c = vertex(j + 1);
    for (int d = 0; d < 3; ++d) {
      b[d] = std::min(a[d], c[d]);
      b[3 + d] = std::max(a[d], c[d]);
    }
    first[k] = j;
    last[k] = j + 1;
    const double e[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    length[k] = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
  }
  for (int k = p - 1; k >= 1; --k) {
    const int l = 2 * k, r = 2 * k + 1;
    double *b = &boxD[std::size_t(k) * 6];
    if (first[l] < 0) {
      first[k] = -1;
      continue;
    }
    first[k] = first[l];
    if (first[r] < 0) {
      last[k] = last[l];
      std::copy(&boxD[std::size_t(l) * 6], &boxD[std::size_t(l) * 6] + 6, b);
      area[k] = area[l];
      length[k] = length[l];
      continue;
    }
    last[k] = last[r];
    const double *bl = &boxD[std::size_t(l) * 6], *br = &boxD[std::size_t(r) * 6];
    for (int d = 0; d < 3; ++d) {
      b[d] = std::min(bl[d], br[d]);
      b[3 + d] = std::max(bl[3 + d], br[3 + d]);
    }
    // The parent's loop = left loop + right loop + triangle (q_first, q_mid, q_last).
    area[k] = area[l] + area[r] + triangleArea(vertex(first[k]), vertex(last[l]), vertex(last[k]));
    length[k] = length[l] + length[r];
  }
  const double total = length[1];

  // The SoA copies for the exact sums over runs of segments (soaRangeAdd).
  vertices_.resize(3 * std::size_t(n + 1));
  tangents_.resize(3 * std::size_t(n));
  for (int i = 0; i <= n; ++i)
    for (int d = 0; d < 3; ++d)
      vertices_[std::size_t(d) * (n + 1) + i] = Real(xyz[3 * i + d] - origin_[d]);
  for (int j = 0; j < n; ++j) {
    const double *a = vertex(j), *c = vertex(j + 1);
    const double e[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double len = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    for (int d = 0; d < 3; ++d)
      tangents_[std::size_t(d) * n + j] = Real(len > 0.0 ? e[d] / len : 0.0);
  }

  for (int k = 1; k < 2 * p; ++k) {
    Real *rec = &nodes_[std::size_t(k) * kNodeStride];
    if (first[k] < 0) {
      rec[0] = rec[1] = rec[2] = huge;
      rec[3] = rec[4] = rec[5] = -huge;
      continue;
    }
    const double *b = &boxD[std::size_t(k) * 6];
    for (int d = 0; d < 3; ++d) {
      rec[d] = roundDown<Real>(b[d] - origin_[d] - pad);
      rec[3 + d] = roundUp<Real>(b[3 + d] - origin_[d] + pad);
    }
    const double *a = vertex(first[k]), *c = vertex(last[k]);
    const double e[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double len = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    for (int d = 0; d < 3; ++d) {
      rec[6 + d] = Real(a[d] - origin_[d]);
      rec[9 + d] = Real(len > 0.0 ? e[d] / len : 0.0);
    }
    rec[12] = Real(len);
    rec[13] = Real(area[k]);
    const double h = length[k] > 0.0 ? area[k] * total / length[k] : 0.0;
    rec[14] = Real(h * h);
    rec[15] = Real(length[k]);
  }
}

template <class Real>
void SegmentTree<Real>::build(const double *x, const double *y, const double *z, int nVertices) {
  scratch_.resize(3 * std::size_t(std::max(nVertices, 0)));
  for (int i = 0; i < nVertices; ++i) {
    scratch_[3 * i] = x[i];
    scratch_[3 * i + 1] = y[i];
    scratch_[3 * i + 2] = z[i];
  }
  build(scratch_.data(), nVertices);
}

template <class Real> SegmentTreeView<Real> SegmentTree<Real>::view() const {
  SegmentTreeView<Real> v;
  v.leaves = leaves_;
  v.segments = segments_;
  for (int k = 0; k < 3; ++k)
    v.origin[k] = origin_[k];
  v.nodes = leaves_ > 0 ? nodes_.data() : nullptr;
  v.vertices = leaves_ > 0 ? vertices_.data() : nullptr;
  v.tangents = leaves_ > 0 ? tangents_.data() : nullptr;
  return v;
}

template class SegmentTree<float>;
template class SegmentTree<double>;

} // namespace tf
