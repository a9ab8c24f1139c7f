// The bench (Bench.h): throughput of the particle step and of the core step
// (Documentation/performance.md), `twisterforge bench` and twisterforge-bench.
//
// Set-up. The scene is tf::defaultScene() (Kernels/Scene/Scene.h: the defaults every scene
// file starts from), or --scene FILE; the bench only adds its synthetic load to it. The core
// is the scene's resampled into M segments (--segments; default the scene's core.segments),
// its core radius a = core_radius_fraction x L capped at l/10 (so that thousands of segments
// still have l >> a); the funnel is the scene's at t = 0, the swirl mode and the Biot-Savart
// tolerance eta (FlowField::swirlTolerance; 0 = exact) from the flags. N particles
// (--particles, not the scene's particle settings) are seeded at once, uniformly in the funnel
// tube r < f(z) around a uniformly random arc length (ParticleSystem's "core" emission, one
// step of N: no seeding ramp); or read from --seeds (one "x y z" or "x,y,z" per line).
//
// Measured, each K times after W warm-up steps, with the median reported:
//   particle step  = the flow snapshot (makeFlowField: profile table, span coefficients,
//                    segment tree), its device mapping and the RK2 advection of all N
//                    particles (ParticleFlowKernels::advect, the loop ParticleSystem::step
//                    runs) plus the ageing pass; seeding/removal of 10 particles a step and
//                    output evaluation are not included;
//   core step      = one FilamentDynamics::step (RK4 of the self-induced motion, image and
//                    LIA, ends on the ground, remeshing check) of the M-segment core.
// Printed: one line of key=value pairs, among them particle_steps_per_s = N / median particle
// step time (wall clock; step_min_ms is the fastest step), cpu_ms_per_step (the median CPU
// time of a step summed over all threads: what the step costs when the cores are not shared
// with other programs is about cpu_ms_per_step / threads), core_step_ms (median;
// core_step_min_ms the fastest) and bytes_per_particle (ParticleSystem's state per particle).
//
// --seeds/--dt/--out (the peer comparison, scripts/peer_compare.py): advect the given seeds K
// steps of DT through the static core's flow and write the final positions ("x y z" lines).
// --compare-host: also advect on the host executor from the same start and print the largest
// position difference (the GPU check of scripts/gpu-check.sh).
//
// The frame bench (--frames K > 0): the real frame loop, TornadoSimulation::advanceTo, of the
// scene (the default scene unless --scene; the swirl from --swirl), with N = --particles alive
// from the start: N particles seeded at t = 0 uniformly in the funnel tube r < f(z) around a
// uniformly random arc length (ParticleSystem's "core" emission keyed by particles.seed, one
// step of N), put into the run's particle system (ParticleIds −N … −1, age 0; the cap raised
// so that the scene's own emission of the K frames never drops them). Each frame is the whole
// frame: core dynamics, emission, particle steps, snapshot rebuilds, checkpoints (no output).
// One untimed frame, then K timed ones; frame_ms is their median (frame_min_ms the fastest),
// frames_per_s = 1000 / frame_ms, realtime_factor = frame_interval / frame time.
// Accuracy: a subset of S = --error-particles of the same seeds (every ⌊N/S⌋-th) is run for
// 1 s of simulated time in the mode, and in a reference run whose particles take fixed steps
// of 1/16 ms on a time axis of 1/8 ms steps (tf::particleReferenceScene: the core's
// instants, the snapshot and the field every 1/8 ms, two RK2 substeps in each); both without
// emission. particle_error_p95_m / _max_m: the 95th percentile and
// the largest distance between a particle's end points in the two (over the particles alive
// in both: error_particles). Two modes, one line each: "adaptive", the scene's particle steps
// sized by need (particles.step_interval, particles.max_turn; --step-interval, --max-turn),
// and "fixed", the old stepping (one RK2 step of each 1 ms core step); --fixed-steps: only it.
// --seeds FILE (with --frames): these N points ("x y z" lines) are the seeds at t = 0 instead
// of the tube seeds (ParticleIds i − N for the i-th line; --particles is then N). --error-time T:
// the accuracy runs last T s (rounded to whole frames, at least one; default 1 s). --out FILE:
// the end points of the accuracy runs, one "run id x y z" line a particle, run "reference",
// "adaptive" or "fixed" (the peer comparison, scripts/peer_compare.py --moving-core).
// density_ms: the median time, after each timed frame, of splatting the particles onto the
// Density output's grid (particles.density_resolution points an axis, density_resolution=;
// theory.md §4.5), not included in frame_ms (the VTK source does it once per frame shown);
// density_cpu_ms its CPU time (all threads).
// output_ms: the median time, after each timed frame, of the particles' outputs (positions,
// Velocity, Speed, StreamFunction, RadialDistance, ArcLength, ids, ages: ParticleSystem::output
// in the frame's snapshot, as the VTK source fills its Particles output for each frame shown),
// not included in frame_ms; output_cpu_ms its CPU time.
// First line, bench_core: the core's share of a frame, the scene's core (and suction vortices)
// alone without particles, 25 frames (or K) after an untimed one, 3 interleaved runs of each:
// core_ms / core_cpu_ms (median wall / CPU a frame) with the core's own step core_step_s
// (theory.md §2.4), core_ms_1dt / core_cpu_ms_1dt with a core step every time.dt.
// --core-step-limit M caps the core's own step of the particle modes at M time.dt (1: as before).
#include "Tools/Bench.h"

