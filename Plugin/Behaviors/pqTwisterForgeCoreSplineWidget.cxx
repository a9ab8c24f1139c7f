// The engine's headers first: its settings have a member named emit, Qt's keyword macro.
#include "Core/CurveResampling.h"
#include "Error.h"
#include "Scene/Scene.h"
#include "Scene/SceneKeys.h"

#include "pqTwisterForgeCoreSplineWidget.h"

#include "pqRenderView.h"

#include "vtk3DWidgetRepresentation.h"
#include "vtkAbstractWidget.h"
#include "vtkActor.h"
#include "vtkCellArray.h"
#include "vtkCommand.h"
#include "vtkEventQtSlotConnect.h"
#include "vtkPVRenderView.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRenderer.h"
#include "vtkSMNewWidgetRepresentationProxy.h"
#include "vtkSMPropertyHelper.h"
#include "vtkSMProxy.h"
#include "vtkSMRenderViewProxy.h"
#include "vtkSMUncheckedPropertyHelper.h"
#include "vtkSplineRepresentation.h"

#include <QBoxLayout>
#include <QGridLayout>
#include <QLabel>

namespace {

// The engine's curve: a bright line the handles sit on, its vertices as dots (unlit: the same
// colour from every side; the GUI test looks for it in its screenshot).
constexpr double kCurveColour[3] = {1.0, 0.2, 0.85};
constexpr double kCurveWidth = 3.0;
constexpr double kVertexSize = 6.0;
// ParaView's own spline line: all but invisible, yet pickable (a picker skips opacity 0).
constexpr double kOwnLineOpacity = 0.02;

const tf::SceneKey &key(const char *path) {
  const tf::SceneKey *k = tf::findSceneKey(path);
  if (!k)
    throw tf::Error(std::string("no scene key ") + path);
  return *k;
}

/// The key's value as the panel holds it (the property's unchecked value, before Apply).
std::int64_t panelInteger(vtkSMProxy *proxy, const tf::SceneKey &k) {
  vtkSMProperty *property = proxy->GetProperty(k.property);
  if (!property)
    return k.defaultValue().integer;
  return vtkSMUncheckedPropertyHelper(property).GetAsInt();
}

} // namespace

pqTwisterForgeCoreSplineWidget::pqTwisterForgeCoreSplineWidget(vtkSMProxy *proxy,
                                                               vtkSMPropertyGroup *group,
                                                               QWidget *parent)
    : Superclass(proxy, group, pqSplinePropertyWidget::SPLINE, parent) {
  this->PolyData = vtkPolyData::New();
  auto *mapper = vtkPolyDataMapper::New();
  mapper->SetInputData(this->PolyData);
  this->Actor = vtkActor::New();
  this->Actor->SetMapper(mapper);
  mapper->Delete();
  this->Actor->PickableOff(); // the handles and ParaView's line take the mouse
  this->Actor->SetVisibility(false);
  vtkProperty *look = this->Actor->GetProperty();
  look->SetColor(kCurveColour[0], kCurveColour[1], kCurveColour[2]);
  look->SetLineWidth(kCurveWidth);
  look->SetPointSize(kVertexSize);
  look->LightingOff();

  this->Message = new QLabel(this);
  this->Message->setObjectName("TwisterForgeCoreCurveMessage");
  this->Message->setWordWrap(true);
  if (auto *grid = qobject_cast<QGridLayout *>(this->layout()))
    grid->addWidget(this->Message, grid->rowCount(), 0, 1, grid->columnCount());
  else if (auto *box = qobject_cast<QBoxLayout *>(this->layout()))
    box->addWidget(this->Message);

  // The four keys the engine makes the curve of, as the panel holds them: their unchecked
  // values change as a handle is dragged or a value typed, their values on Apply and Reset.
  this->Observer = vtkEventQtSlotConnect::New();
  for (const char *path : {"core.points", "core.interpolation", "core.closed", "core.segments"})
    if (vtkSMProperty *property = proxy->GetProperty(key(path).property))
      for (unsigned long event : {vtkCommand::UncheckedPropertyModifiedEvent, vtkCommand::ModifiedEvent})
        this->Observer->Connect(property, event, this, SLOT(updateCurve()));
  this->connect(this, &pqPropertyWidget::viewChanged, this,
                &pqTwisterForgeCoreSplineWidget::onViewChanged);
  this->connect(this, &pqInteractivePropertyWidgetAbstract::widgetVisibilityUpdated, this,
                &pqTwisterForgeCoreSplineWidget::onVisibilityUpdated);
  // (The base class may have had its view and visibility before these connections.)
  this->onViewChanged(this->view());
  this->Visible = this->widgetProxy() && this->widgetProxy()->GetProperty("Visibility") &&
                  vtkSMPropertyHelper(this->widgetProxy(), "Visibility").GetAsInt() != 0;
  this->updateCurve();
}

