// The VTK layer against the engine: the Tornado source's outputs carry what the engine
// computes (same particles, same ids), TornadoVelocity on an image grid equals the engine's
// flow at those points through both of its paths (Tornado input, scene file), time scrubbing
// (forward, back, forward) gives bit for bit the frame of a fresh source, and bad input is
// reported without output.
#include "vtkTornadoSource.h"
#include "vtkTornadoVelocity.h"
#include "vtkTwisterForgeConvert.h"

#include "Error.h"
#include "Funnel/FunnelFlow.h"
#include "Scene/Scene.h"
#include "Terrain/Terrain.h"
#include "Terrain/TerrainSeries.h"
#include "Bodies/Solids.h"
#include "TornadoSimulation.h"

#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkInformation.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkIdTypeArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkTable.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

namespace {

std::string defaultScenePath() { return std::string(TWISTERFORGE_SOURCE_DIR) + "/Data/scenes/default.json"; }

// Counts error events of an algorithm (and keeps the last message).
class ErrorCounter : public vtkCommand {
public:
  static ErrorCounter *New() { return new ErrorCounter; }
  void Execute(vtkObject *, unsigned long, void *data) override {
    ++count;
    if (data)
      last = static_cast<const char *>(data);
  }
  int count = 0;
  std::string last;
};

vtkSmartPointer<vtkImageData> grid() {
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(9, 9, 9);
  image->SetOrigin(-120.0, -120.0, 0.0);
  image->SetSpacing(40.0, 40.0, 130.0);
  return image;
}

tf::Scene shortScene() {
  tf::Scene scene = tf::loadSceneFile(defaultScenePath());
  scene.time.frames = 12;
  return scene;
}

} // namespace

TEST(TornadoSource, OutputsMatchTheEngine) {
  const tf::Scene scene = shortScene();
  tf::TornadoSimulation simulation(scene);
  const int frame = 6;
  ASSERT_TRUE(simulation.advanceTo(frame));

  vtkNew<vtkTornadoSource> source;
  source->SetSceneFile(defaultScenePath().c_str());
  source->UpdateTimeStep(frame * scene.time.frameInterval);

  vtkPolyData *core = vtkPolyData::SafeDownCast(source->GetOutputDataObject(0));
  ASSERT_EQ(core->GetNumberOfPoints(), vtkIdType(simulation.core().points.size()));
  for (vtkIdType i = 0; i < core->GetNumberOfPoints(); ++i) {
    double p[3];
    core->GetPoint(i, p);
    const tf::Vec3 &q = simulation.core().points[std::size_t(i)];
    EXPECT_EQ(p[0], q.x);
    EXPECT_EQ(p[1], q.y);
    EXPECT_EQ(p[2], q.z);
  }

  vtkPolyData *particles = vtkPolyData::SafeDownCast(source->GetOutputDataObject(1));
  ASSERT_NE(simulation.particles(), nullptr);
  ASSERT_GT(simulation.particles()->count(), 0u);
  ASSERT_EQ(particles->GetNumberOfPoints(), vtkIdType(simulation.particles()->count()));
  auto *ids = vtkIdTypeArray::SafeDownCast(particles->GetPointData()->GetArray("ParticleId"));
  ASSERT_NE(ids, nullptr);
  for (vtkIdType i = 0; i < particles->GetNumberOfPoints(); ++i) {
    EXPECT_EQ(ids->GetValue(i), vtkIdType(simulation.particles()->id()[i]));
    double p[3];
    particles->GetPoint(i, p);
    EXPECT_EQ(p[2], simulation.particles()->z()[i]);
  }
  for (const char *name : {"Velocity", "Speed", "StreamFunction", "Age", "RadialDistance", "ArcLength"})
    EXPECT_NE(particles->GetPointData()->GetArray(name), nullptr) << name;

  vtkPolyData *funnel = vtkPolyData::SafeDownCast(source->GetOutputDataObject(2));
  ASSERT_GT(funnel->GetNumberOfCells(), 0);
  // The funnel surface is the Ψ = 0 stream surface (theory.md §6): |Ψ| ≤ 1e-6 α·(1 m).
  vtkDataArray *psi = funnel->GetPointData()->GetArray("StreamFunction");
  ASSERT_NE(psi, nullptr);
  for (vtkIdType i = 0; i < psi->GetNumberOfTuples(); ++i)
    ASSERT_LT(std::abs(psi->GetTuple1(i)), 1e-6 * scene.funnel.alpha) << "point " << i;
  EXPECT_NE(funnel->GetPointData()->GetArray("ArcLength"), nullptr);

  vtkPolyData *glyphs = vtkPolyData::SafeDownCast(source->GetOutputDataObject(3));
  EXPECT_GT(glyphs->GetNumberOfPoints(), 0);
  EXPECT_NE(glyphs->GetPointData()->GetArray("Speed"), nullptr);

  vtkTable *profile = vtkTable::SafeDownCast(source->GetOutputDataObject(4));
  ASSERT_NE(profile, nullptr);
  EXPECT_EQ(profile->GetNumberOfColumns(), 1 + vtkIdType(scene.funnel.keyframes.size()) + 1);
  // The first keyframe's column interpolates its control points (z = 0 is a sample).
  EXPECT_NEAR(profile->GetValue(0, 1).ToDouble(), scene.funnel.keyframes[0].profile[0].y, 1e-9);
}

// Every range VTK reports for `array` (each component, and the L2 norm of a multi-component
// one; plain and finite) equals what VTK computes for an uncached deep copy of it.
void expectVtksOwnRanges(vtkDataArray *array, const std::string &label) {
  vtkSmartPointer<vtkDataArray> copy = vtkSmartPointer<vtkDataArray>::Take(array->NewInstance());
  copy->DeepCopy(array);
  ASSERT_FALSE(copy->GetInformation()->Has(vtkDataArray::PER_COMPONENT())) << label;
  const int c = array->GetNumberOfComponents();
  for (int k = c > 1 ? -1 : 0; k < c; ++k) {
    double got[2], want[2];
    array->GetRange(got, k);
    copy->GetRange(want, k);
    EXPECT_EQ(got[0], want[0]) << label << " component " << k;
    EXPECT_EQ(got[1], want[1]) << label << " component " << k;
    array->GetFiniteRange(got, k);
    copy->GetFiniteRange(want, k);
    EXPECT_EQ(got[0], want[0]) << label << " finite, component " << k;
    EXPECT_EQ(got[1], want[1]) << label << " finite, component " << k;
  }
}

