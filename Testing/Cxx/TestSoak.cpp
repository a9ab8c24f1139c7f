// Soak test (Documentation/reliability.md, "Soak"): thousands of frames with the particle cap
// reached keep memory flat. A run of 1 substep a frame, the particles' outputs written every
// frame into the caller's buffers (as the VTK layer does), the core's geometry and velocity
// taken every frame. The resident set size (RSS, /proc/self/statm) is sampled every 250
// frames; after the warm-up (the cap is reached at frame 25, the first frames allocate the
// scratch space) it must not grow by more than kGrowthBound beyond what the simulation's
// checkpoints (TornadoSimulation: kept within their own memory budget) account for.
// In the sanitizer build the run is shorter and the RSS is not asserted (ASan's quarantine
// holds freed memory on purpose); LeakSanitizer checks the same code for leaks instead.
#include "Error.h"
#include "Particles/Particles.h"
#include "Scene/Scene.h"
#include "TornadoSimulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <vector>

#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__)
#define TF_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TF_UNDER_ASAN 1
#endif
#endif

namespace {

using namespace tf;

constexpr double kGrowthBound = 2.0 * 1024 * 1024; // bytes of RSS growth after the warm-up

double residentBytes() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return double(resident) * double(sysconf(_SC_PAGESIZE));
}

TEST(Soak, ThousandsOfFramesAtTheParticleCapKeepMemoryFlat) {
#ifdef TF_UNDER_ASAN
  const int frames = 500; // slower under ASan; LeakSanitizer checks for leaks at exit
#else
  const int frames = 4000;
#endif
  const int warmup = 500, every = 250;
  Scene scene = defaultScene();
  scene.time.dt = 1e-3;
  scene.time.frameInterval = 1e-3;
  scene.time.frames = frames;
  scene.core.segments = 32;
  scene.funnel.swirl = SwirlMode::Local; // the cheaper swirl: a short test, the same code paths
  scene.core.circulation = 25000.0;
  scene.core.wind = Vec3(8.0, 3.0, 0.0);
  scene.particles.perStep = 20;
  scene.particles.max = 500;
  scene.particles.lifetime = 30.0;
  scene.particles.condensationPerStep = 10; // and condensation, at its own cap
  scene.particles.condensationMax = 300;
  scene.particles.condensationLifetime = 30.0;
  TornadoSimulation sim(scene);

  const std::size_t cap =
      std::size_t(scene.particles.max) + std::size_t(scene.particles.condensationMax);
  std::vector<double> points(3 * cap), velocity(3 * cap), speed(cap), psi(cap), age(cap), r(cap),
      z(cap);
  std::vector<std::int64_t> id(cap);
  double warmRss = 0.0, warmCheckpoints = 0.0, peakExcess = 0.0;
  std::size_t maxCount = 0;
  std::printf("soak: %d frames, particle cap %zu\n  frame      RSS (MiB)  checkpoints (MiB)  particles\n",
              frames, cap);
  for (int k = 0; k < frames; ++k) {
    ASSERT_TRUE(sim.advanceTo(k));
    const ParticleSystem *p = sim.particles();
    ASSERT_NE(p, nullptr);
    maxCount = std::max(maxCount, p->count());
    ParticleOutput out;
    out.points = points.data();
    out.velocity = velocity.data();
    out.speed = speed.data();
    out.streamFunction = psi.data();
    out.id = id.data();
    out.age = age.data();
    out.r = r.data();
    out.z = z.data();
    if (p->count() > 0)
      p->output(sim.flow(), out);
    for (std::size_t i = 0; i < p->count(); ++i)
      ASSERT_TRUE(std::isfinite(points[3 * i]) && std::isfinite(speed[i])) << "frame " << k;
    const FilamentGeometry g = sim.coreGeometry();
    const std::vector<Vec3> v = sim.coreVelocity();
    ASSERT_EQ(v.size(), sim.core().points.size());
    if ((k + 1) % every == 0) {
      const double rss = residentBytes();
      const double checkpoints = double(sim.checkpointBytes());
      std::printf("  %5d  %13.2f  %17.2f  %9zu\n", k + 1, rss / 1048576.0, checkpoints / 1048576.0,
                  p->count());
      if (k + 1 == warmup) {
        warmRss = rss;
        warmCheckpoints = checkpoints;
      } else if (k + 1 > warmup) {
        peakExcess = std::max(peakExcess, (rss - warmRss) - (checkpoints - warmCheckpoints));
      }
    }
  }
  EXPECT_EQ(maxCount, cap) << "the particle cap was never reached";
  std::printf("soak: RSS growth after frame %d beyond the checkpoints: %.3f MiB (bound %.1f MiB)\n",
              warmup, peakExcess / 1048576.0, kGrowthBound / 1048576.0);
#ifndef TF_UNDER_ASAN
  EXPECT_LT(peakExcess, kGrowthBound)
      << "memory grows over the run: " << peakExcess / 1048576.0 << " MiB after the warm-up";
#endif
}

} // namespace
