// The accelerations of theory.md §8.2 against the plain computations they replace:
//  * the segment tree's nearest segment and the precomputed span coefficients give the SAME
//    closest point as the linear scan (bit for bit);
//  * the vectorized exact Biot–Savart sums (funnel swirl, core self-induction) equal the
//    per-segment sums of BiotSavart.h to round-off;
//  * the tree's approximate swirl (near segments exact, far chains by their chords) stays
//    within its stated error bound and within 1e-3 of the exact swirl over many random
//    points, and is continuous across the blending bands;
//  * the core's tree (long cores) stays within its bound;
//  * results do not depend on the thread count, and rebuilding a snapshot allocates nothing.
// Timings are not tested here (Testing/Benchmark, Documentation/performance.md).
#include "Core/BiotSavart.h"
#include "Core/CurveResampling.h"
#include "Core/Filament.h"
#include "Funnel/FunnelFlow.h"
#include "Core/LocalInduction.h"
#include "Particles/ParticleKernels.h"
#include "Particles/Particles.h"
#include "Funnel/ProfileKeyframes.h"
#include "Funnel/SegmentTree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

using namespace tf;

namespace {

Vec3 toVec(const double *p) { return Vec3(p[0], p[1], p[2]); }

/// The rope tornado of Data/scenes/default.json, resampled into `segments`.
Filament ropeCore(int segments) {
  Filament f;
  const std::vector<Vec3> pts = {
      {0, 0, 0}, {40, 10, 250}, {150, 60, 520}, {210, 140, 800}, {200, 220, 1000}};
  f.points = resampleCurve(pts, CurveInterpolation::Spline, false, segments);
  return f;
}

/// A core that comes back near itself: a half ring of radius 200 m standing on the ground,
/// its feet 400 m apart (the far segments of one leg are near the other's funnel).
Filament archCore(int segments) {
  Filament f;
  for (int i = 0; i <= segments; ++i) {
    const double phi = kPi * i / segments;
    f.points.emplace_back(200.0 * std::cos(phi), 30.0 * std::sin(2.0 * phi), 200.0 * std::sin(phi));
  }
  return f;
}

Filament straightCore(int segments) {
  Filament f;
  for (int i = 0; i <= segments; ++i)
    f.points.emplace_back(0.0, 0.0, 1000.0 * i / segments);
  return f;
}

FilamentParams coreParams(const Filament &f, int segments) {
  FilamentParams p;
  p.circulation = 25000.0;
  const double length = polylineLength(f.points, false);
  p.coreRadius = std::min(0.0005 * length, 0.1 * length / segments);
  return p;
}

ProfileKeyframes ropeProfile() {
  return ProfileKeyframes(
      {ProfileKeyframes::Keyframe{0.0, {{0.0, 35.0}, {150.0, 28.0}, {500.0, 40.0}, {1000.0, 90.0}}}});
}

FunnelSettings funnel(SwirlMode swirl) {
  FunnelSettings s;
  s.alpha = 50.0;
  s.swirl = swirl;
  return s;
}

/// Random points around the core: a random arc length (a little beyond the ends too), a
/// random direction perpendicular to the chord there, r from 0.1 m to 2.5 f with f = 40..90 m.
std::vector<Vec3> pointsAround(const Filament &f, int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> out;
  const std::size_t n = f.points.size();
  for (int k = 0; k < count; ++k) {
    const double s = -0.05 + 1.1 * u(rng);
    const double at = std::clamp(s, 0.0, 1.0) * double(n - 1);
    const std::size_t j = std::min(std::size_t(at), n - 2);
    const Vec3 a = f.points[j], b = f.points[j + 1];
    const Vec3 t = glm::normalize(b - a);
    Vec3 e1 = glm::normalize(glm::cross(t, std::abs(t.z) < 0.9 ? Vec3(0, 0, 1) : Vec3(1, 0, 0)));
    const Vec3 e2 = glm::cross(t, e1);
    const double phi = 2.0 * kPi * u(rng);
    const double r = 0.1 + 200.0 * u(rng) * u(rng);
    Vec3 x = a + (at - double(j)) * (b - a) + (s - std::clamp(s, 0.0, 1.0)) * 1000.0 * t +
             r * (std::cos(phi) * e1 + std::sin(phi) * e2);
    if (x.z < 0.0)
      x.z = -x.z; // the air is above the ground
    out.push_back(x);
  }
  return out;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

} // namespace

// ---- Closest point: the tree gives exactly what the scan gives --------------------------------

namespace {
/// The reference: the linear scan's nearest segment (lowest index on ties), its squared distance
/// and foot.
int scanNearest(const FlowField &ff, const double p[3], double &d2Out, double &sOut) {
  int best = 0;
  double bd2 = 1e300, bs = 0.0;
  for (int j = 0; j < ff.nVertices - 1; ++j) {
    double s;
    const double d2 = corePolylineDistance2(ff, j, p, s);
    if (d2 < bd2) {
      bd2 = d2;
      best = j;
      bs = s;
    }
  }
  d2Out = bd2;
  sOut = bs;
  return best;
}
} // namespace

TEST(SegmentTree, NearestSegmentIsTheScansBitForBit) {
  for (int segments : {1, 2, 3, 7, 64, 100, 1024}) {
    for (int shape = 0; shape < 3; ++shape) {
      const Filament f = shape == 0 ? ropeCore(segments)
                                    : (shape == 1 ? archCore(segments) : straightCore(segments));
      FlowFieldStorage storage;
      const FlowField ff = makeFlowField(storage, f, coreParams(f, segments),
                                         funnel(SwirlMode::Local), ropeProfile(), 0.0);
      ASSERT_GE(ff.treeLeaves, segments);
      std::vector<Vec3> points = pointsAround(f, 3000, 11u + unsigned(segments));
      // Far away, on vertices (ties between two segments), on the core itself.
      points.push_back(Vec3(5000.0, -3000.0, 2000.0));
      for (std::size_t i = 0; i < f.points.size(); i += 7)
        points.push_back(f.points[i]);
      points.push_back(0.5 * (f.points[0] + f.points[1]));
      for (const Vec3 &x : points) {
        const double p[3] = {x.x, x.y, x.z};
        double scanD2, scanS;
        const int scan = scanNearest(ff, p, scanD2, scanS);
        double d2, s;
        const int tree = coreTreeNearestSegment(ff, p, d2, s);
        ASSERT_EQ(tree, scan) << segments << " " << shape << " " << x.x << " " << x.y << " " << x.z;
        ASSERT_TRUE(sameBits(d2, scanD2));
        ASSERT_TRUE(sameBits(s, scanS));
      }
    }
  }
}

TEST(SegmentTree, ClosestPointAndFlowAreUnchangedBitForBit) {
  // The snapshot's accelerations (tree, span coefficients) against the same snapshot without
  // them: the same closest point and the same local-swirl velocity, to the bit.
  for (int segments : {5, 64, 300}) {
    const Filament f = ropeCore(segments);
    FlowFieldStorage storage;
    const FlowField fast = makeFlowField(storage, f, coreParams(f, segments),
                                         funnel(SwirlMode::Local), ropeProfile(), 0.0);
    FlowField plain = fast;
    plain.spanCoefficients = nullptr;
    plain.treeNodes = nullptr;
    plain.treeLeaves = 0;
    plain.curveDeviation = -1.0; // every candidate span searched
    for (const Vec3 &x : pointsAround(f, 2000, 3u)) {
      const CorePoint a = coreClosestPoint(fast, x.x, x.y, x.z);
      const CorePoint b = coreClosestPoint(plain, x.x, x.y, x.z);
      ASSERT_EQ(a.span, b.span);
      ASSERT_TRUE(sameBits(a.u, b.u) && sameBits(a.z, b.z));
      for (int k = 0; k < 3; ++k)
        ASSERT_TRUE(sameBits(a.point[k], b.point[k]) && sameBits(a.tangent[k], b.tangent[k]));
      const FlowSample fa = flowVelocity(fast, x.x, x.y, x.z);
      const FlowSample fb = flowVelocity(plain, x.x, x.y, x.z);
      for (int k = 0; k < 3; ++k)
        ASSERT_TRUE(sameBits(fa.velocity[k], fb.velocity[k]));
    }
  }
}

// ---- Skipped spans: the curve's deviation from its chords -------------------------------------

TEST(SpanSkip, CurveDeviationBoundsEverySpansDistanceFromItsChord) {
  // FlowField::curveDeviation against the span-to-chord distance sampled at 1001 points of
  // every span; the bound must hold, and be useful: u(u − 1)(a + b u) is bounded by u(1 − u)
  // <= 1/4 times |a + b u| at its larger end, so for smooth cores (a ≈ a + b) the sampled
  // maximum is close to it (measured: 0.89 of it for 16 rope segments, 0.97 for 64).
  for (const Filament &f : {ropeCore(64), ropeCore(16), archCore(24), archCore(160)}) {
    const int segments = int(f.points.size()) - 1;
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, f, coreParams(f, segments),
                                       funnel(SwirlMode::Local), ropeProfile(), 0.0);
    ASSERT_GT(ff.curveDeviation, 0.0);
    double worst = 0.0;
    for (int j = 0; j < segments; ++j)
      for (int i = 0; i <= 1000; ++i) {
        const double u = i / 1000.0;
        double c[3], d1[3];
        coreSpanEval(ff, j, u, c, d1);
        double e2 = 0.0;
        for (int k = 0; k < 3; ++k) {
          const double chord = ff.core[3 * j + k] + u * (ff.core[3 * j + 3 + k] - ff.core[3 * j + k]);
          e2 += (c[k] - chord) * (c[k] - chord);
        }
        worst = std::max(worst, std::sqrt(e2));
      }
    EXPECT_LE(worst, ff.curveDeviation) << segments;
    EXPECT_GE(worst, 0.8 * ff.curveDeviation) << segments;
  }
}