TEST(TornadoSource, CachesItsArraysRangesAsVTKComputesThem) {
  // tfvtk::CacheArrayRanges, which the source applies to every output: the ranges ParaView's
  // data information reads (GetRange, GetFiniteRange; the L2 norm of a vector) are cached in
  // the arrays and equal to VTK's own computation, for the source's outputs (the Particles,
  // the Density) and for arrays of every type it caches.
  vtkNew<vtkTornadoSource> source;
  source->SetSceneFile(defaultScenePath().c_str());
  source->UpdateTimeStep(0.4);
  for (int port : {0, 1, 2, 8}) {
    vtkDataSet *out = vtkDataSet::SafeDownCast(source->GetOutputDataObject(port));
    ASSERT_NE(out, nullptr);
    ASSERT_GT(out->GetNumberOfPoints(), 0) << "port " << port;
    vtkPointData *pd = out->GetPointData();
    ASSERT_GT(pd->GetNumberOfArrays(), 0);
    for (int i = 0; i < pd->GetNumberOfArrays(); ++i) {
      vtkDataArray *a = pd->GetArray(i);
      const std::string label = "port " + std::to_string(port) + " " + a->GetName();
      EXPECT_TRUE(a->GetInformation()->Has(vtkDataArray::PER_COMPONENT())) << label;
      expectVtksOwnRanges(a, label);
    }
  }
  // Synthetic arrays: double vectors with negative values, float, id, unsigned char; one with
  // a NaN and one with an infinity are not cached (VTK's rules for them apply).
  vtkNew<vtkPolyData> data;
  vtkNew<vtkPoints> points;
  const vtkIdType n = 1000;
  vtkNew<vtkDoubleArray> vectors, nan, inf;
  vtkNew<vtkFloatArray> floats;
  vtkNew<vtkIdTypeArray> ids;
  vtkNew<vtkUnsignedCharArray> bytes;
  vectors->SetNumberOfComponents(3);
  vectors->SetName("vectors");
  for (vtkDataArray *a : std::initializer_list<vtkDataArray *>{floats, ids, bytes, nan, inf})
    a->SetNumberOfComponents(1);
  floats->SetName("floats");
  ids->SetName("ids");
  bytes->SetName("bytes");
  nan->SetName("nan");
  inf->SetName("inf");
  for (vtkIdType i = 0; i < n; ++i) {
    const double u = std::sin(0.37 * double(i)), w = std::cos(1.3 * double(i));
    points->InsertNextPoint(100.0 * u, -3.0 * w, double(i));
    vectors->InsertNextTuple3(u, w - 0.5, u * w * 7.0);
    floats->InsertNextValue(float(1e-3 * u));
    ids->InsertNextValue(vtkIdType(i * 7919 % 1009) - 500);
    bytes->InsertNextValue(static_cast<unsigned char>(i % 5));
    nan->InsertNextValue(i == 500 ? std::nan("") : u);
    inf->InsertNextValue(i == 10 ? std::numeric_limits<double>::infinity() : w);
  }
  data->SetPoints(points);
  for (vtkDataArray *a :
       std::initializer_list<vtkDataArray *>{vectors, floats, ids, bytes, nan, inf})
    data->GetPointData()->AddArray(a);
  tfvtk::CacheArrayRanges(data);
  EXPECT_TRUE(points->GetData()->GetInformation()->Has(vtkDataArray::PER_COMPONENT()));
  expectVtksOwnRanges(points->GetData(), "points");
  for (vtkDataArray *a : std::initializer_list<vtkDataArray *>{vectors, floats, ids, bytes}) {
    EXPECT_TRUE(a->GetInformation()->Has(vtkDataArray::PER_COMPONENT())) << a->GetName();
    expectVtksOwnRanges(a, a->GetName());
  }
  for (vtkDataArray *a : std::initializer_list<vtkDataArray *>{nan, inf})
    EXPECT_FALSE(a->GetInformation()->Has(vtkDataArray::PER_COMPONENT())) << a->GetName();
}

TEST(TornadoVelocity, EqualsTheEngineOnAGridThroughBothPaths) {
  const tf::Scene scene = shortScene();
  const int frame = 4;
  tf::TornadoSimulation simulation(scene);
  ASSERT_TRUE(simulation.advanceTo(frame));
  const tf::FlowField &flow = simulation.flow();

  vtkNew<vtkTornadoSource> source;
  source->SetSceneFile(defaultScenePath().c_str());
  vtkNew<vtkTornadoVelocity> viaTornado;
  viaTornado->SetInputData(grid());
  viaTornado->SetTornadoConnection(source->GetOutputPort(0));
  viaTornado->UpdateTimeStep(frame * scene.time.frameInterval);

  vtkNew<vtkTornadoVelocity> viaScene;
  viaScene->SetInputData(grid());
  viaScene->SetSceneFile(defaultScenePath().c_str());
  viaScene->UpdateTimeStep(frame * scene.time.frameInterval);

  for (vtkTornadoVelocity *filter : {viaTornado.Get(), viaScene.Get()}) {
    vtkImageData *out = vtkImageData::SafeDownCast(filter->GetOutputDataObject(0));
    ASSERT_NE(out, nullptr);
    ASSERT_EQ(out->GetNumberOfPoints(), 9 * 9 * 9);
    vtkDataArray *velocity = out->GetPointData()->GetArray("Velocity");
    vtkDataArray *psi = out->GetPointData()->GetArray("StreamFunction");
    vtkDataArray *r = out->GetPointData()->GetArray("RadialDistance");
    ASSERT_TRUE(velocity && psi && r && out->GetPointData()->GetArray("Speed") &&
                out->GetPointData()->GetArray("ArcLength"));
    for (vtkIdType i = 0; i < out->GetNumberOfPoints(); ++i) {
      double x[3];
      out->GetPoint(i, x);
      const tf::FlowSample expected = tf::flowVelocity(flow, x[0], x[1], x[2]);
      double v[3];
      velocity->GetTuple(i, v);
      for (int c = 0; c < 3; ++c)
        ASSERT_EQ(v[c], expected.velocity[c]) << "point " << i;
      ASSERT_EQ(psi->GetTuple1(i), expected.psi);
      ASSERT_EQ(r->GetTuple1(i), expected.r);
    }
  }
}

