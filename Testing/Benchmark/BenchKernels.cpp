// Google Benchmark suite of the TwisterForge kernels (SPEC §8). Built, not run by ctest; see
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
//
// Particle counters: items_per_second = particle-steps per second.
#include "CurveResampling.h"
#include "Filament.h"
#include "FunnelFlow.h"
#include "ParticleKernels.h"
#include "Particles.h"
#include "ProfileKeyframes.h"
#include "Scene.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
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
