#include "vtkTornadoSource.h"

#include "vtkTwisterForgeConvert.h"

#include "Error.h"
#include "Funnel/ProfilePresets.h"
#include "Scene/Scene.h"
#include "Terrain/Terrain.h"
#include "TornadoSimulation.h"

#include <vtkAlgorithm.h>
#include <vtkImageData.h>
#include <vtkCommunicator.h>
#include <vtkFieldData.h>
#include <vtkDataObject.h>
#include <vtkInformation.h>
#include <vtkInformationVector.h>
#include <vtkMultiProcessController.h>
#include <vtkObjectFactory.h>
#include <vtkPolyData.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkTable.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <system_error>
#include <fstream>
#include <utility>

vtkStandardNewMacro(vtkTornadoSource);

namespace {

// Scene key → property name, so that an engine message about "core.circulation" also
// names the property the user edits in ParaView.
const std::pair<const char *, const char *> kPropertyOfKey[] = {
  {"time.dt", "Dt"},
  {"time.frame_interval", "FrameInterval"},
  {"time.frames", "Frames"},
  {"core.points", "CorePoints"},
  {"core.interpolation", "Interpolation"},
  {"core.segments", "Segments"},
  {"core.circulation", "Circulation"},
  {"core.core_radius_fraction", "CoreRadiusFraction"},
  {"core.self_advection", "SelfAdvection"},
  {"core.wind", "Wind"},
  {"core.top", "Top"},
  {"funnel.alpha", "Alpha"},
  {"funnel.swirl", "Swirl"},
  {"funnel.keyframes", "Keyframes"},
  {"particles.per_step", "ParticlesPerStep"},
  {"particles.max", "ParticlesMax"},
  {"particles.lifetime", "ParticlesLifetime"},
  {"particles.seed", "ParticlesSeed"},
  {"particles.emit_radius_factor", "ParticlesEmitRadiusFactor"},
  {"particles.emit\"", "ParticlesEmit"},
  {"particles.device", "ParticlesDevice"},
  {"terrain.point", "TerrainPoint"},
  {"terrain.normal", "TerrainNormal"},
  {"terrain.type", "TerrainType"},
  {"terrain.file", "TerrainFile"},
  {"terrain.array", "TerrainArray"},
  {"terrain.simplify_error", "TerrainSimplifyError"},
  {"terrain.collision", "TerrainCollision"},
  {"debris.count", "DebrisCount"},
  {"debris.mass", "DebrisMass"},
  {"debris.size", "DebrisSize"},
  {"debris.drag_coefficient", "DebrisDragCoefficient"},
  {"debris.liftoff_speed", "DebrisLiftoffSpeed"},
  {"debris.restitution", "DebrisRestitution"},
  {"debris.friction", "DebrisFriction"},
  {"debris.emit_radius", "DebrisEmitRadius"},
  {"debris.seed", "DebrisSeed"},
  {"solids.source", "SolidsSource"},
  {"solids.position", "SolidsPosition"},
  {"solids.house_size", "SolidsHouseSize"},
  {"solids.plank_thickness", "SolidsPlankThickness"},
  {"solids.plank_height", "SolidsPlankHeight"},
  {"solids.density", "SolidsDensity"},
  {"solids.drag_coefficient", "SolidsDragCoefficient"},
  {"solids.joint_breaking_force", "SolidsJointBreakingForce"},
  {"solids.anchor_to_ground", "SolidsAnchorToGround"},
};

// The terrain.file of a scene whose terrain comes from the Terrain input (validation wants a
// non-empty file for a heightfield; it is never read).
const char *const kTerrainInputFile = "(Terrain input)";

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

std::string withPropertyNames(const std::string &message) {
  std::string names;
  for (const auto &entry : kPropertyOfKey) {
    if (message.find(entry.first) != std::string::npos)
      names += (names.empty() ? "" : ", ") + std::string(entry.second);
  }
  return names.empty() ? message : message + " [property " + names + "]";
}

} // namespace

