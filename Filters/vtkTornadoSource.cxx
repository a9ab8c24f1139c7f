#include "vtkTornadoSource.h"

#include "vtkTwisterForgeConvert.h"

#include "Error.h"
#include "Format.h"
#include "Funnel/ProfilePresets.h"
#include "Scene/Scene.h"
#include "Scene/SceneKeys.h"
#include "Terrain/Terrain.h"
#include "TornadoSimulation.h"

#include <vtkAlgorithm.h>
#include <vtkImageData.h>
#include <vtkCommunicator.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkDataObject.h>
#include <vtkInformation.h>
#include <vtkIntArray.h>
#include <vtkInformationVector.h>
#include <vtkMultiProcessController.h>
#include <vtkObjectFactory.h>
#include <vtkPolyData.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkTable.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <system_error>
#include <fstream>
#include <utility>

vtkStandardNewMacro(vtkTornadoSource);

namespace {

// How each output port divides over pieces (MPI ranks; Documentation/parallel.md). A port
// not listed is FirstPieceOnly: a new port adds its line here only if it is split otherwise.
enum class PieceSplit {
  Partitioned,    // every piece has its share (the particles, by ParticleId mod pieces)
  FirstPieceOnly, // piece 0 has it all; the others only its field data (Scene, Time, ...)
};
const PieceSplit kPortSplit[] = {
  PieceSplit::FirstPieceOnly, // 0 Core (every piece computes it; CorePoints in field data)
  PieceSplit::Partitioned,    // 1 Particles
  PieceSplit::FirstPieceOnly, // 2 Funnel
  PieceSplit::FirstPieceOnly, // 3 Glyphs
  PieceSplit::FirstPieceOnly, // 4 Profile
  PieceSplit::FirstPieceOnly, // 5 Terrain
  PieceSplit::FirstPieceOnly, // 6 Debris (every rank simulates all of it: it is small)
  PieceSplit::FirstPieceOnly, // 7 Solids (likewise)
  PieceSplit::FirstPieceOnly, // 8 Density (the ranks' grids summed: piece 0 holds the whole)
};

PieceSplit pieceSplitOf(int port) {
  return port >= 0 && port < int(sizeof(kPortSplit) / sizeof(kPortSplit[0])) ? kPortSplit[port]
                                                                             : PieceSplit::FirstPieceOnly;
}

/// Empties `data` but for its field data (a piece other than the first of a FirstPieceOnly
/// port: downstream filters still find the Scene, Time, ... there, and a merge adds nothing).
void keepFieldDataOnly(vtkDataObject *data) {
  vtkNew<vtkFieldData> fieldData;
  fieldData->ShallowCopy(data->GetFieldData());
  data->Initialize();
  data->SetFieldData(fieldData);
}

/// The particle partition of piece `piece` of `pieces`, with the global sum over the MPI
/// ranks of ParaView's controller (pvbatch, pvserver). False when the pieces are not the
/// controller's ranks (a streamed request in one process, say): then there is nobody to sum
/// with, and the caller simulates every particle and keeps its own.
bool mpiPartition(int piece, int pieces, tf::ParticlePartition &partition) {
  vtkMultiProcessController *controller = vtkMultiProcessController::GetGlobalController();
  if (!controller || controller->GetNumberOfProcesses() != pieces ||
      controller->GetLocalProcessId() != piece)
    return false;
  partition.piece = piece;
  partition.pieces = pieces;
  partition.sum = [controller](std::int64_t *values, int count) {
    // Through a buffer on the stack (no allocation a step): vtkTypeInt64 (long long) and
    // std::int64_t (long) are distinct types here.
    constexpr int kChunk = 64;
    vtkTypeInt64 in[kChunk], out[kChunk];
    for (int begin = 0; begin < count; begin += kChunk) {
      const int n = std::min(kChunk, count - begin);
      std::copy(values + begin, values + begin + n, in);
      controller->AllReduce(in, out, vtkIdType(n), vtkCommunicator::SUM_OP);
      std::copy(out, out + n, values + begin);
    }
  };
  return true;
}

/// The element-wise sum of `count` int64 values over the ranks of `controller`, in place: the
/// Density grid's (millions of values, mostly zeros: a grid covers the whole domain, the
/// particles a part of it). Only the blocks of values that are nonzero on some rank travel:
/// one AllReduce (max) of a flag a block, then one AllReduce (sum) of those blocks, packed in
/// `buffer` (kept by the caller: no allocation once the grid is steady). Exact: integers.
void sumOverRanks(vtkMultiProcessController *controller, std::int64_t *values, int count,
                  std::vector<vtkTypeInt64> &buffer) {
  constexpr int kBlock = 1 << 14;
  const int blocks = (count + kBlock - 1) / kBlock;
  std::vector<int> mine(std::size_t(blocks), 0), any(std::size_t(blocks), 0);
  for (int b = 0; b < blocks; ++b) {
    const std::int64_t *begin = values + std::size_t(b) * kBlock;
    const std::int64_t *end = values + std::min(count, (b + 1) * kBlock);
    mine[std::size_t(b)] = std::any_of(begin, end, [](std::int64_t v) { return v != 0; }) ? 1 : 0;
  }
  controller->AllReduce(mine.data(), any.data(), vtkIdType(blocks), vtkCommunicator::MAX_OP);
  std::size_t packed = 0;
  for (int b = 0; b < blocks; ++b)
    if (any[std::size_t(b)])
      packed += std::size_t(std::min(count, (b + 1) * kBlock) - b * kBlock);
  if (packed == 0)
    return;
  buffer.resize(2 * packed);
  vtkTypeInt64 *in = buffer.data(), *out = in + packed;
  std::size_t at = 0;
  for (int b = 0; b < blocks; ++b)
    if (any[std::size_t(b)]) {
      const int n = std::min(count, (b + 1) * kBlock) - b * kBlock;
      std::copy(values + std::size_t(b) * kBlock, values + std::size_t(b) * kBlock + n, in + at);
      at += std::size_t(n);
    }
  controller->AllReduce(in, out, vtkIdType(packed), vtkCommunicator::SUM_OP);
  at = 0;
  for (int b = 0; b < blocks; ++b)
    if (any[std::size_t(b)]) {
      const int n = std::min(count, (b + 1) * kBlock) - b * kBlock;
      std::copy(out + at, out + at + n, values + std::size_t(b) * kBlock);
      at += std::size_t(n);
    }
}

/// An engine error as the ParaView user reads it: the message, and the property of the key it
/// is about (from the error's key field and the key table).
std::string withProperty(const tf::Error &e) {
  const tf::SceneKey *key = tf::sceneKeyOfError(e.key());
  if (!key || !key->property)
    return e.what();
  // core.wind[i]...: the list form of core.wind, the Core Wind Keyframes table.
  if (e.key().rfind("core.wind[", 0) == 0 && e.key().find("].") != std::string::npos)
    return std::string(e.what()) + " (property CoreWindKeyframes)";
  return std::string(e.what()) + " (property " + key->property + ")";
}

/// The descriptor of `path` for a setter expecting one of `types`; nullptr (and an error) if
/// there is none.
const tf::SceneKey *keyForSetter(vtkObject *self, const char *path,
                                 std::initializer_list<tf::KeyType> types, const char *setter) {
  const tf::SceneKey *key = path ? tf::findSceneKey(path) : nullptr;
  if (!key || !key->set) {
    vtkErrorWithObjectMacro(self, << setter << ": \"" << (path ? path : "(null)")
                                  << "\" is not a scene key that can be set this way "
                                     "(Documentation/scene-file.md lists the keys)");
    return nullptr;
  }
  for (tf::KeyType t : types)
    if (key->type == t)
      return key;
  vtkErrorWithObjectMacro(self, << setter << ": the scene key \"" << path
                                << "\" is not of this setter's type");
  return nullptr;
}

} // namespace

