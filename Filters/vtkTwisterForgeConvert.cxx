#include "vtkTwisterForgeConvert.h"

#include "Bodies/SolidPieces.h"
#include "Error.h"
#include "Format.h"
#include "Funnel/FunnelFlow.h"
#include "Funnel/FunnelSurface.h"
#include "Scene/Scene.h"
#include "TornadoSimulation.h"

#include "Terrain/PlanePatch.h"
#include "Terrain/Sea.h"
#include "Terrain/Terrain.h"
#include "Terrain/TerrainSeries.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkPointSet.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkDataSet.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkIdTypeArray.h>
#include <vtkInformation.h>
#include <vtkInformationDoubleVectorKey.h>
#include <vtkInformationInformationVectorKey.h>
#include <vtkInformationVector.h>
#include <vtkIntArray.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataReader.h>

#include <array>
#include <filesystem>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <type_traits>

#include <initializer_list>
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

vtkSmartPointer<vtkDoubleArray> newArray(const char *name, int components, vtkIdType n) {
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName(name);
  array->SetNumberOfComponents(components);
  array->SetNumberOfTuples(n);
  return array;
}

/// n double-precision points, to be filled through their raw pointer.
vtkSmartPointer<vtkPoints> newPoints(vtkIdType n) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(n);
  return points;
}

/// The first n ids of `id` as a vtkIdTypeArray named `name`.
vtkSmartPointer<vtkIdTypeArray> idArray(const char *name, const std::vector<std::int64_t> &id,
                                        vtkIdType n) {
  auto ids = vtkSmartPointer<vtkIdTypeArray>::New();
  ids->SetName(name);
  ids->SetNumberOfTuples(n);
  for (vtkIdType i = 0; i < n; ++i)
    ids->SetValue(i, vtkIdType(id[std::size_t(i)]));
  return ids;
}

vtkSmartPointer<vtkPoints> pointsFrom(const std::vector<tf::Vec3> &v) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(vtkIdType(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i)
    points->SetPoint(vtkIdType(i), v[i].x, v[i].y, v[i].z);
  return points;
}

vtkSmartPointer<vtkCellArray> vertexCells(vtkIdType n) {
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  verts->AllocateExact(n, n);
  for (vtkIdType i = 0; i < n; ++i)
    verts->InsertNextCell(1, &i);
  return verts;
}

// The flow at n points xyz (interleaved): velocity (3 per point) and, where not null, speed,
// stream function, RadialDistance r and ArcLength z. Host threads.
void sampleFlow(const tf::FlowField &flow, const double *xyz, vtkIdType n, double *v, double *s,
                double *p, double *r, double *z) {
#pragma omp parallel for schedule(static) if (n > 4096)
  for (vtkIdType i = 0; i < n; ++i) {
    const double *x = xyz + 3 * i;
    const tf::FlowSample sample = tf::flowVelocity(flow, x[0], x[1], x[2]);
    double *vi = v + 3 * i;
    vi[0] = sample.velocity[0];
    vi[1] = sample.velocity[1];
    vi[2] = sample.velocity[2];
    if (s)
      s[i] = std::sqrt(vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2]);
    if (p)
      p[i] = sample.psi;
    if (r)
      r[i] = sample.r;
    if (z)
      z[i] = sample.z;
  }
}

// Velocity, and Speed or StreamFunction when asked, of the flow at `pts` as point arrays.
void addFlowArrays(const tf::FlowField &flow, const std::vector<tf::Vec3> &pts,
                   vtkPointData *pd, bool speed, bool streamFunction) {
  const vtkIdType n = vtkIdType(pts.size());
  auto velocity = newArray("Velocity", 3, n);
  auto speedArray = newArray("Speed", 1, n);
  auto psi = newArray("StreamFunction", 1, n);
  sampleFlow(flow, &pts.data()->x, n, velocity->GetPointer(0),
             speed ? speedArray->GetPointer(0) : nullptr,
             streamFunction ? psi->GetPointer(0) : nullptr, nullptr, nullptr);
  pd->AddArray(velocity);
  pd->SetActiveVectors("Velocity");
  if (speed)
    pd->AddArray(speedArray);
  if (streamFunction)
    pd->AddArray(psi);
}

} // namespace

