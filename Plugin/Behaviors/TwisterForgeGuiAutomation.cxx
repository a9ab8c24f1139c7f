// TwisterForge GUI automation: C entry points for scripts that drive the GUI from its own
// Python (paraview --script, Testing/GUI/), which has no Qt bindings. Through ctypes:
//   lib = ctypes.CDLL(plugin_path)     # the loaded plug-in: the same library, not a copy
//   lib.twisterforge_gui_activate(b"TwisterForgeApplyProfilePreset")
// twisterforge_gui_activate(name) finds the QAction or the button of that object name in the
// GUI's widgets (toolbars, menus, panels) and triggers / clicks it, as a user's click does;
// it returns 1 when it did, 0 when no enabled one was found.
// twisterforge_gui_describe(name, buffer, size) writes "text|where" for the QAction of that
// object name (its text and the object names of the widgets showing it: a toolbar, a menu)
// ("NAME (hidden)" for a widget not shown) and returns its length, or -1 when there is none.
// twisterforge_gui_wait(ms) runs the GUI's event loop for ms milliseconds (timers fire, views
// render) while the calling script waits, as if the user did nothing for that long.
// twisterforge_gui_label(name, buffer, size) writes the plain text of the label the Properties
// panel shows for the property widget of that object name (the property's name): the label
// beside it, or for a group's widget (Core Points) the group's header; returns its length, or
// -1 when the shown panel has no such widget or label.
// twisterforge_gui_panel_rows(buffer, size) writes one line per widget of the shown panel's
// grid, "row column span objectName class label-text" (to look at a panel from a script).
// twisterforge_gui_set_text(name, text) types text into the line edit of the panel's widget
// of that object name and presses Enter, as a user's edit does (the source becomes modified);
// returns 1 when it did.
// twisterforge_gui_activate also clicks the first button inside a widget of that name (a
// command-button property such as Resume Particles).
//
// Widgets by object name (the first shown one, else the first), for the GUI tests of the
// profile editor (pqTwisterForgeProfileWidget) and the screenshots:
//   twisterforge_gui_mouse(name, action, x, y, button): a synthesized mouse event at (x, y) in
//     the widget's pixels, as a user's (action 0 press, 1 move with the button held, 2
//     release; button 1 left, 2 right);
//   twisterforge_gui_key(name, key): a key press (a Qt::Key code, e.g. 0x01000007 Delete),
//     after the shortcut override Qt sends first: 2 when the widget took the key from the
//     GUI's shortcuts, 1 when not;
//   twisterforge_gui_set_value(name, value): a spin box's value, a combo box's index or a
//     check box's state, set as typing or clicking does (its signals fire); a property's
//     widget of the panel: the first such box inside it;
//   twisterforge_gui_show(name): scrolls the panel holding it so that it is seen;
//   twisterforge_gui_resize_dock(name, width, height): a dock's size (the Properties panel;
//     0 leaves that side);
//   twisterforge_gui_resize(name, width, height): a widget's size ("" the main window);
//   twisterforge_gui_grab(name, path): saves a picture of the widget ("" the main window);
//   twisterforge_gui_geometry(name, xywh): its rectangle in the main window's pixels;
//   twisterforge_gui_profile_pixel(z, r, xy) and _strip_pixel(t, xy): the editor's pixel of a
//     profile point (z, r) in its plot, of a keyframe time in its strip;
//   twisterforge_gui_profile_curve(which, zr, max): the (z, r) samples of a curve it drew (0
//     the picked keyframe, 1 the blend at the current time, 2 the ghost), returns their count;
//   twisterforge_gui_profile_rows(rows, max): the (time, z, r) rows it shows, flattened,
//     returns their count of values;
//   twisterforge_gui_profile_message(buffer, size): its message line; _picked(): the picked
//     keyframe. Each returns -1 (or 0) when there is no such widget.
//
// The Core Points group's widget (pqTwisterForgeCoreSplineWidget) and the render view:
//   twisterforge_gui_core_curve(xyz, max): the engine's curve it drew, flattened (x, y, z),
//     returns its count of points; _core_points(xyz, max): the control points it was made
//     of; _core_shown(): 1 when the curve is in a render view and shown, else 0;
//     _core_message(buffer, size): its line under the table (each -1 without the widget);
//   twisterforge_gui_view_pixel(x, y, z, xy): the pixel of the world point (x, y, z) in the
//     active render view: xy[0], xy[1] in its widget's coordinates, xy[2], xy[3] on the
//     screen;
//   twisterforge_gui_core_move_handle(index, x, y, z, phase): handle `index` of the widget
//     moved in the view as a drag does (pqTwisterForgeCoreSplineWidget::moveHandle): phase 0
//     the drag's start, 1 a step to (x, y, z), 2 its end; returns 1 when it did.
#include "pqActiveObjects.h"
#include "pqCoreUtilities.h"
#include "pqProxyWidget.h"
#include "pqRenderView.h"
#include "pqTwisterForgeCoreSplineWidget.h"
#include "pqTwisterForgeProfileWidget.h"

