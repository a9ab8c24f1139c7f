// twisterforge — run a TwisterForge scene from the command line.
//
//   twisterforge run SCENE.json --out DIR [--frames N] [--threads N] [--device D]
//                    [--density] [--overwrite] [--quiet]
//   twisterforge bench [options]   (the engine tool Kernels/Tools/Bench.h)
//
// The flags are parsed by CLI11 (Kernels/Tools/Flags.h): every valued flag as `--flag VALUE`
// or `--flag=VALUE`; `--help` after the program or a subcommand prints its usage and exits 0;
// a usage error (an unknown flag, a bad value: the flag and its allowed range) exits 2.
//
// Writes DIR/core_NNNN.vtp, DIR/particles_NNNN.vtp and DIR/funnel_NNNN.vtp per frame, a scene
// with debris DIR/debris_NNNN.vtp, one with solids DIR/solids_NNNN.vtp, and DIR/terrain.vtp
// once (the ground: the heightfield's TIN or a square of the plane; a sea, which moves, gives
// DIR/terrain_NNNN.vtp a frame instead); and DIR/tornado.pvd, the
// time series ParaView opens. Its parts are the Tornado source's output ports, by number and
// name (kPorts): 0 Core, 1 Particles, 2 Funnel, 5 Terrain (the one terrain.vtp at every time
// step), 6 Debris, 7 Solids; ports 3 Glyphs and 4 Profile (a table) are not written. With
// --density also DIR/density_NNNN.vti per frame, port 8 Density (the particles per m³ of each
// kind on particles.density_resolution³ points: 2 float arrays, 16 MiB a frame at 128³
// before compression, hence off by default).
// Frames are written into a temporary folder inside DIR and moved into place only when the
// whole run has succeeded: on any error the program prints the message, exits non-zero and
// leaves no frames behind. Each file is moved by one rename (atomic), the collection last; a
// SIGINT/SIGTERM/SIGHUP stops the run the same way; a folder holding another run's output is
// refused unless --overwrite (Documentation/reliability.md, "Atomic output").
#include "vtkTwisterForgeConvert.h"

#include "Error.h"
#include "Particles/ParticleDensity.h"
#include "Scene/Scene.h"
#include "Tools/Bench.h"
#include "Tools/Flags.h"
#include "TornadoSimulation.h"

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLPolyDataWriter.h>

#ifdef _OPENMP
#include <omp.h>
#endif
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

constexpr const char *kRunSynopsis =
  "twisterforge run SCENE.json --out DIR [--frames N] [--threads N] [--device D]\n"
  "                        [--density] [--overwrite] [--quiet]\n";

struct Options {
  std::string scene;
  std::string out;
  int frames = 0;  // 0: the scene's
  int threads = 0; // 0: OpenMP's default
  std::string device; // empty: the scene's particles.device
  bool quiet = false;
  bool overwrite = false; // replace another run's output in DIR
  bool density = false;   // also write the Density (port 8) as density_NNNN.vti
};

// More OpenMP threads than this is a typo, not a machine (and would exhaust the process limits).
constexpr int kMaxThreads = 1024;

