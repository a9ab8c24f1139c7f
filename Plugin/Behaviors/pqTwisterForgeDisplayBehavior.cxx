#if TWISTERFORGE_GUI_PYTHON
#include "vtkPython.h" // Python.h comes before any standard header
#endif
#include "pqTwisterForgeDisplayBehavior.h"

#include "pqActiveObjects.h"
#include "pqApplicationCore.h"
#include "pqDataRepresentation.h"
#include "pqObjectBuilder.h"
#include "pqOutputPort.h"
#include "pqPipelineSource.h"
#include "pqRenderView.h"
#include "pqView.h"

#include "vtkDataObject.h"
#include "vtkMath.h"
#include "vtkPVArrayInformation.h"
#include "vtkPVDataInformation.h"
#include "vtkSMEnumerationDomain.h"
#include "vtkSMPVRepresentationProxy.h"
#include "vtkSMProperty.h"
#include "vtkSMPropertyHelper.h"
#include "vtkSMRenderViewProxy.h"
#include "vtkSMSourceProxy.h"
#include "vtkSMStringVectorProperty.h"
#include "vtkSMTransferFunctionManager.h"
#include "vtkSMTransferFunctionProxy.h"
#include "vtkSMViewProxy.h"

#include <QString>

#if TWISTERFORGE_GUI_PYTHON
#include "vtkPythonInterpreter.h"
#endif

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

// Sets a property by the text the Properties panel shows: a string property takes it as is,
// an int property with an enumeration domain takes the entry's value. Absent: nothing.
void setText(vtkSMProxy *proxy, const char *name, const char *text) {
  vtkSMProperty *property = proxy->GetProperty(name);
  if (!property)
    return;
  if (vtkSMStringVectorProperty::SafeDownCast(property)) {
    vtkSMPropertyHelper(property).Set(text);
    return;
  }
  auto *domain = property->FindDomain<vtkSMEnumerationDomain>();
  if (domain && domain->HasEntryText(text))
    vtkSMPropertyHelper(property).Set(domain->GetEntryValueForText(text));
}

void setNumber(vtkSMProxy *proxy, const char *name, double value) {
  if (proxy->GetProperty(name))
    vtkSMPropertyHelper(proxy, name).Set(value);
}

void setColour(vtkSMProxy *proxy, const double rgb[3]) {
  for (const char *name : {"DiffuseColor", "AmbientColor"})
    if (proxy->GetProperty(name))
      vtkSMPropertyHelper(proxy, name).Set(rgb, 3);
}

// The point array's range (component -1: the magnitude), or false when the port lacks it.
bool pointRange(vtkSMSourceProxy *source, int port, const char *array, double range[2]) {
  vtkPVDataInformation *info = source->GetDataInformation(port);
  vtkPVArrayInformation *a = info ? info->GetArrayInformation(array, vtkDataObject::POINT) : nullptr;
  if (!a)
    return false;
  a->GetComponentRange(a->GetNumberOfComponents() > 1 ? -1 : 0, range);
  return range[0] <= range[1];
}

// Colours by a point array (component -1: the magnitude of a vector). `empty`: also when the
// port has no such array yet (the dust at t = 0). `grow`: the colour map grows as the
// animation plays (speeds rise after t = 0).
bool colourBy(vtkSMProxy *repr, vtkSMSourceProxy *source, int port, const char *array,
              int component, bool grow, bool empty = false) {
  double range[2];
  const bool present = pointRange(source, port, array, range);
  if (!present && !empty)
    return false;
  if (!vtkSMPVRepresentationProxy::SetScalarColoring(repr, array, vtkDataObject::POINT,
                                                    component))
    return false;
  if (vtkSMProxy *lut = vtkSMPropertyHelper(repr, "LookupTable", true).GetAsProxy()) {
    if (grow)
      vtkSMPropertyHelper(lut, "AutomaticRescaleRangeMode")
        .Set(vtkSMTransferFunctionManager::GROW_ON_APPLY_AND_TIMESTEP);
    lut->UpdateVTKObjects();
  }
  if (present)
    vtkSMPVRepresentationProxy::RescaleTransferFunctionToDataRange(repr, false, false);
  return true;
}

void noColouring(vtkSMProxy *repr, const double rgb[3]) {
  vtkSMPVRepresentationProxy::SetScalarColoring(repr, nullptr, vtkDataObject::POINT);
  setColour(repr, rgb);
}