#include "QVTKOpenGLNativeWidget.h"
#include "QVTKOpenGLStereoWidget.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSMRenderViewProxy.h"

#include <QAbstractButton>
#include <QAction>
#include <QApplication>
#include <QEventLoop>
#include <QGridLayout>
#include <QLabel>
#include <QLineEdit>
#include <QAbstractSpinBox>
#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QKeyEvent>
#include <QMainWindow>
#include <QMouseEvent>
#include <QPixmap>
#include <QScrollArea>
#include <QSpinBox>
#include <QString>
#include <QTextDocumentFragment>
#include <QTimer>
#include <QStringList>
#include <QWidget>
#include <QWindow>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace {

QAction *findAction(const QString &name, QStringList *where = nullptr) {
  QAction *found = nullptr;
  for (QWidget *widget : QApplication::allWidgets())
    for (QAction *action : widget->actions())
      if (action->objectName() == name) {
        found = action;
        if (where)
          where->append((widget->objectName().isEmpty() ? widget->metaObject()->className()
                                                        : widget->objectName()) +
                        (widget->isVisible() ? "" : " (hidden)"));
      }
  return found;
}

// The shown panel's widget of that object name (a property's widget), and its panel.
QWidget *panelWidget(const QString &name, pqProxyWidget **owner = nullptr) {
  for (QWidget *widget : QApplication::allWidgets())
    if (auto *panel = qobject_cast<pqProxyWidget *>(widget))
      if (panel->isVisible())
        for (QWidget *child : panel->findChildren<QWidget *>(name, Qt::FindDirectChildrenOnly)) {
          if (owner)
            *owner = panel;
          return child;
        }
  return nullptr;
}

QWidget *findWidget(const QString &name) {
  QWidget *found = nullptr;
  for (QWidget *widget : QApplication::allWidgets())
    if (widget->objectName() == name) {
      if (widget->isVisible())
        return widget;
      if (!found)
        found = widget;
    }
  return found;
}

pqTwisterForgeProfileWidget *profileEditor() {
  pqTwisterForgeProfileWidget *found = nullptr;
  for (QWidget *widget : QApplication::allWidgets())
    if (auto *editor = qobject_cast<pqTwisterForgeProfileWidget *>(widget)) {
      if (editor->isVisible())
        return editor;
      if (!found)
        found = editor;
    }
  return found;
}

pqTwisterForgeCoreSplineWidget *coreWidget() {
  pqTwisterForgeCoreSplineWidget *found = nullptr;
  for (QWidget *widget : QApplication::allWidgets())
    if (auto *core = qobject_cast<pqTwisterForgeCoreSplineWidget *>(widget)) {
      if (core->isVisible())
        return core;
      if (!found)
        found = core;
    }
  return found;
}

