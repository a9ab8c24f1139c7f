// Google Benchmark suite of the TwisterForge kernels (theory.md §8). Built, not run by ctest; see
// scripts/bench.sh and Documentation/performance.md.
//
//   BM_ParticleStep/N/mode     RK2 advection of N particles (1e3 .. 1e6) around the rope
//                              tornado's 64-segment core; mode 0 "local", 1 "biot_savart" with
//                              the segment tree (η = 1e-3), 2 "biot_savart" exact
//   BM_CoreStep/M              one RK4 step of an M-segment core (16 .. 4096)
//   BM_ClosestPoint/M/tree     the smooth closest point, tree (1) or linear scan (0)
//   BM_EvaluationParts/M/part  the parts of one flow evaluation (see there)
//   BM_BiotSavart/M/mode       |v_BS + v_image| at a point: 0 exact (SoA), 1 exact (plain
//                              loop), 2 segment tree η = 1e-3
//   BM_TerrainHeight/N/path    height + smooth normal of an N × N grid TIN (N = 64 .. 512)
//                              at a random point: path 0 Embree (vertical ray, then the
//                              double-precision answer), 1 the binned flat view (TerrainMesh.h)
//   BM_TerrainSegment/N/path   the first crossing of a particle-sized step (≤ 3 m) with the
//                              same TIN: 0 Embree, 1 the flat view
//   BM_TerrainCollision/N      the particle collision pass (TerrainCollision.h) over N =
//                              1.5e5 funnel particles' 5 cm steps (a fifth within 1 m of
//                              the ground) on a 256 × 256 TIN, host threads; items = particles
//
// Particle counters: items_per_second = particle-steps per second.
#include "Core/CurveResampling.h"
#include "Core/Filament.h"
#include "Funnel/FunnelFlow.h"
#include "Particles/ParticleKernels.h"
#include "Particles/Particles.h"
#include "Funnel/ProfileKeyframes.h"
#include "Scene/Scene.h"
#include "Terrain/Terrain.h"
#include "Terrain/TerrainCollision.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

using namespace tf;

namespace {

struct Setup {
  Filament core;
  FilamentParams params;
  FunnelSettings funnel;
  ProfileKeyframes profile;
  FlowFieldStorage storage;
  FlowField flow;

  Setup(int segments, SwirlMode swirl, double tolerance)
      : profile({ProfileKeyframes::Keyframe{
            0.0, {{0.0, 35.0}, {150.0, 28.0}, {500.0, 40.0}, {1000.0, 90.0}}}}) {
    const std::vector<Vec3> pts = {
        {0, 0, 0}, {40, 10, 250}, {150, 60, 520}, {210, 140, 800}, {200, 220, 1000}};
    core.points = resampleCurve(pts, CurveInterpolation::Spline, false, segments);
    const double length = polylineLength(core.points, false);
    params.circulation = 25000.0;
    params.coreRadius = std::min(0.0005 * length, 0.1 * length / segments);
    params.wind = Vec3(8.0, 3.0, 0.0);
    params.targetSegmentLength = length / segments;
    FilamentDynamics(params).anchorEnds(core, 0.05 * params.targetSegmentLength);
    funnel.alpha = 50.0;
    funnel.swirl = swirl;
    flow = makeFlowField(storage, core, params, funnel, profile, 0.0);
    flow.swirlTolerance = swirl == SwirlMode::BiotSavart ? tolerance : 0.0;
  }

