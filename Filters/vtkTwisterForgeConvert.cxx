#include "vtkTwisterForgeConvert.h"

#include "Error.h"
#include "Scene.h"
#include "TornadoSimulation.h"

#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>

#include <vector>

namespace tfvtk {

namespace {

vtkSmartPointer<vtkDoubleArray> vectorArray(const char *name, const std::vector<tf::Vec3> &v) {
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName(name);
  array->SetNumberOfComponents(3);
  array->SetNumberOfTuples(vtkIdType(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i)
    array->SetTypedTuple(vtkIdType(i), &v[i].x);
  return array;
}

vtkSmartPointer<vtkDoubleArray> scalarArray(const char *name, const std::vector<double> &v) {
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName(name);
  array->SetNumberOfTuples(vtkIdType(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i)
    array->SetValue(vtkIdType(i), v[i]);
  return array;
}

void addFieldValue(vtkFieldData *fd, const char *name, double value) {
  vtkNew<vtkDoubleArray> array;
  array->SetName(name);
  array->SetNumberOfTuples(1);
  array->SetValue(0, value);
  fd->AddArray(array);
}

} // namespace

void CoreToPolyData(tf::TornadoSimulation &simulation, vtkPolyData *output) {
  output->Initialize();
  const tf::Filament &core = simulation.core();
  const std::vector<tf::Vec3> &q = core.points;
  const vtkIdType n = vtkIdType(q.size());

  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(n);
  for (vtkIdType i = 0; i < n; ++i)
    points->SetPoint(i, q[std::size_t(i)].x, q[std::size_t(i)].y, q[std::size_t(i)].z);
  output->SetPoints(points);

  vtkNew<vtkCellArray> lines;
  lines->InsertNextCell(core.closed ? n + 1 : n);
  for (vtkIdType i = 0; i < n; ++i)
    lines->InsertCellPoint(i);
  if (core.closed)
    lines->InsertCellPoint(0);
  output->SetLines(lines);

  const tf::FilamentGeometry g = simulation.coreGeometry();
  vtkPointData *pd = output->GetPointData();
  pd->AddArray(vectorArray("Velocity", simulation.coreVelocity()));
  pd->SetActiveVectors("Velocity");
  pd->AddArray(scalarArray("Curvature", g.curvature));
  pd->AddArray(vectorArray("Tangent", g.tangent));
  pd->AddArray(vectorArray("Normal", g.normal));
  pd->AddArray(vectorArray("Binormal", g.binormal));
  pd->AddArray(scalarArray("ArcLength", g.arcLength));
  pd->SetActiveScalars("ArcLength");

  vtkFieldData *fd = output->GetFieldData();
  addFieldValue(fd, "Circulation", simulation.scene().core.circulation);
  addFieldValue(fd, "CoreRadius", simulation.coreRadius());
  addFieldValue(fd, "Time", simulation.time());
}

bool LoadScene(const std::string &path, tf::Scene &scene, std::string &error) {
  try {
    scene = tf::loadSceneFile(path);
    return true;
  } catch (const tf::Error &e) {
    error = e.what();
  } catch (const std::exception &e) {
    error = std::string("scene file \"") + path + "\": " + e.what();
  }
  return false;
}

} // namespace tfvtk