vtkTornadoSource::vtkTornadoSource() {
  // Input ports (all optional): 0 Terrain, 1 Solids, 2 DebrisSeeds.
  // Output ports: 0 Core … 4 Profile, 5 Terrain, 6 Debris, 7 Solids.
  this->SetNumberOfInputPorts(3);
  this->SetNumberOfOutputPorts(8);

  // The defaults of the scene file (SPEC §7), taken from the engine: one set of defaults.
  const tf::Scene defaults = tf::defaultScene();
  this->Dt = defaults.time.dt;
  this->FrameInterval = defaults.time.frameInterval;
  this->Frames = defaults.time.frames;
  for (const tf::Vec3 &p : defaults.core.points)
    this->AddCorePoint(p.x, p.y, p.z);
  this->Interpolation = defaults.core.interpolation == tf::CurveInterpolation::Spline ? 0 : 1;
  this->Segments = defaults.core.segments;
  this->Circulation = defaults.core.circulation;
  this->CoreRadiusFraction = defaults.core.coreRadiusFraction;
  this->SelfAdvection = defaults.core.selfAdvection;
  for (int i = 0; i < 3; ++i) {
    this->Wind[i] = defaults.core.wind[i];
    this->TerrainPoint[i] = defaults.terrain.point[i];
    this->TerrainNormal[i] = defaults.terrain.normal[i];
  }
  this->Top = defaults.core.top == tf::TopMode::Tethered ? 0 : 1;
  this->Alpha = defaults.funnel.alpha;
  this->Swirl = defaults.funnel.swirl == tf::SwirlMode::BiotSavart ? 0 : 1;
  for (const tf::ProfileKeyframe &k : defaults.funnel.keyframes)
    for (const tf::Vec2 &zr : k.profile)
      this->AddKeyframePoint(k.time, zr.x, zr.y);
  this->ParticlesPerStep = defaults.particles.perStep;
  this->ParticlesMax = defaults.particles.max;
  this->ParticlesLifetime = defaults.particles.lifetime;
  this->ParticlesSeed = static_cast<int>(defaults.particles.seed);
  this->ParticlesEmit = defaults.particles.emit == tf::EmitMode::Base ? 0 : 1;
  this->ParticlesEmitRadiusFactor = defaults.particles.emitRadiusFactor;
  this->ParticlesDevice = static_cast<int>(defaults.particles.device);
  this->TerrainType = defaults.terrain.type == tf::TerrainType::Plane ? 0 : 1;
  this->TerrainFile = defaults.terrain.file;
  this->TerrainArray = defaults.terrain.array;
  this->TerrainSimplifyError = defaults.terrain.simplifyError;
  this->TerrainCollision = defaults.terrain.collision == tf::TerrainCollision::Remove ? 0 : 1;
  const tf::DebrisSettings &d = defaults.debris;
  this->DebrisCount = d.count;
  this->DebrisMass = d.mass;
  this->DebrisSize = d.size;
  this->DebrisDragCoefficient = d.dragCoefficient;
  this->DebrisLiftoffSpeed = d.liftoffSpeed;
  this->DebrisRestitution = d.restitution;
  this->DebrisFriction = d.friction;
  this->DebrisEmitRadius = d.emitRadius;
  this->DebrisSeed = static_cast<int>(d.seed);
  const tf::SolidsSettings &g = defaults.solids;
  this->SolidsSource = static_cast<int>(g.source);
  for (int i = 0; i < 3; ++i) {
    this->SolidsPosition[i] = g.position[i];
    this->SolidsHouseSize[i] = g.houseSize[i];
  }
  this->SolidsPlankThickness = g.plankThickness;
  this->SolidsPlankHeight = g.plankHeight;
  this->SolidsDensity = g.density;
  this->SolidsDragCoefficient = g.dragCoefficient;
  this->SolidsJointBreakingForce = g.jointBreakingForce;
  this->SolidsAnchorToGround = g.anchorToGround;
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
  return this->Superclass::FillOutputPortInformation(port, info);
}

void vtkTornadoSource::AddKeyframePoint(double time, double z, double r) {
  this->KeyframePoints.insert(this->KeyframePoints.end(), {time, z, r});
  this->Modified();
}

void vtkTornadoSource::RemoveAllKeyframePoints() {
  if (!this->KeyframePoints.empty()) {
    this->KeyframePoints.clear();
    this->Modified();
  }
}

vtkTornadoSource::~vtkTornadoSource() = default;

void vtkTornadoSource::AddCorePoint(double x, double y, double z) {
  this->CorePoints.insert(this->CorePoints.end(), {x, y, z});
  this->Modified();
}

void vtkTornadoSource::RemoveAllCorePoints() {
  if (!this->CorePoints.empty()) {
    this->CorePoints.clear();
    this->Modified();
  }
}