pqTwisterForgeCoreSplineWidget::~pqTwisterForgeCoreSplineWidget() {
  // The base classes' destructors change the view (viewChanged): not this one's slots then.
  QObject::disconnect(this, nullptr, this, nullptr);
  this->Observer->Disconnect();
  this->Observer->Delete();
  if (this->Renderer)
    this->Renderer->RemoveActor(this->Actor);
  this->Renderer = nullptr;
  this->Actor->Delete();
  this->PolyData->Delete();
}

void pqTwisterForgeCoreSplineWidget::fadeOwnLine() {
  // The widget proxy's client-side object holds the widget and its representation.
  auto *widget = vtk3DWidgetRepresentation::SafeDownCast(
      this->widgetProxy() ? this->widgetProxy()->GetClientSideObject() : nullptr);
  auto *spline =
      vtkSplineRepresentation::SafeDownCast(widget ? widget->GetRepresentation() : nullptr);
  if (!spline)
    return;
  for (vtkProperty *line : {spline->GetLineProperty(), spline->GetSelectedLineProperty()})
    if (line) {
      line->SetOpacity(kOwnLineOpacity);
      line->SetLineWidth(1.0);
    }
}

void pqTwisterForgeCoreSplineWidget::updateCurve() {
  vtkSMProxy *proxy = this->proxy();
  // The engine's own route: a scene whose core keys take the panel's values through the key
  // table (as vtkTornadoSource sets them), then the simulation's call for its initial core.
  tf::Scene scene;
  QString text;
  this->Points.clear();
  this->Curve.clear();
  try {
    const tf::SceneKey &points = key("core.points");
    if (vtkSMProperty *property = proxy->GetProperty(points.property)) {
      vtkSMUncheckedPropertyHelper helper(property);
      const unsigned int n = helper.GetNumberOfElements();
      for (unsigned int i = 0; i + 2 < n; i += 3)
        this->Points.emplace_back(helper.GetAsDouble(i), helper.GetAsDouble(i + 1),
                                  helper.GetAsDouble(i + 2));
    }
    scene.core.points = this->Points;
    for (const char *path : {"core.interpolation", "core.closed", "core.segments"}) {
      const tf::SceneKey &k = key(path);
      tf::KeyValue value = k.defaultValue();
      value.integer = panelInteger(proxy, k);
      if (k.type == tf::KeyType::Integer && !k.range.contains(double(value.integer)))
        throw tf::Error("\"" + std::string(path) + "\" = " + std::to_string(value.integer) +
                            " is out of range " + k.range.text(),
                        path, std::to_string(value.integer));
      if (k.type == tf::KeyType::Choice &&
          (value.integer < 0 || value.integer >= std::int64_t(k.choices.size())))
        throw tf::Error("\"" + std::string(path) + "\": no choice " + std::to_string(value.integer),
                        path, std::to_string(value.integer));
      k.set(scene, value);
    }
    const tf::CoreSettings &c = scene.core;
    this->Curve = tf::resampleCurve(c.points, c.interpolation, c.closed, c.segments);
    text = tr("The core the engine makes of these points (drawn in the view with the handles): "
              "%1, %2 segments of %3 m.")
               .arg(c.interpolation == tf::CurveInterpolation::Spline ? tr("a spline")
                                                                      : tr("a polyline"))
               .arg(c.segments)
               .arg(QString::number(tf::polylineLength(this->Curve, c.closed) / c.segments, 'g', 4));
  } catch (const std::exception &e) {
    this->Curve.clear();
    text = tr("No core from these points: %1").arg(QString::fromUtf8(e.what()));
  }
  this->Message->setText(text);
  this->Message->setStyleSheet(this->Curve.empty() ? "color: rgb(190, 30, 30);" : "");

  vtkNew<vtkPoints> vertices;
  vertices->SetDataTypeToDouble();
  vtkNew<vtkCellArray> line, dots;
  const vtkIdType n = vtkIdType(this->Curve.size());
  for (vtkIdType i = 0; i < n; ++i) {
    const tf::Vec3 &p = this->Curve[std::size_t(i)];
    vertices->InsertNextPoint(p.x, p.y, p.z);
    dots->InsertNextCell(1, &i);
  }
  if (n > 1) {
    line->InsertNextCell(scene.core.closed ? n + 1 : n);
    for (vtkIdType i = 0; i < n; ++i)
      line->InsertCellPoint(i);
    if (scene.core.closed)
      line->InsertCellPoint(0);
  }
  this->PolyData->SetPoints(vertices);
  this->PolyData->SetLines(line);
  this->PolyData->SetVerts(dots);
  this->PolyData->Modified();
  this->Actor->SetVisibility(this->Visible && !this->Curve.empty());

  // ParaView's own line, faded, closes with the core (its Closed is not in the group).
  if (vtkSMProxy *widget = this->widgetProxy())
    if (widget->GetProperty("Closed") &&
        vtkSMPropertyHelper(widget, "Closed").GetAsInt() != int(scene.core.closed)) {
      vtkSMPropertyHelper(widget, "Closed").Set(int(scene.core.closed));
      widget->UpdateVTKObjects();
    }
  this->render();
}