// An int property of the source, or 0 when it has none.
int intProperty(vtkSMProxy *proxy, const char *name) {
  return proxy->GetProperty(name) ? vtkSMPropertyHelper(proxy, name).GetAsInt() : 0;
}

// The particles as twisterforge.look colours them (Plugin/twisterforge/look.py, FIRE, DUST,
// CONDENSATION): a fire's by their Flame (theory.md §4.7: smoke grey, embers deep red, flames
// orange to a white-hot core), others by their Kind (dust brown, condensation white, flame
// orange, smoke grey), and without a Kind array by their Age.
void styleParticles(vtkSMProxy *repr, vtkSMSourceProxy *source, int port) {
  double range[2];
  const bool fire = pointRange(source, port, "Flame", range) ||
                    intProperty(source, "ParticlesFlamePerStep") > 0 ||
                    intProperty(source, "ParticlesSmokePerStep") > 0;
  if (fire && colourBy(repr, source, port, "Flame", 0, false, true)) {
    if (vtkSMProxy *lut = vtkSMPropertyHelper(repr, "LookupTable", true).GetAsProxy()) {
      const double points[] = {0.0,  0.22, 0.21, 0.20, 0.02, 0.50, 0.11, 0.03,
                               0.12, 0.92, 0.32, 0.03, 0.3,  1.00, 0.60, 0.10,
                               0.6,  1.00, 0.86, 0.40, 1.0,  1.00, 0.98, 0.80};
      vtkSMPropertyHelper(lut, "RGBPoints").Set(points, sizeof(points) / sizeof(points[0]));
      vtkSMPropertyHelper(lut, "AutomaticRescaleRangeMode")
        .Set(vtkSMTransferFunctionManager::NEVER);
      lut->UpdateVTKObjects();
    }
    return;
  }
  const bool kind = source->GetProperty("ParticlesPerStep") != nullptr || // a Tornado: always
                    pointRange(source, port, "Kind", range);
  if (kind && colourBy(repr, source, port, "Kind", 0, false, true)) {
    if (vtkSMProxy *lut = vtkSMPropertyHelper(repr, "LookupTable", true).GetAsProxy()) {
      // Python's InterpretValuesAsCategories.
      vtkSMPropertyHelper(lut, "IndexedLookup").Set(1);
      const char *annotations[] = {"0", "dust", "1", "condensation", "2", "flame", "3", "smoke"};
      vtkSMPropertyHelper a(lut, "Annotations");
      a.SetNumberOfElements(8);
      for (unsigned int i = 0; i < 8; ++i)
        a.Set(i, annotations[i]);
      const double colours[] = {0.45, 0.34, 0.22, 0.90, 0.91, 0.92,
                                1.00, 0.60, 0.10, 0.22, 0.21, 0.20};
      vtkSMPropertyHelper(lut, "IndexedColors").Set(colours, 12);
      lut->UpdateVTKObjects();
    }
    return;
  }
  // The dust by its age.
  colourBy(repr, source, port, "Age", 0, true, true);
}

