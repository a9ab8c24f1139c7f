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
#include "pqProxyWidget.h"

#include <QAbstractButton>
#include <QAction>
#include <QApplication>
#include <QEventLoop>
#include <QGridLayout>
#include <QLabel>
#include <QLineEdit>
#include <QString>
#include <QTextDocumentFragment>
#include <QTimer>
#include <QStringList>
#include <QWidget>

#include <algorithm>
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
}