  /// n points uniformly in the tube r < f(z) around the core (the "core" emission).
  void seeds(std::size_t n, std::vector<double> &x, std::vector<double> &y,
             std::vector<double> &z) const {
    ParticleSettings s;
    s.perStep = int(n);
    s.max = int(n);
    s.lifetime = 1e9;
    s.emit = EmitMode::Core;
    s.device = DeviceMode::Cpu;
    ParticleSystem ps(s);
    ParticleDomain domain = defaultParticleDomain(flow, params.ground);
    domain.radius *= 4.0;
    domain.top *= 4.0;
    ps.step(flow, 0, 1e-3, params.ground, domain);
    x.assign(ps.x(), ps.x() + ps.count());
    y.assign(ps.y(), ps.y() + ps.count());
    z.assign(ps.z(), ps.z() + ps.count());
  }
};

void BM_ParticleStep(benchmark::State &state) {
  const std::size_t n = std::size_t(state.range(0));
  const int mode = int(state.range(1));
  Setup s(64, mode == 0 ? SwirlMode::Local : SwirlMode::BiotSavart, mode == 1 ? 1e-3 : 0.0);
  std::vector<double> x, y, z;
  s.seeds(n, x, y, z);
  const ParticleFlowKernels k = funnelFlowKernels();
  ParticleExecution exec;
  for (auto _ : state) {
    k.advect(s.flow, 1e-3, x.data(), y.data(), z.data(), x.size(), exec);
    benchmark::DoNotOptimize(x.data());
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(x.size()));
}
BENCHMARK(BM_ParticleStep)
    ->ArgsProduct({{1000, 10000, 100000, 1000000}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_CoreStep(benchmark::State &state) {
  const int segments = int(state.range(0));
  Setup s(segments, SwirlMode::Local, 0.0);
  FilamentDynamics dynamics(s.params);
  Filament core = s.core;
  // dt scaled by 64/M: the cost does not depend on it, and fine cores then stay healthy (the
  // tilted base near its image moves at ~Γ/(4π ℓ); see Bench.cxx).
  const double dt = 1e-3 * std::min(1.0, 64.0 / segments);
  double t = 0.0;
  for (auto _ : state) {
    dynamics.step(core, dt, t);
    t += dt;
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()));
}
BENCHMARK(BM_CoreStep)->RangeMultiplier(2)->Range(16, 4096)->Unit(benchmark::kMicrosecond)->UseRealTime();

std::vector<Vec3> probePoints(const Setup &s, std::size_t n) {
  std::vector<double> x, y, z;
  s.seeds(n, x, y, z);
  std::vector<Vec3> p(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    p[i] = Vec3(x[i], y[i], z[i]);
  return p;
}

void BM_ClosestPoint(benchmark::State &state) {
  Setup s(int(state.range(0)), SwirlMode::Local, 0.0);
  FlowField ff = s.flow;
  if (state.range(1) == 0) {
    ff.treeNodes = nullptr;
    ff.treeLeaves = 0;
  }
  const std::vector<Vec3> p = probePoints(s, 4096);
  std::size_t i = 0;
  for (auto _ : state) {
    const Vec3 &x = p[i++ & 4095];
    benchmark::DoNotOptimize(coreClosestPoint(ff, x.x, x.y, x.z));
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()));
}
BENCHMARK(BM_ClosestPoint)->ArgsProduct({{16, 64, 256, 1024, 4096}, {0, 1}});

void BM_BiotSavart(benchmark::State &state) {
  const int mode = int(state.range(1));
  Setup s(int(state.range(0)), SwirlMode::BiotSavart, mode == 2 ? 1e-3 : 0.0);
  FlowField ff = s.flow;
  if (mode == 1)
    ff.coreSoA = nullptr;
  const std::vector<Vec3> p = probePoints(s, 4096);
  std::vector<double> rt(p.size());
  for (std::size_t k = 0; k < p.size(); ++k)
    rt[k] = flowVelocity(ff, p[k].x, p[k].y, p[k].z).r;
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & 4095;
    const double x[3] = {p[k].x, p[k].y, p[k].z};
    double v[3];
    if (mode == 2)
      coreBiotSavartVelocityTree(ff, x, rt[k], v);
    else
      coreBiotSavartVelocity(ff, x, v);
    benchmark::DoNotOptimize(v);
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()));
}
BENCHMARK(BM_BiotSavart)->ArgsProduct({{16, 64, 256, 1024, 4096}, {0, 1, 2}});