TEST(SpanSkip, ClosestPointIsTheFullSearchsBitForBitAndSkipsMostNeighbours) {
  // The closest point with the skip (curveDeviation known) against the same snapshot searching
  // all three candidate spans (curveDeviation = −1), over points around a gently curved rope
  // and a strongly curved arch, near the axis and far from it, including the concave side of
  // vertices; and the skip must actually happen for most neighbouring spans of the rope.
  long skipped = 0, neighbours = 0;
  for (const Filament &f : {ropeCore(64), archCore(24), archCore(160), straightCore(10)}) {
    const int segments = int(f.points.size()) - 1;
    FlowFieldStorage storage;
    const FlowField fast = makeFlowField(storage, f, coreParams(f, segments),
                                         funnel(SwirlMode::Local), ropeProfile(), 0.0);
    FlowField full = fast;
    full.curveDeviation = -1.0;
    for (const Vec3 &x : pointsAround(f, 4000, 11u)) {
      const CorePoint a = coreClosestPoint(fast, x.x, x.y, x.z);
      const CorePoint b = coreClosestPoint(full, x.x, x.y, x.z);
      ASSERT_EQ(a.span, b.span) << x.x << " " << x.y << " " << x.z;
      ASSERT_TRUE(sameBits(a.u, b.u) && sameBits(a.z, b.z));
      for (int k = 0; k < 3; ++k)
        ASSERT_TRUE(sameBits(a.point[k], b.point[k]) && sameBits(a.tangent[k], b.tangent[k]));
      if (segments != 64)
        continue;
      // Count the skips of the rope's neighbouring spans the way the kernel decides them.
      const double p[3] = {x.x, x.y, x.z};
      double d2, s;
      const int best = coreTreeNearestSegment(fast, p, d2, s);
      double bestD2;
      coreSpanClosest(fast, best, p, s, bestD2);
      for (int c = best - 1; c <= best + 1; c += 2) {
        if (c < 0 || c >= segments)
          continue;
        ++neighbours;
        double sc;
        const double chord2 = corePolylineDistance2(fast, c, p, sc);
        skipped += coreSpanCannotWin(fast, p, chord2, std::sqrt(bestD2)) ? 1 : 0;
      }
    }
  }
  EXPECT_GT(skipped, neighbours / 2) << skipped << " of " << neighbours;
}

TEST(SpanSkip, AChordsDistanceLessTheDeviationNeverExceedsItsSpans) {
  // What the skip relies on, at points where the curve bulges towards x (the concave side of
  // a 90-degree fold and of an arch): for every span j, its chord's distance less
  // curveDeviation is at most the span's own distance (sampled at 2001 points, then the best
  // sample refined by the span search), and a span that coreSpanCannotWin skips for a
  // distance D has no point nearer than D. Fails with curveDeviation = 0 (checked).
  Filament fold;
  for (int i = 0; i <= 6; ++i)
    fold.points.emplace_back(i <= 3 ? 0.0 : 100.0 * (i - 3), 0.0, i <= 3 ? 100.0 * i : 300.0);
  long bulging = 0;
  for (const Filament &f : {fold, archCore(12)}) {
    const int segments = int(f.points.size()) - 1;
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, f, coreParams(f, segments),
                                       funnel(SwirlMode::Local), ropeProfile(), 0.0);
    for (const Vec3 &x : pointsAround(f, 600, 17u)) {
      const double p[3] = {x.x, x.y, x.z};
      for (int j = 0; j < segments; ++j) {
        double s;
        const double chord2 = corePolylineDistance2(ff, j, p, s);
        double best2 = 1e300, bestU = 0.0;
        for (int i = 0; i <= 2000; ++i) {
          double c[3], d1[3];
          coreSpanEval(ff, j, i / 2000.0, c, d1);
          const double d2 = (c[0] - p[0]) * (c[0] - p[0]) + (c[1] - p[1]) * (c[1] - p[1]) +
                            (c[2] - p[2]) * (c[2] - p[2]);
          if (d2 < best2) {
            best2 = d2;
            bestU = i / 2000.0;
          }
        }
        double refined2;
        coreSpanClosest(ff, j, p, bestU, refined2);
        const double spanDistance = std::sqrt(std::min(best2, refined2));
        bulging += spanDistance < std::sqrt(chord2) ? 1 : 0;
        ASSERT_LE(std::sqrt(chord2) - ff.curveDeviation, spanDistance + 1e-9)
            << "span " << j << " at " << x.x << " " << x.y << " " << x.z;
        // A distance just below the span's: the span must not be skipped for it.
        EXPECT_FALSE(coreSpanCannotWin(ff, p, chord2, spanDistance * (1.0 - 1e-6)));
      }
    }
  }
  EXPECT_GT(bulging, 100); // the curve does come nearer than its chords at many points
}

namespace {
/// The x, y and z of points, as the particle arrays hold them.
struct Coordinates {
  std::vector<double> x, y, z;
};
Coordinates coordinatesOf(const std::vector<Vec3> &points) {
  Coordinates c;
  for (const Vec3 &q : points) {
    c.x.push_back(q.x);
    c.y.push_back(q.y);
    c.z.push_back(q.z);
  }
  return c;
}
} // namespace

// ---- Warm start: the hinted nearest segment is the search's ------------------------------------

namespace {
/// The exact distance from p to the nearest segment outside the window [c − H, c + H],
/// H = kHintHalfWidth.
double farDistance(const FlowField &ff, const double p[3], int c) {
  double lb = 1e300;
  for (int j = 0; j < ff.nVertices - 1; ++j) {
    if (j >= c - kHintHalfWidth && j <= c + kHintHalfWidth)
      continue;
    double s;
    lb = std::min(lb, std::sqrt(corePolylineDistance2(ff, j, p, s)));
  }
  return lb;
}
} // namespace

TEST(WarmStart, HintedNearestSegmentIsTheExhaustiveSearchs) {
  // Criterion (CoreCurve.h, coreHintNearest): the hint of x is its nearest segment j and a
  // lower bound D on the distance to every segment outside the window [j − H, j + H] (H = kHintHalfWidth); at x'
  // with δ = |x' − x| the window's nearest segment b (exact distances at x') is taken only
  // when d_b(x') < D − δ, since every distance moves by at most δ. Checked against the
  // exhaustive scan at x' for random points and displacements from 1 µm to 100 m, and for
  // adversarial points: on the bisector of two segments at a vertex (a tie inside the
  // window), on the core and on vertices, between the arch's legs (the far leg close),
  // far away, and NaN; chained hints (D less the distance moved) too.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  long used = 0, total = 0;
  for (int segments : {1, 2, 3, 7, 64, 300}) {
    for (int shape = 0; shape < 3; ++shape) {
      const Filament f = shape == 0 ? ropeCore(segments)
                                    : (shape == 1 ? archCore(segments) : straightCore(segments));
      FlowFieldStorage storage;
      FlowField tree = makeFlowField(storage, f, coreParams(f, segments),
                                     funnel(SwirlMode::Local), ropeProfile(), 0.0);
      FlowField scan = tree; // the hint from the scan (no tree) as well
      scan.treeNodes = nullptr;
      scan.treeLeaves = 0;
      std::vector<Vec3> points = pointsAround(f, 1500, 31u + unsigned(segments));
      for (std::size_t i = 0; i < f.points.size(); i += 3) {
        points.push_back(f.points[i]);
        if (i > 0 && i + 1 < f.points.size()) { // the bisector plane at vertex i, off the core
          const Vec3 a = glm::normalize(f.points[i] - f.points[i - 1]);
          const Vec3 b = glm::normalize(f.points[i + 1] - f.points[i]);
          Vec3 n = glm::cross(a, b);
          if (glm::length(n) < 1e-9)
            n = glm::cross(a, Vec3(1, 0, 0));
          points.push_back(f.points[i] + 37.0 * glm::normalize(glm::cross(n, a + b)));
        }
      }
      points.push_back(Vec3(0.0, 0.0, 150.0)); // between the arch's legs
      points.push_back(Vec3(5000.0, -3000.0, 2000.0));
      for (const FlowField *ff : {&tree, &scan}) {
        for (const Vec3 &x0 : points) {
          const double p[3] = {x0.x, x0.y, x0.z};
          CoreHint hint;
          double d2, s, sd2, ss;
          const int j = coreNearestSegmentHinted(*ff, p, d2, s, nullptr, &hint);
          ASSERT_EQ(j, scanNearest(*ff, p, sd2, ss));
          ASSERT_TRUE(sameBits(d2, sd2) && sameBits(s, ss));
          ASSERT_EQ(hint.segment, j);
          ASSERT_LE(hint.far, farDistance(*ff, p, j)); // a lower bound
          for (int trial = 0; trial < 6; ++trial) {
            const double scale = std::pow(10.0, -6.0 + 8.0 * (0.5 + 0.5 * u(rng)));
            const double q[3] = {p[0] + scale * u(rng), p[1] + scale * u(rng),
                                 p[2] + scale * u(rng)};
            CoreHint next;
            double hd2, hs;
            const int h = coreNearestSegmentHinted(*ff, q, hd2, hs, &hint, &next);
            const int e = scanNearest(*ff, q, sd2, ss);
            ASSERT_EQ(h, e) << segments << " " << shape << " " << scale;
            ASSERT_TRUE(sameBits(hd2, sd2) && sameBits(hs, ss));
            used += coreHintHolds(*ff, hint, q) ? 1 : 0;
            ++total;
            // The next hint (chained or fresh) is sound at q.
            ASSERT_LE(next.far, farDistance(*ff, q, next.segment));
            // … and a second hop from it too.
            const double q2[3] = {q[0] + 0.01 * u(rng), q[1] + 0.01 * u(rng), q[2]};
            const int h2 = coreNearestSegmentHinted(*ff, q2, hd2, hs, &next, nullptr);
            ASSERT_EQ(h2, scanNearest(*ff, q2, sd2, ss));
            ASSERT_TRUE(sameBits(hd2, sd2) && sameBits(hs, ss));
          }
        }
      }
      // NaN: never hinted, no crash.
      const double nan = std::nan("");
      const double pn[3] = {nan, 0.0, 0.0};
      CoreHint hint;
      hint.segment = 0;
      hint.far = 1.0;
      EXPECT_FALSE(coreHintHolds(tree, hint, pn));
    }
  }
  // The certificate must actually be taken often (else the test shows nothing) and not always.
  EXPECT_GT(used, total / 4);
  EXPECT_LT(used, total);
}