int copyPoints(const std::vector<tf::Vec3> &points, double *xyz, int max) {
  const int n = std::min(static_cast<int>(points.size()), max);
  for (int i = 0; xyz && i < n; ++i) {
    const tf::Vec3 &p = points[static_cast<std::size_t>(i)];
    xyz[3 * i] = p.x;
    xyz[3 * i + 1] = p.y;
    xyz[3 * i + 2] = p.z;
  }
  return static_cast<int>(points.size());
}

/// The active render view, and the object showing its pixels: the VTK widget inside its
/// pqQVTKWidget (QVTKOpenGLNativeWidget, or the OpenGL window of QVTKOpenGLStereoWidget in
/// stereo mode).
pqRenderView *activeRenderView(QObject **target = nullptr) {
  auto *view = qobject_cast<pqRenderView *>(pqActiveObjects::instance().activeView());
  if (!view || !view->widget())
    return nullptr;
  if (target) {
    *target = nullptr;
    if (auto *native = view->widget()->findChild<QVTKOpenGLNativeWidget *>())
      *target = native;
    else if (auto *stereo = view->widget()->findChild<QVTKOpenGLStereoWidget *>())
      *target = stereo->embeddedOpenGLWindow();
  }
  return view;
}

int copyOut(const QString &text, char *buffer, int size) {
  if (!buffer || size <= 0)
    return -1;
  const QByteArray bytes = text.toUtf8();
  const int n = std::min(size - 1, bytes.size());
  std::memcpy(buffer, bytes.constData(), static_cast<std::size_t>(n));
  buffer[n] = '\0';
  return n;
}

} // namespace