TEST(TornadoVelocity, ShowsTheTurbulence) {
  // The default scene with the curl-noise turbulence on (theory.md §3.7), written next to the
  // test: Tornado Velocity, through the Tornado and through the scene file, is the engine's
  // flow with it, which differs from the flow without it by the turbulence itself.
  std::ifstream in(defaultScenePath());
  std::stringstream text;
  text << in.rdbuf();
  std::string json = text.str();
  const std::string at = "\"max_wind_radius\": 1.0,";
  const std::size_t where = json.find(at);
  ASSERT_NE(where, std::string::npos);
  json.insert(where + at.size(), " \"turbulence_amplitude\": 3.0, \"turbulence_length\": 25.0, "
                                 "\"turbulence_time\": 2.0, \"turbulence_seed\": 4,");
  const std::string path =
      (std::filesystem::temp_directory_path() / "twisterforge_turbulent_default.json").string();
  std::ofstream(path) << json;

  tf::Scene scene = tf::loadSceneFile(path);
  ASSERT_EQ(scene.funnel.turbulenceAmplitude, 3.0);
  const int frame = 3;
  tf::TornadoSimulation simulation(scene);
  ASSERT_TRUE(simulation.advanceTo(frame));
  const tf::FlowField &flow = simulation.flow();
  ASSERT_EQ(flow.turbulenceAmplitude, 3.0);

  vtkNew<vtkTornadoSource> source;
  source->SetSceneFile(path.c_str());
  vtkNew<vtkTornadoVelocity> viaTornado;
  viaTornado->SetInputData(grid());
  viaTornado->SetTornadoConnection(source->GetOutputPort(0));
  viaTornado->UpdateTimeStep(frame * scene.time.frameInterval);
  vtkNew<vtkTornadoVelocity> viaScene;
  viaScene->SetInputData(grid());
  viaScene->SetSceneFile(path.c_str());
  viaScene->UpdateTimeStep(frame * scene.time.frameInterval);

  for (vtkTornadoVelocity *filter : {viaTornado.Get(), viaScene.Get()}) {
    vtkImageData *out = vtkImageData::SafeDownCast(filter->GetOutputDataObject(0));
    ASSERT_NE(out, nullptr);
    vtkDataArray *velocity = out->GetPointData()->GetArray("Velocity");
    ASSERT_NE(velocity, nullptr);
    int turbulent = 0;
    for (vtkIdType i = 0; i < out->GetNumberOfPoints(); ++i) {
      double x[3], v[3], u[3];
      out->GetPoint(i, x);
      velocity->GetTuple(i, v);
      const tf::FlowSample expected = tf::flowVelocity(flow, x[0], x[1], x[2]);
      tf::turbulenceVelocity(flow, x[0], x[1], x[2], u);
      for (int c = 0; c < 3; ++c)
        ASSERT_EQ(v[c], expected.velocity[c]) << "point " << i;
      turbulent += std::abs(u[0]) + std::abs(u[1]) + std::abs(u[2]) > 0.1 ? 1 : 0;
    }
    EXPECT_GT(turbulent, out->GetNumberOfPoints() / 2); // the grid's air is turbulent
  }
  std::filesystem::remove(path);
}


TEST(TornadoVelocity, SuctionVorticesThroughBothPathsAndTheCoreLines) {
  // A scene with suction vortices (theory.md §2.8): the Core output holds the core and one
  // polyline per suction vortex (cell array VortexId 0, 1, ..., N; point arrays for all
  // points; CorePoints the core's alone), and TornadoVelocity, through the Core output (its
  // SuctionVortexPoints) and through the scene file, equals the engine's flow with them.
  const std::string path =
      std::string(TWISTERFORGE_SOURCE_DIR) + "/Data/scenes/multivortex_wedge.json";
  tf::Scene scene = tf::loadSceneFile(path);
  const int frame = 2;
  tf::TornadoSimulation simulation(scene);
  ASSERT_TRUE(simulation.advanceTo(frame));
  const tf::FlowField &flow = simulation.flow();
  ASSERT_EQ(flow.nSuction, scene.core.suctionVortices);

  vtkNew<vtkTornadoSource> source;
  source->SetSceneFile(path.c_str());
  source->UpdateTimeStep(frame * scene.time.frameInterval);
  vtkPolyData *core = vtkPolyData::SafeDownCast(source->GetOutputDataObject(0));
  ASSERT_NE(core, nullptr);
  const vtkIdType n = vtkIdType(scene.core.suctionVortices);
  ASSERT_EQ(core->GetNumberOfLines(), n + 1);
  vtkDataArray *ids = core->GetCellData()->GetArray("VortexId");
  ASSERT_NE(ids, nullptr);
  for (vtkIdType c = 0; c <= n; ++c)
    EXPECT_EQ(ids->GetTuple1(c), double(c));
  vtkIdType points = vtkIdType(simulation.core().points.size());
  for (const tf::Filament &f : simulation.suctionVortices())
    points += vtkIdType(f.points.size());
  EXPECT_EQ(core->GetNumberOfPoints(), points);
  EXPECT_EQ(core->GetPointData()->GetArray("Velocity")->GetNumberOfTuples(), points);
  EXPECT_EQ(core->GetPointData()->GetArray("ArcLength")->GetNumberOfTuples(), points);
  EXPECT_EQ(core->GetFieldData()->GetArray("CorePoints")->GetNumberOfTuples(),
            vtkIdType(simulation.core().points.size()));

  vtkNew<vtkTornadoVelocity> viaTornado;
  viaTornado->SetInputData(grid());
  viaTornado->SetTornadoConnection(source->GetOutputPort(0));
  viaTornado->UpdateTimeStep(frame * scene.time.frameInterval);
  vtkNew<vtkTornadoVelocity> viaScene;
  viaScene->SetInputData(grid());
  viaScene->SetSceneFile(path.c_str());
  viaScene->UpdateTimeStep(frame * scene.time.frameInterval);
  for (vtkTornadoVelocity *filter : {viaTornado.Get(), viaScene.Get()}) {
    vtkImageData *out = vtkImageData::SafeDownCast(filter->GetOutputDataObject(0));
    ASSERT_NE(out, nullptr);
    ASSERT_EQ(out->GetNumberOfPoints(), 9 * 9 * 9);
    vtkDataArray *velocity = out->GetPointData()->GetArray("Velocity");
    ASSERT_NE(velocity, nullptr);
    for (vtkIdType i = 0; i < out->GetNumberOfPoints(); ++i) {
      double x[3], v[3];
      out->GetPoint(i, x);
      const tf::FlowSample expected = tf::flowVelocity(flow, x[0], x[1], x[2]);
      velocity->GetTuple(i, v);
      for (int c = 0; c < 3; ++c)
        ASSERT_EQ(v[c], expected.velocity[c]) << "point " << i;
    }
  }
}


