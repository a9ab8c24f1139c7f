// The particles in SIMD lanes (theory.md §8.2; Kernels/Funnel/FunnelFlowBatch.h and the host
// loops of Kernels/Particles/ParticleKernels.h): the batched evaluation and the lane engine are
// the scalar path's arithmetic run on several particles at once, so they must give the SAME
// bits as the scalar path for every particle, whatever its neighbours in the batch:
//  * flowVelocityBatch against flowVelocityHinted point by point, every point evaluated in
//    batches of different sizes and different company (so a lane's result cannot depend on
//    the other lanes), both swirl modes, the exact and the tree swirl, every core law, points
//    on the core, beyond its ends, outside the profile table, with and without hints, with
//    and without the curl-noise turbulence;
//  * the host loops (lanes refilled from a range, ranges over threads) against the scalar
//    rk2SubstepStep / rk2MidpointStep particle by particle: positions, persistent hints and
//    substep counts; and the outputs' evaluation against evaluateParticle.
// Timings are not tested (Documentation/performance.md).
#include "Core/CurveResampling.h"
#include "Core/Filament.h"
#include "Funnel/FunnelFlow.h"
#include "Funnel/FunnelFlowBatch.h"
#include "Funnel/ProfileKeyframes.h"
#include "Particles/ParticleKernels.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

using namespace tf;