#include "Tools/Flags.h"

#include "Core/CurveResampling.h"
#include "Error.h"
#include "Core/Filament.h"
#include "Funnel/FunnelFlow.h"
#include "Particles/ParticleKernels.h"
#include "Particles/Particles.h"
#include "Funnel/ProfileKeyframes.h"
#include "Scene/Scene.h"
#include "TornadoSimulation.h"

#ifdef _OPENMP
#include <omp.h>
#endif

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace tf {
namespace tools {

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  if (v.empty())
    return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/// CPU time of the process (all threads), s: on a shared machine the wall time of a step
/// includes the time other programs held the cores; the CPU time does not.
double processCpuSeconds() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec) +
         double(u.ru_stime.tv_sec) + 1e-6 * double(u.ru_stime.tv_usec);
}

std::vector<double> readSeeds(const std::string &path) {
  std::ifstream in(path);
  if (!in)
    throw tf::Error("--seeds \"" + path + "\" cannot be read");
  std::vector<double> xyz;
  std::string line;
  while (std::getline(in, line)) {
    for (char &c : line)
      if (c == ',')
        c = ' ';
    std::istringstream ls(line);
    double p[3];
    if (ls >> p[0] >> p[1] >> p[2])
      xyz.insert(xyz.end(), p, p + 3);
  }
  if (xyz.empty())
    throw tf::Error("--seeds \"" + path + "\" holds no points");
  return xyz;
}

/// The snapshot without its accelerations (Documentation/performance.md): linear scans,
/// per-call span coefficients, the per-segment Biot–Savart loop.
void stripAcceleration(tf::FlowField &flow) {
  flow.spanCoefficients = nullptr;
  flow.curveDeviation = -1.0;
  flow.coreSoA = nullptr;
  flow.segmentTangentSoA = nullptr;
  flow.treeLeaves = 0;
  flow.treeNodes = nullptr;
  flow.treeVertices = nullptr;
  flow.treeTangents = nullptr;
  flow.swirlTolerance = 0.0;
}

struct Positions {
  std::vector<double> x, y, z, age;
};

/// The timed particle loop: K steps (after W warm-up ones) of snapshot + advection + ageing.
struct ParticleBench {
  std::vector<double> stepSeconds, snapshotSeconds, cpuSeconds;
};

ParticleBench runParticles(const tf::Filament &core, const tf::FilamentParams &params,
                           const tf::FunnelSettings &funnel, const tf::ProfileKeyframes &profile,
                           double tolerance, bool baseline, bool hints, double dt, int warmup,
                           int steps, const tf::ParticleExecution &exec, Positions &p,
                           std::ostream *trajectory = nullptr, int every = 1,
                           tf::FilamentDynamics *dynamics = nullptr) {
  const tf::ParticleFlowKernels kernels = tf::funnelFlowKernels();
  tf::FlowFieldStorage storage;
  const std::size_t n = p.x.size();
  // The persistent hints (Particles.h), as the particle system keeps them: none at first.
  // Without the hints' certificates (--no-hints) their segments are still kept (they are the
  // particles' state: the first sample's span, theory.md §4.4) and their bounds dropped
  // before every step, so the searches run, seeded by them.
  std::vector<tf::ParticleHint> hint(n);
  tf::CoreMotion motion;
  tf::ParticlePositionsOnDevice resident;
  resident.attach(p.x.data(), p.y.data(), p.z.data(), n, exec.executor, hint.data());
  resident.push(0, n);
  ParticleBench out;
  auto record = [&](int step) {
    if (!trajectory)
      return;
    resident.pull(0, n);
    for (std::size_t i = 0; i < n; ++i)
      *trajectory << step << " " << i << " " << p.x[i] << " " << p.y[i] << " " << p.z[i] << "\n";
  };
  record(0);
  tf::Filament moving = core;
  for (int s = 0; s < warmup + steps; ++s) {
    if (dynamics && s > 0) // untimed: the core step has its own figure
      dynamics->step(moving, dt, (s - 1) * dt);
    const double c0 = processCpuSeconds();
    const Clock::time_point t0 = Clock::now();
    tf::FlowField flow = tf::makeFlowField(storage, moving, params, funnel, profile, 0.0);
    flow.swirlTolerance = funnel.swirl == tf::SwirlMode::BiotSavart ? tolerance : 0.0;
    if (baseline)
      stripAcceleration(flow);
    const Clock::time_point t1 = Clock::now();
    if (!hints) { // (the device's copy with them: the positions are resident, the hints too)
      resident.pull(0, n);
      for (tf::ParticleHint &h : hint)
        h.far = 0.0f;
      resident.push(0, n);
    }
    {
      const tf::DeviceFlowField field(flow, exec.executor);
      kernels.advectHinted(field.device(), dt, p.x.data(), p.y.data(), p.z.data(), hint.data(),
                           hints ? motion.update(flow) : -1.0, n, exec);
    }
    double *age = p.age.data();
    const std::int64_t count = std::int64_t(n);
    const int threads = tf::particleThreadCount(exec);
#pragma omp parallel for simd schedule(static) num_threads(threads) if (count > 4096)
    for (std::int64_t i = 0; i < count; ++i)
      age[i] += dt;
    const Clock::time_point t2 = Clock::now();
    const double c1 = processCpuSeconds();
    if (s >= warmup) {
      out.stepSeconds.push_back(seconds(t0, t2));
      out.snapshotSeconds.push_back(seconds(t0, t1));
      out.cpuSeconds.push_back(c1 - c0);
    }
    if ((s + 1) % every == 0)
      record(s + 1);
  }
  resident.pull(0, n);
  return out;
}

