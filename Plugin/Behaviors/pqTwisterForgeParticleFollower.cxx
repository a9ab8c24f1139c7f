#include "pqTwisterForgeParticleFollower.h"

#include "pqTwisterForgeDisplayBehavior.h"

#include "pqAnimationManager.h"
#include "pqAnimationScene.h"
#include "pqApplicationCore.h"
#include "pqCoreUtilities.h"
#include "pqDataRepresentation.h"
#include "pqObjectBuilder.h"
#include "pqOutputPort.h"
#include "pqPVApplicationCore.h"
#include "pqPipelineSource.h"
#include "pqProgressManager.h"
#include "pqServerManagerModel.h"
#include "pqView.h"

#include "vtkCommand.h"
#include "vtkSMProperty.h"
#include "vtkSMPropertyHelper.h"
#include "vtkSMSourceProxy.h"

#include <QMainWindow>
#include <QStatusBar>
#include <QTimer>

#include <cstring>
#include <set>

namespace {

// The source's last update as its information property ParticleState gives it (vtkTornadoSource
// GetParticleState: the numbers of the outputs' field data Lagging, Time, ParticleProgress and
// ParticleShare), pulled from the server: a few numbers, where an output's data information
// summarizes every array of every particle. False when the last update failed (empty outputs)
// or the proxy has no such property.
struct ParticleState {
  bool lagging = false;
  double coreTime = 0.0, particleTime = 0.0, progress = 0.0, share = 1.0;
};
bool particleState(vtkSMSourceProxy *proxy, ParticleState &state) {
  vtkSMProperty *property = proxy->GetProperty("ParticleState");
  if (!property)
    return false;
  proxy->UpdatePropertyInformation(property);
  vtkSMPropertyHelper helper(property);
  if (helper.GetNumberOfElements() < 6 || !(helper.GetAsDouble(0) > 0.5))
    return false;
  state.lagging = helper.GetAsDouble(1) > 0.5;
  state.coreTime = helper.GetAsDouble(2);
  state.particleTime = helper.GetAsDouble(3);
  state.progress = helper.GetAsDouble(4);
  state.share = helper.GetAsDouble(5);
  return true;
}

} // namespace

pqTwisterForgeParticleFollower::pqTwisterForgeParticleFollower(QObject *parent)
    : QObject(parent) {
  pqApplicationCore *core = pqApplicationCore::instance();
  pqServerManagerModel *model = core->getServerManagerModel();
  QObject::connect(model, &pqServerManagerModel::sourceAdded, this,
                   &pqTwisterForgeParticleFollower::onSourceAdded);
  QObject::connect(model, &pqServerManagerModel::preSourceRemoved, this,
                   &pqTwisterForgeParticleFollower::onSourceRemoved);
  for (pqPipelineSource *source : model->findItems<pqPipelineSource *>())
    this->onSourceAdded(source);
  // Made in the GUI (not by a script): the GUI's budget.
  pqObjectBuilder *builder = core->getObjectBuilder();
  QObject::connect(builder, &pqObjectBuilder::sourceCreated, this,
                   &pqTwisterForgeParticleFollower::onCreatedInGui);
  QObject::connect(builder,
                   QOverload<pqPipelineSource *, const QString &>::of(
                     &pqObjectBuilder::readerCreated),
                   this, [this](pqPipelineSource *reader, const QString &) {
                     this->onCreatedInGui(reader);
                   });
  QObject::connect(core->getProgressManager(), &pqProgressManager::abort, this,
                   &pqTwisterForgeParticleFollower::onAbort);
  // Not while the animation plays: it asks for every frame itself.
  if (pqPVApplicationCore *pv = pqPVApplicationCore::instance()) {
    pqAnimationManager *animation = pv->animationManager();
    auto watch = [this](pqAnimationScene *scene) {
      if (!scene)
        return;
      QObject::connect(scene, SIGNAL(beginPlay()), this, SLOT(onBeginPlay()), Qt::UniqueConnection);
      QObject::connect(scene, SIGNAL(endPlay()), this, SLOT(onEndPlay()), Qt::UniqueConnection);
    };
    if (animation) {
      watch(animation->getActiveScene());
      QObject::connect(animation, &pqAnimationManager::activeSceneChanged, this, watch);
    }
  }
}