// The render-view look of one output port, by its name (Plugin/TwisterForge.xml.in).
// Returns whether its colour map's scalar bar is worth showing.
bool styleRenderPort(vtkSMProxy *repr, vtkSMSourceProxy *source, int port, const QString &name,
                     double size) {
  auto *pv = vtkSMPVRepresentationProxy::SafeDownCast(repr);
  if (!pv)
    return false;
  bool bar = false;
  if (name == "Core") {
    pv->SetRepresentationType("Surface");
    setNumber(repr, "RenderLinesAsTubes", 1);
    setNumber(repr, "LineWidth", 8.0);
    // The core's speed is its Velocity's magnitude; without it, colour along its length.
    bar = colourBy(repr, source, port, "Velocity", -1, true) ||
          colourBy(repr, source, port, "ArcLength", 0, false);
  } else if (name == "Particles") {
    pv->SetRepresentationType("Point Gaussian");
    setText(repr, "ShaderPreset", "Sphere");
    // 0.15 m in a 60 m fire whirl, 2.5 m in a 1 km tornado (as twisterforge.look).
    setNumber(repr, "GaussianRadius", std::max(0.05, 0.0025 * size));
    styleParticles(repr, source, port);
  } else if (name == "Funnel") {
    pv->SetRepresentationType("Surface");
    const double grey[3] = {0.78, 0.8, 0.84};
    noColouring(repr, grey);
    setNumber(repr, "Opacity", 0.3);
  } else if (name == "Glyphs") {
    pv->SetRepresentationType("3D Glyphs");
    setNumber(repr, "Orient", 1);
    setText(repr, "SelectOrientationVectors", "Velocity");
    double range[2];
    if (pointRange(source, port, "Speed", range) && range[1] > 0) {
      setNumber(repr, "Scaling", 1);
      setText(repr, "ScaleMode", "Magnitude");
      setText(repr, "SelectScaleArray", "Speed");
      setNumber(repr, "ScaleFactor", 0.04 * size / range[1]); // the fastest: 4 % of the tornado
    }
    colourBy(repr, source, port, "Speed", 0, true, true);
  } else if (name == "Terrain") {
    pv->SetRepresentationType("Surface");
    if (colourBy(repr, source, port, "Elevation", 0, false)) {
      double range[2];
      bar = pointRange(source, port, "Elevation", range) && range[1] > range[0];
      if (vtkSMProxy *lut = vtkSMPropertyHelper(repr, "LookupTable", true).GetAsProxy()) {
        vtkSMTransferFunctionProxy::ApplyPreset(lut, "Linear Green (Gr4L)", true);
        // Flat ground (one elevation) takes the map's middle colour, not its darkest.
        auto *function = vtkSMTransferFunctionProxy::SafeDownCast(lut);
        if (function && !bar && pointRange(source, port, "Elevation", range)) {
          vtkSMPropertyHelper(lut, "AutomaticRescaleRangeMode")
            .Set(vtkSMTransferFunctionManager::NEVER);
          function->RescaleTransferFunction(range[0] - 100.0, range[0] + 100.0);
        }
        lut->UpdateVTKObjects();
      }
    }
  } else if (name == "Debris") {
    pv->SetRepresentationType("Points");
    setNumber(repr, "RenderPointsAsSpheres", 1);
    setNumber(repr, "PointSize", 5.0);
    colourBy(repr, source, port, "Speed", 0, true, true);
  } else if (name == "Solids") {
    pv->SetRepresentationType("Surface");
    const double wood[3] = {0.62, 0.45, 0.28};
    noColouring(repr, wood);
  }
  repr->UpdateVTKObjects();
  return bar;
}

// The Profile table in a chart: z along the core on x, the radii on y.
void styleChartPort(vtkSMProxy *repr, vtkSMViewProxy *view) {
  if (!repr->GetProperty("XArrayName"))
    return;
  vtkSMPropertyHelper(repr, "UseIndexForXAxis").Set(0);
  vtkSMPropertyHelper(repr, "XArrayName").Set("ArcLength");
  // Every radius column is a curve; ArcLength is the x axis, not one of them.
  if (vtkSMProperty *series = repr->GetProperty("SeriesVisibility")) {
    vtkSMPropertyHelper helper(series);
    std::vector<std::string> pairs;
    for (unsigned int i = 0; i + 1 < helper.GetNumberOfElements(); i += 2) {
      const std::string name = helper.GetAsString(i);
      pairs.push_back(name);
      pairs.push_back(name == "ArcLength" ? "0" : helper.GetAsString(i + 1));
    }
    if (pairs.empty())
      pairs = {"ArcLength", "0"};
    helper.SetNumberOfElements(static_cast<unsigned int>(pairs.size()));
    for (unsigned int i = 0; i < pairs.size(); ++i)
      helper.Set(i, pairs[i].c_str());
  }
  repr->UpdateVTKObjects();
  if (view->GetProperty("BottomAxisTitle")) {
    vtkSMPropertyHelper(view, "BottomAxisTitle").Set("z, arc length along the core (m)");
    vtkSMPropertyHelper(view, "LeftAxisTitle").Set("funnel radius r (m)");
    view->UpdateVTKObjects();
  }
}