namespace {

// The per-component ranges of n tuples of c components at v, and (norms) the L2 norm's range;
// false when a value is not finite (then nothing is cached: VTK's own rules apply).
template <class T>
bool finiteRanges(const T *v, vtkIdType n, int c, std::vector<double> &range, bool norms,
                  double norm[2]) {
  range.assign(2 * std::size_t(c), 0.0);
  if (c == 1) { // the common case, in local variables (it vectorizes)
    T lo = v[0], hi = v[0];
    bool finite = true;
    for (vtkIdType i = 0; i < n; ++i) {
      const T x = v[i];
      lo = x < lo ? x : lo;
      hi = x > hi ? x : hi;
      if constexpr (std::is_floating_point_v<T>)
        finite &= (x - x == T(0)); // false for an infinity or a NaN
    }
    range[0] = double(lo);
    range[1] = double(hi);
    norm[0] = norm[1] = 0.0;
    return finite;
  }
  std::vector<T> lo(v, v + c), hi(v, v + c);
  double lowSq = std::numeric_limits<double>::infinity(), highSq = 0.0;
  for (vtkIdType i = 0; i < n; ++i) {
    const T *t = v + i * c;
    double sq = 0.0;
    for (int k = 0; k < c; ++k) {
      const T x = t[k];
      if constexpr (std::is_floating_point_v<T>) {
        if (!std::isfinite(x))
          return false;
      }
      lo[std::size_t(k)] = x < lo[std::size_t(k)] ? x : lo[std::size_t(k)];
      hi[std::size_t(k)] = x > hi[std::size_t(k)] ? x : hi[std::size_t(k)];
      if (norms)
        sq += double(x) * double(x);
    }
    if (norms) {
      lowSq = sq < lowSq ? sq : lowSq;
      highSq = sq > highSq ? sq : highSq;
    }
  }
  for (int k = 0; k < c; ++k) {
    range[2 * std::size_t(k)] = double(lo[std::size_t(k)]);
    range[2 * std::size_t(k) + 1] = double(hi[std::size_t(k)]);
  }
  norm[0] = std::sqrt(lowSq);
  norm[1] = std::sqrt(highSq);
  return true;
}

// Stores `range` (2 per component) as the array's cached range and finite range, and `norm`
// (may be null) as its L2 norm's: the values must all be finite.
void cacheFiniteRanges(vtkDataArray *array, const double *range, const double *norm);

void cacheRanges(vtkDataArray *array) {
  if (!array || array->GetNumberOfTuples() < 1 || !array->HasStandardMemoryLayout())
    return;
  vtkInformation *info = array->GetInformation();
  if (info->Has(vtkDataArray::PER_COMPONENT()) || info->Has(vtkDataArray::PER_FINITE_COMPONENT()))
    return; // cached already (by VTK or by us; Modified() would have removed it)
  const vtkIdType n = array->GetNumberOfTuples();
  const int c = array->GetNumberOfComponents();
  std::vector<double> range;
  double norm[2] = {0.0, 0.0};
  const bool norms = c > 1 && array->GetDataType() == VTK_DOUBLE;
  bool ok = false;
  void *data = array->GetVoidPointer(0);
  switch (array->GetDataType()) {
  case VTK_DOUBLE:
    ok = finiteRanges(static_cast<const double *>(data), n, c, range, norms, norm);
    break;
  case VTK_FLOAT:
    ok = finiteRanges(static_cast<const float *>(data), n, c, range, false, norm);
    break;
  case VTK_ID_TYPE:
    ok = finiteRanges(static_cast<const vtkIdType *>(data), n, c, range, false, norm);
    break;
  case VTK_INT:
    ok = finiteRanges(static_cast<const int *>(data), n, c, range, false, norm);
    break;
  case VTK_UNSIGNED_CHAR:
    ok = finiteRanges(static_cast<const unsigned char *>(data), n, c, range, false, norm);
    break;
  default:
    break; // left to VTK
  }
  if (ok)
    cacheFiniteRanges(array, range.data(), norms ? norm : nullptr);
}

void cacheFiniteRanges(vtkDataArray *array, const double *range, const double *norm) {
  vtkInformation *info = array->GetInformation();
  const int c = array->GetNumberOfComponents();
  // All values finite: the range and the finite range are the same.
  for (vtkInformationInformationVectorKey *key :
       {vtkDataArray::PER_COMPONENT(), vtkDataArray::PER_FINITE_COMPONENT()}) {
    vtkNew<vtkInformationVector> components;
    for (int k = 0; k < c; ++k) {
      vtkNew<vtkInformation> component;
      component->Set(vtkDataArray::COMPONENT_RANGE(), range + 2 * k, 2);
      components->Append(component);
    }
    info->Set(key, components);
  }
  if (norm) {
    info->Set(vtkDataArray::L2_NORM_RANGE(), norm, 2);
    info->Set(vtkDataArray::L2_NORM_FINITE_RANGE(), norm, 2);
  }
}

void cacheAttributeRanges(vtkFieldData *attributes) {
  if (!attributes)
    return;
  for (int i = 0; i < attributes->GetNumberOfArrays(); ++i)
    cacheRanges(vtkDataArray::SafeDownCast(attributes->GetAbstractArray(i)));
}

} // namespace

void CacheArrayRanges(vtkDataObject *data) {
  if (auto *points = vtkPointSet::SafeDownCast(data))
    if (points->GetPoints())
      cacheRanges(points->GetPoints()->GetData());
  if (auto *set = vtkDataSet::SafeDownCast(data)) {
    cacheAttributeRanges(set->GetPointData());
    cacheAttributeRanges(set->GetCellData());
  } else if (auto *table = vtkTable::SafeDownCast(data)) {
    cacheAttributeRanges(table->GetRowData());
  }
}

void SetSceneField(vtkDataObject *output, const tf::Scene &scene) {
  vtkNew<vtkStringArray> sceneJson;
  sceneJson->SetName("Scene");
  sceneJson->InsertNextValue(tf::sceneToJson(scene));
  output->GetFieldData()->AddArray(sceneJson);
}

