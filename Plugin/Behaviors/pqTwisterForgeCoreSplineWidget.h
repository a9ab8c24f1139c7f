// TwisterForge GUI: the Core Points group's widget (panel_widget="TwisterForgeCoreSpline"):
// ParaView's interactive spline widget on CorePoints (its handles in the render view, the
// X, Y, Z table, the P / 1 / 2 keys), showing the ENGINE's curve instead of its own.
//
// ParaView's widget draws a spline of its own (vtkSplineRepresentation's), which is not the
// core the engine simulates. This widget keeps ParaView's handles and their interaction and
// draws in the render view, with them, the curve tf::resampleCurve makes of the current
// points (Documentation/theory.md §2.1: the centripetal Catmull–Rom spline or the polyline,
// resampled into Core Segments equal segments; the same call as the simulation's initial
// core), its vertices as dots. The points, Core Interpolation, Core Closed and Core Segments
// are read as the panel holds them (their unchecked values: before Apply), so the curve follows
// a handle while it is dragged, a table edit, and those settings. ParaView's own line is made
// all but transparent (it stays pickable: Ctrl+click on it inserts a point, a drag moves the
// curve). A line under the table says what is drawn, or the engine's message when the points
// make no core. Drawn in the client's renderer of the view (the handles' one): the built-in
// and local-rendering sessions the GUI uses.
#pragma once

#include "pqSplinePropertyWidget.h"

#include "Vec.h"

#include "vtkRenderer.h"
#include "vtkWeakPointer.h"

#include <QPointer>

#include <vector>

class QLabel;
class pqView;
class vtkActor;
class vtkEventQtSlotConnect;
class vtkPolyData;

class pqTwisterForgeCoreSplineWidget : public pqSplinePropertyWidget {
  Q_OBJECT
  typedef pqSplinePropertyWidget Superclass;

public:
  pqTwisterForgeCoreSplineWidget(vtkSMProxy *proxy, vtkSMPropertyGroup *group,
                                 QWidget *parent = nullptr);
  ~pqTwisterForgeCoreSplineWidget() override;

  // What is drawn (used by the GUI tests through TwisterForgeGuiAutomation.cxx).
  /// The engine's curve as last drawn (empty when the points make no core).
  const std::vector<tf::Vec3> &drawnCurve() const { return this->Curve; }
  /// The control points it was made of (CorePoints as the panel holds them).
  const std::vector<tf::Vec3> &controlPoints() const { return this->Points; }
  /// Whether the curve is in a render view and shown (with the widget's handles).
  bool curveShown() const;
  /// The line under the table.
  QString message() const;
  /// The view's renderer the curve and the handles are drawn in (nullptr: none).
  vtkRenderer *renderer() const { return this->Renderer.GetPointer(); }
  /// Moves handle `index` as a drag of it does, for the GUI tests: phase 0 the drag's start,
  /// 1 a step (the handle's representation moved to (x, y, z), then the widget's interaction
  /// event, which ParaView turns into the property's unchecked value), 2 its end. Only the
  /// mouse picking the handle is left out. False without the handle.
  bool moveHandle(int index, double x, double y, double z, int phase);

private Q_SLOTS:
  /// The curve again from the panel's current values.
  void updateCurve();
  void onViewChanged(pqView *view);
  void onVisibilityUpdated(bool visible);

private:
  /// ParaView's own spline line: all but transparent, still pickable.
  void fadeOwnLine();

  vtkEventQtSlotConnect *Observer = nullptr;
  vtkPolyData *PolyData = nullptr;
  vtkActor *Actor = nullptr;
  vtkWeakPointer<vtkRenderer> Renderer; ///< where Actor is (the view owns it)
  QPointer<QLabel> Message;
  std::vector<tf::Vec3> Points;
  std::vector<tf::Vec3> Curve;
  bool Visible = false;
};