namespace {

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

Filament ropeCore(int segments) {
  Filament f;
  const std::vector<Vec3> pts = {
      {0, 0, 0}, {40, 10, 250}, {150, 60, 520}, {210, 140, 800}, {200, 220, 1000}};
  f.points = resampleCurve(pts, CurveInterpolation::Spline, false, segments);
  return f;
}

Filament archCore(int segments) {
  Filament f;
  for (int i = 0; i <= segments; ++i) {
    const double phi = kPi * i / segments;
    f.points.emplace_back(200.0 * std::cos(phi), 30.0 * std::sin(2.0 * phi), 200.0 * std::sin(phi));
  }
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
  // The table covers z in [0, 1000] m; points beyond the core's ends (z < 0, z > L) take the
  // profile's extension terms (profileAt's scalar branch inside the batch).
  return ProfileKeyframes(
      {ProfileKeyframes::Keyframe{0.0, {{0.0, 35.0}, {150.0, 28.0}, {500.0, 40.0}, {1000.0, 90.0}}}});
}

FunnelSettings funnel(SwirlMode swirl) {
  FunnelSettings s;
  s.alpha = 50.0;
  s.swirl = swirl;
  return s;
}

/// Points around the core: a random arc length (up to 15 % beyond the ends), a random
/// direction, r from 0.1 m to 200 m; plus the vertices themselves (r = 0 on the axis at the
/// vertices: the on-axis select) and points far away.
std::vector<Vec3> pointsAround(const Filament &f, int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> out;
  const std::size_t n = f.points.size();
  for (int k = 0; k < count; ++k) {
    const double s = -0.15 + 1.3 * u(rng);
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
    out.push_back(x);
  }
  for (const Vec3 &v : f.points)
    out.push_back(v);
  out.push_back(Vec3(5000.0, -3000.0, 2000.0));
  out.push_back(Vec3(-1.0, 2.0, -400.0));
  return out;
}

void expectSameSample(const FlowSample &a, const FlowSample &b, const char *what, std::size_t i) {
  for (int k = 0; k < 3; ++k)
    ASSERT_TRUE(sameBits(a.velocity[k], b.velocity[k]))
        << what << " point " << i << " v[" << k << "] " << a.velocity[k] << " vs " << b.velocity[k];
  ASSERT_TRUE(sameBits(a.psi, b.psi)) << what << " point " << i;
  ASSERT_TRUE(sameBits(a.r, b.r)) << what << " point " << i;
  ASSERT_TRUE(sameBits(a.z, b.z)) << what << " point " << i;
}

void expectSameHint(const CoreHint &a, const CoreHint &b, const char *what, std::size_t i) {
  ASSERT_EQ(a.segment, b.segment) << what << " point " << i;
  ASSERT_TRUE(sameBits(a.far, b.far)) << what << " point " << i;
  for (int k = 0; k < 3; ++k)
    ASSERT_TRUE(sameBits(a.point[k], b.point[k])) << what << " point " << i;
}

/// Three suction vortices around the rope core (theory.md §2.8): copies of it offset by 15 m,
/// 20 m and 25 m along fixed directions, one of them shorter (different vertex counts).
std::vector<Filament> suctionAround(const Filament &core) {
  std::vector<Filament> out;
  const Vec3 offsets[3] = {{15.0, 0.0, 0.0}, {-10.0, 17.0, 0.0}, {-12.0, -22.0, 0.0}};
  for (int k = 0; k < 3; ++k) {
    Filament f;
    const std::size_t n = k == 2 ? core.points.size() / 2 : core.points.size();
    for (std::size_t i = 0; i < n; ++i)
      f.points.push_back(core.points[i] + offsets[k]);
    out.push_back(f);
  }
  return out;
}

/// A flow with the scalar samples only (FunnelFlow.h): the host loops then evaluate it point
/// by point, which is the reference (the same functions as the device kernels).
using ScalarFunnel = FunnelFlowSampler;

/// The snapshots of the host-loop tests around `f` (64 segments), by mode: 0 the local swirl,
/// 1 the tree swirl, 2 the exact swirl of a snapshot without the SoA arrays (made by hand: its
/// per-segment `omp simd` reduction follows the vector width, so the lanes' AVX2 copy must
/// call it compiled for the baseline, FunnelFlowBatch.h), 3 the local swirl with the
/// curl-noise turbulence (Turbulence.h), 4 the tree swirl with the suction vortices `suction`
/// (theory.md §2.8). The Vatistas law.
FlowField hostLoopField(int mode, const Filament &f, FlowFieldStorage &storage,
                        const std::vector<Filament> &suction) {
  FunnelSettings settings =
      funnel(mode == 0 || mode == 3 ? SwirlMode::Local : SwirlMode::BiotSavart);
  if (mode == 3) {
    settings.turbulenceAmplitude = 6.0;
    settings.turbulenceLength = 4.0;
    settings.turbulenceTime = 3.0;
    settings.turbulenceSeed = 5;
  }
  FlowField ff = makeFlowField(storage, f, coreParams(f, 64), settings, ropeProfile(), 1.0);
  ff.swirlTolerance = mode == 1 || mode == 4 ? 5e-4 : 0.0;
  if (mode == 4)
    attachSuctionVortices(ff, storage, suction, 5000.0, 9.0);
  if (mode == 2) {
    ff.coreSoA = nullptr;
    ff.segmentTangentSoA = nullptr;
  }
  ff.coreModel = kCoreVatistas;
  return ff;
}

/// The coordinates of `pts` as three arrays.
void splitCoordinates(const std::vector<Vec3> &pts, std::vector<double> &x, std::vector<double> &y,
                      std::vector<double> &z) {
  x.resize(pts.size());
  y.resize(pts.size());
  z.resize(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    x[i] = pts[i].x;
    y[i] = pts[i].y;
    z[i] = pts[i].z;
  }
}

} // namespace