void CoreToPolyData(tf::TornadoSimulation &simulation, vtkPolyData *output) {
  output->Initialize();
  const tf::Filament &core = simulation.core();
  const std::vector<tf::Filament> &suction = simulation.suctionVortices();
  // The core, then the suction vortices (theory.md §2.8), one polyline each: the points and
  // the point arrays in that order, the cell array VortexId (0 the core, k the k-th suction
  // vortex).
  std::vector<tf::Vec3> q = core.points;
  std::vector<tf::Vec3> velocity = simulation.coreVelocity();
  tf::FilamentGeometry g = simulation.coreGeometry();
  for (std::size_t k = 0; k < suction.size(); ++k) {
    const std::vector<tf::Vec3> &p = suction[k].points;
    q.insert(q.end(), p.begin(), p.end());
    const std::vector<tf::Vec3> v = simulation.suctionVelocity(k);
    velocity.insert(velocity.end(), v.begin(), v.end());
    const tf::FilamentGeometry gk = simulation.suctionGeometry(k);
    g.curvature.insert(g.curvature.end(), gk.curvature.begin(), gk.curvature.end());
    g.tangent.insert(g.tangent.end(), gk.tangent.begin(), gk.tangent.end());
    g.normal.insert(g.normal.end(), gk.normal.begin(), gk.normal.end());
    g.binormal.insert(g.binormal.end(), gk.binormal.begin(), gk.binormal.end());
    g.arcLength.insert(g.arcLength.end(), gk.arcLength.begin(), gk.arcLength.end());
  }

  output->SetPoints(pointsFrom(q));

  vtkNew<vtkCellArray> lines;
  const vtkIdType n = vtkIdType(core.points.size());
  lines->InsertNextCell(core.closed ? n + 1 : n);
  for (vtkIdType i = 0; i < n; ++i)
    lines->InsertCellPoint(i);
  if (core.closed)
    lines->InsertCellPoint(0);
  vtkIdType first = n;
  for (const tf::Filament &f : suction) {
    const vtkIdType m = vtkIdType(f.points.size());
    lines->InsertNextCell(m);
    for (vtkIdType i = 0; i < m; ++i)
      lines->InsertCellPoint(first + i);
    first += m;
  }
  output->SetLines(lines);
  vtkNew<vtkIntArray> vortexId;
  vortexId->SetName("VortexId");
  vortexId->SetNumberOfTuples(vtkIdType(suction.size()) + 1);
  for (vtkIdType c = 0; c <= vtkIdType(suction.size()); ++c)
    vortexId->SetValue(c, int(c));
  output->GetCellData()->AddArray(vortexId);

  vtkPointData *pd = output->GetPointData();
  pd->AddArray(vectorArray("Velocity", velocity));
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
  SetSceneField(output, simulation.scene());
  // The core's points again, as field data: what a piece other than the first keeps of the
  // Core (Documentation/parallel.md), so that TornadoVelocity works on every piece.
  fd->AddArray(vectorArray("CorePoints", core.points));
  if (!suction.empty()) {
    // The same for the suction vortices: their points one after the other, and where each
    // starts (suction.size() + 1 offsets).
    fd->AddArray(vectorArray("SuctionVortexPoints",
                             std::vector<tf::Vec3>(q.begin() + n, q.end())));
    vtkNew<vtkIntArray> start;
    start->SetName("SuctionVortexStart");
    int offset = 0;
    start->InsertNextValue(offset);
    for (const tf::Filament &f : suction)
      start->InsertNextValue(offset += int(f.points.size()));
    fd->AddArray(start);
  }
}

void KeepParticlesOfPiece(vtkPolyData *particles, int piece, int pieces) {
  auto *ids = vtkIdTypeArray::SafeDownCast(particles->GetPointData()->GetArray("ParticleId"));
  if (!ids || pieces <= 1)
    return;
  const vtkIdType n = particles->GetNumberOfPoints();
  vtkNew<vtkPolyData> kept;
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkPointData *from = particles->GetPointData();
  vtkPointData *to = kept->GetPointData();
  to->CopyAllocate(from, n);
  vtkIdType k = 0;
  for (vtkIdType i = 0; i < n; ++i) {
    if (ids->GetValue(i) % pieces != piece)
      continue;
    points->InsertNextPoint(particles->GetPoint(i));
    to->CopyData(from, i, k++);
  }
  kept->SetPoints(points);
  kept->SetVerts(vertexCells(k));
  kept->GetFieldData()->ShallowCopy(particles->GetFieldData());
  particles->ShallowCopy(kept);
}

namespace {
/// n points, one vertex cell each, and their point arrays in this order, with Velocity the
/// active vectors and Speed the active scalars (the Particles and Debris outputs).
void setPointCloud(vtkPolyData *output, vtkPoints *points, vtkIdType n,
                   std::initializer_list<vtkDataArray *> arrays) {
  output->SetPoints(points);
  output->SetVerts(vertexCells(n));
  vtkPointData *pd = output->GetPointData();
  for (vtkDataArray *a : arrays)
    pd->AddArray(a);
  pd->SetActiveVectors("Velocity");
  pd->SetActiveScalars("Speed");
}
} // namespace