/// The frame bench's scene for a mode: "adaptive", "fixed" or "reference".
tf::Scene framesScene(const BenchOptions &o, const std::string &mode, long cap, int frames) {
  tf::Scene scene = o.scene.empty() ? tf::defaultScene() : tf::loadSceneFile(o.scene);
  if (!o.sceneSwirl)
    scene.funnel.swirl = o.swirl;
  tf::ParticleSettings &ps = scene.particles;
  ps.device = o.device == "gpu" ? tf::DeviceMode::Gpu : tf::DeviceMode::Cpu;
  ps.max = int(std::min<long>(cap, 100000000));
  ps.condensationMax = ps.max; // the seeds are of both kinds (by their ids)
  if (mode == "adaptive") {
    if (o.stepInterval > 0.0)
      ps.stepInterval = o.stepInterval;
    if (o.maxTurn > 0.0)
      ps.maxTurn = o.maxTurn;
  } else if (mode == "fixed") {
    ps.stepInterval = scene.time.dt; // every core step
    ps.fixedSubsteps = 1;
  } else {
    scene = tf::particleReferenceScene(scene);
  }
  scene.time.frames = std::max(scene.time.frames, frames + 1);
  return scene;
}

/// N particles in the funnel tube of the run's snapshot at t = 0 (the frame bench's set-up).
tf::ParticleState tubeSeeds(tf::TornadoSimulation &sim, long n) {
  tf::ParticleSettings ps = sim.scene().particles;
  ps.perStep = int(n);
  ps.max = int(n);
  ps.condensationPerStep = 0;
  ps.condensationMax = 0;
  ps.lifetime = 1e9;
  ps.emit = tf::EmitMode::Core;
  ps.emitRadiusFactor = 1.0;
  ps.device = tf::DeviceMode::Cpu;
  ps.fixedSubsteps = 0;
  tf::ParticleSystem system(ps);
  const tf::FlowField &flow = sim.flow();
  const tf::GroundPlane &ground = sim.dynamics().params().ground;
  tf::ParticleDomain domain = tf::defaultParticleDomain(flow, ground);
  domain.radius *= 4.0;
  domain.top *= 4.0;
  system.step(flow, 0, sim.scene().time.dt, ground, domain); // seeds, and one RK2 step
  tf::ParticleState state = system.saveState();
  const std::int64_t count = std::int64_t(state.x.size());
  for (std::int64_t i = 0; i < count; ++i) {
    state.id[std::size_t(i)] = i - count; // below every id the run's emission gives
    state.age[std::size_t(i)] = 0.0;
  }
  state.lastStep = -1;
  return state;
}

/// The seeds of --seeds (x, y, z triples) as a state at t = 0: ParticleIds i − N.
tf::ParticleState fileSeeds(const std::vector<double> &xyz) {
  tf::ParticleState state;
  const std::size_t n = xyz.size() / 3;
  for (std::size_t i = 0; i < n; ++i) {
    state.x.push_back(xyz[3 * i]);
    state.y.push_back(xyz[3 * i + 1]);
    state.z.push_back(xyz[3 * i + 2]);
    state.age.push_back(0.0);
    state.id.push_back(std::int64_t(i) - std::int64_t(n));
  }
  state.lastStep = -1;
  return state;
}

tf::ParticleState subset(const tf::ParticleState &all, std::size_t count) {
  tf::ParticleState s;
  const std::size_t n = all.x.size();
  const std::size_t stride = count > 0 ? std::max<std::size_t>(1, n / count) : n + 1;
  for (std::size_t i = 0; i < n && s.x.size() < count; i += stride) {
    s.x.push_back(all.x[i]);
    s.y.push_back(all.y[i]);
    s.z.push_back(all.z[i]);
    s.age.push_back(all.age[i]);
    s.id.push_back(all.id[i]);
  }
  s.lastStep = all.lastStep;
  return s;
}

struct EndPoints {
  std::vector<std::int64_t> id;
  std::vector<double> x, y, z;
};

/// The seeds' end points after `seconds` of simulated time in `scene` (its emission off),
/// rounded to whole frames (at least one).
EndPoints endPointsAfter(tf::Scene scene, const tf::ParticleState &seeds, double seconds) {
  scene.particles.perStep = 0;
  scene.particles.condensationPerStep = 0;
  scene.particles.flamePerStep = 0;
  scene.particles.smokePerStep = 0;
  const int frames = std::max(1, int(std::lround(seconds / scene.time.frameInterval)));
  scene.time.frames = std::max(scene.time.frames, frames + 1);
  tf::TornadoSimulation sim(scene);
  sim.setCheckpointPolicy(1, 0);
  sim.particles()->restoreState(seeds);
  sim.advanceTo(frames);
  const tf::ParticleSystem &p = *sim.particles();
  EndPoints e;
  e.id.assign(p.id(), p.id() + p.count());
  e.x.assign(p.x(), p.x() + p.count());
  e.y.assign(p.y(), p.y() + p.count());
  e.z.assign(p.z(), p.z() + p.count());
  return e;
}