TEST(TornadoVelocity, NonFinitePointsGetNaNAndOneWarning) {
  // Points 1 (NaN x), 3 (+inf z) and 4 (-inf y) are not finite; 0 and 2 are ordinary points.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const double coords[5][3] = {
    {30.0, -20.0, 100.0}, {nan, 0.0, 50.0}, {-60.0, 10.0, 400.0}, {0.0, 0.0, inf}, {5.0, -inf, 1.0}};
  const bool finite[5] = {true, false, true, false, false};
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (const auto &x : coords)
    points->InsertNextPoint(x);
  vtkNew<vtkPolyData> probe;
  probe->SetPoints(points);

  const tf::Scene scene = shortScene();
  const int frame = 4;
  tf::TornadoSimulation simulation(scene);
  ASSERT_TRUE(simulation.advanceTo(frame));

  vtkNew<vtkTornadoSource> source;
  source->SetSceneFile(defaultScenePath().c_str());
  vtkNew<vtkTornadoVelocity> viaTornado;
  viaTornado->SetTornadoConnection(source->GetOutputPort(0));
  vtkNew<vtkTornadoVelocity> viaScene;
  viaScene->SetSceneFile(defaultScenePath().c_str());
  for (vtkTornadoVelocity *filter : {viaTornado.Get(), viaScene.Get()}) {
    filter->SetInputData(probe);
    vtkNew<ErrorCounter> warnings, errors;
    filter->AddObserver(vtkCommand::WarningEvent, warnings);
    filter->AddObserver(vtkCommand::ErrorEvent, errors);
    filter->UpdateTimeStep(frame * scene.time.frameInterval);
    EXPECT_EQ(errors->count, 0) << errors->last;
    EXPECT_EQ(warnings->count, 1);
    EXPECT_NE(warnings->last.find("3 of 5 input points"), std::string::npos) << warnings->last;
    vtkPolyData *out = vtkPolyData::SafeDownCast(filter->GetOutputDataObject(0));
    ASSERT_NE(out, nullptr);
    ASSERT_EQ(out->GetNumberOfPoints(), 5);
    vtkPointData *pd = out->GetPointData();
    for (const char *name : {"Velocity", "Speed", "StreamFunction", "RadialDistance", "ArcLength"}) {
      vtkDataArray *a = pd->GetArray(name);
      ASSERT_NE(a, nullptr) << name;
      for (vtkIdType i = 0; i < 5; ++i)
        for (int c = 0; c < a->GetNumberOfComponents(); ++c) {
          const double value = a->GetComponent(i, c);
          if (finite[i])
            EXPECT_TRUE(std::isfinite(value)) << name << " point " << i;
          else
            EXPECT_TRUE(std::isnan(value)) << name << " point " << i << " is " << value;
        }
    }
    // The finite points are sampled as always: the engine's flow there.
    for (vtkIdType i : {0, 2}) {
      const tf::FlowSample expected =
        tf::flowVelocity(simulation.flow(), coords[i][0], coords[i][1], coords[i][2]);
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(pd->GetArray("Velocity")->GetComponent(i, c), expected.velocity[c]);
      EXPECT_EQ(pd->GetArray("StreamFunction")->GetTuple1(i), expected.psi);
    }
  }
}

TEST(TornadoSource, ScrubbingGivesTheFreshFrameBitForBit) {
  const double t4 = 4 * 0.04, t2 = 2 * 0.04;
  vtkNew<vtkTornadoSource> scrubbed;
  scrubbed->SetSceneFile(defaultScenePath().c_str());
  scrubbed->UpdateTimeStep(t4);
  scrubbed->UpdateTimeStep(t2);
  scrubbed->UpdateTimeStep(t4);
  vtkNew<vtkTornadoSource> fresh;
  fresh->SetSceneFile(defaultScenePath().c_str());
  fresh->UpdateTimeStep(t4);
  for (int port : {0, 1}) {
    vtkPolyData *a = vtkPolyData::SafeDownCast(scrubbed->GetOutputDataObject(port));
    vtkPolyData *b = vtkPolyData::SafeDownCast(fresh->GetOutputDataObject(port));
    ASSERT_EQ(a->GetNumberOfPoints(), b->GetNumberOfPoints());
    ASSERT_GT(a->GetNumberOfPoints(), 0);
    for (vtkIdType i = 0; i < a->GetNumberOfPoints(); ++i) {
      double p[3], q[3];
      a->GetPoint(i, p);
      b->GetPoint(i, q);
      ASSERT_EQ(p[0], q[0]);
      ASSERT_EQ(p[1], q[1]);
      ASSERT_EQ(p[2], q[2]);
    }
  }
}

namespace {
// Every point of port `port` of a and b, bit for bit (and some points).
void expectSamePoints(vtkTornadoSource *a, vtkTornadoSource *b, int port) {
  vtkPolyData *pa = vtkPolyData::SafeDownCast(a->GetOutputDataObject(port));
  vtkPolyData *pb = vtkPolyData::SafeDownCast(b->GetOutputDataObject(port));
  ASSERT_EQ(pa->GetNumberOfPoints(), pb->GetNumberOfPoints()) << "port " << port;
  ASSERT_GT(pa->GetNumberOfPoints(), 0) << "port " << port;
  for (vtkIdType i = 0; i < pa->GetNumberOfPoints(); ++i) {
    double p[3], q[3];
    pa->GetPoint(i, p);
    pb->GetPoint(i, q);
    ASSERT_EQ(p[0], q[0]) << "port " << port << ", point " << i;
    ASSERT_EQ(p[1], q[1]);
    ASSERT_EQ(p[2], q[2]);
  }
}
} // namespace

