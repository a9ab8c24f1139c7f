#include "vtkTornadoSource.h"

#include "vtkTwisterForgeConvert.h"

#include "Error.h"
#include "Scene.h"
#include "TornadoSimulation.h"

#include <vtkInformation.h>
#include <vtkInformationVector.h>
#include <vtkObjectFactory.h>
#include <vtkPolyData.h>
#include <vtkStreamingDemandDrivenPipeline.h>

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
  {"terrain.point", "TerrainPoint"},
  {"terrain.normal", "TerrainNormal"},
};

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
  this->SetNumberOfInputPorts(0);
  this->SetNumberOfOutputPorts(1);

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
  if (!this->SceneFile.empty())
    return tfvtk::LoadScene(this->SceneFile, scene, error);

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
  try {
    if (this->Interpolation != 0 && this->Interpolation != 1)
      throw tf::Error("core.interpolation: must be 0 (spline) or 1 (polyline), got " +
                      std::to_string(this->Interpolation));
    if (this->Top != 0 && this->Top != 1)
      throw tf::Error("core.top: must be 0 (tethered) or 1 (free), got " +
                      std::to_string(this->Top));
    scene.core.interpolation =
      this->Interpolation == 0 ? tf::CurveInterpolation::Spline : tf::CurveInterpolation::Polyline;
    scene.core.top = this->Top == 0 ? tf::TopMode::Tethered : tf::TopMode::Free;
    tf::validateScene(scene);
  } catch (const tf::Error &e) {
    error = withPropertyNames(e.what());
    return false;
  }
  return true;
}

bool vtkTornadoSource::PrepareSimulation(const tf::Scene &scene, std::string &error) {
  const std::string key = tf::sceneToJson(scene);
  if (this->Simulation && key == this->SimulationScene)
    return true;
  this->Simulation.reset();
  this->SimulationScene.clear();
  try {
    this->Simulation = std::make_unique<tf::TornadoSimulation>(scene);
    this->SimulationScene = key;
    return true;
  } catch (const tf::Error &e) {
    error = this->SceneFile.empty() ? withPropertyNames(e.what()) : e.what();
  }
  return false;
}

int vtkTornadoSource::RequestInformation(vtkInformation *, vtkInformationVector **,
                                         vtkInformationVector *outputVector) {
  vtkInformation *outInfo = outputVector->GetInformationObject(0);
  outInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
  outInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_RANGE());

  tf::Scene scene;
  std::string error;
  if (!this->CurrentScene(scene, error)) {
    // Reported again by RequestData, which leaves the output empty.
    return 1;
  }
  std::vector<double> times(static_cast<std::size_t>(scene.time.frames));
  for (std::size_t k = 0; k < times.size(); ++k)
    times[k] = double(k) * scene.time.frameInterval;
  outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_STEPS(), times.data(),
               static_cast<int>(times.size()));
  const double range[2] = {times.front(), times.back()};
  outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_RANGE(), range, 2);
  return 1;
}

int vtkTornadoSource::RequestData(vtkInformation *, vtkInformationVector **,
                                  vtkInformationVector *outputVector) {
  vtkInformation *outInfo = outputVector->GetInformationObject(0);
  vtkPolyData *output = vtkPolyData::GetData(outInfo);
  output->Initialize();

  tf::Scene scene;
  std::string error;
  if (!this->CurrentScene(scene, error) || !this->PrepareSimulation(scene, error)) {
    vtkErrorMacro(<< error);
    return 0;
  }

  tf::TornadoSimulation &simulation = *this->Simulation;
  double requested = 0.0;
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
    requested = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
  const int frame = simulation.frameAt(requested);

  try {
    const bool finished = simulation.advanceTo(frame, [this](double fraction) {
      this->UpdateProgress(fraction);
      return !this->CheckAbort();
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

  tfvtk::CoreToPolyData(simulation, output);
  output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), simulation.time());
  return 1;
}

void vtkTornadoSource::PrintSelf(ostream &os, vtkIndent indent) {
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SceneFile: " << (this->SceneFile.empty() ? "(none)" : this->SceneFile) << "\n";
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
  os << indent << "TerrainPoint: " << this->TerrainPoint[0] << " " << this->TerrainPoint[1]
     << " " << this->TerrainPoint[2] << "\n";
  os << indent << "TerrainNormal: " << this->TerrainNormal[0] << " " << this->TerrainNormal[1]
     << " " << this->TerrainNormal[2] << "\n";
}