/// The 95th percentile and the largest end-point distance over the ids in both (ids sorted).
void endPointErrors(const EndPoints &a, const EndPoints &ref, double &p95, double &most,
                    std::size_t &compared) {
  std::vector<double> d;
  std::size_t j = 0;
  for (std::size_t i = 0; i < a.id.size(); ++i) {
    while (j < ref.id.size() && ref.id[j] < a.id[i])
      ++j;
    if (j < ref.id.size() && ref.id[j] == a.id[i]) {
      const double dx = a.x[i] - ref.x[j], dy = a.y[i] - ref.y[j], dz = a.z[i] - ref.z[j];
      const double e = std::sqrt(dx * dx + dy * dy + dz * dz);
      d.push_back(std::isfinite(e) ? e : 1e300);
    }
  }
  compared = d.size();
  p95 = most = 0.0;
  if (d.empty())
    return;
  std::sort(d.begin(), d.end());
  p95 = d[std::min(d.size() - 1, std::size_t(std::ceil(0.95 * double(d.size()))) - 1)];
  most = d.back();
}

/// The core's share of a frame (theory.md §2.4, "The core's own step"): the scene without particles
/// (no emission, no snapshots: the core and its suction vortices only), `frames` frames after
/// an untimed one, the core step capped at `limit` time.dt (1: a core step every time.dt, the
/// stepping before; 0: the engine's choice). Medians over the frames of the wall and CPU time,
/// in ms; `substeps`: the core step's m at the end.
void coreFrameCost(const tf::Scene &base, int limit, int frames, double &wallMs, double &cpuMs,
                   int &substeps) {
  tf::Scene scene = tf::coreOnlyScene(base);
  scene.time.frames = std::max(scene.time.frames, frames + 2);
  tf::TornadoSimulation sim(scene);
  sim.setCoreStepLimit(limit);
  sim.advanceTo(1);
  std::vector<double> wall, cpu;
  for (int f = 2; f < frames + 2; ++f) {
    const double c0 = processCpuSeconds();
    const Clock::time_point t0 = Clock::now();
    sim.advanceTo(f);
    wall.push_back(seconds(t0, Clock::now()));
    cpu.push_back(processCpuSeconds() - c0);
  }
  wallMs = 1e3 * median(wall);
  cpuMs = 1e3 * median(cpu);
  substeps = sim.coreSubsteps();
}

