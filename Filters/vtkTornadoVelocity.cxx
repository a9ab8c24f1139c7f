#include "vtkTornadoVelocity.h"

#include "vtkTwisterForgeConvert.h"

#include "Error.h"
#include "Scene/Scene.h"
#include "TornadoSimulation.h"

#include <vtkDataArray.h>
#include <vtkDataSet.h>
#include <vtkFieldData.h>
#include <vtkInformation.h>
#include <vtkInformationVector.h>
#include <vtkObjectFactory.h>
#include <vtkCellArray.h>
#include <vtkIdList.h>
#include <vtkPolyData.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkStringArray.h>

#include <vector>

vtkStandardNewMacro(vtkTornadoVelocity);

vtkTornadoVelocity::vtkTornadoVelocity() { this->SetNumberOfInputPorts(2); }

vtkTornadoVelocity::~vtkTornadoVelocity() = default;

int vtkTornadoVelocity::FillInputPortInformation(int port, vtkInformation *info) {
  if (port == 1) {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
    return 1;
  }
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkDataSet");
  return 1;
}

int vtkTornadoVelocity::RequestInformation(vtkInformation *request,
                                           vtkInformationVector **inputVector,
                                           vtkInformationVector *outputVector) {
  // With a Tornado connected, its time steps come down the pipeline. With a scene file, the
  // filter announces the scene's frames unless the data input has times of its own.
  if (this->GetNumberOfInputConnections(1) > 0 || this->SceneFile.empty())
    return this->Superclass::RequestInformation(request, inputVector, outputVector);
  vtkInformation *inInfo = inputVector[0]->GetInformationObject(0);
  if (inInfo && inInfo->Has(vtkStreamingDemandDrivenPipeline::TIME_STEPS()))
    return 1;
  tf::Scene scene;
  try {
    scene = tfvtk::LoadScene(this->SceneFile);
  } catch (const tf::Error &) {
    return 1; // reported by RequestData
  }
  std::vector<double> times(std::size_t(scene.time.frames));
  for (std::size_t k = 0; k < times.size(); ++k)
    times[k] = double(k) * scene.time.frameInterval;
  vtkInformation *outInfo = outputVector->GetInformationObject(0);
  outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_STEPS(), times.data(), int(times.size()));
  const double range[2] = {times.front(), times.back()};
  outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_RANGE(), range, 2);
  return 1;
}