vtkTornadoSource::vtkTornadoSource() {
  // Input ports (all optional): 0 Terrain, 1 Solids, 2 DebrisSeeds.
  // Output ports: 0 Core … 4 Profile, 5 Terrain, 6 Debris, 7 Solids, 8 Density.
  this->SetNumberOfInputPorts(3);
  this->SetNumberOfOutputPorts(9);

  // The defaults of the scene file, from the engine's key table: one set of defaults.
  this->Properties = std::make_unique<tf::Scene>(tf::defaultScene());
}

int vtkTornadoSource::FillInputPortInformation(int port, vtkInformation *info) {
  // 0 Terrain: a 2D image or a point set; 1 Solids, 2 DebrisSeeds: polydata. All optional.
  info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  info->Remove(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE());
  if (port == 0) {
    info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
    info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPointSet");
  } else {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  }
  return 1;
}

int vtkTornadoSource::FillOutputPortInformation(int port, vtkInformation *info) {
  if (port == 4) {
    info->Set(vtkDataObject::DATA_TYPE_NAME(), "vtkTable");
    return 1;
  }
  if (port == 8) {
    info->Set(vtkDataObject::DATA_TYPE_NAME(), "vtkImageData");
    return 1;
  }
  return this->Superclass::FillOutputPortInformation(port, info);
}

void vtkTornadoSource::AddKeyframePoint(double time, double z, double r) {
  // Consecutive rows with the same time form one keyframe's profile.
  std::vector<tf::ProfileKeyframe> &keyframes = this->Properties->funnel.keyframes;
  if (keyframes.empty() || !(keyframes.back().time == time))
    keyframes.push_back({time, {}});
  keyframes.back().profile.emplace_back(z, r);
  this->Modified();
}

void vtkTornadoSource::RemoveAllKeyframePoints() {
  if (!this->Properties->funnel.keyframes.empty()) {
    this->Properties->funnel.keyframes.clear();
    this->Modified();
  }
}

void vtkTornadoSource::AddWindKeyframe(double time, double x, double y, double z) {
  this->Properties->core.windKeyframes.push_back({time, tf::Vec3(x, y, z)});
  this->Modified();
}

void vtkTornadoSource::RemoveAllWindKeyframes() {
  if (!this->Properties->core.windKeyframes.empty()) {
    this->Properties->core.windKeyframes.clear();
    this->Modified();
  }
}

void vtkTornadoSource::SetSceneNumber(const char *path, double value) {
  this->UpdateSceneKey(path, {tf::KeyType::Number}, "SetSceneNumber", [value](tf::KeyValue &v) {
    // -0 and 0 compare equal but are different values of a key.
    if (v.number == value && std::signbit(v.number) == std::signbit(value))
      return false;
    v.number = value;
    return true;
  });
}

void vtkTornadoSource::SetSceneInteger(const char *path, int value) {
  this->UpdateSceneKey(path, {tf::KeyType::Integer, tf::KeyType::Boolean, tf::KeyType::Choice},
                       "SetSceneInteger", [value](tf::KeyValue &v) {
                         if (v.integer == value)
                           return false;
                         v.integer = value;
                         return true;
                       });
}

void vtkTornadoSource::SetSceneVector(const char *path, double x, double y, double z) {
  const tf::Vec3 value(x, y, z);
  this->UpdateSceneKey(path, {tf::KeyType::Vector3}, "SetSceneVector", [&value](tf::KeyValue &v) {
    if (v.vector == value)
      return false;
    v.vector = value;
    return true;
  });
}

void vtkTornadoSource::SetSceneString(const char *path, const char *value) {
  const std::string text = value ? value : "";
  this->UpdateSceneKey(path, {tf::KeyType::String}, "SetSceneString", [&text](tf::KeyValue &v) {
    if (v.text == text)
      return false;
    v.text = text;
    return true;
  });
}

void vtkTornadoSource::SetSceneKeyGiven(const char *path, int given) {
  const tf::SceneKey *key = path ? tf::findSceneKey(path) : nullptr;
  if (key && key->applies != tf::KeyApplies::Present) {
    vtkErrorMacro(<< "SetSceneKeyGiven: the scene key \"" << path << "\" is always given");
    return;
  }
  this->UpdateSceneKey(path, {tf::KeyType::Vector3}, "SetSceneKeyGiven", [given](tf::KeyValue &v) {
    if (v.present == (given != 0))
      return false;
    v.present = given != 0;
    return true;
  });
}

void vtkTornadoSource::UpdateSceneKey(const char *path, std::initializer_list<tf::KeyType> types,
                                      const char *setter,
                                      const std::function<bool(tf::KeyValue &)> &change) {
  const tf::SceneKey *key = keyForSetter(this, path, types, setter);
  if (!key)
    return;
  tf::KeyValue v = key->get(*this->Properties);
  if (!change(v))
    return;
  key->set(*this->Properties, v);
  this->Modified();
}

double vtkTornadoSource::GetSceneNumber(const char *path) const {
  const tf::SceneKey *key = path ? tf::findSceneKey(path) : nullptr;
  return key && key->get && key->type == tf::KeyType::Number ? key->get(*this->Properties).number
                                                             : 0.0;
}

int vtkTornadoSource::GetSceneInteger(const char *path) const {
  const tf::SceneKey *key = path ? tf::findSceneKey(path) : nullptr;
  return key && key->get ? static_cast<int>(key->get(*this->Properties).integer) : 0;
}

/// The particles in parts (SetParticleParts): part k owns the particles whose id is k mod P,
/// its run alone from t = 0 to the frame, no part asking the others (the cap must not bind).
struct vtkTornadoSource::Parts {
  std::string key; // the run (generation), frame and piece the parts are of
  int frame = 0;
  int count = 1;                                           // P
  std::vector<std::unique_ptr<tf::TornadoSimulation>> runs; // runs[k]: part k, while it runs
  std::vector<tf::ParticleState> done; // the particles of the parts at the frame, in order
  std::vector<std::vector<tf::ParticleCheckpoint>> checkpoints; // those of the parts done
  std::unique_ptr<tf::TornadoSimulation> shown; // the last part done, with the parts done
  long framesDone = 0; // over all parts, for ParticleProgress
  unsigned long version = 0; // changes with what is shown (the Density's state)
};