extern "C" {

Q_DECL_EXPORT int twisterforge_gui_activate(const char *name) {
  const QString objectName = QString::fromUtf8(name);
  if (QAction *action = findAction(objectName)) {
    if (!action->isEnabled())
      return 0;
    action->trigger();
    return 1;
  }
  for (QWidget *widget : QApplication::allWidgets())
    if (auto *button = qobject_cast<QAbstractButton *>(widget))
      if (button->objectName() == objectName && button->isEnabled()) {
        button->click();
        return 1;
      }
  if (QWidget *widget = panelWidget(objectName))
    if (auto *button = widget->findChild<QAbstractButton *>())
      if (button->isEnabled()) {
        button->click();
        return 1;
      }
  return 0;
}

Q_DECL_EXPORT void twisterforge_gui_wait(int milliseconds) {
  QEventLoop loop;
  QTimer::singleShot(std::max(0, milliseconds), &loop, &QEventLoop::quit);
  loop.exec();
}

Q_DECL_EXPORT int twisterforge_gui_label(const char *name, char *buffer, int size) {
  pqProxyWidget *panel = nullptr;
  QWidget *widget = panelWidget(QString::fromUtf8(name), &panel);
  auto *grid = panel ? qobject_cast<QGridLayout *>(panel->layout()) : nullptr;
  const int index = grid ? grid->indexOf(widget) : -1;
  if (index < 0)
    return -1;
  int row = 0, column = 0, rows = 0, columns = 0;
  grid->getItemPosition(index, &row, &column, &rows, &columns);
  QLabel *label = nullptr;
  if (column == 1) { // a property: its label beside it
    QLayoutItem *left = grid->itemAtPosition(row, 0);
    label = qobject_cast<QLabel *>(left ? left->widget() : nullptr);
  } else if (row > 0) { // a group's widget: its header above it
    QLayoutItem *above = grid->itemAtPosition(row - 1, 0);
    QWidget *header = above ? above->widget() : nullptr;
    label = header ? (qobject_cast<QLabel *>(header) ? nullptr : header->findChild<QLabel *>())
                   : nullptr;
  }
  if (!label)
    return -1;
  return copyOut(QTextDocumentFragment::fromHtml(label->text()).toPlainText().trimmed(), buffer,
                 size);
}

Q_DECL_EXPORT int twisterforge_gui_panel_rows(char *buffer, int size) {
  QStringList rows;
  for (QWidget *widget : QApplication::allWidgets())
    if (auto *panel = qobject_cast<pqProxyWidget *>(widget))
      if (panel->isVisible())
        if (auto *grid = qobject_cast<QGridLayout *>(panel->layout()))
          for (int i = 0; i < grid->count(); ++i) {
            QWidget *w = grid->itemAt(i)->widget();
            if (!w)
              continue;
            int row = 0, column = 0, rs = 0, cs = 0;
            grid->getItemPosition(i, &row, &column, &rs, &cs);
            auto *label = qobject_cast<QLabel *>(w);
            if (!label)
              label = w->findChild<QLabel *>(QString(), Qt::FindDirectChildrenOnly);
            rows << QString("%1 %2 %3 %4 %5 %6")
                      .arg(row)
                      .arg(column)
                      .arg(cs)
                      .arg(w->objectName().isEmpty() ? "-" : w->objectName())
                      .arg(w->metaObject()->className())
                      .arg(label ? label->text() : QString());
          }
  return copyOut(rows.join("\n"), buffer, size);
}

Q_DECL_EXPORT int twisterforge_gui_set_text(const char *name, const char *text) {
  QWidget *widget = panelWidget(QString::fromUtf8(name));
  auto *edit = widget ? widget->findChild<QLineEdit *>() : nullptr;
  if (!edit || !edit->isEnabled())
    return 0;
  const QString value = QString::fromUtf8(text);
  edit->setText(value);
  Q_EMIT edit->textEdited(value);
  Q_EMIT edit->editingFinished();
  return 1;
}

Q_DECL_EXPORT int twisterforge_gui_describe(const char *name, char *buffer, int size) {
  QStringList where;
  QAction *action = findAction(QString::fromUtf8(name), &where);
  if (!action || !buffer || size <= 0)
    return -1;
  return copyOut(action->text() + "|" + where.join(","), buffer, size);
}

Q_DECL_EXPORT int twisterforge_gui_mouse(const char *name, int action, double x, double y,
                                         int button) {
  QWidget *widget = findWidget(QString::fromUtf8(name));
  if (!widget)
    return 0;
  const Qt::MouseButton which = button == 2 ? Qt::RightButton : Qt::LeftButton;
  const QPointF local(x, y);
  const QPointF global = widget->mapToGlobal(local.toPoint());
  const QEvent::Type type = action == 0   ? QEvent::MouseButtonPress
                            : action == 1 ? QEvent::MouseMove
                                          : QEvent::MouseButtonRelease;
  QMouseEvent event(type, local, local, global, action == 1 ? Qt::NoButton : which,
                    action == 2 ? Qt::NoButton : which, Qt::NoModifier);
  if (action == 0)
    widget->setFocus(Qt::MouseFocusReason);
  QApplication::sendEvent(widget, &event);
  return 1;
}

Q_DECL_EXPORT int twisterforge_gui_key(const char *name, int key) {
  QWidget *widget = findWidget(QString::fromUtf8(name));
  if (!widget)
    return 0;
  // As Qt does for a key typed: the focus widget is first asked whether it takes the key before
  // the shortcuts (accepted: 2, and the shortcuts do not see it).
  QKeyEvent override(QEvent::ShortcutOverride, key, Qt::NoModifier);
  override.ignore();
  QApplication::sendEvent(widget, &override);
  QKeyEvent press(QEvent::KeyPress, key, Qt::NoModifier);
  QApplication::sendEvent(widget, &press);
  QKeyEvent release(QEvent::KeyRelease, key, Qt::NoModifier);
  QApplication::sendEvent(widget, &release);
  return override.isAccepted() ? 2 : 1;
}

Q_DECL_EXPORT int twisterforge_gui_set_value(const char *name, double value) {
  QWidget *widget = findWidget(QString::fromUtf8(name));
  // A property's widget in the panel (CoreInterpolation): the one box or combo inside it.
  if (widget && !qobject_cast<QAbstractSpinBox *>(widget) && !qobject_cast<QComboBox *>(widget) &&
      !qobject_cast<QCheckBox *>(widget))
    for (QWidget *inner : widget->findChildren<QWidget *>())
      if (qobject_cast<QAbstractSpinBox *>(inner) || qobject_cast<QComboBox *>(inner) ||
          qobject_cast<QCheckBox *>(inner)) {
        widget = inner;
        break;
      }
  if (auto *spin = qobject_cast<QDoubleSpinBox *>(widget))
    spin->setValue(value);
  else if (auto *ispin = qobject_cast<QSpinBox *>(widget))
    ispin->setValue(static_cast<int>(value));
  else if (auto *combo = qobject_cast<QComboBox *>(widget))
    combo->setCurrentIndex(static_cast<int>(value));
  else if (auto *check = qobject_cast<QCheckBox *>(widget))
    check->setChecked(value != 0.0);
  else
    return 0;
  return 1;
}

Q_DECL_EXPORT int twisterforge_gui_show(const char *name) {
  QWidget *widget = findWidget(QString::fromUtf8(name));
  if (!widget)
    return 0;
  for (QWidget *parent = widget->parentWidget(); parent; parent = parent->parentWidget())
    if (auto *scroll = qobject_cast<QScrollArea *>(parent)) {
      scroll->ensureWidgetVisible(widget, 10, 10);
      return 1;
    }
  return 1;
}

Q_DECL_EXPORT int twisterforge_gui_resize_dock(const char *name, int width, int height) {
  auto *dock = qobject_cast<QDockWidget *>(findWidget(QString::fromUtf8(name)));
  auto *window = qobject_cast<QMainWindow *>(pqCoreUtilities::mainWidget());
  if (!dock || !window)
    return 0;
  if (width > 0)
    window->resizeDocks({dock}, {width}, Qt::Horizontal);
  if (height > 0)
    window->resizeDocks({dock}, {height}, Qt::Vertical);
  QApplication::processEvents();
  return 1;
}

Q_DECL_EXPORT int twisterforge_gui_grab(const char *name, const char *path) {
  QWidget *widget =
    name && *name ? findWidget(QString::fromUtf8(name)) : pqCoreUtilities::mainWidget();
  if (!widget || !path)
    return 0;
  QApplication::processEvents();
  return widget->grab().save(QString::fromUtf8(path)) ? 1 : 0;
}

Q_DECL_EXPORT int twisterforge_gui_profile_pixel(double z, double r, double *xy) {
  pqTwisterForgeProfileWidget *editor = profileEditor();
  if (!editor || !xy)
    return 0;
  const QPointF p = editor->pixelOf(z, r);
  xy[0] = p.x();
  xy[1] = p.y();
  return 1;
}

Q_DECL_EXPORT int twisterforge_gui_profile_strip_pixel(double t, double *xy) {
  pqTwisterForgeProfileWidget *editor = profileEditor();
  if (!editor || !xy)
    return 0;
  const QPointF p = editor->stripPixelOf(t);
  xy[0] = p.x();
  xy[1] = p.y();
  return 1;
}

Q_DECL_EXPORT int twisterforge_gui_profile_curve(int which, double *zr, int max) {
  pqTwisterForgeProfileWidget *editor = profileEditor();
  if (!editor)
    return -1;
  const std::vector<tf::Vec2> &curve = editor->drawnCurve(which);
  const int n = std::min(static_cast<int>(curve.size()), max);
  for (int i = 0; zr && i < n; ++i) {
    zr[2 * i] = curve[static_cast<std::size_t>(i)].x;
    zr[2 * i + 1] = curve[static_cast<std::size_t>(i)].y;
  }
  return static_cast<int>(curve.size());
}

Q_DECL_EXPORT int twisterforge_gui_profile_message(char *buffer, int size) {
  pqTwisterForgeProfileWidget *editor = profileEditor();
  return editor ? copyOut(editor->message(), buffer, size) : -1;
}

Q_DECL_EXPORT int twisterforge_gui_profile_picked() {
  pqTwisterForgeProfileWidget *editor = profileEditor();
  return editor ? editor->pickedKeyframe() : -1;
}

Q_DECL_EXPORT int twisterforge_gui_geometry(const char *name, int *xywh) {
  QWidget *widget = findWidget(QString::fromUtf8(name));
  QWidget *window = pqCoreUtilities::mainWidget();
  if (!widget || !window || !xywh)
    return 0;
  const QPoint corner = widget->mapTo(window, QPoint(0, 0));
  xywh[0] = corner.x();
  xywh[1] = corner.y();
  xywh[2] = widget->width();
  xywh[3] = widget->height();
  return widget->isVisible() ? 1 : 0;
}

Q_DECL_EXPORT int twisterforge_gui_resize(const char *name, int width, int height) {
  QWidget *widget =
    name && *name ? findWidget(QString::fromUtf8(name)) : pqCoreUtilities::mainWidget();
  if (!widget)
    return 0;
  widget->resize(width, height);
  QApplication::processEvents();
  return 1;
}

Q_DECL_EXPORT int twisterforge_gui_profile_rows(double *rows, int max) {
  pqTwisterForgeProfileWidget *editor = profileEditor();
  if (!editor)
    return -1;
  const QVariantList values = editor->rows();
  for (int i = 0; rows && i < std::min(max, static_cast<int>(values.size())); ++i)
    rows[i] = values[i].toDouble();
  return static_cast<int>(values.size());
}

Q_DECL_EXPORT int twisterforge_gui_core_curve(double *xyz, int max) {
  pqTwisterForgeCoreSplineWidget *core = coreWidget();
  return core ? copyPoints(core->drawnCurve(), xyz, max) : -1;
}

Q_DECL_EXPORT int twisterforge_gui_core_points(double *xyz, int max) {
  pqTwisterForgeCoreSplineWidget *core = coreWidget();
  return core ? copyPoints(core->controlPoints(), xyz, max) : -1;
}

Q_DECL_EXPORT int twisterforge_gui_core_shown() {
  pqTwisterForgeCoreSplineWidget *core = coreWidget();
  return core ? (core->curveShown() ? 1 : 0) : -1;
}

Q_DECL_EXPORT int twisterforge_gui_core_message(char *buffer, int size) {
  pqTwisterForgeCoreSplineWidget *core = coreWidget();
  return core ? copyOut(core->message(), buffer, size) : -1;
}

Q_DECL_EXPORT int twisterforge_gui_view_pixel(double x, double y, double z, double *xy) {
  QObject *target = nullptr;
  pqRenderView *view = activeRenderView(&target);
  vtkRenderer *renderer = view ? view->getRenderViewProxy()->GetRenderer() : nullptr;
  if (!renderer || !renderer->GetRenderWindow() || !xy)
    return 0;
  renderer->SetWorldPoint(x, y, z, 1.0);
  renderer->WorldToDisplay();
  const double *d = renderer->GetDisplayPoint();
  // VTK's display y runs up from the bottom row; Qt's down from the top, in device-independent
  // pixels.
  const int height = renderer->GetRenderWindow()->GetSize()[1];
  double ratio = 1.0;
  if (auto *window = qobject_cast<QWindow *>(target))
    ratio = window->devicePixelRatio();
  else if (auto *widget = qobject_cast<QWidget *>(target))
    ratio = widget->devicePixelRatioF();
  xy[0] = d[0] / ratio;
  xy[1] = (height - 1 - d[1]) / ratio;
  // The same pixel on the screen (a picture of the screen).
  QPoint screen(static_cast<int>(std::lround(xy[0])), static_cast<int>(std::lround(xy[1])));
  if (auto *window = qobject_cast<QWindow *>(target))
    screen = window->mapToGlobal(screen);
  else if (auto *widget = qobject_cast<QWidget *>(target))
    screen = widget->mapToGlobal(screen);
  xy[2] = screen.x();
  xy[3] = screen.y();
  return 1;
}

Q_DECL_EXPORT int twisterforge_gui_core_move_handle(int index, double x, double y, double z,
                                                    int phase) {
  pqTwisterForgeCoreSplineWidget *core = coreWidget();
  return core && core->moveHandle(index, x, y, z, phase) ? 1 : 0;
}
}