TEST(ParticleLanes, BatchIsTheScalarFlowBitForBit) {
  const int models[4] = {kCoreFilament, kCoreRankine, kCoreBurgersRott, kCoreVatistas};
  for (int shape = 0; shape < 3; ++shape) {
    const int segments = shape == 2 ? 7 : 64;
    const Filament f = shape == 1 ? archCore(segments) : ropeCore(segments);
    FlowFieldStorage storage;
    for (int mode = 0; mode < 3; ++mode) { // local, biot_savart exact, biot_savart tree
      FlowField ff = makeFlowField(storage, f, coreParams(f, segments),
                                   funnel(mode == 0 ? SwirlMode::Local : SwirlMode::BiotSavart),
                                   ropeProfile(), 0.0);
      ff.swirlTolerance = mode == 2 ? 5e-4 : 0.0;
      ff.wind[0] = 3.0;
      ff.wind[1] = -1.5;
      const std::vector<Vec3> pts = pointsAround(f, 400, 7u + unsigned(shape * 3 + mode));
      const std::size_t n = pts.size();
      for (int model : models) {
        ff.coreModel = model;
        ff.maxWindRadius = 0.8;
        // Two of the laws with the curl-noise turbulence on (Turbulence.h; the core's ground
        // plane ramps it down near z = 0), two without.
        const bool turbulent = model == kCoreRankine || model == kCoreVatistas;
        ff.turbulenceAmplitude = turbulent ? 5.0 : 0.0;
        ff.turbulenceLength = 7.0;
        ff.turbulencePhase = 0.4;
        ff.turbulenceSeed = 11;
        // The scalar reference, with a cold hint search recording the hint (as a first stage),
        // and a second evaluation 0.3 m away seeded by it (as a midpoint).
        std::vector<FlowSample> ref(n), refMid(n);
        std::vector<CoreHint> refHint(n), refMidHint(n);
        for (std::size_t i = 0; i < n; ++i) {
          refHint[i].exactFar = int(i % 2);
          ref[i] = flowVelocityHinted(ff, pts[i].x, pts[i].y, pts[i].z, nullptr, &refHint[i]);
          refMid[i] = flowVelocityHinted(ff, pts[i].x + 0.3, pts[i].y, pts[i].z - 0.2,
                                         &refHint[i], &refMidHint[i]);
        }
        // The batch: every point in batches of 1, 3, 5 and 8, the batches starting at
        // different offsets (other neighbours each time).
        for (int size : {1, 3, 5, kFlowBatch}) {
          for (std::size_t begin = 0; begin < n; begin += std::size_t(size)) {
            const int m = int(std::min(n - begin, std::size_t(size)));
            double x[kFlowBatch], y[kFlowBatch], z[kFlowBatch], mx[kFlowBatch], my[kFlowBatch],
                mz[kFlowBatch];
            CoreHint hint[kFlowBatch], midHint[kFlowBatch];
            const CoreHint *none[kFlowBatch], *in[kFlowBatch];
            CoreHint *out[kFlowBatch], *midOut[kFlowBatch];
            for (int l = 0; l < m; ++l) {
              const Vec3 &p = pts[begin + std::size_t(l)];
              x[l] = p.x;
              y[l] = p.y;
              z[l] = p.z;
              mx[l] = p.x + 0.3;
              my[l] = p.y;
              mz[l] = p.z - 0.2;
              hint[l].exactFar = int((begin + std::size_t(l)) % 2);
              none[l] = nullptr;
              out[l] = &hint[l];
              in[l] = &hint[l];
              midOut[l] = &midHint[l];
            }
            FlowSample s[kFlowBatch], sm[kFlowBatch];
            flowVelocityBatch(ff, m, x, y, z, none, out, s);
            flowVelocityBatch(ff, m, mx, my, mz, in, midOut, sm);
            for (int l = 0; l < m; ++l) {
              const std::size_t i = begin + std::size_t(l);
              expectSameSample(s[l], ref[i], "first", i);
              expectSameHint(hint[l], refHint[i], "first hint", i);
              expectSameSample(sm[l], refMid[i], "midpoint", i);
              expectSameHint(midHint[l], refMidHint[i], "midpoint hint", i);
            }
          }
        }
        // Null hints in and out (Tornado Velocity's plain evaluation).
        for (std::size_t begin = 0; begin < n; begin += kFlowBatch) {
          const int m = int(std::min(n - begin, std::size_t(kFlowBatch)));
          double x[kFlowBatch], y[kFlowBatch], z[kFlowBatch];
          const CoreHint *none[kFlowBatch];
          CoreHint *noOut[kFlowBatch];
          for (int l = 0; l < m; ++l) {
            x[l] = pts[begin + std::size_t(l)].x;
            y[l] = pts[begin + std::size_t(l)].y;
            z[l] = pts[begin + std::size_t(l)].z;
            none[l] = nullptr;
            noOut[l] = nullptr;
          }
          FlowSample s[kFlowBatch];
          flowVelocityBatch(ff, m, x, y, z, none, noOut, s);
          for (int l = 0; l < m; ++l)
            expectSameSample(s[l], flowVelocity(ff, x[l], y[l], z[l]), "plain", begin + l);
        }
      }
    }
  }
}