/// An N × N grid of rolling hills, 2 km wide.
const TerrainSurface &benchTerrain(int n) {
  static std::vector<std::pair<int, std::unique_ptr<TerrainSurface>>> cache;
  for (auto &c : cache)
    if (c.first == n)
      return *c.second;
  const double half = 1000.0, h = 2.0 * half / (n - 1);
  const double origin[2] = {-half, -half}, spacing[2] = {h, h};
  std::vector<double> z;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = -half + i * h, y = -half + j * h;
      z.push_back(25.0 * std::sin(x / 120.0) * std::cos(y / 170.0) + 4.0 * std::sin((x + y) / 37.0));
    }
  cache.emplace_back(n, std::make_unique<TerrainSurface>(
                            TerrainSamples::fromGrid(origin, spacing, n, n, z)));
  return *cache.back().second;
}

void BM_TerrainHeight(benchmark::State &state) {
  const TerrainSurface &t = benchTerrain(int(state.range(0)));
  const bool flat = state.range(1) == 1;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-990.0, 990.0);
  std::vector<Vec2> p(4096);
  for (Vec2 &q : p)
    q = Vec2(u(rng), u(rng));
  std::size_t i = 0;
  for (auto _ : state) {
    const Vec2 &q = p[i++ & 4095];
    double z = 0.0, n[3];
    Vec3 normal;
    if (flat)
      terrainHeightAt(t.mesh(), q.x, q.y, z, n);
    else
      t.heightAt(q.x, q.y, z, normal);
    benchmark::DoNotOptimize(z);
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()));
}
BENCHMARK(BM_TerrainHeight)->ArgsProduct({{64, 256, 512}, {0, 1}});

/// Steps of up to 3 m from just above the surface, about half of them crossing it.
std::vector<Vec3> benchSteps(const TerrainSurface &t, std::size_t n) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-990.0, 990.0), d(-1.5, 1.5), up(0.0, 1.0);
  std::vector<Vec3> s;
  for (std::size_t k = 0; k < n; ++k) {
    const double x = u(rng), y = u(rng);
    double z;
    Vec3 nn;
    t.heightAt(x, y, z, nn);
    const Vec3 a(x, y, z + up(rng));
    s.push_back(a);
    s.push_back(a + Vec3(d(rng), d(rng), -2.0 * up(rng)));
  }
  return s;
}

void BM_TerrainSegment(benchmark::State &state) {
  const TerrainSurface &t = benchTerrain(int(state.range(0)));
  const bool flat = state.range(1) == 1;
  const std::vector<Vec3> s = benchSteps(t, 4096);
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = 2 * (i++ & 4095);
    if (flat) {
      const double a[3] = {s[k].x, s[k].y, s[k].z}, b[3] = {s[k + 1].x, s[k + 1].y, s[k + 1].z};
      double tHit = 0.0;
      benchmark::DoNotOptimize(terrainSegmentEntry(t.mesh(), a, b, tHit));
    } else {
      GroundHit hit;
      benchmark::DoNotOptimize(t.intersect(s[k], s[k + 1], hit));
    }
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()));
}
BENCHMARK(BM_TerrainSegment)->ArgsProduct({{64, 256, 512}, {0, 1}});

/// A funnel's particles: within 200 m of the base, a fifth within 1 m of the ground, the rest
/// up to 800 m high, each moving 5 cm (50 m/s × dt = 1e-3 s) in a random direction.
std::vector<Vec3> funnelSteps(const TerrainSurface &t, std::size_t n) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> s;
  for (std::size_t k = 0; k < n; ++k) {
    const double r = 200.0 * std::sqrt(u(rng)), th = 2.0 * kPi * u(rng);
    const double x = r * std::cos(th), y = r * std::sin(th);
    double z;
    Vec3 nn;
    t.heightAt(x, y, z, nn);
    const double above = k % 5 == 0 ? u(rng) : 800.0 * u(rng);
    const Vec3 a(x, y, z + above);
    const Vec3 d = glm::normalize(Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
    s.push_back(a);
    s.push_back(a + 0.05 * d);
  }
  return s;
}