// With a time budget the core comes from a core-only run: an edit of the particles (or debris,
// solids: what the core does not feel) keeps that run and its history, any other edit builds a
// new one; the outputs are those of a fresh source with the edited scene either way.
TEST(TornadoSource, AParticleEditKeepsTheCoresRun) {
  const double t = 6 * 0.04;
  vtkNew<vtkTornadoSource> edited;
  edited->SetSceneFile(defaultScenePath().c_str());
  edited->SetParticleTimeBudget(1e6); // the particles reach t in every update
  edited->UpdateTimeStep(t);
  ASSERT_EQ(edited->GetCoreRunCount(), 1u);
  edited->SetSceneInteger("particles.per_step", 7);
  edited->SetSceneNumber("particles.max_turn", 0.03);
  edited->UpdateTimeStep(t);
  EXPECT_EQ(edited->GetCoreRunCount(), 1u) << "a particle edit rebuilt the core's run";
  vtkNew<vtkTornadoSource> fresh;
  fresh->SetSceneFile(defaultScenePath().c_str());
  fresh->SetSceneInteger("particles.per_step", 7);
  fresh->SetSceneNumber("particles.max_turn", 0.03);
  fresh->UpdateTimeStep(t);
  for (int port : {0, 1, 2})
    expectSamePoints(edited, fresh, port);
  // A core edit: a new core-only run, and the edited core.
  edited->SetSceneNumber("core.circulation", 1.05 * edited->GetSceneNumber("core.circulation"));
  fresh->SetSceneNumber("core.circulation", edited->GetSceneNumber("core.circulation"));
  edited->UpdateTimeStep(t);
  fresh->UpdateTimeStep(t);
  EXPECT_EQ(edited->GetCoreRunCount(), 2u);
  for (int port : {0, 1, 2})
    expectSamePoints(edited, fresh, port);
}

TEST(TornadoVelocity, WithoutTornadoIsAnErrorAndEmpty) {
  vtkNew<vtkTornadoVelocity> filter;
  filter->SetInputData(grid());
  vtkNew<ErrorCounter> errors;
  filter->AddObserver(vtkCommand::ErrorEvent, errors);
  filter->Update();
  EXPECT_GE(errors->count, 1);
  EXPECT_NE(errors->last.find("Scene File"), std::string::npos) << errors->last;
  EXPECT_EQ(vtkImageData::SafeDownCast(filter->GetOutputDataObject(0))->GetNumberOfPoints(), 0);
}

TEST(TornadoSource, BadPropertyIsAnErrorAndEmpty) {
  vtkNew<vtkTornadoSource> source;
  source->SetSceneNumber("core.circulation", 0.0);
  vtkNew<ErrorCounter> errors;
  source->AddObserver(vtkCommand::ErrorEvent, errors);
  source->Update();
  EXPECT_GE(errors->count, 1);
  EXPECT_NE(errors->last.find("core.circulation"), std::string::npos) << errors->last;
  EXPECT_NE(errors->last.find("(property CoreCirculation)"), std::string::npos) << errors->last;
  for (int port = 0; port < 4; ++port)
    EXPECT_EQ(vtkPolyData::SafeDownCast(source->GetOutputDataObject(port))->GetNumberOfPoints(), 0);
  // Fixed, it works again.
  source->SetSceneNumber("core.circulation", 1.0e4);
  source->Update();
  EXPECT_GT(vtkPolyData::SafeDownCast(source->GetOutputDataObject(0))->GetNumberOfPoints(), 0);
}

// A scene file is loaded INTO the properties, never in their place: SetSceneFile gives every
// key the file's value (wedge.json: circulation 80000, 64 segments), an edit afterwards is in
// effect (the Core's Scene, Save's document); SetSceneFileName (ParaView's property: the
// server-manager layer copies the values) leaves the properties as they are and offers the
// file's scene; a file that cannot be loaded is an error naming it, with empty outputs, until
// the name is cleared.
TEST(TornadoSource, SceneFileLoadsIntoTheProperties) {
  const std::string wedge = std::string(TWISTERFORGE_SOURCE_DIR) + "/Data/scenes/wedge.json";
  vtkNew<vtkTornadoSource> source;
  source->SetSceneFile(wedge.c_str());
  EXPECT_EQ(source->GetSceneNumber("core.circulation"), 80000.0);
  EXPECT_EQ(source->GetSceneInteger("core.segments"), 64);
  source->SetSceneNumber("core.circulation", 12345.0);
  const tf::Scene saved = tf::parseScene(source->GetSceneAsJson());
  EXPECT_EQ(saved.core.circulation, 12345.0);
  EXPECT_EQ(saved.core.points, tf::loadSceneFile(wedge).core.points);

  vtkNew<vtkTornadoSource> named;
  named->SetSceneFileName(wedge.c_str());
  EXPECT_EQ(named->GetSceneNumber("core.circulation"), tf::defaultScene().core.circulation);
  EXPECT_EQ(tf::parseScene(named->GetSceneFileJson()).core.circulation, 80000.0);

  const std::string bad = std::string(TWISTERFORGE_SOURCE_DIR) +
                          "/Testing/Data/scenes/bad_truncated.json";
  vtkNew<ErrorCounter> errors;
  named->AddObserver(vtkCommand::ErrorEvent, errors);
  named->SetSceneFileName(bad.c_str());
  named->Update();
  EXPECT_GE(errors->count, 1);
  EXPECT_NE(errors->last.find("bad_truncated.json"), std::string::npos) << errors->last;
  EXPECT_EQ(vtkPolyData::SafeDownCast(named->GetOutputDataObject(0))->GetNumberOfPoints(), 0);
  EXPECT_STREQ(named->GetSceneFileJson(), "");
  named->SetSceneFileName("");
  named->Update();
  EXPECT_GT(vtkPolyData::SafeDownCast(named->GetOutputDataObject(0))->GetNumberOfPoints(), 0);
}