namespace {
/// Thrown by a part's sum: a part alone cannot know the others' counts.
struct PartNeedsTheOthers {};

/// The particles alive over the frames 1..frame of a run from t = 0, from above: each kind's
/// seeds a frame, for at most its lifetime, within its cap (the domain's removals ignored).
double particleFramesUpTo(const tf::Scene &scene, int frame) {
  std::int64_t perStep[tf::kParticleKinds], cap[tf::kParticleKinds];
  double lifetime[tf::kParticleKinds];
  tf::particlesPerStepOfKinds(scene.particles, perStep);
  tf::particleCapsOfKinds(scene.particles, cap);
  tf::particleLifetimesOfKinds(scene.particles, lifetime);
  const double perFrame = scene.time.frameInterval / scene.time.dt; // core steps a frame
  double total = 0.0;
  for (int k = 0; k < tf::kParticleKinds; ++k)
    for (int f = 1; f <= frame; ++f)
      total += std::min(double(cap[k]),
                        double(perStep[k]) * perFrame *
                          std::min(double(f), lifetime[k] / scene.time.frameInterval));
  return total;
}

/// Whether the particles seeded up to `frame` stay within every kind's cap: then no part of a
/// run split into parts needs the others' counts (ParticleSystem's cap rule).
bool capsHoldUpTo(const tf::Scene &scene, int frame) {
  std::int64_t perStep[tf::kParticleKinds], cap[tf::kParticleKinds];
  tf::particlesPerStepOfKinds(scene.particles, perStep);
  tf::particleCapsOfKinds(scene.particles, cap);
  const double coreSteps = double(frame) * scene.time.frameInterval / scene.time.dt;
  for (int k = 0; k < tf::kParticleKinds; ++k)
    if (double(perStep[k]) * (coreSteps + 1.0) > double(cap[k]))
      return false;
  return true;
}
} // namespace

bool vtkTornadoSource::CheckResponsiveProperties(std::string &error) const {
  if (!(this->ParticleTimeBudget >= 0.0 && this->ParticleTimeBudget <= 1e9)) {
    error = "particle time budget: must be in [0, 1e9] s (0: no budget), got " +
            tf::formatNumber(this->ParticleTimeBudget) + " (property ParticleTimeBudget)";
    return false;
  }
  if (this->ParticleParts < 0 || this->ParticleParts > 64) {
    error = "particle parts: must be in [0, 64] (0: automatic, 1: never), got " +
            std::to_string(this->ParticleParts) + " (property ParticleParts)";
    return false;
  }
  return true;
}

int vtkTornadoSource::ChooseParts(const tf::Scene &scene, int frame) const {
  if (!capsHoldUpTo(scene, frame))
    return 1; // a part alone could not apply the cap
  if (this->ParticleParts >= 1)
    return this->ParticleParts;
  // Parts of about one budget each, so that the first part is at the time in the first
  // update: the core's frames (every part runs them, unless it replays the core-only run's
  // tape) and its share of the particles; none when one budget suffices, and none when more
  // than 16 such parts are needed or the budget is too small for the core.
  const double budget = this->ParticleTimeBudget;
  const double room = budget - double(frame) * this->PartCoreFrameSeconds();
  const double work = particleFramesUpTo(scene, frame) * this->ParticleFrameSeconds;
  if (work <= budget || room < 0.5 * budget)
    return 1;
  const double parts = std::ceil(work / room);
  return parts > 16.0 ? 1 : int(parts);
}

void vtkTornadoSource::MeasureParticles(std::chrono::steady_clock::time_point started, int frames,
                                        double particleFrames, double coreFrameSeconds) {
  // Enough to measure: the core's share (coreFrameSeconds a frame) taken off.
  if (frames <= 0 || particleFrames < 2e4)
    return;
  const double spent =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  this->ParticleFrameSeconds =
    std::max(spent - double(frames) * coreFrameSeconds, 0.1 * spent) / particleFrames;
}

double vtkTornadoSource::PartCoreFrameSeconds() const {
  // A part replays the core-only run's tape where it has one: no core steps.
  const tf::TornadoSimulation *core = this->CoreSimulation.get();
  return core && core->coreTape() && !core->coreTape()->states.empty() ? 0.0
                                                                       : this->CoreFrameSeconds;
}

tf::TornadoSimulation &vtkTornadoSource::ShownRun() {
  if (this->PartRuns) {
    if (this->PartRuns->shown)
      return *this->PartRuns->shown;
    if (!this->PartRuns->runs.empty() && this->PartRuns->runs.front())
      return *this->PartRuns->runs.front(); // the first part, on its way
  }
  return *this->Simulation;
}

bool vtkTornadoSource::AdvanceParts(const tf::Scene &scene,
                                    const std::shared_ptr<const tf::TerrainSurface> &terrain,
                                    int frame, const std::function<bool(double)> &progress,
                                    const std::function<bool(int)> &withinBudget) {
  Parts &parts = *this->PartRuns;
  try {
    while (int(parts.done.size()) < parts.count) {
      const int k = int(parts.done.size());
      std::unique_ptr<tf::TornadoSimulation> &run = parts.runs[std::size_t(k)];
      if (!run) {
        // (Its checkpoints, of its particles, become the whole run's with the others'.)
        run = std::make_unique<tf::TornadoSimulation>(scene, terrain);
        tf::ParticlePartition partition;
        partition.piece = k;
        partition.pieces = parts.count;
        partition.sum = [](std::int64_t *, int) { throw PartNeedsTheOthers(); };
        run->setParticlePartition(partition);
        // The core-only run's history instead of the core's own steps (the same core).
        run->setCoreTape(this->CoreSimulation ? this->CoreSimulation->coreTape() : nullptr);
      }
      // The particles' speed measured on the way (ChooseParts' next estimate).
      const int from = run->currentFrame();
      const auto started = std::chrono::steady_clock::now();
      double particleFrames = 0.0;
      auto counted = [&](int f) {
        particleFrames += double(run->particles()->count());
        return withinBudget(f);
      };
      const bool finished = run->advanceTo(frame, progress, counted);
      const int frames = run->currentFrame() - from;
      parts.framesDone += frames;
      particleFrames += double(run->particles()->count());
      this->MeasureParticles(started, frames, particleFrames, this->PartCoreFrameSeconds());
      if (!finished)
        return true; // the budget, or an abort: the next update goes on with this part
      parts.done.push_back(run->particles()->saveState());
      parts.checkpoints.push_back(run->checkpointParticles());
      std::vector<const tf::ParticleState *> done;
      for (const tf::ParticleState &state : parts.done)
        done.push_back(&state);
      std::vector<tf::ParticleCheckpoint> checkpoints; // the whole run's, with the last part
      if (int(parts.done.size()) == parts.count) {
        std::vector<const std::vector<tf::ParticleCheckpoint> *> all;
        for (const std::vector<tf::ParticleCheckpoint> &c : parts.checkpoints)
          all.push_back(&c);
        checkpoints = tf::mergePieceCheckpoints(all);
        parts.checkpoints.clear();
      }
      run->adoptWholeParticles(tf::mergePieceStates(done), std::move(checkpoints));
      parts.shown = std::move(run);
      ++parts.version;
      if (int(parts.done.size()) < parts.count && !withinBudget(frame))
        return true; // the budget is spent: the next part in the next update
    }
  } catch (const PartNeedsTheOthers &) {
    this->PartRuns.reset(); // the cap can bind before the frame: the run goes on whole
    return false;
  }
  return true;
}