TEST(ParticleLanes, SuctionVorticesInTheBatchAreTheScalarFlowBitForBit) {
  // The suction vortices' velocity (FunnelFlow.h addSuctionVelocity) in batches of every size
  // against the scalar evaluation: both swirl modes, exact and tree swirl.
  const Filament f = ropeCore(64);
  const std::vector<Filament> suction = suctionAround(f);
  FlowFieldStorage storage;
  for (int mode = 0; mode < 3; ++mode) {
    FlowField ff = makeFlowField(storage, f, coreParams(f, 64),
                                 funnel(mode == 0 ? SwirlMode::Local : SwirlMode::BiotSavart),
                                 ropeProfile(), 0.0);
    attachSuctionVortices(ff, storage, suction, 5000.0, 9.0);
    ASSERT_EQ(ff.nSuction, 3);
    ff.swirlTolerance = mode == 2 ? 5e-4 : 0.0;
    ff.coreModel = kCoreVatistas;
    std::vector<Vec3> pts = pointsAround(f, 300, 91u + unsigned(mode));
    for (const Filament &v : suction) // on the suction vortices themselves too
      pts.insert(pts.end(), v.points.begin(), v.points.end());
    const std::size_t n = pts.size();
    for (int size : {1, 3, kFlowBatch})
      for (std::size_t begin = 0; begin < n; begin += std::size_t(size)) {
        const int m = int(std::min(n - begin, std::size_t(size)));
        double x[kFlowBatch], y[kFlowBatch], z[kFlowBatch];
        const CoreHint *none[kFlowBatch];
        CoreHint *noOut[kFlowBatch];
        for (int l = 0; l < m; ++l) {
          x[l] = pts[begin + std::size_t(l)].x;
          y[l] = pts[begin + std::size_t(l)].y;
          z[l] = pts[begin + std::size_t(l)].z;
          none[l] = nullptr;
          noOut[l] = nullptr;
        }
        FlowSample s[kFlowBatch];
        flowVelocityBatch(ff, m, x, y, z, none, noOut, s);
        for (int l = 0; l < m; ++l)
          expectSameSample(s[l], flowVelocity(ff, x[l], y[l], z[l]), "suction", begin + l);
      }
  }
}

TEST(ParticleLanes, DegenerateSnapshotsArePointByPoint) {
  // A one-node profile (f constant) and a one-vertex core (the vertical line): the batch falls
  // back to the scalar flow point by point, the same bits.
  const Filament f = ropeCore(16);
  FlowFieldStorage storage;
  FlowField ff = makeFlowField(storage, f, coreParams(f, 16), funnel(SwirlMode::Local),
                               ropeProfile(), 0.0);
  const std::vector<Vec3> pts = pointsAround(f, 40, 3u);
  for (int c = 0; c < 2; ++c) {
    FlowField g = ff;
    if (c == 0)
      g.nProfile = 1;
    else
      g.nVertices = 1;
    double x[kFlowBatch], y[kFlowBatch], z[kFlowBatch];
    const CoreHint *none[kFlowBatch];
    CoreHint *noOut[kFlowBatch];
    for (int l = 0; l < kFlowBatch; ++l) {
      x[l] = pts[std::size_t(l)].x;
      y[l] = pts[std::size_t(l)].y;
      z[l] = pts[std::size_t(l)].z;
      none[l] = nullptr;
      noOut[l] = nullptr;
    }
    FlowSample s[kFlowBatch];
    flowVelocityBatch(g, kFlowBatch, x, y, z, none, noOut, s);
    for (int l = 0; l < kFlowBatch; ++l)
      expectSameSample(s[l], flowVelocity(g, x[l], y[l], z[l]), "degenerate", std::size_t(l));
  }
}