// The Terrain input: a 2D image with an elevation array becomes the TIN on output
// port 5 (Elevation = z, unit Normals), the core's base sits on it; a missing array and a plane
// terrain type behave as documented.
TEST(TornadoSource, TerrainInputImage) {
  vtkNew<vtkImageData> image;
  image->SetDimensions(41, 41, 1);
  image->SetOrigin(-1000.0, -1000.0, 0.0);
  image->SetSpacing(50.0, 50.0, 1.0);
  vtkNew<vtkDoubleArray> elevation;
  elevation->SetName("elevation");
  elevation->SetNumberOfTuples(41 * 41);
  for (int j = 0; j < 41; ++j)
    for (int i = 0; i < 41; ++i) {
      const double x = -1000.0 + 50.0 * i, y = -1000.0 + 50.0 * j;
      elevation->SetValue(j * 41 + i, 20.0 * std::sin(x / 300.0) * std::cos(y / 400.0));
    }
  image->GetPointData()->AddArray(elevation);
  vtkNew<vtkTornadoSource> source;
  source->SetInputData(0, image);
  source->SetSceneInteger("terrain.type", 1);
  source->SetSceneInteger("time.frames", 3);
  source->SetSceneInteger("particles.per_step", 2);
  source->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, "elevation");
  vtkNew<ErrorCounter> errors;
  source->AddObserver(vtkCommand::ErrorEvent, errors);
  source->UpdateTimeStep(2 * 0.04);
  ASSERT_EQ(errors->count, 0) << errors->last;
  vtkPolyData *terrain = vtkPolyData::SafeDownCast(source->GetOutputDataObject(5));
  ASSERT_EQ(terrain->GetNumberOfPoints(), 41 * 41);
  EXPECT_EQ(terrain->GetNumberOfPolys(), 2 * 40 * 40);
  vtkDataArray *z = terrain->GetPointData()->GetArray("Elevation");
  vtkDataArray *n = terrain->GetPointData()->GetArray("Normals");
  ASSERT_TRUE(z && n);
  for (vtkIdType i = 0; i < terrain->GetNumberOfPoints(); i += 97) {
    EXPECT_EQ(z->GetTuple1(i), terrain->GetPoint(i)[2]);
    const double *v = n->GetTuple3(i);
    EXPECT_NEAR(v[0] * v[0] + v[1] * v[1] + v[2] * v[2], 1.0, 1e-12);
    EXPECT_GT(v[2], 0.0);
  }
  vtkPolyData *core = vtkPolyData::SafeDownCast(source->GetOutputDataObject(0));
  ASSERT_GT(core->GetNumberOfPoints(), 0);
  // The default core's base (0, 0, 0) is on this terrain (h(0, 0) = 0); after two frames it
  // has moved and is still on the surface: the TIN of the same samples, built by the engine.
  std::vector<double> heights(41 * 41);
  for (int k = 0; k < 41 * 41; ++k)
    heights[std::size_t(k)] = elevation->GetValue(k);
  const double origin[2] = {-1000.0, -1000.0}, spacing[2] = {50.0, 50.0};
  const tf::TerrainSurface tin(tf::TerrainSamples::fromGrid(origin, spacing, 41, 41, heights));
  const double *base = core->GetPoint(0);
  double h = 0.0;
  tf::Vec3 normal;
  ASSERT_TRUE(tin.heightAt(base[0], base[1], h, normal));
  EXPECT_NEAR(base[2], h, 1e-9);
  EXPECT_GT(std::hypot(base[0], base[1]), 0.01); // it did move

  // A missing array: an error naming it and the arrays there are; empty outputs.
  source->SetSceneString("terrain.array", "nope");
  source->UpdateTimeStep(0.04);
  EXPECT_GE(errors->count, 1);
  EXPECT_NE(errors->last.find("no elevation array \"nope\""), std::string::npos) << errors->last;
  EXPECT_NE(errors->last.find("\"elevation\""), std::string::npos) << errors->last;
  EXPECT_EQ(vtkPolyData::SafeDownCast(source->GetOutputDataObject(0))->GetNumberOfPoints(), 0);
  // A plane terrain ignores the input: port 5 is the plane's square.
  const int before = errors->count;
  source->SetSceneInteger("terrain.type", 0);
  source->UpdateTimeStep(0.04);
  EXPECT_EQ(errors->count, before) << errors->last;
  EXPECT_EQ(vtkPolyData::SafeDownCast(source->GetOutputDataObject(5))->GetNumberOfPoints(), 4);
}

// The debris and solids: the Debris (6) and Solids (7) ports of the source, and the pieces of a vtkPolyData.
TEST(TornadoFilters, DebrisAndSolidsPorts) {
  vtkNew<vtkTornadoSource> source;
  source->SetSceneInteger("particles.per_step", 0);
  source->SetSceneInteger("funnel.swirl", 1);
  source->SetSceneInteger("time.frames", 3);
  source->SetSceneInteger("debris.count", 50);
  source->SetSceneInteger("solids.source", 1);
  source->SetSceneVector("solids.position", 50.0, 0.0, 0.0);
  ASSERT_EQ(source->GetNumberOfOutputPorts(), 9);
  source->UpdateTimeStep(1 * source->GetSceneNumber("time.frame_interval"));
  vtkPolyData *debris = vtkPolyData::SafeDownCast(source->GetOutputDataObject(6));
  ASSERT_NE(debris, nullptr);
  EXPECT_EQ(debris->GetNumberOfPoints(), 50);
  for (const char *name : {"Velocity", "Speed", "Mass", "Size", "DebrisId", "Age"})
    EXPECT_NE(debris->GetPointData()->GetArray(name), nullptr) << name;
  vtkPolyData *solids = vtkPolyData::SafeDownCast(source->GetOutputDataObject(7));
  ASSERT_NE(solids, nullptr);
  EXPECT_EQ(solids->GetNumberOfCells(), 72 * 12); // the default house: 72 planks
  EXPECT_NE(solids->GetCellData()->GetArray("PieceId"), nullptr);
  EXPECT_NE(solids->GetCellData()->GetArray("Broken"), nullptr);
  EXPECT_NE(solids->GetPointData()->GetArray("Velocity"), nullptr);

  // Back into pieces: by the PieceId cell array, and (without it) by connected components.
  std::vector<tf::SolidPiece> pieces;
  ASSERT_NO_THROW(pieces = tfvtk::PiecesFromPolyData(solids));
  EXPECT_EQ(pieces.size(), 72u);
  vtkNew<vtkPolyData> copy;
  copy->DeepCopy(solids);
  copy->GetCellData()->RemoveArray("PieceId");
  ASSERT_NO_THROW(pieces = tfvtk::PiecesFromPolyData(copy));
  EXPECT_EQ(pieces.size(), 72u);
  for (const tf::SolidPiece &p : pieces) {
    EXPECT_EQ(p.vertices.size(), 8u);
    EXPECT_EQ(p.triangles.size(), 12u);
    EXPECT_NO_THROW(tf::massProperties(p));
  }
  vtkNew<vtkPolyData> empty;
  try {
    tfvtk::PiecesFromPolyData(empty);
    ADD_FAILURE() << "no error for a polydata without polygons";
  } catch (const tf::Error &e) {
    EXPECT_NE(std::string(e.what()).find("solids"), std::string::npos) << e.what();
  }
}