vtkTornadoSource::~vtkTornadoSource() = default;

void vtkTornadoSource::AddCorePoint(double x, double y, double z) {
  this->Properties->core.points.emplace_back(x, y, z);
  this->Modified();
}

void vtkTornadoSource::RemoveAllCorePoints() {
  if (!this->Properties->core.points.empty()) {
    this->Properties->core.points.clear();
    this->Modified();
  }
}

int vtkTornadoSource::GetNumberOfCorePoints() const {
  return static_cast<int>(this->Properties->core.points.size());
}

// ---- The scene file: loaded into the properties, never in their place --------------------------

bool vtkTornadoSource::LoadSceneFile(tf::Scene &scene, std::string &error) const {
  try {
    scene = tfvtk::LoadScene(this->SceneFile);
    return true;
  } catch (const tf::Error &e) {
    error = e.what();
  }
  return false;
}

void vtkTornadoSource::SetSceneFileName(const char *path) {
  const std::string name = path ? path : "";
  if (name == this->SceneFile)
    return;
  this->SceneFile = name;
  const std::string before = this->SceneFileError;
  this->SceneFileError.clear();
  tf::Scene scene;
  if (!name.empty() && !this->LoadSceneFile(scene, this->SceneFileError))
    vtkErrorMacro(<< this->SceneFileError);
  // The name alone does not change the tornado (the properties do); whether the file loads
  // does (an error empties the outputs).
  if (this->SceneFileError != before)
    this->Modified();
}

void vtkTornadoSource::SetSceneFile(const char *path) {
  const std::string name = path ? path : "";
  if (name == this->SceneFile)
    return;
  this->SceneFile = name;
  this->SceneFileError.clear();
  tf::Scene scene;
  if (!name.empty()) {
    if (this->LoadSceneFile(scene, this->SceneFileError)) {
      *this->Properties = scene;
      this->FunnelProfilePreset = 0;
    } else {
      vtkErrorMacro(<< this->SceneFileError);
    }
  }
  this->Modified();
}

const char *vtkTornadoSource::GetSceneFileJson() {
  this->SceneFileJson.clear();
  if (this->SceneFile.empty())
    return this->SceneFileJson.c_str();
  // No error message here: ParaView pulls this on every pipeline-information update; the
  // error is reported by SetSceneFileName and by every update (CurrentScene). Nor does the
  // file read now change whether the source is in error: that follows the name's setting.
  tf::Scene scene;
  std::string error;
  if (!this->LoadSceneFile(scene, error))
    return this->SceneFileJson.c_str();
  // The file paths it names, resolved against its folder, in their shortest form.
  for (const tf::SceneKey &key : tf::sceneKeys())
    if (key.isPath()) {
      tf::KeyValue v = key.get(scene);
      if (!v.text.empty()) {
        v.text = std::filesystem::path(v.text).lexically_normal().string();
        key.set(scene, v);
      }
    }
  try {
    this->SceneFileJson = tf::sceneToJson(scene);
  } catch (const tf::Error &) {
    this->SceneFileJson.clear();
  }
  return this->SceneFileJson.c_str();
}

bool vtkTornadoSource::CurrentScene(tf::Scene &scene, std::string &error) {
  // A heightfield's surface comes from the Terrain input when one is connected (its file is
  // then not read); a plane terrain ignores the input.
  const bool terrainInput = this->GetNumberOfInputConnections(0) > 0;
  if (!this->SceneFileError.empty()) {
    // The Scene File the properties were to be loaded from cannot be: say so on every update
    // rather than run the properties as if it had been.
    error = this->SceneFileError + " (property SceneFile)";
    return false;
  }

  scene = *this->Properties;
  if (terrainInput && scene.terrain.type == tf::TerrainType::Heightfield)
    scene.terrain.source = tf::TerrainSource::Input;
  // Profile preset: replaces the Keyframes table by the preset's one keyframe.
  if (this->FunnelProfilePreset != 0) {
    const auto &presets = tf::allProfilePresets();
    if (this->FunnelProfilePreset < 0 ||
        this->FunnelProfilePreset > static_cast<int>(presets.size())) {
      error = "funnel profile preset: must be 0 (the Keyframes table) to " +
              std::to_string(presets.size()) + ", got " +
              std::to_string(this->FunnelProfilePreset) + " (property FunnelProfilePreset)";
      return false;
    }
    const tf::ProfilePreset preset =
      presets[static_cast<std::size_t>(this->FunnelProfilePreset - 1)];
    try {
      scene.funnel.keyframes = {{0.0, tf::presetProfile(preset, this->FunnelPresetHeight,
                                                        this->FunnelPresetBaseRadius)}};
    } catch (const tf::Error &e) {
      const char *property =
        e.key() == "preset.height" ? "FunnelPresetHeight" : "FunnelPresetBaseRadius";
      error = "funnel profile preset \"" + tf::profilePresetName(preset) + "\": " + e.what() +
              " (property " + property + ")";
      return false;
    }
  }
  try {
    tf::validateScene(scene);
  } catch (const tf::Error &e) {
    error = withProperty(e);
    return false;
  }
  return true;
}

std::shared_ptr<const tf::TerrainSurface>
vtkTornadoSource::CurrentTerrain(tf::Scene &scene, vtkInformationVector **inputVector) {
  vtkDataObject *input = nullptr;
  const bool fromInput = scene.terrain.type == tf::TerrainType::Heightfield &&
                         scene.terrain.source == tf::TerrainSource::Input;
  if (fromInput && inputVector && inputVector[0] &&
      inputVector[0]->GetNumberOfInformationObjects() > 0)
    input = vtkDataObject::GetData(inputVector[0], 0);
  if (fromInput && !input)
    throw tf::Error("Terrain input: connected but it holds no data");
  if (scene.terrain.type != tf::TerrainType::Heightfield) {
    this->Terrain.reset();
    this->TerrainKey.clear();
    return nullptr;
  }
  // The elevation array (terrain.array) names the array of the input's image or the file's.
  const std::string array = scene.terrain.array;
  const std::string key = (input ? "input " + std::to_string(input->GetMTime())
                                 : "file " + scene.terrain.file) +
                          " array " + array + " error " +
                          std::to_string(scene.terrain.simplifyError);
  if (this->Terrain && key == this->TerrainKey)
    return this->Terrain;
  this->Terrain.reset();
  this->TerrainKey.clear();
  tf::TerrainOptions options;
  options.simplifyError = scene.terrain.simplifyError;
  this->Terrain = input ? tfvtk::TerrainFromDataObject(input, array, options, "Terrain input")
                        : tfvtk::ReadTerrain(scene);
  this->TerrainKey = key;
  return this->Terrain;
}

