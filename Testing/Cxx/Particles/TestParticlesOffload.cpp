// A dump of the particle state after N steps, for bitwise comparison across builds (theory.md §4:
// results do not depend on the thread count or the device).
//
// Build it twice, host-only and with offload (TWISTERFORGE_OFFLOAD, see
// scripts/cmake/TwisterForgeOffload.cmake), run the offload build with
// OMP_TARGET_OFFLOAD=DISABLED (or on a machine with a GPU), and compare the standard outputs
// byte for byte (cmp). The particle loops run through ParticleExecutor::Device, i.e. the
// `omp target` regions in the offload build (their host fallback without a device) and the
// host loops in the host-only build, then again through ParticleExecutor::Host; both runs
// must print the same hash. What differs between builds (offload compiled, devices) goes to
// standard error.
//
//   usage: TestParticlesOffload [steps=100] [per_step=100]
//   exit status: 0 when the device and host runs agree, 1 otherwise.
#include "Funnel/FlowField.h"
#include "Particles/ParticleKernels.h"
#include "Particles/Particles.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

using namespace tf;

namespace {

/// FNV-1a, 64 bits, over raw bytes.
struct Fnv1a {
  std::uint64_t h = 0xcbf29ce484222325ull;
  void add(const void *data, std::size_t bytes) {
    const unsigned char *p = static_cast<const unsigned char *>(data);
    for (std::size_t i = 0; i < bytes; ++i) {
      h ^= p[i];
      h *= 0x100000001b3ull;
    }
  }
  template <class T> void add(const std::vector<T> &v) { add(v.data(), v.size() * sizeof(T)); }
};

/// A bent core of 33 vertices rising 400 m, a cone profile f = 25 + 0.08 z (tabulated); with
/// `suction`, two suction vortices (theory.md §2.8): the core's copies 12 m to either side.
struct Flow {
  std::vector<double> core, arc, tangent, radius, slope, suctionVertices;
  std::vector<int> suctionStart;
  FlowField field;
  explicit Flow(int swirl, bool suction = false) {
    const int nv = 33;
    double s = 0.0;
    double prev[3] = {0, 0, 0};
    for (int i = 0; i < nv; ++i) {
      const double t = double(i) / (nv - 1);
      const double p[3] = {40.0 * t * t, 15.0 * std::sin(3.0 * t), 400.0 * t};
      if (i > 0)
        s += std::sqrt((p[0] - prev[0]) * (p[0] - prev[0]) + (p[1] - prev[1]) * (p[1] - prev[1]) +
                       (p[2] - prev[2]) * (p[2] - prev[2]));
      const double d[3] = {80.0 * t, 45.0 * std::cos(3.0 * t), 400.0};
      const double dl = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      core.insert(core.end(), {p[0], p[1], p[2]});
      tangent.insert(tangent.end(), {d[0] / dl, d[1] / dl, d[2] / dl});
      arc.push_back(s);
      std::memcpy(prev, p, sizeof prev);
    }
    const int np = 129;
    for (int k = 0; k < np; ++k) {
      radius.push_back(25.0 + 0.08 * 450.0 * k / (np - 1));
      slope.push_back(0.08);
    }
    field.nVertices = nv;
    field.core = core.data();
    field.arcLength = arc.data();
    field.tangent = tangent.data();
    field.circulation = 6000.0;
    field.delta2 = 0.04;
    field.deltaF2 = 0.04;
    field.alpha = 300.0;
    field.swirl = swirl;
    field.hasGround = 1;
    field.nProfile = np;
    field.zMin = 0.0;
    field.dz = 450.0 / (np - 1);
    field.profileRadius = radius.data();
    field.profileSlope = slope.data();
    if (suction) {
      suctionStart = {0, nv, 2 * nv};
      for (double side : {12.0, -12.0})
        for (int i = 0; i < nv; ++i)
          suctionVertices.insert(suctionVertices.end(),
                                 {core[3 * i] + side, core[3 * i + 1], core[3 * i + 2]});
      field.nSuction = 2;
      field.suctionStart = suctionStart.data();
      field.suctionVertices = suctionVertices.data();
      field.suctionCirculation = 900.0;
      field.suctionDelta2 = 9.0;
    }
  }
};

struct Run {
  std::uint64_t hash = 0;
  std::size_t count = 0;
  std::vector<double> x, y, z, velocity, psi;
  std::vector<std::int64_t> id;
};

Run run(int swirl, EmitMode emit, ParticleExecutor executor, int steps, int perStep,
        bool turbulent, bool suction = false) {
  Flow flow(swirl, suction);
  if (turbulent) { // the curl-noise turbulence (Turbulence.h), ramped down at the ground
    flow.field.turbulenceAmplitude = 6.0;
    flow.field.turbulenceLength = 12.0;
    flow.field.turbulencePhase = 0.75;
    flow.field.turbulenceSeed = 31;
  }
  ParticleSettings s;
  s.perStep = perStep;
  s.max = 40 * perStep;
  s.lifetime = 1.5;
  s.condensationPerStep = perStep / 2 + 1; // the funnel's condensation too (theory.md §4.5)
  s.condensationMax = 20 * perStep;
  s.condensationLifetime = 1.0;
  s.seed = 2024;
  s.emit = emit;
  s.emitRadiusFactor = 0.9;
  s.device = DeviceMode::Cpu;
  ParticleSystem ps(s);
  ParticleExecution exec;
  exec.executor = executor;
  ps.setExecution(exec);
  const ParticleDomain domain = defaultParticleDomain(flow.field, GroundPlane());
  for (int n = 0; n < steps; ++n)
    ps.step(flow.field, n, 0.02, GroundPlane(), domain);
  Run r;
  r.count = ps.count();
  const std::size_t c = r.count;
  r.x.assign(ps.x(), ps.x() + c);
  r.y.assign(ps.y(), ps.y() + c);
  r.z.assign(ps.z(), ps.z() + c);
  r.id.assign(ps.id(), ps.id() + c);
  std::vector<double> age(ps.age(), ps.age() + c), speed(c), rr(c), zz(c);
  r.velocity.resize(3 * c);
  r.psi.resize(c);
  ParticleOutput out;
  out.velocity = r.velocity.data();
  out.speed = speed.data();
  out.streamFunction = r.psi.data();
  out.r = rr.data();
  out.z = zz.data();
  ps.output(flow.field, out);
  Fnv1a h;
  for (const std::vector<double> *v : {&r.x, &r.y, &r.z, &age, &r.velocity, &speed, &r.psi, &rr, &zz})
    h.add(*v);
  h.add(r.id);
  r.hash = h.h;
  return r;
}

} // namespace