// The Kind array of the Particles port and the Density port (8): the image of
// particles.density_resolution³ points whose integrals are the particle counts of each kind;
// another resolution gives another grid of the same particles; 0 empties the port.
TEST(TornadoFilters, KindsAndDensityPort) {
  vtkNew<vtkTornadoSource> source;
  source->SetSceneInteger("time.frames", 4);
  source->SetSceneInteger("particles.density_resolution", 24);
  const double t = 3 * source->GetSceneNumber("time.frame_interval");
  source->UpdateTimeStep(t);
  vtkPolyData *particles = vtkPolyData::SafeDownCast(source->GetOutputDataObject(1));
  ASSERT_NE(particles, nullptr);
  vtkDataArray *kind = particles->GetPointData()->GetArray("Kind");
  auto *ids = vtkIdTypeArray::SafeDownCast(particles->GetPointData()->GetArray("ParticleId"));
  ASSERT_NE(kind, nullptr);
  ASSERT_NE(ids, nullptr);
  // The default scene: D dust and C condensation a core step (4 and 25), ids n · (D + C) + i,
  // i < D dust (theory.md §4.5).
  const int dust = source->GetSceneInteger("particles.per_step");
  const int perStep = dust + source->GetSceneInteger("particles.condensation_per_step");
  ASSERT_GT(dust, 0);
  ASSERT_GT(perStep, dust);
  double count[2] = {0.0, 0.0};
  for (vtkIdType i = 0; i < particles->GetNumberOfPoints(); ++i) {
    const int k = int(kind->GetTuple1(i));
    ASSERT_EQ(k, ids->GetValue(i) % perStep < dust ? 0 : 1) << "particle " << i;
    count[k] += 1.0;
  }
  EXPECT_GT(count[0], 0.0);
  EXPECT_GT(count[1], 0.0);
  auto *density = vtkImageData::SafeDownCast(source->GetOutputDataObject(8));
  ASSERT_NE(density, nullptr);
  int dims[3];
  density->GetDimensions(dims);
  EXPECT_EQ(dims[0], 24);
  EXPECT_EQ(dims[1], 24);
  EXPECT_EQ(dims[2], 24);
  double spacing[3];
  density->GetSpacing(spacing);
  const char *names[2] = {"DustDensity", "CondensationDensity"};
  for (int k = 0; k < 2; ++k) {
    vtkDataArray *a = density->GetPointData()->GetArray(names[k]);
    ASSERT_NE(a, nullptr) << names[k];
    double total = 0.0;
    for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
      total += a->GetTuple1(i);
    EXPECT_NEAR(total * spacing[0] * spacing[1] * spacing[2], count[k], 0.01 * count[k])
        << names[k];
  }
  // Another resolution: the same particles, a new grid.
  source->SetSceneInteger("particles.density_resolution", 16);
  source->UpdateTimeStep(t);
  particles = vtkPolyData::SafeDownCast(source->GetOutputDataObject(1));
  EXPECT_EQ(double(particles->GetNumberOfPoints()), count[0] + count[1]);
  density = vtkImageData::SafeDownCast(source->GetOutputDataObject(8));
  density->GetDimensions(dims);
  EXPECT_EQ(dims[0], 16);
  source->SetSceneInteger("particles.density_resolution", 0);
  source->UpdateTimeStep(t);
  density = vtkImageData::SafeDownCast(source->GetOutputDataObject(8));
  EXPECT_EQ(density->GetNumberOfPoints(), 0);
}

TEST(TornadoFilters, FireGivesTemperatureAndFlameArrays) {
  // The default scene has no fire: no Temperature or Flame. With flame and smoke (theory.md
  // §4.7): the arrays, Kind 2 and 3 by the id layout (the default's dust and condensation, 5 flame, 3 smoke
  // a core step), Temperature in [T_a, T_a + ΔT] (T_a for dust and condensation), Flame in
  // [0, 1] (0 but for flame).
  vtkNew<vtkTornadoSource> source;
  source->SetSceneInteger("time.frames", 4);
  source->SetSceneInteger("particles.density_resolution", 0);
  const double t = 3 * source->GetSceneNumber("time.frame_interval");
  source->UpdateTimeStep(t);
  vtkPolyData *particles = vtkPolyData::SafeDownCast(source->GetOutputDataObject(1));
  ASSERT_NE(particles, nullptr);
  ASSERT_GT(particles->GetNumberOfPoints(), 0);
  EXPECT_EQ(particles->GetPointData()->GetArray("Temperature"), nullptr);
  EXPECT_EQ(particles->GetPointData()->GetArray("Flame"), nullptr);

  source->SetSceneInteger("particles.flame_per_step", 5);
  source->SetSceneInteger("particles.smoke_per_step", 3);
  source->UpdateTimeStep(t);
  particles = vtkPolyData::SafeDownCast(source->GetOutputDataObject(1));
  vtkDataArray *temperature = particles->GetPointData()->GetArray("Temperature");
  vtkDataArray *flame = particles->GetPointData()->GetArray("Flame");
  vtkDataArray *kind = particles->GetPointData()->GetArray("Kind");
  auto *ids = vtkIdTypeArray::SafeDownCast(particles->GetPointData()->GetArray("ParticleId"));
  ASSERT_NE(temperature, nullptr);
  ASSERT_NE(flame, nullptr);
  const double ambient = source->GetSceneNumber("particles.ambient_temperature");
  const double hottest = ambient + source->GetSceneNumber("particles.fire_temperature");
  // The id layout of a step: dust, condensation, flame, smoke (ParticleSettings.h).
  const int dust = int(source->GetSceneInteger("particles.per_step"));
  const int condensation = int(source->GetSceneInteger("particles.condensation_per_step"));
  const int period = dust + condensation + 5 + 3;
  int count[4] = {0, 0, 0, 0};
  for (vtkIdType i = 0; i < particles->GetNumberOfPoints(); ++i) {
    const int r = int(ids->GetValue(i) % period);
    const int k = r < dust ? 0 : r < dust + condensation ? 1 : r < dust + condensation + 5 ? 2 : 3;
    ASSERT_EQ(int(kind->GetTuple1(i)), k) << "particle " << i;
    ++count[k];
    const double T = temperature->GetTuple1(i), F = flame->GetTuple1(i);
    if (k < 2) {
      EXPECT_EQ(T, ambient);
      EXPECT_EQ(F, 0.0);
    } else {
      EXPECT_GE(T, ambient);
      EXPECT_LE(T, hottest);
      EXPECT_GE(F, 0.0);
      EXPECT_LE(F, k == 2 ? 1.0 : 0.0);
    }
  }
  for (int k = 0; k < 4; ++k)
    EXPECT_GT(count[k], 0) << "kind " << k;
}