bool vtkTornadoSource::PrepareSimulation(const tf::Scene &scene,
                                         const std::shared_ptr<const tf::TerrainSurface> &terrain,
                                         int piece, int pieces, std::string &error) {
  // The particles of one piece (MPI rank) when the pieces are ranks that can sum; otherwise
  // all of them (one piece, or a streamed request the output is then cut from).
  tf::ParticlePartition partition;
  const bool partitioned = pieces > 1 && mpiPartition(piece, pieces, partition);
  // The density's resolution is an output setting: changing it does not rerun the tornado.
  tf::Scene keyed = scene;
  keyed.particles.densityResolution = 0;
  const std::string key = tf::sceneToJson(keyed) + "\nterrain " + this->TerrainKey +
                          (partitioned ? " piece " + std::to_string(piece) + "/" +
                                             std::to_string(pieces)
                                       : std::string());
  if (this->Simulation && key == this->SimulationScene)
    return true;
  this->Simulation.reset();
  this->SimulationScene.clear();
  this->SimulationBodies.clear();
  try {
    ++this->SimulationGeneration;
    this->Simulation = std::make_unique<tf::TornadoSimulation>(scene, terrain);
    if (partitioned)
      this->Simulation->setParticlePartition(partition);
    this->ParticlesPartitioned = partitioned;
    this->SimulationScene = key;
    return true;
  } catch (const tf::Error &e) {
    error = withProperty(e);
  }
  return false;
}

bool vtkTornadoSource::PrepareBodies(const tf::Scene &scene, vtkInformationVector **inputVector,
                                     std::string &error) {
  vtkPolyData *pieces = inputVector ? vtkPolyData::GetData(inputVector[1], 0) : nullptr;
  vtkPolyData *seeds = inputVector ? vtkPolyData::GetData(inputVector[2], 0) : nullptr;
  std::string key = std::to_string(pieces ? pieces->GetMTime() : 0) + " " +
                    std::to_string(seeds ? seeds->GetMTime() : 0);
  if (!pieces && scene.solids.source == tf::SolidsSource::File)
    key += " " + scene.solids.file;
  if (key == this->SimulationBodies)
    return true;
  try {
    if (pieces) {
      this->Simulation->setSolidPieces(tfvtk::PiecesFromPolyData(pieces));
    } else if (scene.solids.source == tf::SolidsSource::File) {
      this->Simulation->setSolidPieces(tfvtk::ReadSolidPieces(scene.solids.file));
    }
    if (seeds) {
      std::vector<tf::Vec3> points(static_cast<std::size_t>(seeds->GetNumberOfPoints()));
      for (vtkIdType i = 0; i < seeds->GetNumberOfPoints(); ++i) {
        double x[3];
        seeds->GetPoint(i, x);
        points[static_cast<std::size_t>(i)] = tf::Vec3(x[0], x[1], x[2]);
      }
      this->Simulation->setDebrisPoints(std::move(points));
    }
  } catch (const tf::Error &e) {
    error = e.what();
    this->Simulation.reset();
    this->SimulationScene.clear();
    return false;
  }
  this->SimulationBodies = key;
  return true;
}

int vtkTornadoSource::RequestUpdateExtent(vtkInformation *, vtkInformationVector **inputVector,
                                          vtkInformationVector *) {
  // The pipeline asks the inputs for the outputs' time: a temporal Terrain input would then
  // hand over another height field at every frame and restart the run on it. A heightfield's
  // Terrain input is taken at one time, its first (a terrain that moves is a terrain.file
  // .vti.series, Documentation/user-guide.md). Otherwise (a plane ignores the input; the
  // Solids and DebrisSeeds ports) the request is left as the pipeline made it: an upstream
  // Tornado connected by simple.Tornado() keeps being asked for the same time.
  if (this->Properties->terrain.type != tf::TerrainType::Heightfield)
    return 1;
  vtkInformationVector *in = inputVector[0];
  for (int k = 0; in && k < in->GetNumberOfInformationObjects(); ++k) {
    vtkInformation *info = in->GetInformationObject(k);
    if (info->Has(vtkStreamingDemandDrivenPipeline::TIME_STEPS()) &&
        info->Length(vtkStreamingDemandDrivenPipeline::TIME_STEPS()) > 0)
      info->Set(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP(),
                info->Get(vtkStreamingDemandDrivenPipeline::TIME_STEPS())[0]);
  }
  return 1;
}

int vtkTornadoSource::RequestInformation(vtkInformation *, vtkInformationVector **,
                                         vtkInformationVector *outputVector) {
  const int ports = this->GetNumberOfOutputPorts();
  for (int port = 0; port < ports; ++port) {
    vtkInformation *outInfo = outputVector->GetInformationObject(port);
    outInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
    outInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_RANGE());
    // Any piece can be asked for, on every port (how each port splits: kPortSplit).
    outInfo->Set(vtkAlgorithm::CAN_HANDLE_PIECE_REQUEST(), 1);
  }

  tf::Scene scene;
  std::string error;
  if (!this->CurrentScene(scene, error)) {
    // Reported again by RequestData, which leaves the outputs empty.
    return 1;
  }
  // The Density image: resolution³ points (its origin and spacing follow the core each frame).
  const int n = scene.particles.densityResolution;
  const int extent[6] = {0, n - 1, 0, n - 1, 0, n - 1};
  outputVector->GetInformationObject(8)->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(),
                                             extent, 6);
  std::vector<double> times(static_cast<std::size_t>(scene.time.frames));
  for (std::size_t k = 0; k < times.size(); ++k)
    times[k] = double(k) * scene.time.frameInterval;
  const double range[2] = {times.front(), times.back()};
  for (int port = 0; port < ports; ++port) {
    vtkInformation *outInfo = outputVector->GetInformationObject(port);
    outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_STEPS(), times.data(),
                 static_cast<int>(times.size()));
    outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_RANGE(), range, 2);
  }
  return 1;
}