TEST(ParticleLanes, NewtonLanesAreTheScalarNewtonBitForBit) {
  // The masked Newton iteration of four lanes against coreSpanClosest: every span of a rope
  // core from starts at the span ends, inside and outside [0, 1], each lane in company of
  // lanes that converge at other iterations or not at all (a span far from the point).
  const Filament f = ropeCore(64);
  FlowFieldStorage storage;
  const FlowField ff = makeFlowField(storage, f, coreParams(f, 64), funnel(SwirlMode::Local),
                                     ropeProfile(), 0.0);
  std::mt19937_64 rng(5u);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<Vec3> pts = pointsAround(f, 300, 9u);
  int lanesChecked = 0, iterated = 0;
  for (std::size_t i = 0; i + 4 <= pts.size(); i += 2) {
    int span[4];
    double x[4], y[4], z[4], u0[4];
    for (int l = 0; l < 4; ++l) {
      // Mostly the point's nearest span or a neighbour (Newton iterates), sometimes any span.
      const double p[3] = {pts[i + std::size_t(l)].x, pts[i + std::size_t(l)].y,
                           pts[i + std::size_t(l)].z};
      double bd2, bs;
      const int nearest = coreScanNearestSegment(ff, p, bd2, bs);
      const double pickSpan = u(rng);
      span[l] = pickSpan < 0.6 ? nearest
                               : (pickSpan < 0.85 ? std::clamp(nearest + (pickSpan < 0.72 ? -1 : 1), 0, 63)
                                                  : int(u(rng) * 64.0) % 64);
      x[l] = pts[i + std::size_t(l)].x;
      y[l] = pts[i + std::size_t(l)].y;
      z[l] = pts[i + std::size_t(l)].z;
      const double pick = u(rng);
      u0[l] = pick < 0.1 ? 0.0 : (pick < 0.2 ? 1.0 : (pick < 0.3 ? -0.5 : (pick < 0.6 ? bs : u(rng))));
    }
    for (int m = 1; m <= 4; ++m) {
      double uo[4], d2[4];
      coreSpanClosestLanes(ff, m, span, x, y, z, u0, uo, d2);
      for (int l = 0; l < m; ++l) {
        const double p[3] = {x[l], y[l], z[l]};
        double refD2;
        const double refU = coreSpanClosest(ff, span[l], p, u0[l], refD2);
        ASSERT_TRUE(sameBits(uo[l], refU)) << i << " " << l << " " << uo[l] << " " << refU;
        ASSERT_TRUE(sameBits(d2[l], refD2)) << i << " " << l;
        ++lanesChecked;
        iterated += refU > 0.0 && refU < 1.0 ? 1 : 0;
      }
    }
  }
  EXPECT_GT(lanesChecked, 1000);
  EXPECT_GT(iterated, lanesChecked / 3); // most lanes took Newton steps (an inner minimum)
}