int main(int argc, char **argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 100;
  const int perStep = argc > 2 ? std::atoi(argv[2]) : 100;
  std::fprintf(stderr, "offload compiled: %s, devices: %d\n",
               particleOffloadCompiled() ? "yes" : "no", particleOffloadDeviceCount());
  bool agree = true;
  // The local and the biot_savart swirl, and the local swirl with turbulence (emit core).
  for (int variant = 0; variant < 3; ++variant)
    for (EmitMode emit : {EmitMode::Base, EmitMode::Core}) {
      const int swirl = variant == 1 ? int(kSwirlBiotSavart) : int(kSwirlLocal);
      const bool turbulent = variant == 2;
      if (turbulent && emit == EmitMode::Base)
        continue; // one turbulent run is enough (its cost: the noise at every sample)
      const Run device = run(swirl, emit, ParticleExecutor::Device, steps, perStep, turbulent);
      const Run host = run(swirl, emit, ParticleExecutor::Host, steps, perStep, turbulent);
      const char *name = emit == EmitMode::Base ? "base" : "core";
      const char *swirlName =
          variant == 0 ? "local" : (variant == 1 ? "biot_savart" : "local+turbulence");
      std::printf("swirl %s, emit %s: steps %d, per_step %d, particles %zu, hash %016" PRIx64
                  "\n",
                  swirlName, name, steps, perStep, device.count, device.hash);
      for (std::size_t i = 0; i < device.count && i < 2; ++i)
        std::printf("  id %" PRId64 " x %a %a %a v %a %a %a psi %a\n", device.id[i],
                    device.x[i], device.y[i], device.z[i], device.velocity[3 * i],
                    device.velocity[3 * i + 1], device.velocity[3 * i + 2], device.psi[i]);
      if (host.hash != device.hash || host.count != device.count) {
        std::printf("  host executor: hash %016" PRIx64 " differs\n", host.hash);
        agree = false;
      }
    }
  { // the suction vortices' velocity (theory.md §2.8): their arrays mapped to the device too
    const Run device = run(kSwirlLocal, EmitMode::Core, ParticleExecutor::Device, steps, perStep, false, true);
    const Run host = run(kSwirlLocal, EmitMode::Core, ParticleExecutor::Host, steps, perStep, false, true);
    std::printf("swirl local, emit core, suction vortices: steps %d, per_step %d, particles %zu, "
                "hash %016" PRIx64 "\n",
                steps, perStep, device.count, device.hash);
    if (host.hash != device.hash || host.count != device.count) {
      std::printf("  host executor: hash %016" PRIx64 " differs\n", host.hash);
      agree = false;
    }
  }
  return agree ? 0 : 1;
}