int vtkTornadoSource::RequestData(vtkInformation *request, vtkInformationVector **inputVector,
                                  vtkInformationVector *outputVector) {
  vtkInformation *outInfo = outputVector->GetInformationObject(0);
  vtkPolyData *output = vtkPolyData::GetData(outInfo);
  vtkPolyData *particles = vtkPolyData::GetData(outputVector, 1);
  vtkPolyData *funnel = vtkPolyData::GetData(outputVector, 2);
  vtkPolyData *glyphs = vtkPolyData::GetData(outputVector, 3);
  vtkTable *profile = vtkTable::GetData(outputVector, 4);
  vtkPolyData *terrainOutput = vtkPolyData::GetData(outputVector, 5);
  vtkPolyData *debris = vtkPolyData::GetData(outputVector, 6);
  vtkPolyData *solids = vtkPolyData::GetData(outputVector, 7);
  vtkImageData *density = vtkImageData::GetData(outputVector, 8);
  density->Initialize();
  std::fill(this->ParticleState, this->ParticleState + 6, 0.0); // until this update succeeds
  terrainOutput->Initialize();
  debris->Initialize();
  solids->Initialize();
  output->Initialize();
  particles->Initialize();
  funnel->Initialize();
  glyphs->Initialize();
  profile->Initialize();

  // The time and piece asked for on the port whose consumer triggered this update (any port
  // may be the only one connected: the Particles to a pathline filter, say).
  int port = 0;
  if (request && request->Has(vtkDemandDrivenPipeline::FROM_OUTPUT_PORT()))
    port = std::max(0, request->Get(vtkDemandDrivenPipeline::FROM_OUTPUT_PORT()));
  vtkInformation *timeInfo = outputVector->GetInformationObject(port);
  int piece = 0, pieces = 1;
  if (timeInfo && timeInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES())) {
    pieces = std::max(1, timeInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES()));
    piece = timeInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER());
  }
  if (piece < 0 || piece >= pieces)
    return 1; // no such piece: the outputs stay empty

  tf::Scene scene;
  std::string error;
  if (!this->CurrentScene(scene, error) || !this->CheckResponsiveProperties(error)) {
    vtkErrorMacro(<< error);
    return 0;
  }
  std::shared_ptr<const tf::TerrainSurface> terrain;
  try {
    terrain = this->CurrentTerrain(scene, inputVector);
  } catch (const tf::Error &e) {
    vtkErrorMacro(<< withProperty(e));
    return 0;
  }
  if (!this->PrepareSimulation(scene, terrain, piece, pieces, error) ||
      !this->PrepareBodies(scene, inputVector, error)) {
    vtkErrorMacro(<< error);
    return 0;
  }

  tf::TornadoSimulation &simulation = *this->Simulation;
  double requested = 0.0;
  if (timeInfo && timeInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
    requested = timeInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
  const int frame = simulation.frameAt(requested);

  // Progress and abort (Documentation/user-guide.md, "Responsive editing"). A partitioned run
  // sums over the ranks while it steps: one rank alone must not stop (the others would wait
  // for it in the sum), so every decision to stop is taken by all ranks together, one
  // AllReduce (max) of one flag at each substep (abort) or whole frame (time budget); every
  // rank makes these calls at the same substeps, its run being the same as the others'.
  vtkMultiProcessController *controller =
    this->ParticlesPartitioned ? vtkMultiProcessController::GetGlobalController() : nullptr;
  auto anyRank = [controller](bool mine) {
    if (!controller)
      return mine;
    int in = mine ? 1 : 0, out = 0;
    controller->AllReduce(&in, &out, 1, vtkCommunicator::MAX_OP);
    return out != 0;
  };
  bool aborted = false; // some rank was asked to abort: the advance stopped
  auto progressOver = [this, &anyRank, &aborted](double from, double to) {
    return [this, &anyRank, &aborted, from, to](double fraction) {
      this->UpdateProgress(from + (to - from) * fraction);
      // (Not at the end of a finished advance: there is nothing left to stop.)
      if (fraction < 1.0 && anyRank(this->AbortRequested()))
        aborted = true;
      return !aborted;
    };
  };
  // The core first, from its own run, when the particles (debris, solids) have a time budget.
  tf::TornadoSimulation *coreRun = &simulation;
  const bool budgeted = this->ParticleTimeBudget > 0.0 && simulation.hasFunnel();
  // The same request again with nothing changed (no Modified, the same run and frame): the
  // pipeline re-executes for an output that does not cover its request — a rank's empty
  // Density piece — on that rank alone. It must not advance lagging particles (the advance is
  // collective on MPI ranks): the state stays as the last update left it.
  const bool repeat =
    this->ParticlesLagging && this->RequestKey(frame, piece, pieces) == this->LastRequest;
  if (repeat && budgeted && this->CoreSimulation &&
      this->CoreSimulationScene == this->CoreRunKey(scene))
    coreRun = this->CoreSimulation.get();
  if (!repeat)
    this->ParticlesLagging = false;
  // The particles in parts (SetParticleParts) are of one run and one piece; they go on to
  // their own frame (Parts::frame) whatever later time is asked for meanwhile (a time step, the
  // animation playing: parts chasing a moving time would never arrive), and the whole run they
  // then make goes on from there. An earlier time: the parts aim at it while no part has passed
  // it; otherwise their work is of a later frame, and the run goes on whole from t = 0.
  const std::string partsKey = std::to_string(this->SimulationGeneration) + " piece " +
                               std::to_string(piece) + "/" + std::to_string(pieces);
  if (this->PartRuns && budgeted && this->PartRuns->key == partsKey &&
      frame < this->PartRuns->frame && this->PartRuns->done.empty()) {
    const tf::TornadoSimulation *first = this->PartRuns->runs.front().get();
    if (!first || first->currentFrame() < frame ||
        (first->currentFrame() == frame && first->atFrame()))
      this->PartRuns->frame = frame;
  }
  if (this->PartRuns &&
      (!budgeted || this->PartRuns->key != partsKey || frame < this->PartRuns->frame)) {
    if (this->PartRuns->key.rfind(std::to_string(this->SimulationGeneration) + " ", 0) == 0)
      this->NoPartsGeneration = this->SimulationGeneration;
    this->PartRuns.reset();
  }
  try {
    if (repeat) {
      // nothing to advance
    } else if (budgeted) {
      if (!this->PrepareCoreSimulation(scene, terrain, error)) {
        vtkErrorMacro(<< error);
        return 0;
      }
      const auto started = std::chrono::steady_clock::now();
      this->CoreSimulation->advanceTo(frame, progressOver(0.0, 0.05));
      const int frames = this->CoreSimulation->currentFrame() - this->CoreSimulation->lastStartFrame();
      if (frames >= 10)
        this->CoreFrameSeconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() /
          double(frames);
      coreRun = this->CoreSimulation.get();
    }
    if (!aborted && !repeat) {
      const auto started = std::chrono::steady_clock::now();
      const double budget = this->ParticleTimeBudget;
      auto spentSeconds = [&started] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      };
      tf::TornadoSimulation::FrameDone withinBudget;
      if (budgeted)
        withinBudget = [&](int) { return !anyRank(spentSeconds() > budget); };
      // The whole run from t = 0 replays the core-only run's history too (the same core: one
      // core computed an update, not two).
      if (budgeted && simulation.step() == 0 && this->CoreSimulation &&
          simulation.hasFunnel())
        simulation.setCoreTape(this->CoreSimulation->coreTape());
      // After an edit (the run at t = 0), particles that need several budgets go in parts.
      if (budgeted && !this->ParticlesPartitioned && !this->PartRuns && frame > 0 &&
          this->NoPartsGeneration != this->SimulationGeneration &&
          simulation.step() == 0 && simulation.checkpointCount() == 0 && simulation.hasFunnel() &&
          !simulation.solids() && this->SimulationBodies == "0 0") {
        const int count = this->ChooseParts(scene, frame);
        if (count >= 2) {
          this->PartRuns = std::make_unique<Parts>();
          this->PartRuns->key = partsKey;
          this->PartRuns->frame = frame;
          this->PartRuns->count = count;
          this->PartRuns->runs.resize(std::size_t(count));
        }
      }
      bool inParts = false; // the parts took this update
      if (this->PartRuns && this->AdvanceParts(scene, terrain, this->PartRuns->frame,
                                               progressOver(0.05, 1.0), withinBudget)) {
        Parts &parts = *this->PartRuns;
        inParts = true;
        if (int(parts.done.size()) == parts.count) {
          // Every part: the whole run at the parts' frame. It goes on to a later time asked
          // for meanwhile with what is left of the budget, or in the next update.
          this->Simulation = std::move(parts.shown);
          this->PartRuns.reset();
          inParts = this->Simulation->currentFrame() >= frame || !withinBudget(frame);
          this->ParticlesLagging = this->Simulation->currentFrame() < frame;
        } else {
          this->ParticlesLagging = true;
        }
      }
      if (!inParts) {
        tf::TornadoSimulation &whole = *this->Simulation; // (after the parts, the run they made)
        // The particles' speed measured on the way (ChooseParts' estimate).
        const int from = whole.currentFrame();
        const auto wholeStarted = std::chrono::steady_clock::now(); // (after any parts)
        double particleFrames = 0.0;
        tf::TornadoSimulation::FrameDone counted;
        if (budgeted)
          counted = [&](int f) {
            particleFrames += double(whole.particles() ? whole.particles()->count() : 0);
            return withinBudget(f);
          };
        const bool finished =
          whole.advanceTo(frame, progressOver(budgeted ? 0.05 : 0.0, 1.0), counted);
        // Not finished: stopped at a whole frame by the budget, or aborted (then a consistent
        // substep short of the frame). Either way the next update continues from there.
        this->ParticlesLagging = !finished;
        if (budgeted && whole.particles()) {
          particleFrames += double(whole.particles()->count());
          this->MeasureParticles(wholeStarted,
                                 whole.currentFrame() - std::max(from, whole.lastStartFrame()),
                                 particleFrames, this->CoreFrameSeconds);
        }
      }
    }
    if (!budgeted || (!aborted && !this->ParticlesLagging))
      coreRun = this->Simulation.get(); // everything at the frame: all outputs from the one run
  } catch (const tf::Error &e) {
    this->Simulation.reset();
    this->SimulationScene.clear();
    this->CoreSimulation.reset();
    this->CoreSimulationScene.clear();
    this->PartRuns.reset();
    vtkErrorMacro(<< e.what());
    return 0;
  }
  tf::TornadoSimulation &shown = this->ShownRun(); // the particles' run (or a part's)
  if (aborted) {
    this->ParticlesLagging = true;
    // The abort is consumed by the update it stopped (the executive does not clear it): the
    // next update continues.
    this->SetAbortExecute(0);
  }

  try {
    tfvtk::CoreToPolyData(*coreRun, output);
    tfvtk::ParticlesToPolyData(shown, particles);
    tfvtk::FunnelToPolyData(*coreRun, funnel);
    tfvtk::GlyphsToPolyData(*coreRun, glyphs);
    tfvtk::ProfileToTable(*coreRun, profile);
    tfvtk::TerrainToPolyData(*coreRun, terrainOutput);
    tfvtk::DebrisToPolyData(shown, debris);
    tfvtk::SolidsToPolyData(shown, solids);
    this->UpdateDensity(shown, scene.particles.densityResolution);
    density->ShallowCopy(this->DensityImage);
    if (coreRun != &shown)
      tfvtk::SetSceneField(output, shown.scene()); // the scene, not the core-only run's
  } catch (const tf::Error &e) {
    vtkErrorMacro(<< e.what());
    return 0;
  }
  // Lagging = 1 on every output while the particles (debris, solids) are behind the time of
  // the core; the Particles' field data Time says where they are.
  for (int p = 0; p < this->GetNumberOfOutputPorts(); ++p) {
    vtkDataObject *data = outputVector->GetInformationObject(p)->Get(vtkDataObject::DATA_OBJECT());
    vtkNew<vtkIntArray> lagging;
    lagging->SetName("Lagging");
    lagging->InsertNextValue(this->ParticlesLagging ? 1 : 0);
    data->GetFieldData()->AddArray(lagging);
  }
  // In parts: the fraction of the particles shown, and how far the parts are (the GUI's
  // progress while it follows them); otherwise 1 and the particles' time over the core's.
  {
    double share = 1.0, progress = 1.0;
    if (this->PartRuns) {
      const Parts &parts = *this->PartRuns;
      share = double(std::max<std::size_t>(parts.done.size(), 1)) / double(parts.count);
      progress = double(parts.framesDone) / (double(parts.count) * double(std::max(frame, 1)));
    } else if (this->ParticlesLagging && coreRun->time() > 0.0) {
      progress = shown.time() / coreRun->time();
    }
    for (const auto &field : {std::make_pair("ParticleShare", share),
                              std::make_pair("ParticleProgress", progress)}) {
      vtkNew<vtkDoubleArray> array;
      array->SetName(field.first);
      array->InsertNextValue(field.second);
      particles->GetFieldData()->AddArray(array);
    }
    // The same numbers for the information property ParticleState (GetParticleState).
    const double state[6] = {1.0, this->ParticlesLagging ? 1.0 : 0.0, coreRun->time(),
                             shown.time(), progress, share};
    std::copy(state, state + 6, this->ParticleState);
  }
  // Pieces (Documentation/parallel.md): a merge of all pieces holds everything once.
  if (pieces > 1) {
    if (!this->ParticlesPartitioned)
      tfvtk::KeepParticlesOfPiece(particles, piece, pieces); // all simulated: keep this share
    for (int p = 0; p < this->GetNumberOfOutputPorts(); ++p)
      if (piece != 0 && pieceSplitOf(p) == PieceSplit::FirstPieceOnly)
        keepFieldDataOnly(outputVector->GetInformationObject(p)->Get(vtkDataObject::DATA_OBJECT()));
  }
  // The arrays' ranges, cached in them (tfvtk::CacheArrayRanges): the GUI gathers every
  // output's data information after each update, and VTK would compute them there one value
  // at a time (the Density's cached image keeps its ranges from the update that splatted it).
  for (int p = 0; p < this->GetNumberOfOutputPorts(); ++p)
    tfvtk::CacheArrayRanges(outputVector->GetInformationObject(p)->Get(vtkDataObject::DATA_OBJECT()));
  // The time of the core (the requested frame's, but after an abort): the particles' own time
  // is their field data Time.
  for (int port = 0; port < this->GetNumberOfOutputPorts(); ++port)
    outputVector->GetInformationObject(port)->Get(vtkDataObject::DATA_OBJECT())->GetInformation()->Set(
      vtkDataObject::DATA_TIME_STEP(), coreRun->time());
  this->LastRequest = this->RequestKey(frame, piece, pieces); // after SetAbortExecute(0)
  return 1;
}