TEST(ParticleLanes, HostLoopsAreTheScalarStepsBitForBit) {
  // The lane engine (lanes refilled within ranges of kParticleRange, ranges over threads)
  // against the scalar rk2SubstepStep particle by particle, with persistent hints, a moving
  // core and counts that differ from particle to particle (the swirl-following runs with the
  // midpoints from the span where its radius allows); then the plain RK2 step.
  // The snapshots of hostLoopField (mode 3's turbulence length also sizes the substeps,
  // rk2SubstepCount).
  for (int mode = 0; mode < 5; ++mode) {
    const Filament f = ropeCore(64);
    FlowFieldStorage storage;
    const std::vector<Filament> suction = suctionAround(f);
    const FlowField ff = hostLoopField(mode, f, storage, suction);
    // The core's carry: a velocity, a curved displacement (c₂, c₃) and a rotation Ω varying
    // along the core.
    std::vector<double> coreCarry(kCoreCarryStride * std::size_t(ff.nVertices));
    for (int v = 0; v < ff.nVertices; ++v) {
      double *c = &coreCarry[kCoreCarryStride * std::size_t(v)];
      c[0] = 4.0 + 0.01 * v;
      c[1] = -2.0;
      c[2] = 0.5 * std::sin(0.1 * v);
      c[3] = 30.0 * std::cos(0.07 * v);
      c[4] = -12.0;
      c[5] = 5.0 + 0.1 * v;
      c[6] = 200.0;
      c[7] = -150.0 * std::sin(0.05 * v);
      c[8] = 40.0;
      c[9] = 0.02 * std::cos(0.03 * v); // Ω, rad/s
      c[10] = -0.05;
      c[11] = 0.01;
    }
    const std::vector<Vec3> pts = pointsAround(f, 1001, 21u + unsigned(mode));
    const std::size_t n = pts.size();
    std::vector<double> x, y, z;
    splitCoordinates(pts, x, y, z);
    std::vector<double> plainX;
    for (int run = 0; run < 4; ++run) {
      const int threads = 1 + run % 2;
      const bool frame = run >= 2; // plain midpoint substeps, then swirl-following ones
      std::vector<double> lx = x, ly = y, lz = z, sx = x, sy = y, sz = z;
      std::vector<ParticleHint> lh(n), sh(n);
      ParticleExecution exec;
      exec.threads = threads;
      std::int64_t scalarTotal = 0, laneTotal = 0;
      double motion = -1.0;
      const double turn = frame ? 0.1 : 0.05;
      // The swirl-following runs with the span walk's radius too (their midpoints from the
      // span where it allows, theory.md §4.4), as a step of several core steps has it.
      FlowField stepped = ff;
      if (frame)
        stepped.spanWalkRadius = coreSpanWalkRadius(ff);
      for (int step = 0; step < 3; ++step) {
        laneTotal += funnelFlowKernels().advectSubstepped(stepped, 0.02, turn, 0, lx.data(),
                                                          ly.data(), lz.data(), lh.data(), motion,
                                                          n, exec, coreCarry.data(), frame);
        for (std::size_t i = 0; i < n; ++i)
          scalarTotal += rk2SubstepStep<ScalarFunnel>(stepped, 0.02, turn, 0, sx[i], sy[i],
                                                      sz[i], &sh[i], motion, coreCarry.data(),
                                                      frame);
        motion = 0.0; // the same core: its certificates hold from the second step on
      }
      EXPECT_EQ(laneTotal, scalarTotal);
      EXPECT_GT(scalarTotal, std::int64_t(3 * n)); // the counts differ: more than 1 on average
      for (std::size_t i = 0; i < n; ++i) {
        ASSERT_TRUE(sameBits(lx[i], sx[i]) && sameBits(ly[i], sy[i]) && sameBits(lz[i], sz[i]))
            << mode << " " << threads << " " << frame << " " << i;
        ASSERT_EQ(lh[i].segment, sh[i].segment) << i;
        ASSERT_EQ(std::memcmp(&lh[i].far, &sh[i].far, sizeof(float)), 0) << i;
      }
      if (run == 0)
        plainX = lx;
      if (frame) { // the swirl-following substeps were taken: most particles end elsewhere
        std::size_t moved = 0;
        for (std::size_t i = 0; i < n; ++i)
          moved += lx[i] != plainX[i] ? 1 : 0;
        EXPECT_GT(moved, n / 2) << mode;
      }
      // One RK2 midpoint step (advectHinted): the lanes' single substep.
      std::vector<double> px = x, py = y, pz = z, qx = x, qy = y, qz = z;
      std::vector<ParticleHint> ph(n), qh(n);
      funnelFlowKernels().advectHinted(ff, 0.01, px.data(), py.data(), pz.data(), ph.data(), -1.0,
                                       n, exec);
      for (std::size_t i = 0; i < n; ++i)
        rk2MidpointStep<ScalarFunnel>(ff, 0.01, qx[i], qy[i], qz[i], &qh[i], -1.0);
      for (std::size_t i = 0; i < n; ++i) {
        ASSERT_TRUE(sameBits(px[i], qx[i]) && sameBits(py[i], qy[i]) && sameBits(pz[i], qz[i]))
            << mode << " " << threads << " " << i;
        ASSERT_EQ(ph[i].segment, qh[i].segment) << i;
      }
    }
  }
}