TEST(WarmStart, WindowDistancesAreThePolylineDistancesBitForBit) {
  // coreWindowDistances2 (the hint window's segments in one `omp simd` loop over the SoA
  // vertices) against corePolylineDistance2 one segment at a time: the same bits, for every
  // window of every core (the last windows take the one-at-a-time fallback), points near and
  // far, on a vertex, and a zero-length segment (its foot 0).
  long compared = 0;
  for (int segments : {1, 3, 7, 64}) {
    for (int shape = 0; shape < 3; ++shape) {
      Filament f = shape == 0 ? ropeCore(segments)
                              : (shape == 1 ? archCore(segments) : straightCore(segments));
      if (segments >= 7)
        f.points[3] = f.points[4]; // segment 3 of zero length
      FlowFieldStorage storage;
      const FlowField ff = makeFlowField(storage, f, coreParams(f, segments),
                                         funnel(SwirlMode::Local), ropeProfile(), 0.0);
      ASSERT_NE(ff.coreSoA, nullptr);
      FlowField plain = ff; // without the SoA vertices: the fallback for every window
      plain.coreSoA = nullptr;
      std::vector<Vec3> points = pointsAround(f, 200, 7u + unsigned(segments));
      points.push_back(f.points[f.points.size() / 2]);
      const int n = ff.nVertices - 1;
      for (const Vec3 &q : points) {
        const double x[3] = {q.x, q.y, q.z};
        for (int lo = 0; lo < n; ++lo) {
          const int hi = std::min(n - 1, lo + kHintWindow - 1);
          for (const FlowField *g : {&ff, static_cast<const FlowField *>(&plain)}) {
            double d2[kHintWindow], sv[kHintWindow];
            coreWindowDistances2(*g, lo, hi, x, d2, sv);
            for (int k = lo; k <= hi; ++k) {
              double s;
              const double e2 = corePolylineDistance2(ff, k, x, s);
              ASSERT_TRUE(sameBits(d2[k - lo], e2) && sameBits(sv[k - lo], s))
                  << segments << " " << shape << " window " << lo << " segment " << k;
              ++compared;
            }
          }
        }
      }
    }
  }
  EXPECT_GT(compared, 100000);
}

TEST(WarmStart, RK2StepIsTheUnhintedStepBitForBit) {
  // The particle step warm-starts its midpoint stage from its first stage: the same bits as
  // two plain flowVelocity calls, in both swirl modes, exact and tree swirl.
  struct Plain {
    static FlowSample sample(const FlowField &f, double x, double y, double z) {
      return flowVelocity(f, x, y, z);
    }
  };
  for (int segments : {7, 64, 400}) {
    for (int mode = 0; mode < 3; ++mode) {
      const Filament f = mode == 2 ? archCore(segments) : ropeCore(segments);
      FlowFieldStorage storage;
      FlowField ff = makeFlowField(storage, f, coreParams(f, segments),
                                   funnel(mode == 0 ? SwirlMode::Local : SwirlMode::BiotSavart),
                                   ropeProfile(), 0.0);
      ff.swirlTolerance = mode == 2 ? 5e-4 : 0.0;
      const std::vector<Vec3> pts = pointsAround(f, 2000, 41u);
      Coordinates c = coordinatesOf(pts);
      std::vector<double> &x = c.x, &y = c.y, &z = c.z;
      std::vector<double> px = x, py = y, pz = z;
      ParticleExecution exec;
      exec.threads = 2;
      for (int step = 0; step < 3; ++step) {
        funnelFlowKernels().advect(ff, 0.05, x.data(), y.data(), z.data(), pts.size(), exec);
        for (std::size_t i = 0; i < pts.size(); ++i)
          rk2MidpointStep<Plain>(ff, 0.05, px[i], py[i], pz[i]);
      }
      for (std::size_t i = 0; i < pts.size(); ++i)
        ASSERT_TRUE(sameBits(x[i], px[i]) && sameBits(y[i], py[i]) && sameBits(z[i], pz[i]))
            << segments << " " << mode << " " << i;
    }
  }
}

TEST(WarmStart, CoreMotionBoundsTheVertexDisplacement) {
  // CoreMotion::update: unknown (−1) at first and when the vertex count changes; otherwise at
  // least the largest vertex displacement, and only a round-off margin above it.
  const Filament f = ropeCore(64);
  const ProfileKeyframes profile = ropeProfile();
  FlowFieldStorage storage;
  CoreMotion motion;
  EXPECT_EQ(motion.update(makeFlowField(storage, f, coreParams(f, 64), funnel(SwirlMode::Local),
                                        profile, 0.0)),
            -1.0);
  Filament g = f;
  for (std::size_t i = 0; i < g.points.size(); ++i)
    g.points[i] += Vec3(0.01 * double(i % 5), -0.02 * std::sin(double(i)), i == 17 ? 0.7 : 0.0);
  double truth = 0.0;
  for (std::size_t i = 0; i < g.points.size(); ++i)
    truth = std::max(truth, glm::length(g.points[i] - f.points[i]));
  const double m =
      motion.update(makeFlowField(storage, g, coreParams(g, 64), funnel(SwirlMode::Local), profile, 0.0));
  EXPECT_GE(m, truth);
  EXPECT_LE(m, truth + 1e-5);
  const Filament h = ropeCore(65);
  EXPECT_EQ(motion.update(makeFlowField(storage, h, coreParams(h, 65), funnel(SwirlMode::Local),
                                        profile, 0.0)),
            -1.0);
  motion.reset();
  EXPECT_EQ(motion.update(makeFlowField(storage, h, coreParams(h, 65), funnel(SwirlMode::Local),
                                        profile, 0.0)),
            -1.0);
}

TEST(WarmStart, PersistentCertificatesHoldAcrossCoreMotionWithTheSameBits) {
  // The persistent hints' certificates over steps in which the core moves (by up to 5 cm a
  // step, as a tornado's core does at dt = 1 ms): the first stage's nearest segment comes from
  // the hint's window for most particles, and the positions are the bits of the step whose
  // hints carry their segments only (no bound: the searches run, seeded by them; the first
  // sample from the last midpoint's span, theory.md §4.4, in both).
  using Plain = FunnelFlowSampler; // (FunnelFlow.h)
  for (int segments : {64, 400}) {
    const Filament f0 = ropeCore(segments);
    const std::vector<Vec3> pts = pointsAround(f0, 3000, 5u);
    Coordinates c = coordinatesOf(pts);
    std::vector<double> &x = c.x, &y = c.y, &z = c.z;
    std::vector<double> px = x, py = y, pz = z;
    std::vector<ParticleHint> hints(pts.size()), segmentsOnly(pts.size());
    FlowFieldStorage storage;
    CoreMotion motion;
    ParticleExecution exec;
    exec.threads = 2;
    long certified = 0, tried = 0;
    for (int step = 0; step < 6; ++step) {
      Filament f = f0;
      for (std::size_t i = 0; i < f.points.size(); ++i) {
        const double h = f.points[i].z / 1000.0;
        f.points[i] += Vec3(0.05 * step * h, 0.03 * std::sin(0.3 * step + 3.0 * h), 0.0);
      }
      const FlowField ff = makeFlowField(storage, f, coreParams(f, segments),
                                         funnel(SwirlMode::Local), ropeProfile(), 0.0);
      const double m = motion.update(ff);
      EXPECT_EQ(m < 0.0, step == 0);
      for (std::size_t i = 0; i < pts.size(); ++i) {
        if (step > 0) { // would the first stage take its segment from the window?
          CoreHint in;
          in.segment = hints[i].segment;
          in.far = double(hints[i].far) - m;
          in.point[0] = x[i];
          in.point[1] = y[i];
          in.point[2] = z[i];
          const double p[3] = {x[i], y[i], z[i]};
          ++tried;
          certified += in.far > 0.0 && coreHintHolds(ff, in, p) ? 1 : 0;
        }
        segmentsOnly[i].far = 0.0f;
        rk2MidpointStep<Plain>(ff, 0.02, px[i], py[i], pz[i], &segmentsOnly[i], -1.0);
      }
      // The particle kernels' own hinted loop (2 threads).
      funnelFlowKernels().advectHinted(ff, 0.02, x.data(), y.data(), z.data(), hints.data(), m,
                                       pts.size(), exec);
      for (std::size_t i = 0; i < pts.size(); ++i)
        ASSERT_TRUE(sameBits(x[i], px[i]) && sameBits(y[i], py[i]) && sameBits(z[i], pz[i]) &&
                    hints[i].segment == segmentsOnly[i].segment)
            << segments << " step " << step << " " << i;
    }
    // With 64 segments (17 m) the window's neighbours are metres farther than the nearest
    // segment for r up to 200 m, and most certificates hold (measured: 81 %); with 400
    // (2.6 m) that slack is centimetres at these radii and most expire (measured 2 %: the
    // search runs, seeded, with the same result).
    if (segments == 64) {
      EXPECT_GT(certified, tried * 3 / 4) << certified << " of " << tried;
    }
  }
}