pqTwisterForgeParticleFollower::~pqTwisterForgeParticleFollower() {
  for (auto &entry : this->Follows)
    if (entry.second.source && entry.second.observer)
      entry.second.source->getProxy()->RemoveObserver(entry.second.observer);
}

void pqTwisterForgeParticleFollower::onSourceAdded(pqPipelineSource *source) {
  if (!pqTwisterForgeDisplayBehavior::isTornado(source) || this->Follows.count(source))
    return;
  Follow &follow = this->Follows[source];
  follow.source = source;
  follow.timer = new QTimer(this);
  follow.timer->setSingleShot(true);
  follow.timer->setInterval(kInterval);
  follow.timer->setProperty("tfSource", QVariant::fromValue<QObject *>(source));
  QObject::connect(follow.timer, &QTimer::timeout, this,
                   &pqTwisterForgeParticleFollower::onTimeout);
  QObject::connect(source, QOverload<pqPipelineSource *>::of(&pqPipelineSource::dataUpdated), this,
                   &pqTwisterForgeParticleFollower::onDataUpdated);
  QObject::connect(source, &pqProxy::modifiedStateChanged, this,
                   &pqTwisterForgeParticleFollower::onModifiedStateChanged);
  // A property pushed (Apply, Resume Particles clicked, a script's edit): the user asks again.
  follow.observer = pqCoreUtilities::connect(source->getProxy(), vtkCommand::UpdatePropertyEvent,
                                             this, SLOT(onPropertyPushed(vtkObject *, unsigned long, void *)));
}

void pqTwisterForgeParticleFollower::onSourceRemoved(pqPipelineSource *source) {
  auto it = this->Follows.find(source);
  if (it == this->Follows.end())
    return;
  it->second.timer->stop();
  it->second.timer->deleteLater();
  if (it->second.observer)
    source->getProxy()->RemoveObserver(it->second.observer);
  this->Follows.erase(it);
  this->updateAbort();
}

void pqTwisterForgeParticleFollower::onCreatedInGui(pqPipelineSource *source) {
  if (!pqTwisterForgeDisplayBehavior::isTornado(source))
    return;
  vtkSMProxy *proxy = source->getProxy();
  if (!proxy->GetProperty("ParticleTimeBudget") ||
      vtkSMPropertyHelper(proxy, "ParticleTimeBudget").GetAsDouble() != 0.0)
    return;
  vtkSMPropertyHelper(proxy, "ParticleTimeBudget").Set(kGuiBudget);
  proxy->UpdateVTKObjects();
}

void pqTwisterForgeParticleFollower::onDataUpdated(pqPipelineSource *source) {
  auto it = this->Follows.find(source);
  if (it != this->Follows.end())
    it->second.timer->start(); // (re)starts: the check comes after the render settles
}

void pqTwisterForgeParticleFollower::onModifiedStateChanged(pqServerManagerModelItem *item) {
  auto *source = qobject_cast<pqPipelineSource *>(item);
  auto it = this->Follows.find(source);
  if (it == this->Follows.end())
    return;
  if (source->modifiedState() == pqProxy::UNMODIFIED)
    this->reset(it->second); // applied: a new picture, followed from its first update
  else
    it->second.timer->stop(); // an edit in progress: leave the particles where they are
  this->updateAbort();
}

void pqTwisterForgeParticleFollower::onPropertyPushed(vtkObject *proxy, unsigned long, void *) {
  if (this->Resuming)
    return;
  for (auto &entry : this->Follows)
    if (entry.second.source && entry.second.source->getProxy() == proxy)
      this->reset(entry.second);
}

void pqTwisterForgeParticleFollower::onAbort() {
  bool any = false;
  for (auto &entry : this->Follows) {
    Follow &follow = entry.second;
    if (!follow.source || (!follow.timer->isActive() && !follow.stepped))
      continue;
    follow.timer->stop();
    follow.held = true;
    any = true;
    // Where it was stopped: a later update of another time (a time step) starts it again.
    ParticleState state;
    follow.stepped = particleState(follow.source->getSourceProxy(), state);
    follow.coreTime = state.coreTime;
    follow.particleTime = state.particleTime;
    follow.progress = state.progress;
  }
  if (any)
    this->message(tr("TwisterForge: the particles stay where they are (Abort); Resume Particles, "
                     "a time step or Apply continues them."));
  this->updateAbort();
}