TEST(ParticleLanes, OutputsAreTheScalarEvaluationBitForBit) {
  // The outputs' host loop (ranges over threads, samples in lanes) against evaluateParticle
  // particle by particle (the device's function): Velocity, Speed, StreamFunction, r, z, on
  // every snapshot of hostLoopField; every output, then some of them (null arrays skipped), on
  // one thread and two; a count that is not a whole number of lanes or ranges.
  for (int mode = 0; mode < 5; ++mode) {
    const Filament f = ropeCore(64);
    FlowFieldStorage storage;
    const std::vector<Filament> suction = suctionAround(f);
    const FlowField ff = hostLoopField(mode, f, storage, suction);
    const std::vector<Vec3> pts = pointsAround(f, 1203, 41u + unsigned(mode));
    const std::size_t n = pts.size();
    std::vector<double> x, y, z;
    splitCoordinates(pts, x, y, z);
    std::vector<double> v0(3 * n), s0(n), p0(n), r0(n), z0(n);
    for (std::size_t i = 0; i < n; ++i)
      evaluateParticle<ScalarFunnel>(ff, std::int64_t(i), x[i], y[i], z[i], v0.data(), s0.data(),
                                     p0.data(), r0.data(), z0.data());
    std::size_t swirling = 0;
    for (std::size_t i = 0; i < n; ++i)
      swirling += s0[i] > 1.0 ? 1 : 0;
    EXPECT_GT(swirling, n / 2) << "a flow worth comparing";
    for (int run = 0; run < 4; ++run) {
      ParticleExecution exec;
      exec.threads = 1 + run % 2;
      const bool all = run < 2;
      const double nan = std::nan("");
      std::vector<double> v(3 * n, nan), sp(n, nan), ps(n, nan), rr(n, nan), zz(n, nan);
      ParticleFlowOutput out;
      out.velocity = all ? v.data() : nullptr;
      out.speed = sp.data();
      out.streamFunction = all ? ps.data() : nullptr;
      out.r = rr.data();
      out.z = all ? zz.data() : nullptr;
      funnelFlowKernels().evaluate(ff, x.data(), y.data(), z.data(), n, out, exec, nullptr,
                                   -1.0);
      for (std::size_t i = 0; i < n; ++i) {
        ASSERT_TRUE(sameBits(sp[i], s0[i])) << mode << " " << run << " speed " << i;
        ASSERT_TRUE(sameBits(rr[i], r0[i])) << mode << " " << run << " r " << i;
        if (all) {
          for (int k = 0; k < 3; ++k)
            ASSERT_TRUE(sameBits(v[3 * i + k], v0[3 * i + k])) << mode << " v " << i;
          ASSERT_TRUE(sameBits(ps[i], p0[i])) << mode << " " << run << " psi " << i;
          ASSERT_TRUE(sameBits(zz[i], z0[i])) << mode << " " << run << " z " << i;
        } else {
          ASSERT_TRUE(std::isnan(v[3 * i]) && std::isnan(ps[i]) && std::isnan(zz[i]))
              << "a null output is not written, " << i;
        }
      }
    }
  }
}