void ParticlesToPolyData(tf::TornadoSimulation &simulation, vtkPolyData *output) {
  output->Initialize();
  addFieldValue(output->GetFieldData(), "Time", simulation.time());
  const tf::ParticleSystem *particles = simulation.particles();
  if (!particles)
    return;
  const vtkIdType n = vtkIdType(particles->count());
  auto points = newPoints(n);
  auto velocity = newArray("Velocity", 3, n);
  auto speed = newArray("Speed", 1, n);
  auto psi = newArray("StreamFunction", 1, n);
  auto age = newArray("Age", 1, n);
  auto r = newArray("RadialDistance", 1, n);
  auto z = newArray("ArcLength", 1, n);
  vtkNew<vtkUnsignedCharArray> kind; // ParticleKind: 0 dust, 1 condensation, 2 flame, 3 smoke
  kind->SetName("Kind");
  kind->SetNumberOfTuples(n);
  std::vector<std::int64_t> id(std::size_t(n) + 1);
  tf::ParticleOutput out;
  out.points = static_cast<double *>(points->GetData()->GetVoidPointer(0));
  out.velocity = velocity->GetPointer(0);
  out.speed = speed->GetPointer(0);
  out.streamFunction = psi->GetPointer(0);
  out.id = id.data();
  out.age = age->GetPointer(0);
  out.r = r->GetPointer(0);
  out.z = z->GetPointer(0);
  out.kind = kind->GetPointer(0);
  // A fire's scalars (theory.md §4.7), only in a run with one.
  vtkSmartPointer<vtkDoubleArray> temperature, flame;
  if (particles->hasFire()) {
    temperature = newArray("Temperature", 1, n);
    flame = newArray("Flame", 1, n);
    out.temperature = temperature->GetPointer(0);
    out.flame = flame->GetPointer(0);
  }
  if (n > 0)
    particles->output(simulation.flow(), out);
  auto ids = idArray("ParticleId", id, n);
  setPointCloud(output, points, n, {velocity, speed, psi, ids, age, r, z, kind});
  if (temperature) {
    output->GetPointData()->AddArray(temperature);
    output->GetPointData()->AddArray(flame);
  }
}

void DensityToImageData(tf::TornadoSimulation &simulation, int resolution,
                        tf::DensitySplatter &splatter, vtkImageData *output,
                        const std::function<void(std::int64_t *, int)> &sum) {
  output->Initialize();
  addFieldValue(output->GetFieldData(), "Time", simulation.time());
  const tf::ParticleSystem *particles = simulation.particles();
  if (!particles || resolution <= 0)
    return;
  const vtkIdType points = vtkIdType(resolution) * resolution * resolution;
  vtkNew<vtkFloatArray> condensation, dust;
  condensation->SetName("CondensationDensity");
  dust->SetName("DustDensity");
  condensation->SetNumberOfTuples(points);
  dust->SetNumberOfTuples(points);
  float *const out[tf::kDensityKinds] = {dust->GetPointer(0), condensation->GetPointer(0)};
  // A partitioned run's pieces splat their own particles and `sum` adds the integer grids up
  // (the caller makes sure every piece calls it together: Documentation/parallel.md).
  tf::DensityGrid grid;
  splatter.splat(*particles, simulation.densityBox(), resolution,
                 tf::particleThreadCount(particles->execution()), sum, out, grid);
  output->SetDimensions(grid.dims);
  output->SetOrigin(grid.origin);
  output->SetSpacing(grid.spacing);
  // Their ranges from the splat (its least and largest count): no pass over the grid again.
  for (int k = 0; k < tf::kDensityKinds; ++k) {
    const double range[2] = {double(grid.minimum[k]), double(grid.maximum[k])};
    cacheFiniteRanges(k == 0 ? static_cast<vtkDataArray *>(dust) : condensation, range, nullptr);
  }
  output->GetPointData()->AddArray(condensation);
  output->GetPointData()->AddArray(dust);
  output->GetPointData()->SetActiveScalars("CondensationDensity");
  addFieldValue(output->GetFieldData(), "CondensationCount", double(grid.splatted[1]));
  addFieldValue(output->GetFieldData(), "DustCount", double(grid.splatted[0]));
}

void DebrisToPolyData(tf::TornadoSimulation &simulation, vtkPolyData *output) {
  output->Initialize();
  addFieldValue(output->GetFieldData(), "Time", simulation.time());
  const tf::DebrisSystem *debris = simulation.debris();
  if (!debris)
    return;
  const vtkIdType n = vtkIdType(debris->count());
  auto points = newPoints(n);
  auto velocity = newArray("Velocity", 3, n);
  auto speed = newArray("Speed", 1, n);
  auto mass = newArray("Mass", 1, n);
  auto size = newArray("Size", 1, n);
  auto age = newArray("Age", 1, n);
  std::vector<std::int64_t> id(std::size_t(n) + 1);
  tf::DebrisOutput out;
  out.points = static_cast<double *>(points->GetData()->GetVoidPointer(0));
  out.velocity = velocity->GetPointer(0);
  out.speed = speed->GetPointer(0);
  out.mass = mass->GetPointer(0);
  out.size = size->GetPointer(0);
  out.id = id.data();
  out.age = age->GetPointer(0);
  debris->output(out);
  auto ids = idArray("DebrisId", id, n);
  setPointCloud(output, points, n, {velocity, speed, mass, size, ids, age});
}

