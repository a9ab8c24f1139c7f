#include "pqTwisterForgeStarter.h"

#include "pqTwisterForgeDisplayBehavior.h"
#include "pqTwisterForgePanelUnits.h"
#include "pqTwisterForgeParticleFollower.h"

pqTwisterForgeStarter::pqTwisterForgeStarter(QObject *parent) : QObject(parent) {}

pqTwisterForgeStarter::~pqTwisterForgeStarter() = default;

void pqTwisterForgeStarter::onStartup() {
  new pqTwisterForgeDisplayBehavior(this);
  new pqTwisterForgeParticleFollower(this);
  new pqTwisterForgePanelUnits(this);
}

void pqTwisterForgeStarter::onShutdown() {}
