// The bench: throughput of the particle step and of the core step (Documentation/performance.md),
// an engine tool (plain C++, no VTK). `twisterforge bench` (Filters/CommandLine/twisterforge.cxx)
// and the standalone twisterforge-bench (Testing/Benchmark/BenchMain.cpp, for builds without
// ParaView, e.g. on a GPU machine: scripts/gpu-check.sh) both run it, with the same flags and
// the same output line. Bench.cpp says what is set up and measured.
#ifndef TwisterForge_Tools_Bench_h
#define TwisterForge_Tools_Bench_h

#include "Scene/Scene.h"

#include <string>

namespace CLI {
class App;
}

namespace tf {
namespace tools {

/// The bench's flags (defaults as documented by `--help`).
struct BenchOptions {
  long particles = 150000;
  int segments = 0; // 0: the scene's core.segments
  int steps = 20;
  int warmup = 3;
  tf::SwirlMode swirl = tf::SwirlMode::BiotSavart;
  bool sceneSwirl = false; // --swirl scene: the scene's funnel.swirl
  double tolerance = 5e-4;
  std::string device = "cpu";
  int threads = 0; // 0: OpenMP's default
  std::string scene; // empty: tf::defaultScene()
  std::string seeds;
  std::string out;
  double dt = 0.0; // 0: the scene's time.dt
  bool compareHost = false;
  bool baseline = false;   // --no-accel: the snapshot without its acceleration arrays
  bool hints = true;       // --no-hints: no persistent per-particle hints
  bool movingCore = false; // --moving-core: the core steps (RK4, untimed) between particle steps
  std::string trajectory;  // --trajectory FILE: positions every `every` steps
  int every = 1;
  // The frame bench (--frames K > 0; Bench.cpp "The frame bench").
  int frames = 0;
  bool fixedOnly = false;      // --fixed-steps: only the fixed stepping
  int errorParticles = 1000;   // the subset whose end points are checked (0: none)
  double errorTime = 1.0;      // --error-time: the simulated time of the accuracy runs, s
  double stepInterval = 0.0;   // --step-interval (0: the scene's particles.step_interval)
  double maxTurn = 0.0;        // --max-turn (0: the scene's particles.max_turn)
  int coreStepLimit = 0;       // --core-step-limit: the core step's cap in time.dt (0: none)
};

/// Declares the bench's flags and its help (its usage line for the program named `program`,
/// "twisterforge bench" or "twisterforge-bench", and what the default scene is) on `app`: the
/// `bench` subcommand of twisterforge or twisterforge-bench's own App. The values go into
/// `options`, which must outlive the parse.
void addBenchFlags(CLI::App &app, BenchOptions &options, const std::string &program);

/// Runs the bench and prints its one line of key=value pairs on stdout. Returns 0; throws
/// tf::Error (a scene, seeds or output file that cannot be read or written).
int runBench(const BenchOptions &options);

} // namespace tools
} // namespace tf

#endif
