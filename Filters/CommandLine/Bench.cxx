// twisterforge bench — throughput of the particle step and of the core step (SPEC §8).
//
//   twisterforge bench [--particles N] [--segments M] [--steps K] [--warmup W]
//                      [--swirl local|biot_savart|scene] [--tolerance ETA | --exact]
//                      [--device cpu|gpu] [--threads T] [--scene SCENE.json]
//                      [--seeds FILE --dt DT --out FILE] [--compare-host]
//
// Plain C++ on the engine (no VTK), so that the same file also builds the standalone
// twisterforge-bench of Testing/Benchmark (a build without ParaView, e.g. on a GPU machine).
//
// Set-up. The core is the scene's (default: the rope tornado of Data/scenes/default.json)
// resampled into M segments, its core radius a = core_radius_fraction × L capped at ℓ/10 (so
// that thousands of segments still have ℓ >> a); the funnel is the scene's at t = 0, the swirl
// mode and the Biot–Savart tolerance η (FlowField::swirlTolerance; 0 = exact) from the flags.
// N particles are seeded at once, uniformly in the funnel tube r < f(z) around a uniformly
// random arc length (ParticleSystem's "core" emission, one step of N: no seeding ramp); or
// read from --seeds (one "x y z" or "x,y,z" per line).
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
// step time (wall clock; step_min_ms is the fastest step), cpu_ms_per_step (the median CPU time of a step summed over all
// threads: what the step costs when the cores are not shared with other programs is about
// cpu_ms_per_step / threads), core_step_ms (median; core_step_min_ms the fastest) and
// bytes_per_particle (ParticleSystem's state per
// particle).
//
// --seeds/--dt/--out (the peer comparison, scripts/peer_compare.py): advect the given seeds K
// steps of DT through the static core's flow and write the final positions ("x y z" lines).
// --compare-host: also advect on the host executor from the same start and print the largest
// position difference (the GPU check of scripts/gpu-check.sh).
#include "CommandLineFlags.h"
#include "Core/CurveResampling.h"
#include "Error.h"
#include "Core/Filament.h"
#include "Funnel/FunnelFlow.h"
#include "Particles/ParticleKernels.h"
#include "Particles/Particles.h"
#include "Funnel/ProfileKeyframes.h"
#include "Scene/Scene.h"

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

namespace {

using Clock = std::chrono::steady_clock;

struct BenchOptions {
  long particles = 150000;
  int segments = 0; // 0: the scene's core.segments (64 for the built-in scene)
  int steps = 20;
  int warmup = 3;
  tf::SwirlMode swirl = tf::SwirlMode::BiotSavart;
  double tolerance = 5e-4;
  std::string device = "cpu";
  int threads = 0;
  std::string scene;
  std::string seeds;
  std::string out;
  double dt = 0.0; // 0: the scene's time.dt
  bool compareHost = false;
  bool baseline = false; // --no-accel: the snapshot without its acceleration arrays
  bool hints = true;     // --no-hints: no persistent per-particle hints
  bool movingCore = false; // --moving-core: the core steps (RK4, untimed) between particle steps
  std::string trajectory;  // --trajectory FILE: positions every `every` steps
  int every = 1;
  bool sceneSwirl = false; // --swirl scene: the scene file's funnel.swirl
};

constexpr const char *kBenchUsage =
    "usage: twisterforge bench [--particles N] [--segments M] [--steps K] [--warmup W]\n"
    "                          [--swirl local|biot_savart|scene] [--tolerance ETA | --exact]\n"
    "                          [--device cpu|gpu] [--threads T] [--scene SCENE.json]\n"
    "                          [--seeds FILE --dt DT --out FILE] [--compare-host]\n"
    "                          [--no-accel] [--no-hints] [--moving-core]\n"
    "                          [--trajectory FILE [--every R]]\n"
    "\n"
    "  --particles  particles, all seeded at once (default 150000)\n"
    "  --segments   core segments (default: the scene's, 64)\n"
    "  --steps      timed steps after the warm-up (default 20)\n"
    "  --warmup     untimed steps first (default 3)\n"
    "  --swirl      funnel swirl mode: local, biot_savart (default) or scene (the scene's)\n"
    "  --tolerance  Biot-Savart tree tolerance eta relative to G/(2 pi r) (default 5e-4)\n"
    "  --exact      the exact sum over all segments (eta = 0)\n"
    "  --device     cpu (host threads) or gpu (OpenMP target offload)\n"
    "  --threads    host threads (default: OpenMP's)\n"
    "  --scene      take the core, circulation, funnel and ground from a scene file\n"
    "  --seeds      advect these points (\"x y z\" lines) instead of seeding\n"
    "  --dt         particle step (default: the scene's time.dt)\n"
    "  --out        write the final positions (\"x y z\" lines)\n"
    "  --compare-host  also run on the host executor and print the largest difference\n"
    "  --no-accel   the particle step without the snapshot's acceleration arrays (segment\n"
    "               tree, span coefficients, SoA sums): the plain loops, for comparison\n"
    "  --no-hints   no persistent per-particle hints (each step's first closest-point\n"
    "               search starts cold, as before them): the same results, for comparison\n"
    "  --moving-core  the core moves by its own dynamics between particle steps (its step\n"
    "               untimed), as in a simulation: the hints' certificates then allow for\n"
    "               its motion; default: a static core\n"
    "  --trajectory write the positions at the start and after every R-th step\n"
    "               (\"step i x y z\" lines; with --seeds)\n";

using tfcli::UsageError;
using tfcli::parseInteger;
using tfcli::parseReal;

BenchOptions parseBench(const std::vector<std::string> &args) {
  BenchOptions o;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string &a = args[i];
    auto value = [&]() -> const std::string & { return tfcli::flagValue(args, i); };
    if (a == "--particles")
      o.particles = parseInteger(a, value(), 1, 200000000);
    else if (a == "--segments")
      o.segments = int(parseInteger(a, value(), 1, 1 << 20));
    else if (a == "--steps")
      o.steps = int(parseInteger(a, value(), 1, 1000000));
    else if (a == "--warmup")
      o.warmup = int(parseInteger(a, value(), 0, 1000000));
    else if (a == "--swirl" && i + 1 < args.size() && args[i + 1] == "scene") {
      ++i;
      o.sceneSwirl = true;
    } else if (a == "--swirl") {
      const std::string &v = value();
      if (v == "local")
        o.swirl = tf::SwirlMode::Local;
      else if (v == "biot_savart")
        o.swirl = tf::SwirlMode::BiotSavart;
      else
        throw UsageError("--swirl must be local or biot_savart, got \"" + v + "\"");
    } else if (a == "--tolerance")
      o.tolerance = parseReal(a, value(), 0.0);
    else if (a == "--exact")
      o.tolerance = 0.0;
    else if (a == "--device") {
      o.device = value();
      if (o.device != "cpu" && o.device != "gpu")
        throw UsageError("--device must be cpu or gpu, got \"" + o.device + "\"");
    } else if (a == "--threads")
      o.threads = int(parseInteger(a, value(), 1, 4096));
    else if (a == "--scene")
      o.scene = value();
    else if (a == "--seeds")
      o.seeds = value();
    else if (a == "--out")
      o.out = value();
    else if (a == "--dt")
      o.dt = parseReal(a, value(), 1e-12);
    else if (a == "--compare-host")
      o.compareHost = true;
    else if (a == "--no-accel")
      o.baseline = true;
    else if (a == "--no-hints")
      o.hints = false;
    else if (a == "--moving-core")
      o.movingCore = true;
    else if (a == "--trajectory")
      o.trajectory = value();
    else if (a == "--every")
      o.every = int(parseInteger(a, value(), 1, 1000000));
    else
      throw UsageError("unknown option \"" + a + "\"");
  }
  return o;
}