int runFrameBench(const BenchOptions &o) {
  const tf::Scene base = o.scene.empty() ? tf::defaultScene() : tf::loadSceneFile(o.scene);
  const long substeps = std::max(1L, std::lround(base.time.frameInterval / base.time.dt));
  // The seeds, and the reference end points of their subset (shared by the modes).
  tf::ParticleState seeds, few;
  EndPoints reference;
  double referenceDt = 0.0, referenceSubstep = 0.0;
  if (!o.seeds.empty())
    seeds = fileSeeds(readSeeds(o.seeds));
  const long alive = o.seeds.empty() ? o.particles : long(seeds.x.size());
  const long cap =
      alive + long(tf::particlesPerStep(base.particles)) * substeps * long(o.frames + 2) + 16;
  std::vector<std::string> modes;
  if (!o.fixedOnly)
    modes.push_back("adaptive");
  modes.push_back("fixed");
  if (o.seeds.empty()) {
    tf::TornadoSimulation sim(framesScene(o, "fixed", cap, o.frames));
    seeds = tubeSeeds(sim, o.particles);
  }
  std::ofstream endPointsOut;
  if (!o.out.empty()) {
    endPointsOut.open(o.out);
    if (!endPointsOut)
      throw tf::Error("--out \"" + o.out + "\" cannot be written");
    endPointsOut.precision(17);
  }
  auto writeEndPoints = [&](const std::string &run, const EndPoints &e) {
    if (!endPointsOut.is_open())
      return;
    for (std::size_t i = 0; i < e.id.size(); ++i)
      endPointsOut << run << " " << e.id[i] << " " << e.x[i] << " " << e.y[i] << " " << e.z[i]
                   << "\n";
    if (!endPointsOut)
      throw tf::Error("--out \"" + o.out + "\" cannot be written");
  };
  if (o.errorParticles > 0) {
    few = subset(seeds, std::size_t(o.errorParticles));
    const tf::Scene referenceScene = framesScene(o, "reference", cap, o.frames);
    referenceDt = referenceScene.time.dt;
    referenceSubstep = referenceDt / double(referenceScene.particles.fixedSubsteps);
    reference = endPointsAfter(referenceScene, few, o.errorTime);
    writeEndPoints("reference", reference);
  }
  {
    // The core alone, its own step against a step every time.dt, interleaved, 3 runs each.
    const tf::Scene scene = framesScene(o, "adaptive", cap, o.frames);
    const int coreFrames = std::max(o.frames, 25);
    std::vector<double> wallAuto, cpuAuto, wallOne, cpuOne;
    int m = 1, one = 1;
    for (int run = 0; run < 3; ++run) {
      double w = 0.0, c = 0.0;
      coreFrameCost(scene, 0, coreFrames, w, c, m);
      wallAuto.push_back(w);
      cpuAuto.push_back(c);
      coreFrameCost(scene, 1, coreFrames, w, c, one);
      wallOne.push_back(w);
      cpuOne.push_back(c);
    }
    std::ostringstream line;
    line.precision(4);
    line << "bench_core frames=" << coreFrames << " core_dt_s=" << scene.time.dt
         << " core_step_s=" << double(m) * scene.time.dt << " core_ms=" << median(wallAuto)
         << " core_cpu_ms=" << median(cpuAuto) << " core_step_1dt_s=" << scene.time.dt
         << " core_ms_1dt=" << median(wallOne) << " core_cpu_ms_1dt=" << median(cpuOne);
    std::cout << line.str() << std::endl;
  }
  for (const std::string &mode : modes) {
    const tf::Scene scene = framesScene(o, mode, cap, o.frames);
    tf::TornadoSimulation sim(scene);
    sim.setCoreStepLimit(o.coreStepLimit);
    sim.particles()->restoreState(seeds);
    sim.advanceTo(1); // untimed: the hints and the caches warm up
    std::vector<double> frameSeconds, cpuSeconds, densitySeconds, densityCpuSeconds,
        outputSeconds, outputCpuSeconds;
    // The Particles output's arrays (their capacity kept from frame to frame).
    std::vector<double> points, velocity, speed, psi, age, radial, arc;
    std::vector<std::int64_t> ids;
    double substepsMean = 0.0;
    // The Density output's splatting after each frame (theory.md §4.5), timed apart.
    const int resolution = scene.particles.densityResolution;
    tf::DensitySplatter splatter;
    std::vector<float> density[tf::kDensityKinds];
    if (resolution > 0)
      for (std::vector<float> &d : density)
        d.resize(std::size_t(resolution) * resolution * resolution);
    float *const densityOut[tf::kDensityKinds] = {density[0].data(), density[1].data()};
    for (int f = 2; f < o.frames + 2; ++f) {
      const double c0 = processCpuSeconds();
      const Clock::time_point t0 = Clock::now();
      sim.advanceTo(f);
      const Clock::time_point t1 = Clock::now();
      const double c1 = processCpuSeconds();
      frameSeconds.push_back(seconds(t0, t1));
      cpuSeconds.push_back(c1 - c0);
      const tf::ParticleSystem &p = *sim.particles();
      if (p.count() > 0)
        substepsMean = double(p.lastSubsteps()) / double(p.count());
      if (resolution > 0) {
        tf::DensityGrid grid;
        const tf::DensityBox box = sim.densityBox();
        const double e0 = processCpuSeconds();
        const Clock::time_point d0 = Clock::now();
        splatter.splat(p, box, resolution, tf::particleThreadCount(p.execution()), nullptr,
                       densityOut, grid);
        densitySeconds.push_back(seconds(d0, Clock::now()));
        densityCpuSeconds.push_back(processCpuSeconds() - e0);
      }
      const std::size_t n = p.count();
      for (std::vector<double> *v : {&points, &velocity})
        v->resize(3 * n);
      for (std::vector<double> *v : {&speed, &psi, &age, &radial, &arc})
        v->resize(n);
      ids.resize(n);
      tf::ParticleOutput out;
      out.points = points.data();
      out.velocity = velocity.data();
      out.speed = speed.data();
      out.streamFunction = psi.data();
      out.id = ids.data();
      out.age = age.data();
      out.r = radial.data();
      out.z = arc.data();
      const double o0 = processCpuSeconds();
      const Clock::time_point w0 = Clock::now();
      if (n > 0)
        p.output(sim.flow(), out);
      outputSeconds.push_back(seconds(w0, Clock::now()));
      outputCpuSeconds.push_back(processCpuSeconds() - o0);
    }
    double p95 = 0.0, most = 0.0;
    std::size_t compared = 0;
    if (o.errorParticles > 0) {
      const EndPoints ends = endPointsAfter(scene, few, o.errorTime);
      writeEndPoints(mode, ends);
      endPointErrors(ends, reference, p95, most, compared);
    }
    const double frameMs = 1e3 * median(frameSeconds);
    const double frameMinMs = 1e3 * *std::min_element(frameSeconds.begin(), frameSeconds.end());
    const tf::ParticleSettings &ps = scene.particles;
    const long k = std::max(1L, std::lround(ps.stepInterval / scene.time.dt));
    std::ostringstream line;
    line.precision(4);
    line << "bench_frames mode=" << mode << " particles=" << sim.particles()->count()
         << " segments=" << sim.core().points.size() - 1 << " swirl="
         << (scene.funnel.swirl == tf::SwirlMode::Local ? "local" : "biot_savart")
         << " threads=" << tf::particleThreadCount(sim.particles()->execution())
         << " device=" << tf::particleExecutorName(sim.particles()->execution().executor)
         << " frames=" << o.frames << " frame_interval_s=" << scene.time.frameInterval
 << " core_dt_s=" << scene.time.dt
         << " core_step_s=" << double(sim.coreSubsteps()) * scene.time.dt << " particle_step_s=" << double(k) * scene.time.dt
         << " max_turn_rad=" << (mode == "adaptive" ? ps.maxTurn : 0.0)
         << " substeps_mean=" << substepsMean << " frame_ms=" << frameMs
         << " frame_min_ms=" << frameMinMs << " frames_per_s=" << 1e3 / frameMs
         << " realtime_factor=" << scene.time.frameInterval / (1e-3 * frameMs)
         << " cpu_ms_per_frame=" << 1e3 * median(cpuSeconds)
         << " particle_error_p95_m=" << p95 << " particle_error_max_m=" << most
         << " error_particles=" << compared << " error_time_s="
         << std::max(1L, std::lround(o.errorTime / scene.time.frameInterval)) *
                scene.time.frameInterval
         << " reference_step_s=" << referenceSubstep << " reference_dt_s=" << referenceDt
         << " density_resolution=" << resolution << " density_ms="
         << (densitySeconds.empty() ? 0.0 : 1e3 * median(densitySeconds))
         << " density_cpu_ms=" << (densityCpuSeconds.empty() ? 0.0 : 1e3 * median(densityCpuSeconds))
         << " output_ms=" << 1e3 * median(outputSeconds)
         << " output_cpu_ms=" << 1e3 * median(outputCpuSeconds);
    std::cout << line.str() << std::endl;
  }
  return 0;
}

} // namespace