void SolidsToPolyData(tf::TornadoSimulation &simulation, vtkPolyData *output) {
  output->Initialize();
  addFieldValue(output->GetFieldData(), "Time", simulation.time());
  const tf::SolidsSystem *solids = simulation.solids();
  if (!solids)
    return;
  tf::SolidsOutput out;
  solids->output(out);
  output->SetPoints(pointsFrom(out.points));
  vtkNew<vtkCellArray> polys;
  polys->AllocateExact(vtkIdType(out.triangles.size()), 3 * vtkIdType(out.triangles.size()));
  for (const auto &t : out.triangles) {
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    polys->InsertNextCell(3, ids);
  }
  output->SetPolys(polys);
  auto idArray = [](const std::vector<std::int64_t> &v) {
    auto a = vtkSmartPointer<vtkIdTypeArray>::New();
    a->SetName("PieceId");
    a->SetNumberOfTuples(vtkIdType(v.size()));
    for (std::size_t i = 0; i < v.size(); ++i)
      a->SetValue(vtkIdType(i), vtkIdType(v[i]));
    return a;
  };
  auto brokenArray = [](const std::vector<std::uint8_t> &v) {
    auto a = vtkSmartPointer<vtkUnsignedCharArray>::New();
    a->SetName("Broken");
    a->SetNumberOfTuples(vtkIdType(v.size()));
    for (std::size_t i = 0; i < v.size(); ++i)
      a->SetValue(vtkIdType(i), v[i]);
    return a;
  };
  vtkPointData *pd = output->GetPointData();
  pd->AddArray(idArray(out.pointPieceId));
  pd->AddArray(vectorArray("Velocity", out.pointVelocity));
  pd->SetActiveVectors("Velocity");
  pd->AddArray(brokenArray(out.pointBroken));
  vtkCellData *cd = output->GetCellData();
  cd->AddArray(idArray(out.cellPieceId));
  cd->AddArray(brokenArray(out.cellBroken));
  cd->SetActiveScalars("Broken");
}

std::vector<tf::SolidPiece> PiecesFromPolyData(vtkPolyData *input) {
  if (!input || input->GetNumberOfPolys() == 0)
    throw tf::Error("solids: the input has no polygons (pieces must be closed triangle surfaces)");
  std::vector<tf::Vec3> points(std::size_t(input->GetNumberOfPoints()));
  for (vtkIdType i = 0; i < input->GetNumberOfPoints(); ++i)
    input->GetPoint(i, &points[std::size_t(i)].x);
  // The polygons as triangle fans, with their cell's piece id (if any).
  vtkDataArray *pieceIds = input->GetCellData()->GetArray("PieceId");
  const vtkIdType firstPoly = input->GetNumberOfVerts() + input->GetNumberOfLines();
  std::vector<std::array<std::int64_t, 3>> triangles;
  std::vector<std::int64_t> triangleIds;
  vtkCellArray *polys = input->GetPolys();
  vtkIdType npts = 0;
  const vtkIdType *pts = nullptr;
  vtkIdType cell = 0;
  for (polys->InitTraversal(); polys->GetNextCell(npts, pts); ++cell) {
    std::int64_t id = -1;
    if (pieceIds) {
      const double v = pieceIds->GetComponent(firstPoly + cell, 0);
      if (!(v >= 0.0) || v != std::floor(v))
        throw tf::Error("solids: cell array PieceId must hold non-negative integers, got " +
                        tf::formatNumber(v) + " at polygon " + std::to_string(cell));
      id = static_cast<std::int64_t>(v);
    }
    for (vtkIdType k = 1; k + 1 < npts; ++k) {
      triangles.push_back({std::int64_t(pts[0]), std::int64_t(pts[k]), std::int64_t(pts[k + 1])});
      triangleIds.push_back(id);
    }
  }
  return tf::splitSolidPieces(points, triangles, pieceIds ? &triangleIds : nullptr);
}

std::vector<tf::SolidPiece> ReadSolidPieces(const std::string &path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw tf::Error("solids.file: \"" + path + "\" cannot be read (not a file)", "solids.file",
                    "\"" + path + "\"");
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  if (reader->GetErrorCode() != 0 || !reader->GetOutput())
    throw tf::Error("solids.file: \"" + path + "\" cannot be read as a VTK PolyData (.vtp) file",
                    "solids.file", "\"" + path + "\"");
  try {
    return PiecesFromPolyData(reader->GetOutput());
  } catch (const tf::Error &e) {
    throw tf::Error("solids.file \"" + path + "\": " + e.what(), "solids.file", "\"" + path + "\"");
  }
}

void FunnelToPolyData(tf::TornadoSimulation &simulation, vtkPolyData *output) {
  output->Initialize();
  addFieldValue(output->GetFieldData(), "Time", simulation.time());
  if (!simulation.hasFunnel())
    return;
  const tf::FlowField &flow = simulation.flow();
  const tf::SweptSurface s = tf::sweepFunnel(flow, simulation.coreGeometry());
  output->SetPoints(pointsFrom(s.points));
  vtkNew<vtkCellArray> quads;
  quads->AllocateExact(vtkIdType(s.rings - 1) * s.ringPoints, 4 * vtkIdType(s.rings - 1) * s.ringPoints);
  for (int k = 0; k + 1 < s.rings; ++k) {
    for (int a = 0; a < s.ringPoints; ++a) {
      const vtkIdType b = (a + 1) % s.ringPoints;
      const vtkIdType quad[4] = {vtkIdType(k) * s.ringPoints + a, vtkIdType(k) * s.ringPoints + b,
                                 vtkIdType(k + 1) * s.ringPoints + b,
                                 vtkIdType(k + 1) * s.ringPoints + a};
      quads->InsertNextCell(4, quad);
    }
  }
  output->SetPolys(quads);
  vtkPointData *pd = output->GetPointData();
  addFlowArrays(flow, s.points, pd, false, true);
  pd->AddArray(scalarArray("ArcLength", s.height));
  pd->SetActiveScalars("ArcLength");
}