TEST(WarmStart, SegmentSegmentDistanceIsTheLeastOverBothSegments) {
  // Against a dense sampling of both segments: never above the sampled least distance, and
  // within the sampling's resolution of it; parallel, crossing, touching and degenerate pairs.
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int c = 0; c < 300; ++c) {
    double a0[3], a1[3], b0[3], b1[3];
    for (int k = 0; k < 3; ++k) {
      a0[k] = u(rng);
      a1[k] = c % 7 == 0 ? a0[k] : u(rng); // some points
      b0[k] = u(rng);
      b1[k] = c % 5 == 0 ? b0[k] + 0.5 * (a1[k] - a0[k]) : u(rng); // some parallel
    }
    if (c % 11 == 0)
      for (int k = 0; k < 3; ++k)
        b0[k] = a0[k] + 0.3 * (a1[k] - a0[k]); // touching
    double best = 1e300;
    const int n = 400;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) {
        double d = 0.0;
        for (int k = 0; k < 3; ++k) {
          const double q = (a0[k] + (a1[k] - a0[k]) * i / n) - (b0[k] + (b1[k] - b0[k]) * j / n);
          d += q * q;
        }
        best = std::min(best, d);
      }
    best = std::sqrt(best);
    const double got = segmentSegmentDistance(a0, a1, b0, b1);
    EXPECT_LE(got, best + 1e-12) << c;
    EXPECT_GE(got, best - 0.08) << c; // 20 / 400 m spacing: within 0.05·√2 of a sample
  }
}

TEST(WarmStart, LocalBoundOfAPersistentHintIsALowerBound) {
  // The persistent hint's bound in the next snapshot (ParticleKernels.h persistentGuess, with
  // CoreMotion's local bound): for points around a core that moves and bends by metres, never
  // above the true distance to the segments outside the window in the new core, never below
  // the bound the whole core's displacement alone gives, and well above it for many points.
  const int segments = 64;
  const Filament f0 = ropeCore(segments);
  const std::vector<Vec3> pts = pointsAround(f0, 4000, 9u);
  FlowFieldStorage s0, s1;
  Filament f1 = f0;
  for (std::size_t i = 0; i < f1.points.size(); ++i) { // up to 1.5 m, more near the middle
    const double h = f1.points[i].z / 1000.0;
    f1.points[i] += Vec3(1.5 * std::sin(kPi * h), 0.4 * std::sin(3.0 * h), 0.2 * h);
  }
  const FlowField a = makeFlowField(s0, f0, coreParams(f0, segments), funnel(SwirlMode::Local),
                                    ropeProfile(), 0.0);
  FlowField b = makeFlowField(s1, f1, coreParams(f1, segments), funnel(SwirlMode::Local),
                              ropeProfile(), 0.0);
  CoreMotion motion;
  EXPECT_LT(motion.update(a), 0.0);
  const double m = motion.update(b);
  ASSERT_GT(m, 1.0);
  ASSERT_NE(motion.segmentBounds(), nullptr);
  b.hintBounds = motion.segmentBounds();
  FlowField global = b;
  global.hintBounds = nullptr;
  int better = 0, certified = 0;
  for (const Vec3 &q : pts) {
    const double p[3] = {q.x, q.y, q.z};
    double d2, sj;
    const int j = scanNearest(a, p, d2, sj);
    ParticleHint hint;
    hint.segment = j;
    hint.far = float(farDistance(a, p, j) * (1.0 - 1e-6)); // a true bound in the old core
    CoreHint local, plain;
    persistentGuess(b, hint, m, q.x, q.y, q.z, local);
    persistentGuess(global, hint, m, q.x, q.y, q.z, plain);
    const double truth = farDistance(b, p, j);
    EXPECT_LE(local.far, truth) << q.x << " " << q.y << " " << q.z;
    EXPECT_GE(local.far, plain.far);
    better += local.far > plain.far + 0.1 ? 1 : 0;
    certified += local.far > 0.0 && coreHintHolds(b, local, p) ? 1 : 0;
  }
  // Measured: 28 % of the points (r up to 200 m and beyond the ends: far from the core the
  // far segments' distance is no help) gain more than 0.1 m.
  EXPECT_GT(better, int(pts.size()) / 5) << better;
  EXPECT_GT(certified, int(pts.size()) / 2) << certified;

  // A hairpin: the nearest segments outside a point's window may be on the other leg, far
  // along the core. That leg moves 15 m closer while the point's own leg stays: the bound must
  // follow the other leg's distance in the new core, not the near segments' (zero) motion.
  Filament h0;
  for (int i = 0; i <= 30; ++i)
    h0.points.emplace_back(0.0, 0.0, 10.0 * i);
  for (int i = 1; i < 10; ++i) {
    const double phi = kPi * i / 10.0;
    h0.points.emplace_back(25.0 - 25.0 * std::cos(phi), 0.0, 300.0 + 25.0 * std::sin(phi));
  }
  for (int i = 30; i >= 0; --i)
    h0.points.emplace_back(50.0, 0.0, 10.0 * i);
  h0.baseAnchored = false;
  Filament h1 = h0;
  for (std::size_t i = 40; i < h1.points.size(); ++i)
    h1.points[i].x -= 15.0;
  const int hs = int(h0.points.size()) - 1;
  FlowFieldStorage t0, t1;
  const FlowField ha = makeFlowField(t0, h0, coreParams(h0, hs), funnel(SwirlMode::Local),
                                     ropeProfile(), 0.0);
  FlowField hb = makeFlowField(t1, h1, coreParams(h1, hs), funnel(SwirlMode::Local),
                               ropeProfile(), 0.0);
  CoreMotion hm;
  hm.update(ha);
  const double mh = hm.update(hb);
  ASSERT_NE(hm.segmentBounds(), nullptr);
  hb.hintBounds = hm.segmentBounds();
  int near = 0;
  for (int i = 0; i < 400; ++i) {
    const double p[3] = {4.0 + 0.04 * i, 3.0 * std::sin(0.1 * i), 40.0 + 0.5 * i};
    double d2, sj;
    const int j = scanNearest(ha, p, d2, sj);
    ParticleHint hint;
    hint.segment = j;
    hint.far = float(farDistance(ha, p, j) * (1.0 - 1e-6));
    CoreHint g;
    persistentGuess(hb, hint, mh, p[0], p[1], p[2], g);
    const double truth = farDistance(hb, p, j);
    EXPECT_LE(g.far, truth) << i;
    near += truth < double(hint.far) - 5.0 ? 1 : 0; // the other leg came closer
  }
  EXPECT_GT(near, 20) << near; // measured: 47 of the 400
}

