#include "pqTwisterForgePanelUnits.h"

#include "pqPropertyWidget.h"
#include "pqProxyWidget.h"

#include "vtkPVXMLElement.h"
#include "vtkSMProperty.h"
#include "vtkSMProxy.h"

#include <QApplication>
#include <QEvent>
#include <QGridLayout>
#include <QLabel>

pqTwisterForgePanelUnits::pqTwisterForgePanelUnits(QObject *parent) : QObject(parent) {
  // A panel is built whole before it is first shown (pqProxyWidget's constructor).
  QApplication::instance()->installEventFilter(this);
}

pqTwisterForgePanelUnits::~pqTwisterForgePanelUnits() {
  if (QApplication::instance())
    QApplication::instance()->removeEventFilter(this);
}

bool pqTwisterForgePanelUnits::eventFilter(QObject *object, QEvent *event) {
  if (event->type() == QEvent::Show)
    if (auto *panel = qobject_cast<pqProxyWidget *>(object))
      showUnits(panel);
  return QObject::eventFilter(object, event);
}

int pqTwisterForgePanelUnits::showUnits(pqProxyWidget *panel) {
  static const char *done = "TwisterForgeUnitsShown";
  if (!panel || panel->property(done).toBool())
    return 0;
  panel->setProperty(done, true);
  auto *grid = qobject_cast<QGridLayout *>(panel->layout());
  if (!grid || !panel->proxy())
    return 0;
  int changed = 0;
  for (int i = 0; i < grid->count(); ++i) {
    auto *widget = qobject_cast<pqPropertyWidget *>(grid->itemAt(i)->widget());
    vtkSMProperty *property = widget ? widget->property() : nullptr;
    vtkPVXMLElement *hints = property ? property->GetHints() : nullptr;
    vtkPVXMLElement *unit = hints ? hints->FindNestedElementByName("PanelLabelUnit") : nullptr;
    const char *text = unit ? unit->GetAttribute("text") : nullptr;
    if (!text || !*text || !property->GetXMLLabel())
      continue;
    // The label is the widget's neighbour in the grid's first column (pqProxyWidget puts a
    // property's label at (row, 0) and its widget at (row, 1)).
    int row = 0, column = 0, rows = 0, columns = 0;
    grid->getItemPosition(i, &row, &column, &rows, &columns);
    QLayoutItem *left = column == 1 ? grid->itemAtPosition(row, 0) : nullptr;
    auto *label = qobject_cast<QLabel *>(left ? left->widget() : nullptr);
    if (!label)
      continue;
    label->setText(QString("<p>%1 (%2)</p>")
                     .arg(QString::fromUtf8(property->GetXMLLabel()).toHtmlEscaped(),
                          QString::fromUtf8(text).toHtmlEscaped()));
    ++changed;
  }
  return changed;
}