void GlyphsToPolyData(tf::TornadoSimulation &simulation, vtkPolyData *output) {
  output->Initialize();
  addFieldValue(output->GetFieldData(), "Time", simulation.time());
  if (!simulation.hasFunnel())
    return;
  const tf::FlowField &flow = simulation.flow();
  const std::vector<tf::Vec3> pts = tf::glyphLattice(flow, simulation.coreGeometry());
  output->SetPoints(pointsFrom(pts));
  output->SetVerts(vertexCells(vtkIdType(pts.size())));
  addFlowArrays(flow, pts, output->GetPointData(), true, false);
  output->GetPointData()->SetActiveScalars("Speed");
}

void ProfileToTable(tf::TornadoSimulation &simulation, vtkTable *output, int samples) {
  output->Initialize();
  const tf::ProfileKeyframes &profile = simulation.profile();
  const double z0 = profile.zMin(), z1 = profile.zMax();
  auto column = [&](const std::string &name, const std::vector<tf::Vec2> &zr, int component) {
    auto array = newArray(name.c_str(), 1, vtkIdType(zr.size()));
    for (std::size_t i = 0; i < zr.size(); ++i)
      array->SetValue(vtkIdType(i), zr[i][component]);
    output->AddColumn(array);
  };
  const std::vector<tf::Vec2> current = profile.sampled(simulation.time(), z0, z1, samples);
  column("ArcLength", current, 0);
  for (std::size_t i = 0; i < profile.size(); ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "Radius keyframe %zu (t = %g s)", i, profile.times()[i]);
    column(name, profile.sampled(profile.times()[i], z0, z1, samples), 1);
  }
  column("Radius", current, 1);
}

vtkIdType AddFlowArrays(const tf::FlowField &flow, vtkDataSet *dataset) {
  const vtkIdType n = dataset->GetNumberOfPoints();
  auto velocity = newArray("Velocity", 3, n);
  auto speed = newArray("Speed", 1, n);
  auto psi = newArray("StreamFunction", 1, n);
  auto r = newArray("RadialDistance", 1, n);
  auto z = newArray("ArcLength", 1, n);
  // Fetch the coordinates first: GetPoint is not thread-safe for every dataset type. A point
  // with a NaN or infinite coordinate is sampled at the origin (the engine is never given a
  // non-finite position) and its values are then set to NaN.
  std::vector<double> xyz(3 * std::size_t(n));
  std::vector<vtkIdType> nonFinite;
  for (vtkIdType i = 0; i < n; ++i) {
    double *x = &xyz[3 * std::size_t(i)];
    dataset->GetPoint(i, x);
    if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2])) {
      nonFinite.push_back(i);
      x[0] = x[1] = x[2] = 0.0;
    }
  }
  sampleFlow(flow, xyz.data(), n, velocity->GetPointer(0), speed->GetPointer(0),
             psi->GetPointer(0), r->GetPointer(0), z->GetPointer(0));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (vtkIdType i : nonFinite) {
    const double v[3] = {nan, nan, nan};
    velocity->SetTypedTuple(i, v);
    for (vtkDoubleArray *array : {speed.Get(), psi.Get(), r.Get(), z.Get()})
      array->SetValue(i, nan);
  }
  vtkPointData *pd = dataset->GetPointData();
  for (vtkDoubleArray *array : {velocity.Get(), speed.Get(), psi.Get(), r.Get(), z.Get()}) {
    pd->RemoveArray(array->GetName());
    pd->AddArray(array);
  }
  pd->SetActiveVectors("Velocity");
  pd->SetActiveScalars("Speed");
  return vtkIdType(nonFinite.size());
}