void addRunFlags(CLI::App &app, Options &o) {
  using namespace tf::tools;
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast); // the last wins
  tf::tools::setUsage(
      app, kRunSynopsis,
      "Simulate the scene and write DIR/core_NNNN.vtp, particles_NNNN.vtp and funnel_NNNN.vtp "
      "for every frame (and debris_NNNN.vtp, solids_NNNN.vtp when the scene has debris or "
      "solids), DIR/terrain.vtp (the ground) once, and DIR/tornado.pvd, a time series that "
      "ParaView opens, its parts numbered and named as the Tornado source's output ports "
      "(0 Core, 1 Particles, 2 Funnel, 5 Terrain, 6 Debris, 7 Solids; with --density 8 Density). "
      "On any error nothing is written (Documentation/reliability.md).");
  app.add_option("SCENE.json", o.scene, "the scene file (Documentation/scene-file.md)")
      ->required()
      ->type_name("");
  app.add_option("--out", o.out,
                 "output folder (created if needed); one that holds another run's output "
                 "(tornado.pvd or *_NNNN.vtp) is refused unless --overwrite is given")
      ->required()
      ->type_name("DIR");
  app.add_flag("--overwrite", o.overwrite,
               "replace the run in DIR: its files that the new run does not write are removed, "
               "once the new run has succeeded");
  addInteger(app, "--frames", o.frames, 1, 1000000,
             "number of frames to write, overriding time.frames");
  addInteger(app, "--threads", o.threads, 1, kMaxThreads, "OpenMP threads (default: all cores)");
  addChoice(app, "--device", o.device, {"auto", "cpu", "gpu"},
            "where the particle kernels run, overriding particles.device")
      ->type_name("D");
  app.add_flag("--density", o.density,
               "also write DIR/density_NNNN.vti for every frame: the Density output (particles "
               "per m³ of each kind on particles.density_resolution³ points; 16 MiB a frame at "
               "128³ before compression)");
  app.add_flag("--quiet", o.quiet, "no progress output");
}

// Progress on stderr: rewritten in place on a terminal, a line per tenth otherwise.
class Progress {
public:
  Progress(int total, bool quiet)
      : total_(total), quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0),
        start_(std::chrono::steady_clock::now()) {}

  void frameDone(int done) {
    if (quiet_)
      return;
    const double elapsed = seconds();
    const double left = done > 0 ? elapsed / done * (total_ - done) : 0.0;
    std::ostringstream line;
    line << std::fixed << std::setprecision(1) << "twisterforge: frame " << done << " of "
         << total_ << "  elapsed " << elapsed << " s  left " << left << " s";
    if (tty_) {
      std::cerr << "\r" << line.str() << "   " << std::flush;
      if (done == total_)
        std::cerr << "\n";
    } else if (done == total_ || done * 10 / total_ != (done - 1) * 10 / total_) {
      std::cerr << line.str() << "\n";
    }
  }

  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

private:
  int total_;
  bool quiet_;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
};

std::string frameName(const std::string &prefix, int frame, int digits,
                      const char *extension = ".vtp") {
  std::ostringstream s;
  s << prefix << "_" << std::setw(digits) << std::setfill('0') << frame << extension;
  return s.str();
}

// One XML file of `data` (appended, zlib-compressed) by the VTK writer `Writer`.
template <class Writer> void writeXml(vtkDataObject *data, const fs::path &path) {
  vtkNew<Writer> writer;
  writer->SetInputData(data);
  writer->SetFileName(path.string().c_str());
  writer->SetDataModeToAppended();
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1)
    throw tf::Error("cannot write \"" + path.string() + "\"");
}

void writePolyData(vtkPolyData *data, const fs::path &path) {
  writeXml<vtkXMLPolyDataWriter>(data, path);
}

void writeImageData(vtkImageData *data, const fs::path &path) {
  writeXml<vtkXMLImageDataWriter>(data, path);
}

// The Tornado source's output ports (Plugin/TwisterForge.xml): the .pvd's parts carry their
// numbers and names (ParaView's PVD reader names its blocks by the `name` attribute).
constexpr int kCorePort = 0, kParticlesPort = 1, kFunnelPort = 2, kTerrainPort = 5,
              kDebrisPort = 6, kSolidsPort = 7, kDensityPort = 8;

struct CollectionItem {
  double time;
  int part;        // the source's output port
  std::string name; // the port's name
  std::string file;
};

void writeCollection(const fs::path &path, const std::vector<CollectionItem> &items) {
  std::ofstream pvd(path);
  pvd << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "  <Collection>\n";
  pvd << std::setprecision(17);
  for (const CollectionItem &item : items)
    pvd << "    <DataSet timestep=\"" << item.time << "\" group=\"\" part=\"" << item.part
        << "\" name=\"" << item.name << "\" file=\"" << item.file << "\"/>\n";
  pvd << "  </Collection>\n</VTKFile>\n";
  pvd.close();
  if (!pvd)
    throw tf::Error("cannot write \"" + path.string() + "\"");
}