std::string vtkTornadoSource::RequestKey(int frame, int piece, int pieces) {
  return std::to_string(this->GetMTime()) + " run " + std::to_string(this->SimulationGeneration) +
         " bodies " + this->SimulationBodies + " frame " + std::to_string(frame) + " piece " +
         std::to_string(piece) + "/" + std::to_string(pieces);
}

void vtkTornadoSource::UpdateDensity(tf::TornadoSimulation &simulation, int resolution) {
  // The grid depends on the particles' state only (the run, its substep) and the resolution.
  // It is splatted again only when one of them changed, which on MPI ranks happens in the
  // same update on every rank — the update that advanced the particles (collectively) or
  // changed the scene or resolution (a property pushed to every rank) — so the ranks' sum
  // below is made by all of them together, never by one rank re-executing alone
  // (Documentation/parallel.md, "The Density port").
  const std::string state = std::to_string(this->SimulationGeneration) + " step " +
                            std::to_string(simulation.step()) + " resolution " +
                            std::to_string(resolution) +
                            (this->PartRuns ? " parts " + std::to_string(this->PartRuns->version)
                                            : std::string());
  if (this->DensityImage && state == this->DensityState)
    return;
  this->DensityState.clear();
  if (!this->Splatter)
    this->Splatter = std::make_unique<tf::DensitySplatter>();
  vtkMultiProcessController *controller =
    this->ParticlesPartitioned ? vtkMultiProcessController::GetGlobalController() : nullptr;
  std::function<void(std::int64_t *, int)> sum;
  if (controller)
    sum = [this, controller](std::int64_t *values, int count) {
      sumOverRanks(controller, values, count, this->DensitySumBuffer);
    };
  vtkNew<vtkImageData> image;
  tfvtk::DensityToImageData(simulation, resolution, *this->Splatter, image, sum);
  this->DensityImage = image;
  this->DensityState = state;
}