int runBench(const BenchOptions &o) {
#ifdef _OPENMP
  if (o.threads > 0)
    omp_set_num_threads(o.threads);
#endif
  if (o.frames > 0)
    return runFrameBench(o);
  const tf::Scene scene = o.scene.empty() ? tf::defaultScene() : tf::loadSceneFile(o.scene);
  const double dt = o.dt > 0.0 ? o.dt : scene.time.dt;
  const int segments = o.segments > 0 ? o.segments : scene.core.segments;

  // The core: resampled into M segments; ℓ >> a kept for any M.
  tf::Filament core;
  core.points = tf::resampleCurve(scene.core.points, scene.core.interpolation, false, segments);
  const double length = tf::polylineLength(core.points, false);
  tf::FilamentParams params;
  params.circulation = scene.core.circulation;
  params.coreRadius =
      std::min(scene.core.coreRadiusFraction * length, 0.1 * length / double(segments));
  params.selfAdvection = true;
  params.wind = scene.core.wind;
  params.windKeyframes = scene.core.windKeyframes;
  params.top = scene.core.top;
  params.hasGround = true;
  params.ground.point = scene.terrain.point;
  params.ground.normal = glm::normalize(scene.terrain.normal);
  params.targetSegmentLength = length / double(segments);
  tf::FilamentDynamics dynamics(params);
  dynamics.anchorEnds(core, 0.05 * params.targetSegmentLength);
  if (core.baseAnchored)
    core.points.front() = params.ground.project(core.points.front());

  tf::FunnelSettings funnel = scene.funnel;
  if (!o.sceneSwirl)
    funnel.swirl = o.swirl;
  std::vector<tf::ProfileKeyframes::Keyframe> keys;
  for (const tf::ProfileKeyframe &k : funnel.keyframes)
    keys.push_back({k.time, k.profile});
  const tf::ProfileKeyframes profile(keys);

  tf::ParticleExecution exec;
  exec.executor = o.device == "gpu" ? tf::selectParticleExecutor(tf::DeviceMode::Gpu)
                                    : tf::ParticleExecutor::Host;
  exec.threads = o.threads;

  // The particles.
  Positions p;
  if (!o.seeds.empty()) {
    const std::vector<double> xyz = readSeeds(o.seeds);
    const std::size_t n = xyz.size() / 3;
    p.x.resize(n);
    p.y.resize(n);
    p.z.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      p.x[i] = xyz[3 * i];
      p.y[i] = xyz[3 * i + 1];
      p.z[i] = xyz[3 * i + 2];
    }
  } else {
    tf::ParticleSettings ps;
    ps.perStep = int(o.particles);
    ps.max = int(o.particles);
    ps.lifetime = 1e9;
    ps.seed = 1;
    ps.emit = tf::EmitMode::Core;
    ps.emitRadiusFactor = 1.0;
    ps.device = tf::DeviceMode::Cpu;
    tf::ParticleSystem system(ps);
    tf::FlowFieldStorage storage;
    tf::FlowField flow = tf::makeFlowField(storage, core, params, funnel, profile, 0.0);
    // Seed only: the seeding step also advects once; a zero-length domain check is avoided by
    // a generous domain.
    tf::ParticleDomain domain = tf::defaultParticleDomain(flow, params.ground);
    domain.radius *= 4.0;
    domain.top *= 4.0;
    tf::ParticleExecution host;
    host.threads = o.threads;
    system.setExecution(host);
    flow.swirlTolerance = funnel.swirl == tf::SwirlMode::BiotSavart ? o.tolerance : 0.0;
    system.step(flow, 0, dt, params.ground, domain);
    const std::size_t n = system.count();
    p.x.assign(system.x(), system.x() + n);
    p.y.assign(system.y(), system.y() + n);
    p.z.assign(system.z(), system.z() + n);
  }
  p.age.assign(p.x.size(), 0.0);
  const std::size_t n = p.x.size();
  Positions start = p;

  std::ofstream trajectory;
  if (!o.trajectory.empty()) {
    trajectory.open(o.trajectory);
    trajectory.precision(17);
    if (!trajectory)
      throw tf::Error("--trajectory \"" + o.trajectory + "\" cannot be written");
  }
  const ParticleBench pb =
      runParticles(core, params, funnel, profile, o.tolerance, o.baseline, o.hints, dt,
                   o.seeds.empty() ? o.warmup : 0, o.steps, exec, p,
                   o.trajectory.empty() ? nullptr : &trajectory, o.every,
                   o.movingCore ? &dynamics : nullptr);
  const double stepMs = 1e3 * median(pb.stepSeconds);
  const double snapshotMs = 1e3 * median(pb.snapshotSeconds);
  const double rate = double(n) / median(pb.stepSeconds);
  const double cpuMs = 1e3 * median(pb.cpuSeconds);

  // The core step, on a copy of the core (self-advection on). Its cost does not depend on dt;
  // for fine cores dt is scaled by 64/M so that a vertex moves by a similar fraction of a
  // segment whatever M (the default scene's tilted base, mirrored in the ground, induces
  // ~Γ/(4π ℓ) there: a 1000-segment core would otherwise outrun its segments and be remeshed
  // into ever more vertices during the timing).
  std::vector<double> coreSeconds;
  const double coreDt = scene.time.dt * std::min(1.0, 64.0 / double(segments));
  {
    tf::Filament moving = core;
    const int coreSteps = std::max(o.steps, 20);
    for (int s = 0; s < o.warmup + coreSteps; ++s) {
      const Clock::time_point t0 = Clock::now();
      dynamics.step(moving, coreDt, s * coreDt);
      const Clock::time_point t1 = Clock::now();
      if (s >= o.warmup)
        coreSeconds.push_back(seconds(t0, t1));
    }
  }
  const double coreMs = 1e3 * median(coreSeconds);
  const double coreMinMs = 1e3 * *std::min_element(coreSeconds.begin(), coreSeconds.end());
  const double stepMinMs = 1e3 * *std::min_element(pb.stepSeconds.begin(), pb.stepSeconds.end());

  double maxDiff = -1.0;
  if (o.compareHost) {
    Positions host = start;
    tf::ParticleExecution hostExec;
    hostExec.threads = o.threads;
    runParticles(core, params, funnel, profile, o.tolerance, o.baseline, o.hints, dt,
                 o.seeds.empty() ? o.warmup : 0, o.steps, hostExec, host, nullptr, 1,
                 o.movingCore ? &dynamics : nullptr);
    maxDiff = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double d = std::max({std::abs(host.x[i] - p.x[i]), std::abs(host.y[i] - p.y[i]),
                                 std::abs(host.z[i] - p.z[i])});
      maxDiff = std::max(maxDiff, std::isnan(d) ? 1e300 : d);
    }
  }

  if (!o.out.empty()) {
    std::ofstream out(o.out);
    out.precision(17);
    for (std::size_t i = 0; i < n; ++i)
      out << p.x[i] << " " << p.y[i] << " " << p.z[i] << "\n";
    if (!out)
      throw tf::Error("--out \"" + o.out + "\" cannot be written");
  }

  const int threads = tf::particleThreadCount(exec);
  std::ostringstream line;
  line.precision(4);
  line << "bench particles=" << n << (o.baseline ? " accel=off" : " accel=on") << " segments=" << segments << " swirl="
       << (funnel.swirl == tf::SwirlMode::Local ? "local" : "biot_savart")
       << " tolerance=" << (funnel.swirl == tf::SwirlMode::Local ? 0.0 : o.tolerance)
       << " device=" << tf::particleExecutorName(exec.executor) << " threads=" << threads
       << " steps=" << o.steps << " dt=" << dt << " step_ms=" << stepMs
       << " step_min_ms=" << stepMinMs << " snapshot_ms=" << snapshotMs
       << " particle_steps_per_s=" << rate
       << " cpu_ms_per_step=" << cpuMs
       << " ns_per_particle_step=" << 1e9 / rate << " core_step_ms=" << coreMs
       << " core_step_min_ms=" << coreMinMs
       << " core_dt=" << coreDt
       << " bytes_per_particle=" << tf::ParticleSystem::stateBytesPerParticle()
       << " hints=" << (o.hints ? "on" : "off")
       << " core=" << (o.movingCore ? "moving" : "static");
  if (maxDiff >= 0.0)
    line << " max_diff_vs_host_m=" << maxDiff;
  std::cout << line.str() << std::endl;
  return 0;
}