/// The rope tornado of Data/scenes/default.json.
tf::Scene benchScene() {
  tf::Scene s = tf::defaultScene();
  s.time.dt = 0.001;
  s.core.points = {{0, 0, 0}, {40, 10, 250}, {150, 60, 520}, {210, 140, 800}, {200, 220, 1000}};
  s.core.circulation = 25000.0;
  s.core.coreRadiusFraction = 0.0005;
  s.core.wind = tf::Vec3(8.0, 3.0, 0.0);
  s.funnel.alpha = 50.0;
  s.funnel.keyframes = {
      tf::ProfileKeyframe{0.0, {{0.0, 35.0}, {150.0, 28.0}, {500.0, 40.0}, {1000.0, 90.0}}}};
  return s;
}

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

/// The snapshot as it was before SPEC §8's accelerations: linear scans, per-call span
/// coefficients, the per-segment Biot–Savart loop.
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
  std::vector<tf::ParticleHint> hint(hints ? n : 0);
  tf::CoreMotion motion;
  tf::ParticlePositionsOnDevice resident;
  resident.attach(p.x.data(), p.y.data(), p.z.data(), n, exec.executor,
                  hints ? hint.data() : nullptr);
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
    {
      const tf::DeviceFlowField field(flow, exec.executor);
      kernels.advectHinted(field.device(), dt, p.x.data(), p.y.data(), p.z.data(),
                           hints ? hint.data() : nullptr, hints ? motion.update(flow) : -1.0, n,
                           exec);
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

int runBench(const BenchOptions &o) {
#ifdef _OPENMP
  if (o.threads > 0)
    omp_set_num_threads(o.threads);
#endif
  const tf::Scene scene = o.scene.empty() ? benchScene() : tf::loadSceneFile(o.scene);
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

} // namespace

/// The `bench` subcommand: args[0] == "bench". Returns the exit status.
int twisterforgeBench(const std::vector<std::string> &args) {
  for (const std::string &a : args)
    if (a == "--help" || a == "-h") {
      std::cout << kBenchUsage;
      return 0;
    }
  try {
    return runBench(parseBench(args));
  } catch (const UsageError &e) {
    std::cerr << "twisterforge bench: " << e.what() << "\n\n" << kBenchUsage;
    return 2;
  } catch (const std::exception &e) {
    std::cerr << "twisterforge bench: error: " << e.what() << "\n";
    return 1;
  }
}