TEST(WarmStart, AnyGuessGivesTheScansSegmentBitForBit) {
  // A persistent hint is a segment index without a certificate (Particles.h): the tree search
  // starts from its leaf and the siblings of its path. Whatever the guess (right, a
  // neighbour, far off, out of range), the result must be the scan's (lowest index on ties),
  // the same bits, and `far` still a lower bound.
  std::mt19937_64 rng(11);
  for (int segments : {1, 2, 5, 64, 300}) {
    for (int shape = 0; shape < 2; ++shape) {
      const Filament f = shape == 0 ? ropeCore(segments) : archCore(segments);
      FlowFieldStorage storage;
      const FlowField ff = makeFlowField(storage, f, coreParams(f, segments),
                                         funnel(SwirlMode::Local), ropeProfile(), 0.0);
      ASSERT_TRUE(ff.treeNodes != nullptr);
      std::vector<Vec3> points = pointsAround(f, 800, 7u + unsigned(segments));
      points.insert(points.end(), f.points.begin(), f.points.end()); // ties at the vertices
      std::uniform_int_distribution<int> any(0, segments - 1);
      for (const Vec3 &q : points) {
        const double p[3] = {q.x, q.y, q.z};
        double sd2, ss;
        const int e = scanNearest(ff, p, sd2, ss);
        for (int guess : {-7, -1, 0, e, e - 1, e + 1, segments - 1, segments, 1 << 20, any(rng)}) {
          double d2, s, far = 0.0;
          const int j = coreTreeNearestSegment(ff, p, d2, s, &far, guess);
          ASSERT_EQ(j, e) << segments << " " << shape << " guess " << guess;
          ASSERT_TRUE(sameBits(d2, sd2) && sameBits(s, ss));
          ASSERT_LE(far, farDistance(ff, p, j) * farDistance(ff, p, j) * (1.0 + 1e-12) + 1e-300);
          // With the exact far distance from the same traversal (the persistent hints'): the
          // same segment and bits, and the far distance the scan's and the far traversal's.
          double d2x, sx, farX = 0.0, scanD2, scanS, scanFar = 0.0;
          ASSERT_EQ(coreTreeNearestSegment(ff, p, d2x, sx, &farX, guess, true), e);
          ASSERT_TRUE(sameBits(d2x, sd2) && sameBits(sx, ss));
          coreScanNearestSegment(ff, p, scanD2, scanS, &scanFar);
          ASSERT_TRUE(sameBits(farX, scanFar)) << segments << " " << shape << " guess " << guess;
          ASSERT_TRUE(sameBits(farX, coreTreeFarDistance2(ff, p, e)));
          // Through the hinted entry point (a CoreHint without certificate): the same.
          CoreHint in, out;
          in.segment = guess;
          const int h = coreNearestSegmentHinted(ff, p, d2, s, &in, &out);
          ASSERT_EQ(h, e);
          ASSERT_TRUE(sameBits(d2, sd2) && sameBits(s, ss));
          ASSERT_EQ(out.segment, e);
          ASSERT_LE(out.far, farDistance(ff, p, e));
          CoreHint exactOut;
          exactOut.exactFar = 1;
          ASSERT_EQ(coreNearestSegmentHinted(ff, p, d2, s, &in, &exactOut), e);
          const double root = std::sqrt(scanFar);
          ASSERT_TRUE(sameBits(exactOut.far, scanFar < 1e299
                                                 ? root - coreHintMargin(p, root) : 1e300));
        }
      }
      const double nan = std::nan("");
      const double pn[3] = {nan, 0.0, 0.0};
      double d2a, sa, d2b, sb;
      EXPECT_EQ(coreTreeNearestSegment(ff, pn, d2a, sa, nullptr, segments / 2),
                coreTreeNearestSegment(ff, pn, d2b, sb, nullptr, -1));
      EXPECT_TRUE(sameBits(d2a, d2b) && sameBits(sa, sb));
    }
  }
}

/// The funnel kernels with the persistent hints' certificates never used: every hint's bound
/// dropped before each step and the core's motion unknown, so that only the hints' segments
/// act (the first sample's span, theory.md §4.4, and the seeds of the searches); the outputs
/// evaluated without the hints.
static void certificateFreeAdvect(const FlowField &field, double dt, double *x, double *y, double *z,
                           ParticleHint *hints, double, std::size_t n,
                           const ParticleExecution &exec) {
  for (std::size_t i = 0; i < n; ++i)
    hints[i].far = 0.0f;
  funnelFlowKernels().advectHinted(field, dt, x, y, z, hints, -1.0, n, exec);
}
static void coldEvaluate(const FlowField &field, const double *x, const double *y, const double *z,
                  std::size_t n, const ParticleFlowOutput &out, const ParticleExecution &exec,
                  const ParticleHint *, double) {
  funnelFlowKernels().evaluate(field, x, y, z, n, out, exec, nullptr, -1.0);
}

TEST(WarmStart, PersistentHintsRunIsTheUnhintedRunBitForBit) {
  // A whole run of the particle system (seeding in the core tube, removal by lifetime and
  // domain, the cap dropping the oldest, a checkpoint restored mid-run) through a core that
  // moves and bends every step, with the persistent per-particle hints' certificates (the
  // default) and without them (kernels that drop every bound before a step, so that the
  // searches run, seeded by the segments: the segments themselves are state, theory.md §4.4):
  // positions, ages, ids and the hints' segments the same bits at every step, on 1 and 2
  // threads; and the outputs after each step in the next step's snapshot (evaluated from the
  // hints, ParticleSystem::output, against the evaluation without them) the same bits.
  ParticleFlowKernels cold = funnelFlowKernels();
  cold.advectHinted = &certificateFreeAdvect;
  cold.evaluate = &coldEvaluate;
  ParticleSettings st;
  st.perStep = 400;
  st.max = 6000;
  st.lifetime = 0.6;
  st.seed = 3;
  st.emit = EmitMode::Core;
  st.emitRadiusFactor = 1.2;
  st.device = DeviceMode::Cpu;
  st.condensationPerStep = 0; // dust alone: the cap is particles.max
  ParticleDomain domain;
  domain.radius = 260.0;
  domain.top = 950.0;
  for (int segments : {64, 300}) {
    const Filament f0 = ropeCore(segments);
    ParticleSystem hinted(st), plain(st, cold), threads1(st);
    ParticleExecution one;
    one.threads = 1;
    threads1.setExecution(one);
    FlowFieldStorage storage, outputStorage;
    std::size_t most = 0;
    auto snapshot = [&](int n, FlowFieldStorage &into, double kink = 0.0) {
      Filament f = f0;
      for (std::size_t i = 0; i < f.points.size(); ++i) { // moves and bends
        const double h = f.points[i].z / 1000.0;
        f.points[i] += Vec3(6.0 * n * h + kink * std::sin(12.0 * h),
                            20.0 * std::sin(0.3 * n + 3.0 * h), 0.0);
      }
      return makeFlowField(into, f, coreParams(f, segments), funnel(SwirlMode::Local),
                           ropeProfile(), 0.0);
    };
    for (int n = 0; n < 40; ++n) {
      const FlowField ff = snapshot(n, storage);
      if (n == 20) { // a checkpoint: the hints restart from none
        const ParticleState saved = hinted.saveState();
        hinted.reset();
        hinted.restoreState(saved);
      }
      for (ParticleSystem *ps : {&hinted, &plain, &threads1})
        ps->step(ff, n, 0.02, GroundPlane(), domain);
      ASSERT_EQ(hinted.count(), plain.count());
      ASSERT_EQ(threads1.count(), plain.count());
      most = std::max(most, hinted.count());
      for (std::size_t i = 0; i < plain.count(); ++i) {
        for (const ParticleSystem *ps : {&hinted, &threads1}) {
          ASSERT_EQ(ps->id()[i], plain.id()[i]) << segments << " step " << n << " " << i;
          ASSERT_TRUE(sameBits(ps->x()[i], plain.x()[i]) && sameBits(ps->y()[i], plain.y()[i]) &&
                      sameBits(ps->z()[i], plain.z()[i]) &&
                      sameBits(ps->age()[i], plain.age()[i]))
              << segments << " step " << n << " " << i;
          ASSERT_EQ(ps->hints()[i].segment, plain.hints()[i].segment)
              << segments << " step " << n << " " << i;
        }
      }
      // The outputs' snapshot: the next step's, kinked by up to 30 m on even steps (so that
      // some certificates hold only when lowered by the core's motion).
      const FlowField next = snapshot(n + 1, outputStorage, n % 2 == 0 ? 30.0 : 0.0);
      const std::size_t count = plain.count();
      std::vector<double> outputs[2][5];
      const ParticleSystem *systems[2] = {&plain, &hinted};
      for (int k = 0; k < 2; ++k) {
        for (int a = 0; a < 5; ++a)
          outputs[k][a].assign(a == 0 ? 3 * count : count, std::nan(""));
        ParticleOutput out;
        out.velocity = outputs[k][0].data();
        out.speed = outputs[k][1].data();
        out.streamFunction = outputs[k][2].data();
        out.r = outputs[k][3].data();
        out.z = outputs[k][4].data();
        systems[k]->output(next, out);
      }
      for (int a = 0; a < 5; ++a)
        for (std::size_t i = 0; i < outputs[0][a].size(); ++i)
          ASSERT_TRUE(sameBits(outputs[1][a][i], outputs[0][a][i]))
              << segments << " step " << n << " output " << a << " " << i;
    }
    EXPECT_EQ(most, std::size_t(st.max)); // the cap was reached (the oldest dropped)
    EXPECT_GT(hinted.stats().expired + hinted.stats().leftDomain + hinted.stats().dropped, 0u);
  }
}

// ---- Exact sums: vectorized = per segment, to round-off ----------------------------------------