int vtkTornadoSource::GetNumberOfCorePoints() const {
  return static_cast<int>(this->CorePoints.size() / 3);
}

bool vtkTornadoSource::CurrentScene(tf::Scene &scene, std::string &error) {
  const bool terrainInput = this->GetNumberOfInputConnections(0) > 0;
  if (!this->SceneFile.empty()) {
    try {
      scene = tfvtk::LoadScene(this->SceneFile);
    } catch (const tf::Error &e) {
      error = e.what();
      return false;
    }
    // A heightfield's surface comes from the Terrain input when one is connected (the scene's
    // file is then not read); a plane terrain ignores the input.
    if (terrainInput && scene.terrain.type == tf::TerrainType::Heightfield)
      scene.terrain.file = kTerrainInputFile;
    return true;
  }

  scene = tf::defaultScene();
  scene.time.dt = this->Dt;
  scene.time.frameInterval = this->FrameInterval;
  scene.time.frames = this->Frames;
  scene.core.points.clear();
  for (std::size_t i = 0; i + 2 < this->CorePoints.size(); i += 3)
    scene.core.points.emplace_back(this->CorePoints[i], this->CorePoints[i + 1],
                                   this->CorePoints[i + 2]);
  scene.core.segments = this->Segments;
  scene.core.circulation = this->Circulation;
  scene.core.coreRadiusFraction = this->CoreRadiusFraction;
  scene.core.selfAdvection = this->SelfAdvection;
  scene.core.wind = tf::Vec3(this->Wind[0], this->Wind[1], this->Wind[2]);
  scene.terrain.point = tf::Vec3(this->TerrainPoint[0], this->TerrainPoint[1],
                                 this->TerrainPoint[2]);
  scene.terrain.normal = tf::Vec3(this->TerrainNormal[0], this->TerrainNormal[1],
                                  this->TerrainNormal[2]);
  scene.funnel.alpha = this->Alpha;
  scene.funnel.keyframes.clear();
  for (std::size_t i = 0; i + 2 < this->KeyframePoints.size(); i += 3) {
    const double t = this->KeyframePoints[i];
    if (scene.funnel.keyframes.empty() || scene.funnel.keyframes.back().time != t)
      scene.funnel.keyframes.push_back({t, {}});
    scene.funnel.keyframes.back().profile.emplace_back(this->KeyframePoints[i + 1],
                                                       this->KeyframePoints[i + 2]);
  }
  // Profile preset: replaces the Keyframes table by the preset's one keyframe.
  if (this->ProfilePreset != 0) {
    const auto &presets = tf::allProfilePresets();
    if (this->ProfilePreset < 0 || this->ProfilePreset > static_cast<int>(presets.size())) {
      error = "funnel profile preset: must be 0 (the Keyframes table) to " +
              std::to_string(presets.size()) + ", got " + std::to_string(this->ProfilePreset) +
              " [property ProfilePreset]";
      return false;
    }
    const tf::ProfilePreset preset = presets[static_cast<std::size_t>(this->ProfilePreset - 1)];
    try {
      scene.funnel.keyframes = {{0.0, tf::presetProfile(preset, this->PresetHeight,
                                                        this->PresetBaseRadius)}};
    } catch (const tf::Error &e) {
      const std::string what = e.what();
      const char *property =
        what.find("preset.height") != std::string::npos ? "PresetHeight" : "PresetBaseRadius";
      error = "funnel profile preset \"" + tf::profilePresetName(preset) + "\": " + what +
              " [property " + property + "]";
      return false;
    }
  }
  scene.particles.perStep = this->ParticlesPerStep;
  scene.particles.max = this->ParticlesMax;
  scene.particles.lifetime = this->ParticlesLifetime;
  scene.particles.emitRadiusFactor = this->ParticlesEmitRadiusFactor;
  scene.debris.count = this->DebrisCount;
  scene.debris.mass = this->DebrisMass;
  scene.debris.size = this->DebrisSize;
  scene.debris.dragCoefficient = this->DebrisDragCoefficient;
  scene.debris.liftoffSpeed = this->DebrisLiftoffSpeed;
  scene.debris.restitution = this->DebrisRestitution;
  scene.debris.friction = this->DebrisFriction;
  scene.debris.emitRadius = this->DebrisEmitRadius;
  scene.solids.position = tf::Vec3(this->SolidsPosition[0], this->SolidsPosition[1],
                                   this->SolidsPosition[2]);
  scene.solids.houseSize = tf::Vec3(this->SolidsHouseSize[0], this->SolidsHouseSize[1],
                                    this->SolidsHouseSize[2]);
  scene.solids.plankThickness = this->SolidsPlankThickness;
  scene.solids.plankHeight = this->SolidsPlankHeight;
  scene.solids.density = this->SolidsDensity;
  scene.solids.dragCoefficient = this->SolidsDragCoefficient;
  scene.solids.jointBreakingForce = this->SolidsJointBreakingForce;
  scene.solids.anchorToGround = this->SolidsAnchorToGround;
  try {
    if (this->DebrisSeed < 0)
      throw tf::Error("\"debris.seed\" must be >= 0, got " + std::to_string(this->DebrisSeed));
    scene.debris.seed = static_cast<std::uint64_t>(this->DebrisSeed);
    if (this->SolidsSource != 0 && this->SolidsSource != 1)
      throw tf::Error("\"solids.source\" must be 0 (none) or 1 (house), got " +
                      std::to_string(this->SolidsSource) +
                      " (pieces of your own: connect them to the Solids input)");
    scene.solids.source = this->SolidsSource == 0 ? tf::SolidsSource::None : tf::SolidsSource::House;
    auto choice = [](int value, int count, const char *key, const char *names) {
      if (value < 0 || value >= count)
        throw tf::Error("\"" + std::string(key) + "\" must be one of " + names + ", got " +
                        std::to_string(value));
      return value;
    };
    scene.funnel.swirl = choice(this->Swirl, 2, "funnel.swirl", "0 (biot_savart), 1 (local)") == 0
                           ? tf::SwirlMode::BiotSavart
                           : tf::SwirlMode::Local;
    scene.particles.emit = choice(this->ParticlesEmit, 2, "particles.emit", "0 (base), 1 (core)") == 0
                             ? tf::EmitMode::Base
                             : tf::EmitMode::Core;
    scene.particles.device = static_cast<tf::DeviceMode>(
      choice(this->ParticlesDevice, 3, "particles.device", "0 (auto), 1 (cpu), 2 (gpu)"));
    if (this->ParticlesSeed < 0)
      throw tf::Error("\"particles.seed\" must be >= 0, got " +
                      std::to_string(this->ParticlesSeed));
    scene.particles.seed = static_cast<std::uint64_t>(this->ParticlesSeed);
    if (this->Interpolation != 0 && this->Interpolation != 1)
      throw tf::Error("core.interpolation: must be 0 (spline) or 1 (polyline), got " +
                      std::to_string(this->Interpolation));
    if (this->Top != 0 && this->Top != 1)
      throw tf::Error("core.top: must be 0 (tethered) or 1 (free), got " +
                      std::to_string(this->Top));
    scene.core.interpolation =
      this->Interpolation == 0 ? tf::CurveInterpolation::Spline : tf::CurveInterpolation::Polyline;
    scene.core.top = this->Top == 0 ? tf::TopMode::Tethered : tf::TopMode::Free;
    choice(this->TerrainType, 2, "terrain.type", "0 (plane), 1 (heightfield)");
    choice(this->TerrainCollision, 2, "terrain.collision", "0 (remove), 1 (slide)");
    scene.terrain.type =
      this->TerrainType == 0 ? tf::TerrainType::Plane : tf::TerrainType::Heightfield;
    scene.terrain.file = terrainInput && this->TerrainType == 1 ? std::string(kTerrainInputFile)
                                                                : this->TerrainFile;
    scene.terrain.array = this->TerrainArray;
    scene.terrain.simplifyError = this->TerrainSimplifyError;
    scene.terrain.collision = this->TerrainCollision == 0 ? tf::TerrainCollision::Remove
                                                          : tf::TerrainCollision::Slide;
    tf::validateScene(scene);
  } catch (const tf::Error &e) {
    error = withPropertyNames(e.what());
    return false;
  }
  return true;
}