bool vtkTornadoSource::AbortRequested() {
  if (this->GetAbortExecute())
    return true;
  vtkAlgorithm *container = this->GetContainerAlgorithm();
  return container && container->GetAbortExecute();
}

void vtkTornadoSource::ResumeParticles() {
  if (this->ParticlesLagging)
    this->Modified();
}

std::string vtkTornadoSource::CoreRunKey(const tf::Scene &scene) const {
  // What the core-only run's outputs (Core, Funnel, Glyphs, Profile, Terrain) depend on: the
  // scene less its particles, debris and solids, which the core does not feel.
  tf::Scene keyed = scene;
  keyed.particles = tf::ParticleSettings();
  keyed.debris = tf::DebrisSettings();
  keyed.solids = tf::SolidsSettings();
  return tf::sceneToJson(keyed) + "\nterrain " + this->TerrainKey;
}

bool vtkTornadoSource::PrepareCoreSimulation(
  const tf::Scene &scene, const std::shared_ptr<const tf::TerrainSurface> &terrain,
  std::string &error) {
  const std::string key = this->CoreRunKey(scene);
  if (this->CoreSimulation && this->CoreSimulationScene == key)
    return true; // also after an edit of the particles, debris or solids: the core's history
  this->CoreSimulation.reset();
  this->CoreSimulationScene.clear();
  // The scene without what the core does not feel: the same core, bit for bit.
  const tf::Scene coreOnly = tf::coreOnlyScene(scene);
  try {
    this->CoreSimulation = std::make_unique<tf::TornadoSimulation>(coreOnly, terrain);
    // Its history, for the particles in parts to replay (about 1.6 kB a core step at 64
    // segments: 10 MB for the default scene's 6 s).
    this->CoreSimulation->recordCoreTape(std::size_t(64) << 20);
    ++this->CoreSimulationGeneration;
    this->CoreSimulationScene = key;
    return true;
  } catch (const tf::Error &e) {
    error = withProperty(e);
  }
  return false;
}

// ---- Save (the scene in effect written back to a scene file) --------------------------------

void vtkTornadoSource::SetSaveSceneFile(const char *path) {
  // Not Modified(): where the scene is saved does not change the tornado.
  this->SaveSceneFile = path ? path : "";
}

std::string vtkTornadoSource::GetSceneAsJson() {
  tf::Scene scene;
  std::string error;
  if (!this->CurrentScene(scene, error)) {
    vtkErrorMacro(<< "Save: the scene is not valid, nothing written: " << error);
    return std::string();
  }
  try {
    // A height field's file is written as an absolute path, so that the saved scene finds it
    // wherever it is saved.
    if (scene.terrain.type == tf::TerrainType::Heightfield && !scene.terrain.file.empty()) {
      std::error_code failed;
      const std::filesystem::path file = std::filesystem::absolute(scene.terrain.file, failed);
      if (!failed)
        scene.terrain.file = file.lexically_normal().string();
    }
    return tf::sceneToJson(scene);
  } catch (const tf::Error &e) {
    vtkErrorMacro(<< "Save: " << e.what());
  }
  return std::string();
}

int vtkTornadoSource::SaveScene() {
  if (this->SaveSceneFile.empty()) {
    vtkErrorMacro(<< "Save: no file given: set Save Scene File (SaveSceneFile) first");
    return 0;
  }
  return this->SaveSceneAs(this->SaveSceneFile.c_str());
}

int vtkTornadoSource::SaveSceneAs(const char *path) {
  if (!path || !*path) {
    vtkErrorMacro(<< "Save: no file given (SaveSceneFile is empty)");
    return 0;
  }
  const std::string json = this->GetSceneAsJson();
  if (json.empty())
    return 0;
  // Write a sibling first and rename it over the target, so that a failed write leaves the
  // previous file as it was.
  const std::string target(path);
  const std::string partial = target + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    out << json;
    out.close();
    if (!out) {
      std::remove(partial.c_str());
      vtkErrorMacro(<< "Save: cannot write the scene file \"" << target
                    << "\" (SaveSceneFile): check the folder exists and is writable");
      return 0;
    }
  }
  if (std::rename(partial.c_str(), target.c_str()) != 0) {
    std::remove(partial.c_str());
    vtkErrorMacro(<< "Save: cannot write the scene file \"" << target << "\" (SaveSceneFile)");
    return 0;
  }
  return 1;
}

void vtkTornadoSource::PrintSelf(ostream &os, vtkIndent indent) {
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SceneFile: " << (this->SceneFile.empty() ? "(none)" : this->SceneFile) << "\n";
  os << indent << "SaveSceneFile: " << (this->SaveSceneFile.empty() ? "(none)" : this->SaveSceneFile) << "\n";
  // Every scene key with its property and value, from the key table.
  for (const tf::SceneKey &key : tf::sceneKeys()) {
    if (!key.property)
      continue;
    os << indent << key.property << " (" << key.path << "): ";
    if (key.type == tf::KeyType::Points)
      os << this->Properties->core.points.size() << " points";
    else if (key.type == tf::KeyType::Keyframes)
      os << this->Properties->funnel.keyframes.size() << " keyframes";
    else
      os << key.format(key.get(*this->Properties));
    os << "\n";
  }
  os << indent << "FunnelProfilePreset: " << this->FunnelProfilePreset << "\n";
  os << indent << "FunnelPresetHeight: " << this->FunnelPresetHeight << "\n";
  os << indent << "FunnelPresetBaseRadius: " << this->FunnelPresetBaseRadius << "\n";
}