TEST(BiotSavartSums, VectorizedExactSwirlEqualsTheSegmentSum) {
  for (int segments : {1, 31, 32, 33, 64, 257}) {
    const Filament f = archCore(segments);
    FilamentParams params = coreParams(f, segments);
    params.ground.point = Vec3(0.0, 0.0, -2.0);
    params.ground.normal = glm::normalize(Vec3(0.1, 0.05, 1.0));
    FlowFieldStorage storage;
    const FlowField ff =
        makeFlowField(storage, f, params, funnel(SwirlMode::BiotSavart), ropeProfile(), 0.0);
    std::vector<Vec3> image;
    for (const Vec3 &q : f.points)
      image.push_back(params.ground.reflect(q));
    double worst = 0.0;
    for (const Vec3 &x : pointsAround(f, 500, 5u)) {
      const Vec3 expected =
          polylineVelocity(x, f.points.data(), f.points.size(), false, params.circulation,
                           params.delta2(), f.points.size()) +
          polylineVelocity(x, image.data(), image.size(), false, -params.circulation,
                           params.delta2(), image.size());
      const double p[3] = {x.x, x.y, x.z};
      double v[3];
      coreBiotSavartVelocity(ff, p, v);
      worst = std::max(worst, glm::length(toVec(v) - expected) / glm::length(expected));
    }
    EXPECT_LT(worst, 1e-12) << segments;
  }
}

TEST(BiotSavartSums, FilamentVelocityEqualsTheSegmentSums) {
  // FilamentDynamics::velocity (SoA sums) against BiotSavart.h's polylineVelocity plus LIA,
  // for an open core with an anchored base on a tilted ground, a free-space ring and a half
  // ring with both feet down.
  struct Case {
    Filament f;
    FilamentParams p;
  };
  std::vector<Case> cases;
  {
    Case c{ropeCore(80), FilamentParams()};
    c.p.circulation = 2.5e4;
    c.p.coreRadius = 0.5;
    c.p.top = TopMode::Free;
    cases.push_back(c);
  }
  {
    Case c{Filament(), FilamentParams()};
    for (int i = 0; i < 96; ++i)
      c.f.points.emplace_back(50.0 * std::cos(2 * kPi * i / 96), 50.0 * std::sin(2 * kPi * i / 96),
                              80.0);
    c.f.closed = true;
    c.p.circulation = -3000.0;
    c.p.coreRadius = 0.2;
    cases.push_back(c);
  }
  {
    Case c{archCore(70), FilamentParams()};
    for (Vec3 &q : c.f.points)
      q.y = 0.0;
    c.f.points.front().z = c.f.points.back().z = 0.0;
    c.p.circulation = 1e4;
    c.p.coreRadius = 0.4;
    cases.push_back(c);
  }
  for (Case &c : cases) {
    FilamentDynamics dyn(c.p);
    dyn.anchorEnds(c.f, 1e-6);
    std::vector<Vec3> v;
    dyn.velocity(c.f, c.f.points, v);
    const FilamentParams &p = dyn.params();
    const std::size_t n = c.f.points.size();
    std::vector<Vec3> image;
    for (const Vec3 &q : c.f.points)
      image.push_back(p.ground.reflect(q));
    double worst = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const bool tethered = !c.f.closed && i + 1 == n && !c.f.topAnchored && p.top == TopMode::Tethered;
      if (tethered)
        continue;
      const bool onGround = !c.f.closed && ((i == 0 && c.f.baseAnchored) || (i + 1 == n && c.f.topAnchored));
      Vec3 e = p.wind + polylineVelocity(c.f.points[i], c.f.points.data(), n, c.f.closed,
                                         p.circulation, p.delta2(), i);
      if (p.hasGround)
        e += polylineVelocity(c.f.points[i], image.data(), n, c.f.closed, -p.circulation,
                              p.delta2(), onGround ? i : n);
      Vec3 prev, next;
      if (dyn.neighbours(c.f, c.f.points, i, prev, next))
        e += localInductionVelocity(prev, c.f.points[i], next, p.circulation, p.coreRadius);
      else if (!c.f.closed && n >= 3) // a free end: its one-sided LIA
        e += i == 0 ? endLocalInductionVelocity(c.f.points[0], c.f.points[1], c.f.points[2], true,
                                                p.circulation, p.coreRadius)
                    : endLocalInductionVelocity(c.f.points[n - 1], c.f.points[n - 2],
                                                c.f.points[n - 3], false, p.circulation,
                                                p.coreRadius);
      if (onGround)
        e = p.ground.tangential(e);
      worst = std::max(worst, glm::length(v[i] - e));
      scale = std::max(scale, glm::length(e));
    }
    EXPECT_LT(worst, 1e-12 * scale);
  }
}

// ---- The tree's swirl: within its bound and within 1e-3 ---------------------------------------

TEST(SegmentTree, SwirlErrorIsWithinTheBoundAndBelow1e3) {
  // For every point (a few beyond the ends too): |v_tree − v_exact| <= the bound the traversal
  // reports (Σ of the chords' 2 S_k/d_k³ |Γ|/(4π), at most 2 η |Γ|/(2π ρ), ρ = r̃ or, beyond
  // an end, the distance to the end vertex) plus float round-off (1e-5 |v|); and, in the
  // funnel (0 <= z <= L), the swirl v_θ = sign(Γ)|v_BS + v_image| within 1e-3 of the exact one
  // for η = 5e-4 (the bound is then 1e-3 of Γ/(2π r̃); measured up to 6e-4 of v_θ on the arch,
  // whose far leg and image cancel part of the swirl; 1.6e-4 on the rope core).
  for (int segments : {64, 160, 1024}) {
    for (int shape = 0; shape < 2; ++shape) {
      const Filament f = shape == 0 ? ropeCore(segments) : archCore(segments);
      FlowFieldStorage storage;
      FlowField ff = makeFlowField(storage, f, coreParams(f, segments),
                                   funnel(SwirlMode::BiotSavart), ropeProfile(), 0.0);
      for (double eta : {5e-4, 1e-3, 2e-3}) {
        ff.swirlTolerance = eta;
        double worstRel = 0.0, worstBoundUse = 0.0, worstBound = 0.0;
        for (const Vec3 &x : pointsAround(f, 4000, 17u + unsigned(segments))) {
          const double p[3] = {x.x, x.y, x.z};
          const FlowSample fs = flowVelocity(ff, x.x, x.y, x.z);
          // The tolerance's length scale as flowVelocity takes it: r̃, and beyond an end the
          // distance to the end vertex.
          const double length = ff.arcLength[ff.nVertices - 1];
          const double beyond = fs.z < 0.0 ? -fs.z : (fs.z > length ? fs.z - length : 0.0);
          const double rt = std::sqrt(fs.r * fs.r + ff.deltaF2 + beyond * beyond);
          double exact[3], approx[3], bound = 0.0;
          coreBiotSavartVelocity(ff, p, exact);
          coreBiotSavartVelocityTree(ff, p, rt, approx, &bound);
          const double err = glm::length(toVec(approx) - toVec(exact));
          const double mag = glm::length(toVec(exact));
          const double limit = 2.0 * eta * std::abs(ff.circulation) / (2.0 * kPi * rt);
          ASSERT_LE(bound, limit * (1.0 + 1e-6));
          ASSERT_LE(err, bound + 1e-5 * mag) << segments << " " << shape << " " << eta;
          if (beyond == 0.0) // the funnel: v_θ relative error
            worstRel = std::max(worstRel, std::abs(glm::length(toVec(approx)) - mag) / mag);
          worstBoundUse = std::max(worstBoundUse, err / (bound + 1e-5 * mag));
          worstBound = std::max(worstBound, bound / mag);
        }
        if (eta <= 5e-4) {
          EXPECT_LT(worstRel, 1e-3) << segments << " " << shape << " " << eta;
        }
        std::printf("[ swirl tree ] segments %4d %s eta %.0e: max |dv_theta|/v_theta %.2e, "
                    "max bound/|v| %.2e, max error/bound %.2f\n",
                    segments, shape == 0 ? "rope" : "arch", eta, worstRel, worstBound,
                    worstBoundUse);
      }
    }
  }
}

TEST(SegmentTree, SwirlIsContinuousAcrossTheBlendBands) {
  // Lines probed every 2 cm around a 1024-segment core, where chords switch in and out: the
  // largest step between neighbouring samples, relative to the speed, stays of the order of
  // the field's own variation (same test with the exact sum for comparison).
  const int segments = 1024;
  const Filament f = ropeCore(segments);
  FlowFieldStorage storage;
  FlowField ff = makeFlowField(storage, f, coreParams(f, segments), funnel(SwirlMode::BiotSavart),
                               ropeProfile(), 0.0);
  ff.swirlTolerance = 2e-3;
  double worstTree = 0.0, worstExact = 0.0;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int line = 0; line < 6; ++line) {
    const Vec3 start = f.points[std::size_t(100 + 150 * line)] + Vec3(60.0, 5.0, 0.0);
    const Vec3 dir = glm::normalize(Vec3(u(rng), u(rng), 0.3 * u(rng)));
    Vec3 prevTree(0.0), prevExact(0.0);
    for (int k = 0; k <= 4000; ++k) {
      const Vec3 x = start + 0.02 * k * dir;
      const FlowSample fs = flowVelocity(ff, x.x, x.y, x.z);
      const double rt = std::sqrt(fs.r * fs.r + ff.deltaF2);
      const double p[3] = {x.x, x.y, x.z};
      double vt[3], ve[3];
      coreBiotSavartVelocityTree(ff, p, rt, vt);
      coreBiotSavartVelocity(ff, p, ve);
      if (k > 0) {
        worstTree = std::max(worstTree, glm::length(toVec(vt) - prevTree) / glm::length(toVec(vt)));
        worstExact = std::max(worstExact, glm::length(toVec(ve) - prevExact) / glm::length(toVec(ve)));
      }
      prevTree = toVec(vt);
      prevExact = toVec(ve);
    }
  }
  std::printf("[ swirl tree ] largest step between 2 cm samples: tree %.2e, exact %.2e (of |v|)\n",
              worstTree, worstExact);
  EXPECT_LT(worstTree, 2.0 * worstExact + 2e-5);
}