// The box of the tornado itself (core, funnel, glyphs, particles, debris, solids: not the
// terrain, which reaches far beyond it, nor the density grid over the particles' domain).
bool tornadoBounds(vtkSMSourceProxy *source, double bounds[6]) {
  vtkMath::UninitializeBounds(bounds);
  bool any = false;
  for (unsigned int port = 0; port < source->GetNumberOfOutputPorts(); ++port) {
    const char *name = source->GetOutputPortName(port);
    if (!name || !std::strcmp(name, "Terrain") || !std::strcmp(name, "Profile") ||
        !std::strcmp(name, "Density")) // the particles' whole domain, padded
      continue;
    vtkPVDataInformation *info = source->GetDataInformation(port);
    if (!info || info->GetNumberOfPoints() == 0)
      continue;
    const double *b = info->GetBounds();
    if (!vtkMath::AreBoundsInitialized(b))
      continue;
    if (!any) {
      std::copy(b, b + 6, bounds);
      any = true;
    } else {
      for (int i = 0; i < 3; ++i) {
        bounds[2 * i] = std::min(bounds[2 * i], b[2 * i]);
        bounds[2 * i + 1] = std::max(bounds[2 * i + 1], b[2 * i + 1]);
      }
    }
  }
  return any;
}

// From the side (looking along +y, 12 degrees down), z up, the box in view.
void frame(pqRenderView *view, const double bounds[6]) {
  vtkSMRenderViewProxy *proxy = view->getRenderViewProxy();
  const double centre[3] = {0.5 * (bounds[0] + bounds[1]), 0.5 * (bounds[2] + bounds[3]),
                            0.5 * (bounds[4] + bounds[5])};
  const double down = vtkMath::RadiansFromDegrees(12.0);
  const double direction[3] = {0.0, std::cos(down), -std::sin(down)};
  // ResetCamera below keeps the direction and sets the distance that fits the box.
  const double distance = 1.0;
  const double position[3] = {centre[0] - distance * direction[0],
                              centre[1] - distance * direction[1],
                              centre[2] - distance * direction[2]};
  const double up[3] = {0.0, 0.0, 1.0};
  vtkSMPropertyHelper(proxy, "CameraFocalPoint").Set(centre, 3);
  vtkSMPropertyHelper(proxy, "CameraPosition").Set(position, 3);
  vtkSMPropertyHelper(proxy, "CameraViewUp").Set(up, 3);
  proxy->UpdateVTKObjects();
  double box[6];
  std::copy(bounds, bounds + 6, box);
  proxy->ResetCamera(box);
  vtkSMPropertyHelper(proxy, "CenterOfRotation").Set(centre, 3);
  proxy->UpdateVTKObjects();
}

// The one look, twisterforge.look.apply_look (Plugin/twisterforge/look.py, embedded in the
// plug-in), applied to the Tornado in the render view. False where ParaView has no Python,
// when TWISTERFORGE_LOOK=cxx, or when the module raised (its traceback is in the Output
// Messages): then the C++ styling below (the same representations) is used instead.
bool applyPythonLook(vtkSMProxy *tornado, vtkSMProxy *view) {
#if TWISTERFORGE_GUI_PYTHON
  const char *choice = std::getenv("TWISTERFORGE_LOOK");
  if (choice && std::strcmp(choice, "cxx") == 0)
    return false;
  std::ostringstream code;
  code << "def _twisterforge_apply_look():\n"
          "    from paraview import servermanager as sm\n"
          "    from twisterforge.look import apply_look\n"
          "    session = sm.ActiveConnection.Session\n"
          "    apply_look(sm._getPyProxy(session.GetRemoteObject("
       << tornado->GetGlobalID()
       << ")),\n"
          "               view=sm._getPyProxy(session.GetRemoteObject("
       << view->GetGlobalID()
       << ")))\n"
          "_twisterforge_apply_look()\n"
          "del _twisterforge_apply_look\n";
  vtkPythonInterpreter::Initialize();
  // Apply may be pressed by Python code that released the GIL (a ctypes call, as the GUI
  // tests do): take it for the time of the look.
  vtkPythonScopeGilEnsurer gil(true);
  return vtkPythonInterpreter::RunSimpleString(code.str().c_str()) == 0;
#else
  (void)tornado;
  (void)view;
  return false;
#endif
}

} // namespace