// --- the output folder (Documentation/reliability.md, "Atomic output") -----------------------

constexpr const char *kStagingPrefix = ".twisterforge-partial-";

// SIGINT, SIGTERM or SIGHUP received: the run stops at the next substep, removes its staging
// folder and exits 128 + the signal, leaving DIR as it was.
volatile std::sig_atomic_t gSignal = 0;
extern "C" void onSignal(int sig) { gSignal = sig; }

struct Interrupted {
  int signal;
};

void installSignalHandlers() {
  struct sigaction action {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP})
    sigaction(sig, &action, nullptr);
}

void throwIfInterrupted() {
  if (gSignal != 0)
    throw Interrupted{int(gSignal)};
}

// A file of a run's output: the collection, or NAME_NNNN.vtp or NAME_NNNN.vti (a lower-case
// name, 4+ digits).
bool isRunOutput(const std::string &name) {
  if (name == "tornado.pvd" || name == "terrain.vtp")
    return true;
  const std::size_t underscore = name.rfind('_');
  if (underscore == std::string::npos || underscore == 0 || name.size() < underscore + 9 ||
      (name.compare(name.size() - 4, 4, ".vtp") != 0 &&
       name.compare(name.size() - 4, 4, ".vti") != 0))
    return false;
  for (std::size_t i = 0; i < underscore; ++i)
    if (!std::islower(static_cast<unsigned char>(name[i])))
      return false;
  for (std::size_t i = underscore + 1; i + 4 < name.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(name[i])))
      return false;
  return true;
}

// Whether process `pid` is a running twisterforge (a staging folder of a live run).
bool isLiveTwisterforge(long pid) {
  std::ifstream comm("/proc/" + std::to_string(pid) + "/comm");
  std::string name;
  if (comm >> name)
    return name == "twisterforge";
  return kill(pid_t(pid), 0) == 0 || errno == EPERM;
}

// Removes the staging folders that killed runs left in `out`; refuses a folder another live
// run is writing into. Returns the files of a previous run found there.
std::vector<std::string> inspectOutputFolder(const fs::path &out, const std::string &flag) {
  std::vector<std::string> previous;
  for (const fs::directory_entry &entry : fs::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    if (name.compare(0, std::strlen(kStagingPrefix), kStagingPrefix) == 0) {
      char *end = nullptr;
      const long pid = std::strtol(name.c_str() + std::strlen(kStagingPrefix), &end, 10);
      if (pid == long(getpid()))
        continue;
      if (end && *end == '\0' && pid > 0 && isLiveTwisterforge(pid))
        throw tf::Error(flag + " \"" + out.string() + "\": another twisterforge (process " +
                        std::to_string(pid) + ") is writing into this folder; wait for it or "
                        "choose another folder");
      std::error_code ec;
      fs::remove_all(entry.path(), ec); // left behind by a run that was killed
      continue;
    }
    if (isRunOutput(name) && !entry.is_directory())
      previous.push_back(name);
  }
  std::sort(previous.begin(), previous.end());
  return previous;
}