// ---- The core's tree (long cores) --------------------------------------------------------------

TEST(SegmentTree, LongCoreVelocityIsWithinTheBound) {
  // A 1200-vertex core (above FilamentDynamics' tree threshold) against the exact per-segment
  // sums: the error of every vertex velocity <= 2 η |Γ|/(4π ℓ̄) (core and image trees, η =
  // 1e-4, ℓ̄ the mean segment length) plus round-off, which is far below the velocity itself.
  const int segments = 1199;
  Filament f = ropeCore(segments);
  FilamentParams p;
  p.circulation = 2.5e4;
  p.coreRadius = 0.05;
  FilamentDynamics dyn(p);
  dyn.anchorEnds(f, 1e-6);
  std::vector<Vec3> v;
  dyn.velocity(f, f.points, v);
  const std::size_t n = f.points.size();
  std::vector<Vec3> image;
  for (const Vec3 &q : f.points)
    image.push_back(dyn.params().ground.reflect(q));
  const double meanSegment = polylineLength(f.points, false) / segments;
  const double limit = 2.0 * 1e-4 * p.circulation / (4.0 * kPi * meanSegment);
  double worst = 0.0, speed = 0.0;
  for (std::size_t i = 0; i + 1 < n; ++i) { // (the top is tethered: wind only)
    const bool onGround = i == 0 && f.baseAnchored;
    Vec3 e = polylineVelocity(f.points[i], f.points.data(), n, false, p.circulation, p.delta2(), i) +
             polylineVelocity(f.points[i], image.data(), n, false, -p.circulation, p.delta2(),
                              onGround ? i : n);
    Vec3 prev, next;
    if (dyn.neighbours(f, f.points, i, prev, next))
      e += localInductionVelocity(prev, f.points[i], next, p.circulation, p.coreRadius);
    if (onGround)
      e = dyn.params().ground.tangential(e);
    worst = std::max(worst, glm::length(v[i] - e));
    speed = std::max(speed, glm::length(e));
  }
  std::printf("[ core tree ] 1200 vertices: max error %.3e m/s, bound %.3e, max speed %.3e\n",
              worst, limit, speed);
  EXPECT_LT(worst, limit + 1e-12 * speed);
}

// ---- Threads, allocation ---------------------------------------------------------------------

TEST(SegmentTree, AdvectionIsTheSameForOneAndTwoThreads) {
  // 64 and 400 segments, and 64 with the curl-noise turbulence (Turbulence.h).
  for (int c = 0; c < 3; ++c) {
    const int segments = c == 1 ? 400 : 64;
    const Filament f = ropeCore(segments);
    FlowFieldStorage storage;
    FunnelSettings settings = funnel(SwirlMode::BiotSavart);
    if (c == 2) {
      settings.turbulenceAmplitude = 8.0;
      settings.turbulenceLength = 15.0;
      settings.turbulenceSeed = 12345;
    }
    FlowField ff = makeFlowField(storage, f, coreParams(f, segments), settings, ropeProfile(), 0.5);
    ff.swirlTolerance = 1e-3;
    const std::vector<Vec3> pts = pointsAround(f, 3000, 23u);
    std::vector<double> x[2], y[2], z[2];
    for (int t = 0; t < 2; ++t) {
      for (const Vec3 &q : pts) {
        x[t].push_back(q.x);
        y[t].push_back(q.y);
        z[t].push_back(q.z);
      }
      ParticleExecution exec;
      exec.threads = t + 1;
      for (int step = 0; step < 3; ++step)
        funnelFlowKernels().advect(ff, 1e-2, x[t].data(), y[t].data(), z[t].data(), pts.size(), exec);
      // A substepped particle step too (its counts depend on the turbulence's length).
      funnelFlowKernels().advectSubstepped(ff, 0.02, 0.05, 0, x[t].data(), y[t].data(),
                                           z[t].data(), nullptr, -1.0, pts.size(), exec, nullptr, false);
    }
    for (std::size_t i = 0; i < pts.size(); ++i)
      ASSERT_TRUE(sameBits(x[0][i], x[1][i]) && sameBits(y[0][i], y[1][i]) &&
                  sameBits(z[0][i], z[1][i]));
  }
}

TEST(SegmentTree, RebuildingASnapshotReusesItsStorage) {
  const Filament f = ropeCore(64);
  Filament moved = f;
  for (Vec3 &q : moved.points)
    q += Vec3(1.0, 2.0, 0.0);
  FlowFieldStorage storage;
  const FlowField a = makeFlowField(storage, f, coreParams(f, 64), funnel(SwirlMode::BiotSavart),
                                    ropeProfile(), 0.0);
  const FlowField b = makeFlowField(storage, moved, coreParams(f, 64),
                                    funnel(SwirlMode::BiotSavart), ropeProfile(), 0.0);
  EXPECT_EQ(a.treeNodes, b.treeNodes);
  EXPECT_EQ(a.treeVertices, b.treeVertices);
  EXPECT_EQ(a.spanCoefficients, b.spanCoefficients);
  EXPECT_EQ(a.coreSoA, b.coreSoA);
  EXPECT_NE(a.treeOrigin[0], 0.0);
}

TEST(FirstSampleFromSpan, IsTheClosestPointsFlowOnAStraightCoreAndNearItOnABentOne) {
  // A particle step's first sample from the span of its last midpoint (theory.md §4.4): the
  // core point one Newton step from the chord foot, against the closest point's search.
  // A straight, evenly spaced core: every span is the line itself, linear in u, so the step
  // lands on the closest point from the nearest span and from either neighbour (the cubic
  // continued past its end is still the line): the flow of the search, to round-off. A bent
  // core (the default scene's rope): from the nearest span, one Newton step from the chord's
  // foot is quadratically close to the curve's closest point (the foot is within a few
  // hundredths of the span of it, |C''| is about a metre): within a centimetre, and the flow
  // within 0.1 % of its speed; from a neighbour of the nearest span (a particle that moved on
  // since its last midpoint), when the step stays within a quarter span of its ends, the
  // continued cubic stays within O(ℓ²κ) of the curve: the point within a metre (mostly along
  // the core: the arc length is continued linearly), the flow within 1 %. Refused: no such
  // span, below the base, above the top.
  for (const bool bent : {false, true}) {
    const Filament f = bent ? ropeCore(64) : straightCore(64);
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, f, coreParams(f, 64), funnel(SwirlMode::Local),
                                       ropeProfile(), 0.0);
    const std::vector<Vec3> pts = pointsAround(f, 3000, 41u);
    int tried[2] = {0, 0}, taken[2] = {0, 0};
    double worstPoint[2] = {0.0, 0.0}, worstFlow[2] = {0.0, 0.0};
    for (const Vec3 &p : pts) {
      const CorePoint cp = coreClosestPoint(ff, p.x, p.y, p.z);
      if (cp.span < 0 || cp.span >= ff.nVertices - 1)
        continue;
      const FlowSample full = flowVelocity(ff, p.x, p.y, p.z);
      const double speed = std::hypot(full.velocity[0], full.velocity[1], full.velocity[2]);
      for (int d = -1; d <= 1; ++d) {
        const int j = cp.span + d, kind = d == 0 ? 0 : 1;
        if (j < 0 || j > ff.nVertices - 2)
          continue;
        ++tried[kind];
        FlowSample s;
        const double x[3] = {p.x, p.y, p.z};
        double u;
        if (!flowVelocityFromSpan(ff, j, p.x, p.y, p.z, s))
          continue;
        ASSERT_TRUE(coreSpanNewtonPoint(ff, j, x, u));
        ++taken[kind];
        CorePoint q;
        coreClosestPointAt(ff, j, u, q);
        worstPoint[kind] = std::max(worstPoint[kind], glm::length(toVec(q.point) - toVec(cp.point)));
        worstFlow[kind] = std::max(worstFlow[kind],
                                   std::hypot(s.velocity[0] - full.velocity[0],
                                              s.velocity[1] - full.velocity[1],
                                              s.velocity[2] - full.velocity[2]) /
                                       (speed + 1e-9));
      }
    }
    EXPECT_GT(tried[0], 2500);
    EXPECT_EQ(taken[0], tried[0]); // from the nearest span: always
    EXPECT_GT(taken[1], tried[1] / 10); // from a neighbour: within a quarter span of its end
    EXPECT_LT(taken[1], tried[1]);
    if (!bent) {
      EXPECT_LT(worstPoint[0], 1e-9);
      EXPECT_LT(worstPoint[1], 1e-9);
      EXPECT_LT(worstFlow[0], 1e-12);
      EXPECT_LT(worstFlow[1], 1e-12);
    } else {
      EXPECT_LT(worstPoint[0], 0.05);
      EXPECT_LT(worstFlow[0], 1e-3);
      EXPECT_LT(worstPoint[1], 1.0);
      EXPECT_LT(worstFlow[1], 0.01);
    }
    // Refused: no such span, below the base (the base line continues the core there), above
    // the top.
    FlowSample s;
    const Vec3 base = f.points.front(), top = f.points.back();
    EXPECT_FALSE(flowVelocityFromSpan(ff, -1, base.x + 30.0, base.y, base.z + 5.0, s));
    EXPECT_FALSE(flowVelocityFromSpan(ff, ff.nVertices - 1, base.x + 30.0, base.y, base.z + 5.0, s));
    EXPECT_FALSE(flowVelocityFromSpan(ff, 0, base.x + 30.0, base.y, base.z - 40.0, s));
    EXPECT_FALSE(flowVelocityFromSpan(ff, ff.nVertices - 2, top.x + 30.0, top.y, top.z + 40.0, s));
    EXPECT_TRUE(flowVelocityFromSpan(ff, 0, base.x + 30.0, base.y, base.z + 5.0, s));
  }
}