void BM_TerrainCollision(benchmark::State &state) {
  const TerrainSurface &t = benchTerrain(256);
  const std::size_t n = std::size_t(state.range(0));
  const std::vector<Vec3> s = funnelSteps(t, n);
  std::vector<double> x0(n), y0(n), z0(n), x(n), y(n), z(n);
  for (auto _ : state) {
    state.PauseTiming();
    for (std::size_t k = 0; k < n; ++k) {
      x0[k] = s[2 * k].x, y0[k] = s[2 * k].y, z0[k] = s[2 * k].z;
      x[k] = s[2 * k + 1].x, y[k] = s[2 * k + 1].y, z[k] = s[2 * k + 1].z;
    }
    state.ResumeTiming();
    const TerrainCollisionCounts c = collideWithTerrain(
        t.mesh(), TerrainCollision::Slide, false, x0.data(), y0.data(), z0.data(), x.data(), y.data(),
        z.data(), n, 0);
    benchmark::DoNotOptimize(c);
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(n));
}
BENCHMARK(BM_TerrainCollision)->Arg(150000)->Unit(benchmark::kMillisecond)->UseRealTime();
/// Where one flow evaluation's time goes (Documentation/performance.md, "Where the time goes"),
/// 64 segments, points of the particle bench (uniform in the funnel tube), one at a time:
///   0 nearest segment by the tree            1 nearest segment from a certified hint (the
///   2 closest point (nearest + 3 spans)        RK2 midpoint: the point moved by 5 cm)
///   3 profile f, f' at z                      4 flowVelocity "local"
///   5 flowVelocity "biot_savart" tree η=5e-4  6 flowVelocity "biot_savart" exact
///   7 the swirl alone: coreBiotSavartVelocityTree (core + image)
void BM_EvaluationParts(benchmark::State &state) {
  const int part = int(state.range(1));
  Setup s(int(state.range(0)), part >= 5 ? SwirlMode::BiotSavart : SwirlMode::Local,
          part == 6 ? 0.0 : 5e-4);
  const FlowField &ff = s.flow;
  std::vector<double> x, y, z;
  s.seeds(4096, x, y, z);
  const std::size_t n = x.size();
  std::vector<CoreHint> hints(n);
  std::vector<double> zs(n), rt(n);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.03, 0.03);
  for (std::size_t k = 0; k < n; ++k) {
    const double p[3] = {x[k], y[k], z[k]};
    double d2, sp;
    coreNearestSegmentHinted(ff, p, d2, sp, nullptr, &hints[k]);
    const FlowSample f = flowVelocity(ff, x[k], y[k], z[k]);
    zs[k] = f.z;
    rt[k] = std::sqrt(f.r * f.r + ff.deltaF2);
  }
  long taken = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % n;
    const double p[3] = {x[k] + u(rng), y[k] + u(rng), z[k] + u(rng)};
    double d2, sp, f, fp, v[3];
    switch (part) {
    case 0:
      benchmark::DoNotOptimize(coreTreeNearestSegment(ff, p, d2, sp));
      break;
    case 1:
      taken += coreHintHolds(ff, hints[k], p) ? 1 : 0;
      benchmark::DoNotOptimize(coreNearestSegmentHinted(ff, p, d2, sp, &hints[k], nullptr));
      break;
    case 2:
      benchmark::DoNotOptimize(coreClosestPoint(ff, p[0], p[1], p[2]));
      break;
    case 3:
      profileAt(ff, zs[k], f, fp);
      benchmark::DoNotOptimize(f);
      benchmark::DoNotOptimize(fp);
      break;
    case 7:
      coreBiotSavartVelocityTree(ff, p, rt[k], v);
      benchmark::DoNotOptimize(v);
      break;
    default:
      benchmark::DoNotOptimize(flowVelocity(ff, p[0], p[1], p[2]));
    }
  }
  if (part == 1)
    state.counters["hint_taken"] = double(taken) / double(state.iterations());
  state.SetItemsProcessed(std::int64_t(state.iterations()));
}
BENCHMARK(BM_EvaluationParts)->ArgsProduct({{64}, {0, 1, 2, 3, 4, 5, 6, 7}});

} // namespace

BENCHMARK_MAIN();