void pqTwisterForgeParticleFollower::onBeginPlay() { this->onPlaying(true); }

void pqTwisterForgeParticleFollower::onEndPlay() { this->onPlaying(false); }

void pqTwisterForgeParticleFollower::onPlaying(bool playing) {
  this->Playing = playing;
  if (!playing)
    for (auto &entry : this->Follows)
      entry.second.timer->start(); // the last frame played may be lagging
}

void pqTwisterForgeParticleFollower::onTimeout() {
  auto *source = qobject_cast<pqPipelineSource *>(
    this->sender() ? this->sender()->property("tfSource").value<QObject *>() : nullptr);
  auto it = this->Follows.find(source);
  if (it != this->Follows.end() && it->second.source)
    this->step(it->second);
  this->updateAbort();
}

void pqTwisterForgeParticleFollower::reset(Follow &follow) {
  follow.held = false;
  follow.stepped = false;
}

void pqTwisterForgeParticleFollower::step(Follow &follow) {
  pqPipelineSource *source = follow.source;
  if (this->Playing || source->modifiedState() != pqProxy::UNMODIFIED)
    return;
  vtkSMSourceProxy *proxy = source->getSourceProxy();
  ParticleState state;
  if (!particleState(proxy, state) || !state.lagging) {
    if (follow.stepped)
      this->message(tr("TwisterForge: the particles are at the current time."), 4000);
    follow.stepped = false;
    return; // complete (or an error: empty outputs), nothing to follow
  }
  const double coreTime = state.coreTime, particleTime = state.particleTime,
               progress = state.progress, share = state.share;
  if (follow.stepped && coreTime != follow.coreTime)
    this->reset(follow); // another time asked for (the time changed): follow that one
  if (follow.held)
    return;
  // (In parts the particles shown may stay at the time while the next part advances: the
  // progress says how far they all are.)
  if (follow.stepped && !(progress > follow.progress)) {
    // Our last request did not bring them further (an error, every output hidden): stop.
    follow.held = true;
    this->message(tr("TwisterForge: the particles did not advance (t = %1 s of %2 s); "
                     "Resume Particles tries again.")
                    .arg(particleTime)
                    .arg(coreTime));
    return;
  }
  // The views that show one of its outputs: rendering them updates it.
  std::set<pqView *> views;
  for (int port = 0; port < source->getNumberOfOutputPorts(); ++port)
    for (pqDataRepresentation *repr : source->getOutputPort(port)->getRepresentations(nullptr))
      if (repr->getView() && repr->isVisible())
        views.insert(repr->getView());
  if (views.empty())
    return;
  follow.stepped = true;
  follow.coreTime = coreTime;
  follow.particleTime = particleTime;
  follow.progress = progress;
  if (share < 1.0 && particleTime == coreTime)
    this->message(tr("TwisterForge: %1 % of the particles at t = %2 s, the others on their way "
                     "(Abort stops them)")
                    .arg(qRound(100.0 * share))
                    .arg(coreTime));
  else
    this->message(tr("TwisterForge: particles at t = %1 s of %2 s (Abort stops them)")
                    .arg(particleTime)
                    .arg(coreTime));
  // The source continues from where its particles are (marks its outputs out of date)...
  this->Resuming = true;
  proxy->InvokeCommand("ResumeParticles");
  this->Resuming = false;
  // ...and the views ask for the same time again.
  for (pqView *view : views)
    view->render();
}

void pqTwisterForgeParticleFollower::updateAbort() {
  bool following = false;
  for (const auto &entry : this->Follows)
    following = following || (entry.second.stepped && !entry.second.held);
  pqApplicationCore::instance()->getProgressManager()->setEnableAbort(following);
}

void pqTwisterForgeParticleFollower::message(const QString &text, int milliseconds) {
  if (auto *window = qobject_cast<QMainWindow *>(pqCoreUtilities::mainWidget()))
    window->statusBar()->showMessage(text, milliseconds);
}