namespace {

/// A hairpin: two straight legs 200 m apart joined at the top by a half circle of radius 100 m
/// (its radius of curvature 100 m, the legs' far segments 200 m from each other), `segments`
/// equal arcs of it.
Filament hairpinCore(int segments) {
  const double leg = 400.0, radius = 100.0, arc = kPi * radius, total = 2.0 * leg + arc;
  Filament f;
  for (int i = 0; i <= segments; ++i) {
    const double s = total * i / segments;
    if (s <= leg)
      f.points.emplace_back(-radius, 0.0, s);
    else if (s <= leg + arc) {
      const double phi = (s - leg) / radius;
      f.points.emplace_back(-radius * std::cos(phi), 0.0, leg + radius * std::sin(phi));
    } else
      f.points.emplace_back(radius, 0.0, leg - (s - leg - arc));
  }
  return f;
}

} // namespace

TEST(MidpointFromSpan, RadiusIsHalfTheRingOnAStraightCoreAndBelowTheCurvatureAndTheGaps) {
  // The span walk's radius (ParticleKernels.h coreSpanWalkRadius, theory.md §4.4): on a
  // straight, evenly spaced core of segment ℓ the curvature bound is infinite and the core
  // beyond a segment's ring (the segments more than kSpanWalkRing away, the end lines beyond)
  // starts kSpanWalkRing ℓ from it: W = kSpanWalkRing ℓ / 2. On the hairpin in 256 segments,
  // whose top half circle has a radius of curvature of 100 m, no more than 50 m (and the ring's
  // arc, nine segments of 4.4 m, is within the radius); on a core too curved for its ring (a
  // circle of radius 30 m in 32 segments of 5.6 m: nine of them are 50 m of arc, more than
  // the radius), 0: every midpoint searches; so too on a core of more than kSpanWalkSegments.
  {
    const Filament f = straightCore(64);
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, f, coreParams(f, 64), funnel(SwirlMode::Local),
                                       ropeProfile(), 0.0);
    EXPECT_NEAR(coreSpanWalkRadius(ff), 0.5 * kSpanWalkRing * 1000.0 / 64.0, 1e-9);
  }
  {
    // More than kSpanWalkSegments segments: not computed (its cost grows as N²), 0.
    const Filament f = straightCore(kSpanWalkSegments + 1);
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, f, coreParams(f, kSpanWalkSegments + 1),
                                       funnel(SwirlMode::Local), ropeProfile(), 0.0);
    EXPECT_EQ(coreSpanWalkRadius(ff), 0.0);
  }
  {
    const Filament f = hairpinCore(256);
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, f, coreParams(f, 256), funnel(SwirlMode::Local),
                                       ropeProfile(), 0.0);
    const double w = coreSpanWalkRadius(ff);
    EXPECT_GT(w, 0.0);
    EXPECT_LE(w, 50.0 + 0.5);
  }
  {
    Filament f;
    for (int i = 0; i <= 32; ++i) {
      const double phi = 2.0 * kPi * 0.95 * i / 32;
      f.points.emplace_back(30.0 * std::cos(phi), 30.0 * std::sin(phi), 20.0 * i / 32);
    }
    FlowFieldStorage storage;
    const FlowField ff = makeFlowField(storage, f, coreParams(f, 32), funnel(SwirlMode::Local),
                                       ropeProfile(), 0.0);
    EXPECT_EQ(coreSpanWalkRadius(ff), 0.0);
  }
}

TEST(MidpointFromSpan, TakesOnlyTheClosestPointWhateverTheSpan) {
  // What the radius guarantees: a midpoint's core point from ANY span j that the rule takes
  // (flowSpanMidpointPoint: the Newton step within [0, 1], the point within W) is the
  // closest point's search's, to the Newton step's accuracy — a span of another part of the
  // core (the hairpin's other leg, the rope's far end, a span a few away) is refused. Checked
  // for every span of every point, on the default scene's rope, the arch and the hairpin
  // (256 segments), whose legs are 200 m apart. And most points near the core are taken from
  // their nearest span.
  for (int shape = 0; shape < 3; ++shape) {
    const int segments = shape == 2 ? 256 : 64;
    const Filament f = shape == 0 ? ropeCore(64) : shape == 1 ? archCore(64) : hairpinCore(256);
    FlowFieldStorage storage;
    FlowField ff = makeFlowField(storage, f, coreParams(f, segments), funnel(SwirlMode::Local),
                                 ropeProfile(), 0.0);
    ff.spanWalkRadius = coreSpanWalkRadius(ff);
    ASSERT_GT(ff.spanWalkRadius, 0.0) << shape;
    const std::vector<Vec3> pts = pointsAround(f, 1500, 43u + unsigned(shape));
    int near = 0, nearTaken = 0, wrong = 0, taken = 0;
    double worst = 0.0;
    for (const Vec3 &p : pts) {
      const CorePoint cp = coreClosestPoint(ff, p.x, p.y, p.z);
      const double d = glm::length(p - toVec(cp.point));
      for (int j = 0; j <= ff.nVertices - 2; ++j) {
        CorePoint q;
        CoreHint out;
        if (!flowSpanMidpointPoint(ff, j, p.x, p.y, p.z, nullptr, &out, q)) {
          if (j == cp.span && cp.u > 0.05 && cp.u < 0.95 && d < 0.9 * ff.spanWalkRadius)
            ++near; // (refused where it should take)
          continue;
        }
        ++taken;
        EXPECT_EQ(out.segment, j);
        EXPECT_EQ(out.far, 0.0); // no hint given: no bound
        const double e = glm::length(toVec(q.point) - toVec(cp.point));
        worst = std::max(worst, e);
        if (e > 0.05)
          ++wrong;
        if (j == cp.span && cp.u > 0.05 && cp.u < 0.95 && d < 0.9 * ff.spanWalkRadius) {
          ++near;
          ++nearTaken;
        }
      }
    }
    EXPECT_EQ(wrong, 0) << shape << " worst " << worst;
    EXPECT_GT(taken, 100) << shape;
    EXPECT_GT(nearTaken, 0.95 * near) << shape;
  }
}

TEST(MidpointFromSpan, ParticleStepsStayWithinAMillimetreOfTheSearchedMidpoints) {
  // The particle steps with their midpoints from the span (a snapshot with the span walk's
  // radius) against the same steps with every midpoint searched (radius 0): 25 steps of
  // 40 ms on the default scene's rope, 2000 particles around it, the same hints' segments.
  // The Newton step's point is quadratically close to the closest point: the end points
  // agree within a millimetre (the accuracy target is 0.1 m), and differ (the rule is used).
  const Filament f = ropeCore(64);
  FlowFieldStorage storage;
  FlowField searched = makeFlowField(storage, f, coreParams(f, 64), funnel(SwirlMode::Local),
                                     ropeProfile(), 0.0);
  FlowField walked = searched;
  walked.spanWalkRadius = coreSpanWalkRadius(walked);
  ASSERT_GT(walked.spanWalkRadius, 30.0);
  const std::vector<Vec3> pts = pointsAround(f, 2000, 47u);
  const Coordinates c = coordinatesOf(pts);
  std::vector<double> x[2] = {c.x, c.x}, y[2] = {c.y, c.y}, z[2] = {c.z, c.z};
  std::vector<ParticleHint> hints[2] = {std::vector<ParticleHint>(pts.size()),
                                        std::vector<ParticleHint>(pts.size())};
  ParticleExecution exec;
  exec.threads = 2;
  for (int run = 0; run < 2; ++run)
    for (int step = 0; step < 25; ++step)
      funnelFlowKernels().advectSubstepped(run ? walked : searched, 0.04, 0.25, 0,
                                           x[run].data(), y[run].data(), z[run].data(),
                                           hints[run].data(), -1.0, pts.size(), exec, nullptr,
                                           true);
  double worst = 0.0;
  int differ = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double e = std::hypot(x[1][i] - x[0][i], y[1][i] - y[0][i], z[1][i] - z[0][i]);
    ASSERT_TRUE(std::isfinite(e));
    worst = std::max(worst, e);
    differ += e > 0.0 ? 1 : 0;
  }
  EXPECT_LT(worst, 1e-3);
  EXPECT_GT(differ, int(pts.size()) / 2);
}
