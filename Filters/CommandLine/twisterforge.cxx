// twisterforge — run a TwisterForge scene from the command line.
//
//   twisterforge run SCENE.json --out DIR [--frames N] [--threads N] [--quiet]
//
// Writes DIR/core_NNNN.vtp, DIR/particles_NNNN.vtp and DIR/funnel_NNNN.vtp per frame and
// DIR/tornado.pvd, the time series ParaView opens (parts 0, 1, 2 of each time step).
// Frames are written into a temporary folder inside DIR and moved into place only when the
// whole run has succeeded: on any error the program prints the message, exits non-zero and
// leaves no frames behind.
#include "vtkTwisterForgeConvert.h"

#include "Error.h"
#include "Scene.h"
#include "TornadoSimulation.h"

#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataWriter.h>

#ifdef _OPENMP
#include <omp.h>
#endif
#include <unistd.h>

#include <chrono>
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

constexpr const char *kUsage =
  "usage: twisterforge run SCENE.json --out DIR [--frames N] [--threads N] [--quiet]\n"
  "       twisterforge --help | --version\n"
  "\n"
  "  run        simulate the scene and write DIR/core_NNNN.vtp, particles_NNNN.vtp and\n"
  "             funnel_NNNN.vtp for every frame and DIR/tornado.pvd, a time series that\n"
  "             ParaView opens\n"
  "  --out      output folder (created if needed)\n"
  "  --frames   number of frames to write, overriding time.frames (>= 1)\n"
  "  --threads  OpenMP threads (>= 1; default: all cores)\n"
  "  --quiet    no progress output\n";

struct Options {
  std::string scene;
  std::string out;
  int frames = 0;  // 0: the scene's
  int threads = 0; // 0: OpenMP's default
  bool quiet = false;
};

// A usage error: printed with the usage text, exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

int parsePositive(const std::string &flag, const std::string &value) {
  std::size_t used = 0;
  long v = 0;
  try {
    v = std::stol(value, &used);
  } catch (const std::exception &) {
    used = 0;
  }
  if (used != value.size() || v < 1 || v > 1000000)
    throw UsageError(flag + " must be an integer in [1, 1000000], got \"" + value + "\"");
  return int(v);
}

Options parseArguments(const std::vector<std::string> &args) {
  if (args.empty())
    throw UsageError("missing command");
  if (args[0] != "run")
    throw UsageError("unknown command \"" + args[0] + "\"");
  Options o;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string &a = args[i];
    auto value = [&]() -> const std::string & {
      if (i + 1 >= args.size())
        throw UsageError(a + " needs a value");
      return args[++i];
    };
    if (a == "--out")
      o.out = value();
    else if (a == "--frames")
      o.frames = parsePositive(a, value());
    else if (a == "--threads")
      o.threads = parsePositive(a, value());
    else if (a == "--quiet")
      o.quiet = true;
    else if (!a.empty() && a[0] == '-')
      throw UsageError("unknown option \"" + a + "\"");
    else if (o.scene.empty())
      o.scene = a;
    else
      throw UsageError("more than one scene file given (\"" + o.scene + "\", \"" + a + "\")");
  }
  if (o.scene.empty())
    throw UsageError("missing SCENE.json");
  if (o.out.empty())
    throw UsageError("missing --out DIR");
  return o;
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

std::string frameName(const std::string &prefix, int frame, int digits) {
  std::ostringstream s;
  s << prefix << "_" << std::setw(digits) << std::setfill('0') << frame << ".vtp";
  return s.str();
}

void writePolyData(vtkPolyData *data, const fs::path &path) {
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetInputData(data);
  writer->SetFileName(path.string().c_str());
  writer->SetDataModeToAppended();
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1)
    throw tf::Error("cannot write \"" + path.string() + "\"");
}

struct CollectionItem {
  double time;
  int part;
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
        << "\" file=\"" << item.file << "\"/>\n";
  pvd << "  </Collection>\n</VTKFile>\n";
  pvd.close();
  if (!pvd)
    throw tf::Error("cannot write \"" + path.string() + "\"");
}

int run(const Options &o) {
  tf::Scene scene = tf::loadSceneFile(o.scene);
  if (o.frames > 0) {
    scene.time.frames = o.frames;
    tf::validateScene(scene);
  }
#ifdef _OPENMP
  if (o.threads > 0)
    omp_set_num_threads(o.threads);
#endif
  tf::TornadoSimulation simulation(scene);

  const fs::path out(o.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (!fs::is_directory(out))
    throw tf::Error("--out \"" + o.out + "\" is not a folder and cannot be created");
  const fs::path staging = out / (".twisterforge-partial-" + std::to_string(getpid()));
  fs::remove_all(staging, ec);
  if (!fs::create_directory(staging, ec))
    throw tf::Error("cannot create \"" + staging.string() + "\": " + ec.message());

  const int frames = simulation.frameCount();
  const int digits = std::max(4, int(std::to_string(frames - 1).size()));
  std::vector<CollectionItem> written;
  Progress progress(frames, o.quiet);
  try {
    vtkNew<vtkPolyData> data;
    using Converter = void (*)(tf::TornadoSimulation &, vtkPolyData *);
    const std::pair<const char *, Converter> outputs[] = {
      {"core", tfvtk::CoreToPolyData},
      {"particles", tfvtk::ParticlesToPolyData},
      {"funnel", tfvtk::FunnelToPolyData},
    };
    const int parts = simulation.hasFunnel() ? 3 : 1;
    for (int k = 0; k < frames; ++k) {
      simulation.advanceTo(k);
      for (int part = 0; part < parts; ++part) {
        outputs[part].second(simulation, data);
        const std::string name = frameName(outputs[part].first, k, digits);
        writePolyData(data, staging / name);
        written.push_back({simulation.time(), part, name});
      }
      progress.frameDone(k + 1);
    }
    writeCollection(staging / "tornado.pvd", written);
    // Everything is on disk: move it into place, the collection last.
    for (const CollectionItem &item : written)
      fs::rename(staging / item.file, out / item.file);
    fs::rename(staging / "tornado.pvd", out / "tornado.pvd");
    fs::remove_all(staging);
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
  std::vector<std::string> args(argv + 1, argv + argc);
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << kUsage;
    return 0;
  }
  if (!args.empty() && args[0] == "--version") {
    std::cout << "twisterforge " << TWISTERFORGE_VERSION << "\n";
    return 0;
  }
  try {
    return run(parseArguments(args));
  } catch (const UsageError &e) {
    std::cerr << "twisterforge: " << e.what() << "\n\n" << kUsage;
    return 2;
  } catch (const tf::Error &e) {
    std::cerr << "twisterforge: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception &e) {
    std::cerr << "twisterforge: error: " << e.what() << "\n";
    return 1;
  }
}