TEST(ParticleLanes, OutputsFromThePersistentHintsAreTheColdEvaluationBitForBit) {
  // The outputs after a step, in the snapshot the core has moved on to (by up to 5 m), from
  // the hints that step recorded (CoreMotion::peek's motion and local bound): the same bits as
  // the cold evaluation, in the host loop (1 and 2 threads) and in evaluateParticle (the
  // device's function), with most certificates holding. A certificate that lies (a wrong
  // segment, an unbounded distance) changes the outputs: the hints are what the search used.
  for (int mode : {0, 1, 3, 4}) {
    const Filament f0 = ropeCore(64);
    Filament f1 = f0;
    for (std::size_t i = 0; i < f1.points.size(); ++i) {
      const double h = f1.points[i].z / 1000.0;
      f1.points[i] += Vec3(4.0 * h, 3.0 * std::sin(3.0 * h), 0.5 * h);
    }
    FlowFieldStorage storage0, storage1;
    const std::vector<Filament> suction0 = suctionAround(f0), suction1 = suctionAround(f1);
    const FlowField ff0 = hostLoopField(mode, f0, storage0, suction0);
    const FlowField ff1 = hostLoopField(mode, f1, storage1, suction1);
    const std::vector<Vec3> pts = pointsAround(f0, 1203, 7u + unsigned(mode));
    const std::size_t n = pts.size();
    std::vector<double> x, y, z;
    splitCoordinates(pts, x, y, z);
    ParticleExecution exec;
    exec.threads = 2;
    CoreMotion motion;
    ASSERT_LT(motion.update(ff0), 0.0);
    std::vector<ParticleHint> hints(n);
    funnelFlowKernels().advectHinted(ff0, 0.01, x.data(), y.data(), z.data(), hints.data(),
                                     -1.0, n, exec);
    std::vector<double> bounds, moved;
    const double m = motion.peek(ff1, bounds, moved);
    ASSERT_GT(m, 0.1);
    ASSERT_FALSE(bounds.empty());
    FlowField bounded = ff1;
    bounded.hintBounds = bounds.data();

    std::vector<double> v0(3 * n), s0(n), p0(n), r0(n), z0(n);
    for (std::size_t i = 0; i < n; ++i)
      evaluateParticle<ScalarFunnel>(ff1, std::int64_t(i), x[i], y[i], z[i], v0.data(),
                                     s0.data(), p0.data(), r0.data(), z0.data());
    auto expectCold = [&](const std::vector<double> &v, const std::vector<double> &sp,
                          const std::vector<double> &ps, const std::vector<double> &rr,
                          const std::vector<double> &zz, const char *what) {
      for (std::size_t i = 0; i < n; ++i) {
        for (int k = 0; k < 3; ++k)
          ASSERT_TRUE(sameBits(v[3 * i + k], v0[3 * i + k])) << mode << " " << what << " " << i;
        ASSERT_TRUE(sameBits(sp[i], s0[i]) && sameBits(ps[i], p0[i]) && sameBits(rr[i], r0[i]) &&
                    sameBits(zz[i], z0[i]))
            << mode << " " << what << " " << i;
      }
    };
    std::vector<double> v(3 * n), sp(n), ps(n), rr(n), zz(n);
    ParticleFlowOutput out;
    out.velocity = v.data();
    out.speed = sp.data();
    out.streamFunction = ps.data();
    out.r = rr.data();
    out.z = zz.data();
    for (int threads : {1, 2}) {
      exec.threads = threads;
      funnelFlowKernels().evaluate(bounded, x.data(), y.data(), z.data(), n, out, exec,
                                   hints.data(), m);
      expectCold(v, sp, ps, rr, zz, "host loop");
    }
    for (std::size_t i = 0; i < n; ++i)
      evaluateParticle<ScalarFunnel>(bounded, std::int64_t(i), x[i], y[i], z[i], v.data(),
                                     sp.data(), ps.data(), rr.data(), zz.data(), &hints[i], m);
    expectCold(v, sp, ps, rr, zz, "evaluateParticle");
    std::size_t certified = 0;
    for (std::size_t i = 0; i < n; ++i) {
      CoreHint guess;
      persistentGuess(bounded, hints[i], m, x[i], y[i], z[i], guess);
      const double p[3] = {x[i], y[i], z[i]};
      certified += guess.far > 0.0 && coreHintHolds(bounded, guess, p) ? 1 : 0;
    }
    EXPECT_GT(certified, 3 * n / 4) << mode << ": " << certified << " of " << n;
    // peek remembers nothing: update() then measures the same motion and bound.
    EXPECT_EQ(motion.update(ff1), m);
    ASSERT_NE(motion.segmentBounds(), nullptr);
    for (std::size_t k = 0; k < bounds.size(); ++k)
      ASSERT_EQ(motion.segmentBounds()[k], bounds[k]) << k;
    // Lying certificates: the segment 20 along, its bound unlimited.
    std::vector<ParticleHint> lies = hints;
    for (ParticleHint &h : lies) {
      h.segment = (h.segment + 20) % 64;
      h.far = 1e30f;
    }
    funnelFlowKernels().evaluate(bounded, x.data(), y.data(), z.data(), n, out, exec,
                                 lies.data(), m);
    std::size_t changed = 0;
    for (std::size_t i = 0; i < n; ++i)
      changed += sameBits(sp[i], s0[i]) ? 0 : 1;
    EXPECT_GT(changed, n / 2) << mode << ": the lying hints were not used";
    for (std::size_t i = 0; i < n; ++i)
      evaluateParticle<ScalarFunnel>(bounded, std::int64_t(i), x[i], y[i], z[i], v.data(),
                                     sp.data(), ps.data(), rr.data(), zz.data(), &lies[i], m);
    changed = 0;
    for (std::size_t i = 0; i < n; ++i)
      changed += sameBits(sp[i], s0[i]) ? 0 : 1;
    EXPECT_GT(changed, n / 2) << mode << ": evaluateParticle did not use the lying hints";
  }
}
