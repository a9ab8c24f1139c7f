// TwisterForge GUI: the plug-in's auto-start (ParaView calls onStartup when the plug-in is
// loaded into the GUI). It installs the display behaviour that styles a Tornado's outputs on
// its first Apply (pqTwisterForgeDisplayBehavior), the one that lets the particles catch up
// by themselves after an edit (pqTwisterForgeParticleFollower) and the units in the
// Properties panel's labels (pqTwisterForgePanelUnits).
#pragma once

#include <QObject>

class pqTwisterForgeStarter : public QObject {
  Q_OBJECT

public:
  explicit pqTwisterForgeStarter(QObject *parent = nullptr);
  ~pqTwisterForgeStarter() override;

  void onStartup();
  void onShutdown();

private:
  Q_DISABLE_COPY(pqTwisterForgeStarter)
};
