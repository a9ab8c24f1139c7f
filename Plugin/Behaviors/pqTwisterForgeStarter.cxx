#include "pqTwisterForgeStarter.h"

#include "pqTwisterForgeDisplayBehavior.h"

pqTwisterForgeStarter::pqTwisterForgeStarter(QObject *parent) : QObject(parent) {}

pqTwisterForgeStarter::~pqTwisterForgeStarter() = default;

void pqTwisterForgeStarter::onStartup() { new pqTwisterForgeDisplayBehavior(this); }

void pqTwisterForgeStarter::onShutdown() {}