// A terrain series (theory.md §5.11) read through the VTK layer: a NAME.vti.series of .vti
// frames, each a plane z = c0 + c1 x + c2 y written by hand; the surface between two frames
// is the closed-form interpolation, on the engine's surface and on the Tornado's Terrain port
// at the output time; a bad series names terrain.file and the entry.
namespace {

struct SeriesPlane {
  double time, c0, c1, c2;
};

void writePlaneVti(const std::filesystem::path &path, const SeriesPlane &p) {
  std::ofstream out(path);
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n<ImageData WholeExtent=\"0 20 0 20 0 0\" "
         "Origin=\"-1000 -1000 0\" Spacing=\"100 100 1\">\n<Piece Extent=\"0 20 0 20 0 0\">\n"
         "<PointData Scalars=\"elevation\">\n<DataArray type=\"Float64\" Name=\"elevation\" "
         "format=\"ascii\">\n";
  out.precision(17);
  for (int j = 0; j <= 20; ++j)
    for (int i = 0; i <= 20; ++i)
      out << p.c0 + p.c1 * (-1000.0 + 100.0 * i) + p.c2 * (-1000.0 + 100.0 * j) << "\n";
  out << "</DataArray>\n</PointData>\n<CellData>\n</CellData>\n</Piece>\n</ImageData>\n"
         "</VTKFile>\n";
}

const SeriesPlane kSeries[] = {{0.0, 0.0, 0.0, 0.0}, {0.04, 0.5, 0.001, -0.002}, {0.08, 1.0, -0.002, 0.001}};

double seriesHeight(double x, double y, double t) {
  std::size_t k = t < kSeries[1].time ? 0 : 1;
  const double w = std::clamp((t - kSeries[k].time) / (kSeries[k + 1].time - kSeries[k].time), 0.0, 1.0);
  auto h = [&](const SeriesPlane &p) { return p.c0 + p.c1 * x + p.c2 * y; };
  return (1.0 - w) * h(kSeries[k]) + w * h(kSeries[k + 1]);
}

std::filesystem::path writeSeries(const std::string &folder, const std::string &entries) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / folder;
  std::filesystem::create_directories(dir);
  for (int k = 0; k < 3; ++k)
    writePlaneVti(dir / ("mound_" + std::to_string(k) + ".vti"), kSeries[k]);
  std::ofstream(dir / "mound.vti.series")
    << "{\"file-series-version\": \"1.0\", \"files\": [" << entries << "]}";
  return dir;
}

} // namespace

TEST(TerrainSeriesFiles, ReadThroughTheVtkLayerAndShownAtTheOutputTime) {
  const std::string entries = R"({"name": "mound_0.vti", "time": 0}, {"name": "mound_1.vti", "time": 0.04},
                                 {"name": "mound_2.vti", "time": 0.08})";
  const std::filesystem::path dir = writeSeries("twisterforge_series_ok", entries);
  tf::Scene scene = tf::defaultScene();
  scene.terrain.type = tf::TerrainType::Heightfield;
  scene.terrain.file = (dir / "mound.vti.series").string();
  auto terrain = tfvtk::ReadTerrain(scene);
  ASSERT_EQ(terrain->frameCount(), 3u);
  tf::MovingTerrain ground(terrain);
  for (double t : {0.0, 0.01, 0.04, 0.055, 0.08, 0.2}) {
    ground.setTime(t);
    for (double x : {-900.0, -33.0, 410.0})
      for (double y : {-870.0, 5.0, 760.0}) {
        double z;
        tf::Vec3 n;
        ASSERT_TRUE(ground.heightAt(x, y, z, n));
        EXPECT_NEAR(z, seriesHeight(x, y, t), 1e-12) << "t = " << t;
      }
  }

  // The source: the Terrain port is the surface at each output time.
  const std::filesystem::path sceneFile = dir / "scene.json";
  std::ofstream(sceneFile) << R"({"terrain": {"type": "heightfield", "file": "mound.vti.series"},
                                  "time": {"frames": 4, "frame_interval": 0.02},
                                  "particles": {"per_step": 2}})";
  vtkNew<vtkTornadoSource> source;
  source->SetSceneFile(sceneFile.string().c_str());
  vtkNew<ErrorCounter> errors;
  source->AddObserver(vtkCommand::ErrorEvent, errors);
  for (int frame : {1, 3}) {
    const double t = 0.02 * frame;
    source->UpdateTimeStep(t);
    ASSERT_EQ(errors->count, 0) << errors->last;
    vtkPolyData *out = vtkPolyData::SafeDownCast(source->GetOutputDataObject(5));
    ASSERT_EQ(out->GetNumberOfPoints(), 21 * 21);
    for (vtkIdType i = 0; i < out->GetNumberOfPoints(); i += 37) {
      const double *p = out->GetPoint(i);
      EXPECT_NEAR(p[2], seriesHeight(p[0], p[1], t), 1e-12) << "frame " << frame;
    }
    vtkPolyData *core = vtkPolyData::SafeDownCast(source->GetOutputDataObject(0));
    ASSERT_GT(core->GetNumberOfPoints(), 0);
    const double *b = core->GetPoint(0);
    EXPECT_NEAR(b[2], seriesHeight(b[0], b[1], t), 1e-9) << "the base on the ground, frame " << frame;
  }

  // Bad series: a missing frame file, times that do not increase, an empty list.
  auto expectSeriesError = [&](const std::string &folder, const std::string &list,
                               const std::vector<std::string> &needles) {
    const std::filesystem::path d = writeSeries(folder, list);
    tf::Scene s = scene;
    s.terrain.file = (d / "mound.vti.series").string();
    try {
      tfvtk::ReadTerrain(s);
      ADD_FAILURE() << "no error for " << list;
    } catch (const tf::Error &e) {
      EXPECT_EQ(e.key(), "terrain.file") << e.what();
      EXPECT_NE(std::string(e.what()).find("terrain.file \"" + s.terrain.file + "\""),
                std::string::npos) << e.what();
      for (const std::string &n : needles)
        EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what() << " / " << n;
    }
  };
  expectSeriesError("twisterforge_series_missing",
                    R"({"name": "mound_0.vti", "time": 0}, {"name": "gone.vti", "time": 1})",
                    {"entry 1 \"gone.vti\"", "cannot open"});
  expectSeriesError("twisterforge_series_order",
                    R"({"name": "mound_0.vti", "time": 1}, {"name": "mound_1.vti", "time": 1})",
                    {"entry 1 \"mound_1.vti\"", "increase strictly"});
  expectSeriesError("twisterforge_series_empty", "", {"empty"});
  expectSeriesError("twisterforge_series_csv",
                    R"({"name": "mound_0.vti", "time": 0}, {"name": "dem.csv", "time": 1})",
                    {"entry 1 \"dem.csv\"", ".vti"});
}