int run(const Options &o) {
  installSignalHandlers();
  tf::Scene scene = tf::loadSceneFile(o.scene);
  if (o.frames > 0)
    scene.time.frames = o.frames;
  if (!o.device.empty())
    scene.particles.device = o.device == "cpu"   ? tf::DeviceMode::Cpu
                             : o.device == "gpu" ? tf::DeviceMode::Gpu
                                                 : tf::DeviceMode::Auto;
  tf::validateScene(scene);
#ifdef _OPENMP
  if (o.threads > 0)
    omp_set_num_threads(o.threads);
#endif
  tf::TornadoSimulation simulation(scene, tfvtk::ReadTerrain(scene));
  simulation.setCheckpointPolicy(1, 0); // frames only forward: no checkpoints (memory flat)
  if (scene.solids.source == tf::SolidsSource::File)
    simulation.setSolidPieces(tfvtk::ReadSolidPieces(scene.solids.file));

  const fs::path out(o.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (!fs::is_directory(out))
    throw tf::Error("--out \"" + o.out + "\" is not a folder and cannot be created");
  const std::vector<std::string> previous = inspectOutputFolder(out, "--out");
  if (!previous.empty() && !o.overwrite) {
    const bool pvd = std::find(previous.begin(), previous.end(), "tornado.pvd") != previous.end();
    const std::size_t frameFiles = previous.size() - (pvd ? 1 : 0);
    throw tf::Error("--out \"" + o.out + "\" holds another run's output (" +
                    (pvd ? std::string("tornado.pvd") : std::string()) +
                    (pvd && frameFiles ? " and " : "") +
                    (frameFiles ? std::to_string(frameFiles) + " *_NNNN.vtp file" +
                                    (frameFiles == 1 ? "" : "s")
                                : std::string()) +
                    "); pass --overwrite to replace it, or choose another folder");
  }
  const fs::path staging = out / (".twisterforge-partial-" + std::to_string(getpid()));
  fs::remove_all(staging, ec);
  if (!fs::create_directory(staging, ec))
    throw tf::Error("cannot create \"" + staging.string() + "\": " + ec.message());

  const int frames = simulation.frameCount();
  const int digits = std::max(4, int(std::to_string(frames - 1).size()));
  std::vector<CollectionItem> collection; // the .pvd's entries
  std::vector<std::string> written;        // the frame files, each once
  Progress progress(frames, o.quiet);
  try {
    vtkNew<vtkPolyData> data;
    using Converter = void (*)(tf::TornadoSimulation &, vtkPolyData *);
    struct Output {
      const char *prefix; // the frame files' prefix
      int port;
      const char *name;
      Converter convert;
      bool enabled;
    };
    const bool funnel = simulation.hasFunnel();
    const Output outputs[] = {
      {"core", kCorePort, "Core", tfvtk::CoreToPolyData, true},
      {"particles", kParticlesPort, "Particles", tfvtk::ParticlesToPolyData, funnel},
      {"funnel", kFunnelPort, "Funnel", tfvtk::FunnelToPolyData, funnel},
      {"debris", kDebrisPort, "Debris", tfvtk::DebrisToPolyData,
       funnel && simulation.debris() != nullptr},
      {"solids", kSolidsPort, "Solids", tfvtk::SolidsToPolyData,
       funnel && simulation.solids() != nullptr},
    };
    // A sea or a terrain series is a ground that moves: DIR/terrain_NNNN.vtp a frame instead
    // of one terrain.vtp.
    const bool seaGround = simulation.groundMoves();
    if (!seaGround) {
      tfvtk::TerrainToPolyData(simulation, data);
      writePolyData(data, staging / "terrain.vtp");
    }
    auto terrainEntry = [&](int k) {
      if (!seaGround) {
        collection.push_back({simulation.time(), kTerrainPort, "Terrain", "terrain.vtp"});
        return;
      }
      tfvtk::TerrainToPolyData(simulation, data);
      const std::string name = frameName("terrain", k, digits);
      writePolyData(data, staging / name);
      written.push_back(name);
      collection.push_back({simulation.time(), kTerrainPort, "Terrain", name});
    };
    // The Density (port 8), last in each frame: --density, a scene with a funnel and a grid.
    const bool writeDensity = o.density && funnel && scene.particles.densityResolution > 0;
    tf::DensitySplatter splatter;
    vtkNew<vtkImageData> density;
    for (int k = 0; k < frames; ++k) {
      if (!simulation.advanceTo(k, [](double) { return gSignal == 0; }))
        throwIfInterrupted();
      for (const Output &output : outputs) {
        if (!output.enabled)
          continue;
        throwIfInterrupted();
        output.convert(simulation, data);
        const std::string name = frameName(output.prefix, k, digits);
        writePolyData(data, staging / name);
        written.push_back(name);
        collection.push_back({simulation.time(), output.port, output.name, name});
        if (output.port == kFunnelPort) // the ports in order: the ground after the funnel
          terrainEntry(k);
      }
      if (!funnel)
        terrainEntry(k);
      if (writeDensity) {
        throwIfInterrupted();
        tfvtk::DensityToImageData(simulation, scene.particles.densityResolution, splatter,
                                  density);
        const std::string name = frameName("density", k, digits, ".vti");
        writeImageData(density, staging / name);
        written.push_back(name);
        collection.push_back({simulation.time(), kDensityPort, "Density", name});
      }
      progress.frameDone(k + 1);
    }
    writeCollection(staging / "tornado.pvd", collection);
    throwIfInterrupted();
    // Everything is on disk: move it into place, each file by one rename (atomic: a reader
    // sees the old file or the new one, never a part), the collection last.
    for (const std::string &file : written)
      fs::rename(staging / file, out / file);
    if (!seaGround)
      fs::rename(staging / "terrain.vtp", out / "terrain.vtp");
    fs::rename(staging / "tornado.pvd", out / "tornado.pvd");
    fs::remove_all(staging);
    // --overwrite: the previous run's files this run did not replace go, now that it succeeded.
    for (const std::string &name : previous) {
      const bool replaced = name == "tornado.pvd" || (name == "terrain.vtp" && !seaGround) ||
                            std::find(written.begin(), written.end(), name) != written.end();
      if (!replaced)
        fs::remove(out / name, ec);
    }
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
  if (!o.quiet)
    std::cerr << "twisterforge: wrote " << frames << " frames to " << (out / "tornado.pvd").string()
              << " in " << std::fixed << std::setprecision(1) << progress.seconds() << " s\n";
  return 0;
}

} // namespace

int main(int argc, char *argv[]) {
  CLI::App app("", "twisterforge");
  tf::tools::setUsage(app,
                      "twisterforge run SCENE.json --out DIR [options]\n"
                      "       twisterforge bench [options]\n"
                      "       twisterforge --help | --version | run --help | bench --help",
                      "Run a TwisterForge scene from the command line (run), or measure the "
                      "engine's throughput (bench).");
  app.set_version_flag("--version", "twisterforge " TWISTERFORGE_VERSION);
  app.require_subcommand(1);
  Options options;
  CLI::App *runCommand = app.add_subcommand("run", "simulate a scene and write its frames and a .pvd");
  addRunFlags(*runCommand, options);
  tf::tools::BenchOptions benchOptions;
  CLI::App *bench = app.add_subcommand("bench", "");
  tf::tools::addBenchFlags(*bench, benchOptions, "twisterforge bench");

  // A first word that is neither a subcommand nor a flag of the program itself: name it (CLI11
  // would only say that a subcommand is required).
  if (argc > 1) {
    const std::string first = argv[1];
    if (first != "run" && first != "bench" && first != "-h" && first != "--help" &&
        first != "--version") {
      std::cerr << "twisterforge: unknown " << (first[0] == '-' ? "option" : "command") << " \""
                << first << "\" (the commands: run, bench)\n\n"
                << app.help();
      return 2;
    }
  }
  const int status = tf::tools::parseCommandLine(app, argc, argv);
  if (status >= 0)
    return status;
  const char *const program = bench->parsed() ? "twisterforge bench" : "twisterforge";
  try {
    return bench->parsed() ? tf::tools::runBench(benchOptions) : run(options);
  } catch (const Interrupted &e) {
    std::cerr << program << ": interrupted by signal " << e.signal
              << "; the output folder was left as it was\n";
    return 128 + e.signal;
  } catch (const std::exception &e) {
    std::cerr << program << ": error: " << e.what() << "\n";
    return 1;
  }
}