void TerrainToPolyData(const tf::TornadoSimulation &simulation, vtkPolyData *output) {
  output->Initialize();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> cells;
  auto elevation = newArray("Elevation", 1, 0);
  auto normals = newArray("Normals", 3, 0);
  if (const tf::TerrainMeshView *mesh = simulation.terrainMesh()) {
    // A series: the surface at the simulation's time (TornadoSimulation::movingTerrain).
    const tf::TerrainMeshView &m = *mesh;
    points->SetNumberOfPoints(m.nVertices);
    elevation->SetNumberOfTuples(m.nVertices);
    normals->SetNumberOfTuples(m.nVertices);
    for (int v = 0; v < m.nVertices; ++v) {
      points->SetPoint(v, m.vertices + 3 * v);
      elevation->SetValue(v, m.vertices[3 * v + 2]);
      normals->SetTypedTuple(v, m.normals + 3 * v);
    }
    for (int t = 0; t < m.nTriangles; ++t) {
      const vtkIdType ids[3] = {m.triangles[3 * t], m.triangles[3 * t + 1],
                                m.triangles[3 * t + 2]};
      cells->InsertNextCell(3, ids);
    }
  } else if (const tf::SeaSurface *sea = simulation.sea()) {
    // The water at the frame's time on a square grid under the core's base, 4 × the core's
    // initial length wide. The grid's nodes lie on a fixed lattice (spacing: an eighth of the
    // shortest wavelength, 32 to 256 cells a side), so a node keeps its (x, y) from frame to
    // frame and only its height moves with the waves.
    const tf::SeaField &field = sea->field();
    const double width = 4.0 * simulation.initialLength();
    double shortest = width;
    for (int k = 0; k < field.nWaves; ++k)
      shortest = std::min(shortest, 2.0 * tf::kPi / std::hypot(field.waves[k].kx, field.waves[k].ky));
    const int nCells = std::clamp(int(std::ceil(8.0 * width / shortest)), 32, 256);
    const double h = width / nCells;
    const tf::Vec3 &base = simulation.core().points.front();
    const double x0 = std::floor((base.x - 0.5 * width) / h) * h;
    const double y0 = std::floor((base.y - 0.5 * width) / h) * h;
    const int nodes = nCells + 1;
    points->SetNumberOfPoints(vtkIdType(nodes) * nodes);
    elevation->SetNumberOfTuples(vtkIdType(nodes) * nodes);
    normals->SetNumberOfTuples(vtkIdType(nodes) * nodes);
    for (int j = 0; j < nodes; ++j)
      for (int i = 0; i < nodes; ++i) {
        const vtkIdType v = vtkIdType(j) * nodes + i;
        const double x = x0 + i * h, y = y0 + j * h;
        double z = 0.0;
        tf::Vec3 n;
        sea->heightAt(x, y, z, n);
        points->SetPoint(v, x, y, z);
        elevation->SetValue(v, z);
        normals->SetTypedTuple(v, &n.x);
      }
    for (int j = 0; j < nCells; ++j)
      for (int i = 0; i < nCells; ++i) {
        const vtkIdType a0 = vtkIdType(j) * nodes + i, a1 = a0 + 1, a2 = a0 + nodes + 1,
                        a3 = a0 + nodes;
        const vtkIdType t0[3] = {a0, a1, a2}, t1[3] = {a0, a2, a3};
        cells->InsertNextCell(3, t0);
        cells->InsertNextCell(3, t1);
      }
  } else {
    // A square of the plane, centred under the core's base, 4 × the core's initial length wide.
    const tf::PlanePatch patch = tf::planePatch(simulation.dynamics().params().ground,
                                                simulation.core().points.front(),
                                                2.0 * simulation.initialLength());
    points->SetNumberOfPoints(4);
    elevation->SetNumberOfTuples(4);
    normals->SetNumberOfTuples(4);
    for (int k = 0; k < 4; ++k) {
      const tf::Vec3 &p = patch.corners[std::size_t(k)];
      points->SetPoint(k, p.x, p.y, p.z);
      elevation->SetValue(k, p.z);
      normals->SetTypedTuple(k, &patch.normal.x);
    }
    for (const auto &t : patch.triangles) {
      const vtkIdType ids[3] = {t[0], t[1], t[2]};
      cells->InsertNextCell(3, ids);
    }
  }
  output->SetPoints(points);
  output->SetPolys(cells);
  output->GetPointData()->AddArray(elevation);
  output->GetPointData()->SetNormals(normals);
  output->GetPointData()->SetActiveScalars("Elevation");
}

tf::TerrainSamples TerrainSamplesFromDataObject(vtkDataObject *data, const std::string &arrayName,
                                               const std::string &what) {
  if (!data)
    throw tf::Error(what + ": no data");
  if (auto *image = vtkImageData::SafeDownCast(data)) {
    int dims[3];
    image->GetDimensions(dims);
    if (dims[2] > 1)
      throw tf::Error(what + ": a 3D image (" + std::to_string(dims[0]) + " x " +
                      std::to_string(dims[1]) + " x " + std::to_string(dims[2]) +
                      "); a height field is a 2D image in xy (nx x ny x 1)");
    double origin[3], spacing[3];
    image->GetOrigin(origin);
    image->GetSpacing(spacing);
    vtkDataArray *array = image->GetPointData()->GetArray(arrayName.c_str());
    int nx = dims[0], ny = dims[1];
    double o[2] = {origin[0], origin[1]};
    if (!array) {
      array = image->GetCellData()->GetArray(arrayName.c_str());
      if (array) { // cell data: samples at the cell centres
        nx = std::max(dims[0] - 1, 1);
        ny = std::max(dims[1] - 1, 1);
        o[0] += 0.5 * spacing[0];
        o[1] += 0.5 * spacing[1];
      }
    }
    if (!array) {
      std::string names;
      for (vtkFieldData *fd : {static_cast<vtkFieldData *>(image->GetPointData()),
                               static_cast<vtkFieldData *>(image->GetCellData())})
        for (int k = 0; k < fd->GetNumberOfArrays(); ++k)
          if (const char *name = fd->GetArrayName(k))
            names += std::string(names.empty() ? "" : ", ") + "\"" + name + "\"";
      throw tf::Error(what + ": the image has no elevation array \"" + arrayName +
                          "\" (terrain.array, the Elevation Array property); its arrays: " +
                          (names.empty() ? std::string("none") : names),
                      "terrain.array", "\"" + arrayName + "\"");
    }
    if (array->GetNumberOfComponents() != 1)
      throw tf::Error(what + ": the elevation array \"" + arrayName + "\" has " +
                      std::to_string(array->GetNumberOfComponents()) +
                      " components; it must have 1");
    std::vector<double> heights(std::size_t(array->GetNumberOfTuples()));
    for (vtkIdType i = 0; i < array->GetNumberOfTuples(); ++i)
      heights[std::size_t(i)] = array->GetComponent(i, 0);
    const double step[2] = {spacing[0], spacing[1]};
    return tf::TerrainSamples::fromGrid(o, step, nx, ny, heights, what);
  }
  if (auto *set = vtkPointSet::SafeDownCast(data)) {
    const vtkIdType n = set->GetNumberOfPoints();
    if (n == 0)
      throw tf::Error(what + ": no points; a terrain needs at least 3 points (x, y, z)");
    std::vector<tf::Vec3> pts(static_cast<std::size_t>(n));
    for (vtkIdType i = 0; i < n; ++i)
      set->GetPoint(i, &pts[std::size_t(i)].x);
    return tf::TerrainSamples::fromPoints(std::move(pts), what);
  }
  throw tf::Error(what + ": a " + std::string(data->GetClassName()) +
                  " is not a terrain; give a 2D vtkImageData with an elevation array or a "
                  "point set (vtkPolyData) of (x, y, z) samples");
}