std::shared_ptr<const tf::TerrainSurface>
vtkTornadoSource::CurrentTerrain(tf::Scene &scene, vtkInformationVector **inputVector) {
  vtkDataObject *input = nullptr;
  const bool fromInput = scene.terrain.type == tf::TerrainType::Heightfield &&
                         scene.terrain.file == kTerrainInputFile;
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
  // The elevation array: the one selected on the input (Elevation Array), else terrain.array.
  std::string array = scene.terrain.array;
  vtkInformation *selected = this->GetInputArrayInformation(0);
  if (input && selected && selected->Has(vtkDataObject::FIELD_NAME()) &&
      selected->Get(vtkDataObject::FIELD_NAME()) &&
      *selected->Get(vtkDataObject::FIELD_NAME()) != '\0')
    array = selected->Get(vtkDataObject::FIELD_NAME());
  scene.terrain.array = array;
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
  const std::string key = tf::sceneToJson(scene) + "\nterrain " + this->TerrainKey +
                          (partitioned ? " piece " + std::to_string(piece) + "/" +
                                             std::to_string(pieces)
                                       : std::string());
  if (this->Simulation && key == this->SimulationScene)
    return true;
  this->Simulation.reset();
  this->SimulationScene.clear();
  this->SimulationBodies.clear();
  try {
    this->Simulation = std::make_unique<tf::TornadoSimulation>(scene, terrain);
    if (partitioned)
      this->Simulation->setParticlePartition(partition);
    this->ParticlesPartitioned = partitioned;
    this->SimulationScene = key;
    return true;
  } catch (const tf::Error &e) {
    error = this->SceneFile.empty() ? withPropertyNames(e.what()) : e.what();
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
  if (!this->CurrentScene(scene, error)) {
    vtkErrorMacro(<< error);
    return 0;
  }
  std::shared_ptr<const tf::TerrainSurface> terrain;
  try {
    terrain = this->CurrentTerrain(scene, inputVector);
  } catch (const tf::Error &e) {
    vtkErrorMacro(<< (this->SceneFile.empty() ? withPropertyNames(e.what()) : e.what()));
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

  try {
    // A partitioned run sums over the ranks while it steps: one rank alone must not abort
    // (the others would wait for it forever), so it runs to the frame.
    const bool partitioned = this->ParticlesPartitioned;
    const bool finished = simulation.advanceTo(frame, [this, partitioned](double fraction) {
      this->UpdateProgress(fraction);
      return partitioned || !this->CheckAbort();
    });
    if (!finished) {
      // Aborted: the state stays a consistent substep short of the frame; the next request
      // continues from it.
      return 1;
    }
  } catch (const tf::Error &e) {
    this->Simulation.reset();
    this->SimulationScene.clear();
    vtkErrorMacro(<< e.what());
    return 0;
  }

  try {
    tfvtk::CoreToPolyData(simulation, output);
    tfvtk::ParticlesToPolyData(simulation, particles);
    tfvtk::FunnelToPolyData(simulation, funnel);
    tfvtk::GlyphsToPolyData(simulation, glyphs);
    tfvtk::ProfileToTable(simulation, profile);
    tfvtk::TerrainToPolyData(simulation, terrainOutput);
    tfvtk::DebrisToPolyData(simulation, debris);
    tfvtk::SolidsToPolyData(simulation, solids);
  } catch (const tf::Error &e) {
    vtkErrorMacro(<< e.what());
    return 0;
  }
  // Pieces (Documentation/parallel.md): a merge of all pieces holds everything once.
  if (pieces > 1) {
    if (!this->ParticlesPartitioned)
      tfvtk::KeepParticlesOfPiece(particles, piece, pieces); // all simulated: keep this share
    for (int p = 0; p < this->GetNumberOfOutputPorts(); ++p)
      if (piece != 0 && pieceSplitOf(p) == PieceSplit::FirstPieceOnly)
        keepFieldDataOnly(outputVector->GetInformationObject(p)->Get(vtkDataObject::DATA_OBJECT()));
  }
  for (int port = 0; port < this->GetNumberOfOutputPorts(); ++port)
    outputVector->GetInformationObject(port)->Get(vtkDataObject::DATA_OBJECT())->GetInformation()->Set(
      vtkDataObject::DATA_TIME_STEP(), simulation.time());
  return 1;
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
  os << indent << "Dt: " << this->Dt << "\n";
  os << indent << "FrameInterval: " << this->FrameInterval << "\n";
  os << indent << "Frames: " << this->Frames << "\n";
  os << indent << "CorePoints: " << this->GetNumberOfCorePoints() << "\n";
  os << indent << "Interpolation: " << (this->Interpolation == 0 ? "spline" : "polyline") << "\n";
  os << indent << "Segments: " << this->Segments << "\n";
  os << indent << "Circulation: " << this->Circulation << "\n";
  os << indent << "CoreRadiusFraction: " << this->CoreRadiusFraction << "\n";
  os << indent << "SelfAdvection: " << this->SelfAdvection << "\n";
  os << indent << "Wind: " << this->Wind[0] << " " << this->Wind[1] << " " << this->Wind[2]
     << "\n";
  os << indent << "Top: " << (this->Top == 0 ? "tethered" : "free") << "\n";
  os << indent << "Alpha: " << this->Alpha << "\n";
  os << indent << "Swirl: " << (this->Swirl == 0 ? "biot_savart" : "local") << "\n";
  os << indent << "KeyframePoints: " << this->KeyframePoints.size() / 3 << "\n";
  os << indent << "ParticlesPerStep: " << this->ParticlesPerStep << "\n";
  os << indent << "ParticlesMax: " << this->ParticlesMax << "\n";
  os << indent << "ParticlesLifetime: " << this->ParticlesLifetime << "\n";
  os << indent << "ParticlesSeed: " << this->ParticlesSeed << "\n";
  os << indent << "ParticlesEmit: " << (this->ParticlesEmit == 0 ? "base" : "core") << "\n";
  os << indent << "ParticlesEmitRadiusFactor: " << this->ParticlesEmitRadiusFactor << "\n";
  os << indent << "ParticlesDevice: " << this->ParticlesDevice << "\n";
  os << indent << "TerrainPoint: " << this->TerrainPoint[0] << " " << this->TerrainPoint[1]
     << " " << this->TerrainPoint[2] << "\n";
  os << indent << "TerrainNormal: " << this->TerrainNormal[0] << " " << this->TerrainNormal[1]
     << " " << this->TerrainNormal[2] << "\n";
  os << indent << "TerrainType: " << (this->TerrainType == 0 ? "plane" : "heightfield") << "\n";
  os << indent << "TerrainFile: " << (this->TerrainFile.empty() ? "(none)" : this->TerrainFile)
     << "\n";
  os << indent << "TerrainArray: " << this->TerrainArray << "\n";
  os << indent << "TerrainSimplifyError: " << this->TerrainSimplifyError << "\n";
  os << indent << "TerrainCollision: " << (this->TerrainCollision == 0 ? "remove" : "slide")
     << "\n";
  os << indent << "DebrisCount: " << this->DebrisCount << "\n";
  os << indent << "DebrisMass: " << this->DebrisMass << "\n";
  os << indent << "DebrisSize: " << this->DebrisSize << "\n";
  os << indent << "DebrisDragCoefficient: " << this->DebrisDragCoefficient << "\n";
  os << indent << "DebrisLiftoffSpeed: " << this->DebrisLiftoffSpeed << "\n";
  os << indent << "DebrisRestitution: " << this->DebrisRestitution << "\n";
  os << indent << "DebrisFriction: " << this->DebrisFriction << "\n";
  os << indent << "DebrisEmitRadius: " << this->DebrisEmitRadius << "\n";
  os << indent << "DebrisSeed: " << this->DebrisSeed << "\n";
  os << indent << "SolidsSource: " << (this->SolidsSource == 0 ? "none" : "house") << "\n";
  os << indent << "SolidsPosition: " << this->SolidsPosition[0] << " " << this->SolidsPosition[1]
     << " " << this->SolidsPosition[2] << "\n";
  os << indent << "SolidsHouseSize: " << this->SolidsHouseSize[0] << " "
     << this->SolidsHouseSize[1] << " " << this->SolidsHouseSize[2] << "\n";
  os << indent << "SolidsPlankThickness: " << this->SolidsPlankThickness << "\n";
  os << indent << "SolidsPlankHeight: " << this->SolidsPlankHeight << "\n";
  os << indent << "SolidsDensity: " << this->SolidsDensity << "\n";
  os << indent << "SolidsDragCoefficient: " << this->SolidsDragCoefficient << "\n";
  os << indent << "SolidsJointBreakingForce: " << this->SolidsJointBreakingForce << "\n";
  os << indent << "SolidsAnchorToGround: " << this->SolidsAnchorToGround << "\n";
}