void pqTwisterForgeCoreSplineWidget::onViewChanged(pqView *view) {
  if (this->Renderer)
    this->Renderer->RemoveActor(this->Actor);
  this->Renderer = nullptr;
  auto *renderView = qobject_cast<pqRenderView *>(view);
  auto *pvView = renderView ? vtkPVRenderView::SafeDownCast(
                                  renderView->getRenderViewProxy()->GetClientSideObject())
                            : nullptr;
  // The renderer the widgets (the handles) are drawn in, above the data.
  if (vtkRenderer *renderer = pvView ? pvView->GetNonCompositedRenderer() : nullptr) {
    this->Renderer = renderer;
    renderer->AddActor(this->Actor);
  }
  this->fadeOwnLine();
}

void pqTwisterForgeCoreSplineWidget::onVisibilityUpdated(bool visible) {
  this->Visible = visible;
  this->Actor->SetVisibility(visible && !this->Curve.empty());
  this->render();
}

bool pqTwisterForgeCoreSplineWidget::curveShown() const {
  return this->Renderer && this->Actor->GetVisibility() && this->Renderer->HasViewProp(this->Actor);
}

bool pqTwisterForgeCoreSplineWidget::moveHandle(int index, double x, double y, double z,
                                                int phase) {
  auto *holder = vtk3DWidgetRepresentation::SafeDownCast(
      this->widgetProxy() ? this->widgetProxy()->GetClientSideObject() : nullptr);
  auto *spline =
      vtkSplineRepresentation::SafeDownCast(holder ? holder->GetRepresentation() : nullptr);
  vtkAbstractWidget *widget = holder ? holder->GetWidget() : nullptr;
  if (!spline || !widget || index < 0 || index >= spline->GetNumberOfHandles())
    return false;
  if (phase == 0) {
    widget->InvokeEvent(vtkCommand::StartInteractionEvent);
  } else if (phase == 1) {
    spline->SetHandlePosition(index, x, y, z);
    widget->InvokeEvent(vtkCommand::InteractionEvent);
  } else {
    widget->InvokeEvent(vtkCommand::EndInteractionEvent);
  }
  return true;
}

QString pqTwisterForgeCoreSplineWidget::message() const { return this->Message->text(); }