namespace {

std::string benchSynopsis(const std::string &program) {
  const std::string pad(program.size() + 8, ' ');
  return program + " [--particles N] [--segments M] [--steps K] [--warmup W]\n" + pad +
         "[--swirl local|biot_savart|scene] [--tolerance ETA | --exact]\n" + pad +
         "[--device cpu|gpu] [--threads T] [--scene SCENE.json]\n" + pad +
         "[--seeds FILE --dt DT --out FILE] [--compare-host]\n" + pad +
         "[--no-accel] [--no-hints] [--moving-core]\n" + pad + "[--trajectory FILE [--every R]]\n" +
         program + " --frames K [--particles N] [--swirl local|biot_savart|scene]\n" + pad +
         "[--scene SCENE.json] [--fixed-steps] [--error-particles S]\n" + pad +
         "[--seeds FILE] [--error-time T] [--out FILE]\n" + pad +
         "[--step-interval H] [--max-turn THETA] [--threads T] [--device cpu|gpu]\n";
}

} // namespace

void addBenchFlags(CLI::App &app, BenchOptions &o, const std::string &program) {
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast); // the last wins
  app.description("throughput of the particle step and of the core step");
  setUsage(app, benchSynopsis(program),
           "Throughput of the particle step and of the core step (Documentation/performance.md): "
           "one line of key=value pairs on stdout.\n\n"
           "The scene: the engine's default scene, tf::defaultScene() (Kernels/Scene/Scene.h: "
           "the scene whose values every key of a scene file defaults to, "
           "Documentation/scene-file.md), or the file of --scene. The bench adds only its "
           "synthetic load: the core resampled into --segments, --particles seeded at once in "
           "the funnel tube (instead of the scene's particle settings), the swirl mode and "
           "tolerance, and --dt.");
  addInteger(app, "--particles", o.particles, 1, 200000000,
             "particles, all seeded at once (default 150000)");
  addInteger(app, "--segments", o.segments, 1, 1 << 20,
             "core segments (default: the scene's core.segments)")
      ->type_name("M");
  addInteger(app, "--steps", o.steps, 1, 1000000, "timed steps after the warm-up (default 20)")
      ->type_name("K");
  addInteger(app, "--warmup", o.warmup, 0, 1000000, "untimed steps first (default 3)")
      ->type_name("W");
  app.add_option_function<std::string>(
         "--swirl",
         [&o](const std::string &v) {
           const std::string mode = parseChoice("--swirl", v, {"local", "biot_savart", "scene"});
           o.sceneSwirl = mode == "scene";
           if (mode == "local")
             o.swirl = tf::SwirlMode::Local;
           else if (mode == "biot_savart")
             o.swirl = tf::SwirlMode::BiotSavart;
         },
         "funnel swirl mode: local, biot_savart (default) or scene (the scene's funnel.swirl)")
      ->type_name("local|biot_savart|scene");
  CLI::Option *tolerance =
      addReal(app, "--tolerance", o.tolerance, 0.0, false,
              "Biot-Savart tree tolerance eta relative to G/(2 pi r) (default 5e-4)")
          ->type_name("ETA");
  app.add_flag_callback("--exact", [&o]() { o.tolerance = 0.0; },
                        "the exact sum over all segments (eta = 0)")
      ->excludes(tolerance);
  addChoice(app, "--device", o.device, {"cpu", "gpu"},
            "cpu (host threads, default) or gpu (OpenMP target offload)");
  addInteger(app, "--threads", o.threads, 1, 4096, "host threads (default: OpenMP's)")
      ->type_name("T");
  app.add_option("--scene", o.scene,
                 "take the core, circulation, funnel and ground from this scene file instead "
                 "of tf::defaultScene()")
      ->type_name("SCENE.json");
  app.add_option("--seeds", o.seeds,
                 "advect these points (\"x y z\" lines) instead of seeding (with --frames: "
                 "the seeds at t = 0)")
      ->type_name("FILE");
  addReal(app, "--dt", o.dt, 0.0, true, "particle step, s (default: the scene's time.dt)")
      ->type_name("DT");
  app.add_option("--out", o.out,
                 "write the final positions (\"x y z\" lines; with --frames: the accuracy "
                 "runs' end points, \"run id x y z\" lines, run reference, adaptive or fixed)")
      ->type_name("FILE");
  app.add_flag("--compare-host", o.compareHost,
               "also run on the host executor and print the largest difference");
  app.add_flag("--no-accel", o.baseline,
               "the particle step without the snapshot's acceleration arrays (segment tree, "
               "span coefficients, SoA sums): the plain loops, for comparison");
  app.add_flag_callback("--no-hints", [&o]() { o.hints = false; },
                        "no persistent per-particle hints' certificates (their bounds dropped "
                        "before every step: each midpoint's closest-point search runs, seeded "
                        "by the hint's segment): the same results, for comparison");
  app.add_flag("--moving-core", o.movingCore,
               "the core moves by its own dynamics between particle steps (its step untimed), "
               "as in a simulation: the hints' certificates then allow for its motion; "
               "default: a static core");
  app.add_option("--trajectory", o.trajectory,
                 "write the positions at the start and after every R-th step (\"step i x y z\" "
                 "lines; with --seeds)")
      ->type_name("FILE");
  addInteger(app, "--every", o.every, 1, 1000000, "the R of --trajectory (default 1)")
      ->type_name("R");
  addInteger(app, "--frames", o.frames, 1, 1000000,
             "the frame bench: K frames of the scene's real frame loop with --particles alive "
             "from the start, adaptive and fixed particle steps side by side, each with its "
             "end-point error after 1 s (--error-time) against 1/16 ms steps on a 1/8 ms time axis "
             "(Documentation/performance.md)")
      ->type_name("K");
  addInteger(app, "--core-step-limit", o.coreStepLimit, 0, 1000000,
             "with --frames: the core's own step at most this many time.dt in the particle modes (1: "
             "a core step every time.dt, the stepping before; default 0: the engine's choice, "
             "theory.md §2.4)");
  app.add_flag("--fixed-steps", o.fixedOnly,
               "with --frames: only the fixed stepping (one RK2 step of each core step)");
  addInteger(app, "--error-particles", o.errorParticles, 0, 100000000,
             "with --frames: the seeds whose end points are checked (default 1000; 0: none)")
      ->type_name("S");
  addReal(app, "--error-time", o.errorTime, 0.0, true,
          "with --frames: the simulated time of the accuracy runs, s, rounded to whole frames "
          "(default 1)")
      ->type_name("T");
  addReal(app, "--step-interval", o.stepInterval, 0.0, true,
          "with --frames: the particle step, s (default: the scene's particles.step_interval)")
      ->type_name("H");
  addReal(app, "--max-turn", o.maxTurn, 0.0, true,
          "with --frames: the largest turn a substep, rad (default: the scene's "
          "particles.max_turn)")
      ->type_name("THETA");
}

} // namespace tools
} // namespace tf
