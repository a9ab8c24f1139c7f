// TwisterForge GUI: units in the Properties panel's labels ("Core Circulation (m²/s)").
// pvpython names a property by its XML label (the label's words without spaces), so the XML
// label cannot carry the unit: "Core Circulation (m²/s)" would make the attribute
// CoreCirculationm2s. Instead each property with a unit carries a hint
//   <Hints><PanelLabelUnit text="m²/s" /></Hints>
// (written for every scene key by twisterforge-keys from the unit in the key table,
// Kernels/Scene/SceneKeys.cpp, and by hand for the few other properties), and this behaviour
// appends it to the label ParaView's panel made from the XML label, once, when a panel
// (pqProxyWidget) of any proxy is first shown: the label beside the property's widget becomes
// "XML label (unit)". Nothing else of the panel changes (widgets, search, pvpython names).
#pragma once

#include <QObject>

class pqProxyWidget;

class pqTwisterForgePanelUnits : public QObject {
  Q_OBJECT

public:
  explicit pqTwisterForgePanelUnits(QObject *parent = nullptr);
  ~pqTwisterForgePanelUnits() override;

  /// Appends the units to the labels of the panel's properties that have a PanelLabelUnit
  /// hint; returns how many labels it changed. Safe to call again (a panel is done once).
  static int showUnits(pqProxyWidget *panel);

protected:
  bool eventFilter(QObject *object, QEvent *event) override;

private:
  Q_DISABLE_COPY(pqTwisterForgePanelUnits)
};
