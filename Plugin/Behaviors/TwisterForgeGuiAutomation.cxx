// TwisterForge GUI automation: two C entry points for scripts that drive the GUI from its own
// Python (paraview --script, Testing/GUI/), which has no Qt bindings. Through ctypes:
//   lib = ctypes.CDLL(plugin_path)     # the loaded plug-in: the same library, not a copy
//   lib.twisterforge_gui_activate(b"TwisterForgeApplyProfilePreset")
// twisterforge_gui_activate(name) finds the QAction or the button of that object name in the
// GUI's widgets (toolbars, menus, panels) and triggers / clicks it, as a user's click does;
// it returns 1 when it did, 0 when no enabled one was found.
// twisterforge_gui_describe(name, buffer, size) writes "text|where" for the QAction of that
// object name (its text and the object names of the widgets showing it: a toolbar, a menu)
// ("NAME (hidden)" for a widget not shown) and returns its length, or -1 when there is none.
#include <QAbstractButton>
#include <QAction>
#include <QApplication>
#include <QString>
#include <QStringList>
#include <QWidget>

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
  return 0;
}

Q_DECL_EXPORT int twisterforge_gui_describe(const char *name, char *buffer, int size) {
  QStringList where;
  QAction *action = findAction(QString::fromUtf8(name), &where);
  if (!action || !buffer || size <= 0)
    return -1;
  const QByteArray text = (action->text() + "|" + where.join(",")).toUtf8();
  const int n = std::min(size - 1, text.size());
  std::memcpy(buffer, text.constData(), static_cast<std::size_t>(n));
  buffer[n] = '\0';
  return n;
}
}