std::shared_ptr<const tf::TerrainSurface> TerrainFromDataObject(vtkDataObject *data,
                                                                const std::string &arrayName,
                                                                const tf::TerrainOptions &options,
                                                                const std::string &what) {
  return std::make_shared<const tf::TerrainSurface>(
    TerrainSamplesFromDataObject(data, arrayName, what), options);
}

namespace {

/// A terrain series (Terrain/TerrainSeries.h): every entry of the .series read as a .vti.
std::shared_ptr<const tf::TerrainSurface> ReadTerrainSeries(const tf::Scene &scene,
                                                            const tf::TerrainOptions &options,
                                                            const std::string &what) {
  const std::vector<tf::FileSeriesEntry> entries =
    tf::readFileSeries(scene.terrain.file, what);
  std::vector<tf::TerrainFrame> frames;
  frames.reserve(entries.size());
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const tf::FileSeriesEntry &e = entries[k];
    const std::string entry = what + ", entry " + std::to_string(k) + " \"" + e.name + "\"";
    const auto dot = e.name.find_last_of('.');
    std::string ext = dot == std::string::npos ? "" : e.name.substr(dot);
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    if (ext != ".vti")
      throw tf::Error(entry + ": a terrain series lists .vti height fields (2D images); \"" +
                      ext + "\" is not one");
    if (!std::ifstream(e.path))
      throw tf::Error(entry + ": cannot open \"" + e.path + "\"");
    vtkNew<vtkXMLImageDataReader> reader;
    if (!reader->CanReadFile(e.path.c_str()))
      throw tf::Error(entry + ": not a VTK XML image file");
    reader->SetFileName(e.path.c_str());
    reader->Update();
    tf::TerrainFrame f;
    f.time = e.time;
    f.name = e.name;
    f.samples = TerrainSamplesFromDataObject(reader->GetOutput(), scene.terrain.array, entry);
    if (f.samples.nx == 0)
      throw tf::Error(entry + ": not a height field image");
    frames.push_back(std::move(f));
  }
  return std::make_shared<const tf::TerrainSurface>(frames, options, what);
}

std::shared_ptr<const tf::TerrainSurface> ReadTerrainFile(const tf::Scene &scene) {
  if (scene.terrain.type != tf::TerrainType::Heightfield)
    return nullptr;
  const std::string &file = scene.terrain.file;
  const std::string what = "terrain.file \"" + file + "\"";
  if (tf::isFileSeries(file)) {
    tf::TerrainOptions options;
    options.simplifyError = scene.terrain.simplifyError;
    return ReadTerrainSeries(scene, options, what);
  }
  const auto dot = file.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : file.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".csv")
    return tf::TornadoSimulation::loadTerrain(scene);
  if (ext != ".vti" && ext != ".vtp")
    throw tf::Error(what + ": unknown format \"" + ext +
                    "\"; a terrain file is a .vti height field, .vtp points, a .csv of x,y,z or a "
                    ".vti.series time series of .vti height fields");
  if (!std::ifstream(file))
    throw tf::Error(what + ": cannot open the file");
  tf::TerrainOptions options;
  options.simplifyError = scene.terrain.simplifyError;
  if (ext == ".vti") {
    vtkNew<vtkXMLImageDataReader> reader;
    if (!reader->CanReadFile(file.c_str()))
      throw tf::Error(what + ": not a VTK XML image file");
    reader->SetFileName(file.c_str());
    reader->Update();
    return TerrainFromDataObject(reader->GetOutput(), scene.terrain.array, options, what);
  }
  vtkNew<vtkXMLPolyDataReader> reader;
  if (!reader->CanReadFile(file.c_str()))
    throw tf::Error(what + ": not a VTK XML polydata file");
  reader->SetFileName(file.c_str());
  reader->Update();
  return TerrainFromDataObject(reader->GetOutput(), scene.terrain.array, options, what);
}

} // namespace

std::shared_ptr<const tf::TerrainSurface> ReadTerrain(const tf::Scene &scene) {
  try {
    return ReadTerrainFile(scene);
  } catch (const tf::Error &e) {
    // Every failure to read the terrain is about terrain.file unless it names its own key
    // (terrain.array, terrain.simplify_error).
    if (!e.key().empty())
      throw;
    throw tf::Error(e.what(), "terrain.file", "\"" + scene.terrain.file + "\"");
  }
}

tf::Scene LoadScene(const std::string &path) {
  try {
    return tf::loadSceneFile(path);
  } catch (const tf::Error &) {
    throw;
  } catch (const std::exception &e) {
    throw tf::Error(std::string("scene file \"") + path + "\": " + e.what());
  }
}

} // namespace tfvtk