pqTwisterForgeDisplayBehavior::pqTwisterForgeDisplayBehavior(QObject *parent) : QObject(parent) {
  pqObjectBuilder *builder = pqApplicationCore::instance()->getObjectBuilder();
  QObject::connect(builder, &pqObjectBuilder::sourceCreated, this,
                   &pqTwisterForgeDisplayBehavior::onSourceCreated);
  QObject::connect(builder,
                   QOverload<pqPipelineSource *, const QString &>::of(
                     &pqObjectBuilder::readerCreated),
                   this, [this](pqPipelineSource *reader, const QString &) {
                     this->onSourceCreated(reader);
                   });
}

bool pqTwisterForgeDisplayBehavior::isTornado(pqPipelineSource *source) {
  const char *vtkClass = source ? source->getProxy()->GetVTKClassName() : nullptr;
  return vtkClass && std::strcmp(vtkClass, "vtkTornadoSource") == 0;
}

void pqTwisterForgeDisplayBehavior::onSourceCreated(pqPipelineSource *source) {
  if (!isTornado(source))
    return;
  // The first Apply shows the outputs (pqApplyBehavior), then marks the source UNMODIFIED.
  QObject::connect(source, &pqProxy::modifiedStateChanged, this,
                   &pqTwisterForgeDisplayBehavior::onModifiedStateChanged, Qt::UniqueConnection);
}

void pqTwisterForgeDisplayBehavior::onModifiedStateChanged(pqServerManagerModelItem *item) {
  auto *source = qobject_cast<pqPipelineSource *>(item);
  if (!source || source->modifiedState() != pqProxy::UNMODIFIED)
    return;
  QObject::disconnect(source, &pqProxy::modifiedStateChanged, this,
                      &pqTwisterForgeDisplayBehavior::onModifiedStateChanged);
  showTornado(source);
}

void pqTwisterForgeDisplayBehavior::showTornado(pqPipelineSource *tornado) {
  vtkSMSourceProxy *source = tornado->getSourceProxy();
  double bounds[6];
  const bool framed = tornadoBounds(source, bounds);
  const double size =
    framed ? std::max({bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4]})
           : 100.0;
  std::set<pqView *> views;
  std::set<pqRenderView *> renderViews;
  struct Shown {
    int port;
    QString name;
    pqDataRepresentation *repr;
  };
  std::vector<Shown> shown;
  for (int port = 0; port < tornado->getNumberOfOutputPorts(); ++port) {
    const char *portName = source->GetOutputPortName(port);
    for (pqDataRepresentation *repr : tornado->getOutputPort(port)->getRepresentations(nullptr))
      if (repr->getView() && repr->getProxy())
        shown.push_back({port, portName ? portName : "", repr});
  }
  // The scalar bars Apply showed for the default colouring go; the styled ones come back.
  for (const Shown &s : shown)
    if (qobject_cast<pqRenderView *>(s.repr->getView()) &&
        vtkSMPVRepresentationProxy::GetUsingScalarColoring(s.repr->getProxy()))
      vtkSMPVRepresentationProxy::SetScalarBarVisibility(s.repr->getProxy(),
                                                         s.repr->getView()->getProxy(), false);
  // The render views: the one look (Python) where it can be applied, the C++ styling below
  // where not.
  std::set<pqRenderView *> looked;
  for (const Shown &s : shown)
    if (auto *renderView = qobject_cast<pqRenderView *>(s.repr->getView()))
      if (!looked.count(renderView) && applyPythonLook(source, renderView->getProxy()))
        looked.insert(renderView);
  for (const Shown &s : shown) {
    pqView *view = s.repr->getView();
    vtkSMProxy *proxy = s.repr->getProxy();
    views.insert(view);
    if (auto *renderView = qobject_cast<pqRenderView *>(view)) {
      renderViews.insert(renderView);
      if (looked.count(renderView))
        continue;
      const bool bar = styleRenderPort(proxy, source, s.port, s.name, size);
      if (bar && vtkSMPVRepresentationProxy::GetUsingScalarColoring(proxy))
        vtkSMPVRepresentationProxy::SetScalarBarVisibility(proxy, view->getProxy(), true);
    } else {
      styleChartPort(proxy, view->getViewProxy());
    }
  }
  if (framed)
    for (pqRenderView *view : renderViews)
      if (!looked.count(view))
        frame(view, bounds);
  // Apply made the new Line Chart View active; the render view holds the tornado.
  if (!renderViews.empty())
    pqActiveObjects::instance().setActiveView(*renderViews.begin());
  for (pqView *view : views)
    view->render();
}