int vtkTornadoVelocity::RequestData(vtkInformation *, vtkInformationVector **inputVector,
                                    vtkInformationVector *outputVector) {
  vtkDataSet *input = vtkDataSet::GetData(inputVector[0], 0);
  vtkDataSet *output = vtkDataSet::GetData(outputVector, 0);
  if (!input || !output) {
    vtkErrorMacro(<< "TornadoVelocity: no input dataset");
    return 0;
  }
  output->Initialize();

  try {
    if (vtkPolyData *tornado = vtkPolyData::GetData(inputVector[1], 0)) {
      // The Tornado's Core output: its scene, core radius, time and core points.
      vtkFieldData *fd = tornado->GetFieldData();
      auto *sceneArray = vtkStringArray::SafeDownCast(fd->GetAbstractArray("Scene"));
      vtkDataArray *radius = fd->GetArray("CoreRadius");
      vtkDataArray *time = fd->GetArray("Time");
      if (!sceneArray || sceneArray->GetNumberOfValues() < 1 || !radius || !time ||
          (tornado->GetNumberOfPoints() < 2 && !fd->GetArray("CorePoints")))
        throw tf::Error("TornadoVelocity: input 1 must be the Core output of a Tornado source "
                        "(field data Scene, CoreRadius, Time and at least two core points)");
      const tf::Scene scene = tf::parseScene(sceneArray->GetValue(0));
      // The core's points: its field data CorePoints, which every piece of a distributed
      // Core carries (only piece 0 has the polyline), else the polyline's points.
      std::vector<tf::Vec3> core;
      if (vtkDataArray *cp = fd->GetArray("CorePoints")) {
        if (cp->GetNumberOfComponents() == 3)
          for (vtkIdType i = 0; i < cp->GetNumberOfTuples(); ++i) {
            core.emplace_back();
            cp->GetTuple(i, &core.back().x);
          }
      } else if (tornado->GetNumberOfLines() > 0) {
        // The first polyline (VortexId 0): the core, without the suction vortices' lines.
        vtkNew<vtkIdList> ids;
        tornado->GetLines()->GetCellAtId(0, ids);
        for (vtkIdType i = 0; i < ids->GetNumberOfIds(); ++i) {
          core.emplace_back();
          tornado->GetPoint(ids->GetId(i), &core.back().x);
        }
      } else {
        core.resize(std::size_t(tornado->GetNumberOfPoints()));
        for (vtkIdType i = 0; i < tornado->GetNumberOfPoints(); ++i)
          tornado->GetPoint(i, &core[std::size_t(i)].x);
      }
      // The suction vortices (theory.md §2.8): field data SuctionVortexPoints, split at
      // SuctionVortexStart.
      std::vector<std::vector<tf::Vec3>> suction;
      vtkDataArray *sp = fd->GetArray("SuctionVortexPoints");
      vtkDataArray *ss = fd->GetArray("SuctionVortexStart");
      if (sp && ss && sp->GetNumberOfComponents() == 3)
        for (vtkIdType k = 0; k + 1 < ss->GetNumberOfTuples(); ++k) {
          suction.emplace_back();
          const vtkIdType begin = vtkIdType(ss->GetTuple1(k)), end = vtkIdType(ss->GetTuple1(k + 1));
          for (vtkIdType i = begin; i < end && i < sp->GetNumberOfTuples(); ++i) {
            suction.back().emplace_back();
            sp->GetTuple(i, &suction.back().back().x);
          }
        }
      const tf::CoreFlowSnapshot snapshot(scene, core, radius->GetTuple1(0), time->GetTuple1(0),
                                          suction);
      output->ShallowCopy(input);
      this->WarnNonFinitePoints(tfvtk::AddFlowArrays(snapshot.flow(), output),
                                output->GetNumberOfPoints());
      return 1;
    }

    if (this->SceneFile.empty())
      throw tf::Error("TornadoVelocity: give a Scene File or connect a Tornado source's Core "
                      "output to the second input");
    tf::Scene scene = tfvtk::LoadScene(this->SceneFile);
    // Only the core is needed (the particles do not act on it): no particles to simulate, on
    // every rank of a distributed run alike.
    scene.particles.perStep = 0;
    scene.particles.condensationPerStep = 0;
    const std::string key = tf::sceneToJson(scene);
    if (!this->Simulation || key != this->SimulationScene) {
      this->Simulation.reset();
      this->Simulation = std::make_unique<tf::TornadoSimulation>(scene);
      this->SimulationScene = key;
    }
    vtkInformation *outInfo = outputVector->GetInformationObject(0);
    double t = 0.0;
    if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
      t = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
    const bool finished =
      this->Simulation->advanceTo(this->Simulation->frameAt(t), [this](double fraction) {
        this->UpdateProgress(fraction);
        return !this->CheckAbort();
      });
    if (!finished)
      return 1;
    output->ShallowCopy(input);
    this->WarnNonFinitePoints(tfvtk::AddFlowArrays(this->Simulation->flow(), output),
                              output->GetNumberOfPoints());
    output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), this->Simulation->time());
  } catch (const tf::Error &e) {
    this->Simulation.reset();
    this->SimulationScene.clear();
    output->Initialize();
    vtkErrorMacro(<< e.what());
    return 0;
  }
  return 1;
}

void vtkTornadoVelocity::WarnNonFinitePoints(vtkIdType nonFinite, vtkIdType total) {
  if (nonFinite > 0)
    vtkWarningMacro(<< "TornadoVelocity: " << nonFinite << " of " << total
                    << " input points have a NaN or infinite coordinate; their Velocity, Speed, "
                       "StreamFunction, r and z are NaN");
}

void vtkTornadoVelocity::PrintSelf(ostream &os, vtkIndent indent) {
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SceneFile: " << (this->SceneFile.empty() ? "(none)" : this->SceneFile) << "\n";
}
