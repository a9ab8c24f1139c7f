// TwisterForge GUI: responsive editing (Documentation/user-guide.md, "Responsive editing").
// With a Particle Time Budget an update brings the Core, Funnel, Glyphs, Profile and Terrain
// to the requested time first and the particles (debris, solids) only as far as the budget
// allows; the outputs then carry the field data Lagging = 1. This behaviour makes the GUI
// finish the picture by itself:
//  - a Tornado made in the GUI (Sources menu, File > Open) gets the GUI's budget,
//    kGuiBudget s, at creation (the XML default, which pvpython and pvbatch keep, is 0:
//    every output at the requested time);
//  - after a Tornado (or a TwisterForge Scene) updates, a single-shot timer (kInterval ms)
//    reads its state (the information property ParticleState: the field data's Lagging, Time,
//    ParticleProgress and ParticleShare, without gathering an output's data information);
//    while Lagging = 1 it asks for another update of the
//    same time (Resume Particles, then a render of the views showing it), which continues the
//    particles by at most the budget, until Lagging = 0. Between two such updates the GUI
//    handles input, so every edit stays responsive. The status bar says where the particles
//    are (in parts, Particle Parts: the share shown at the time); the progress bar's Abort
//    button is enabled while a Tornado is being followed.
// It stops (the particles stay where they are, Lagging = 1) when the user edits the
// properties (the source is modified; the next Apply starts again from that picture), on
// Abort (then Apply, a time change or Resume Particles starts it again), when the source is
// deleted, while the animation plays, and when an update it asked for did not bring the
// particles any further (their field data ParticleProgress did not grow: an error, an output
// hidden in every view): it never loops. A time
// change renders the new time, which it then follows instead.
#pragma once

#include <QObject>
#include <QPointer>

#include <map>

class QTimer;
class pqPipelineSource;
class pqServerManagerModelItem;
class vtkObject;

class pqTwisterForgeParticleFollower : public QObject {
  Q_OBJECT

public:
  explicit pqTwisterForgeParticleFollower(QObject *parent = nullptr);
  ~pqTwisterForgeParticleFollower() override;

  /// The Particle Time Budget (s) of a Tornado made in the GUI: an update blocks the GUI for
  /// about the core's run plus this, so the GUI answers a few times a second while the
  /// particles catch up, and each update still advances them by several frames.
  static constexpr double kGuiBudget = 0.25;
  /// The pause (ms) between an update and the next one this behaviour asks for.
  static constexpr int kInterval = 20;

private Q_SLOTS:
  void onSourceAdded(pqPipelineSource *source);
  void onSourceRemoved(pqPipelineSource *source);
  void onCreatedInGui(pqPipelineSource *source);
  void onDataUpdated(pqPipelineSource *source);
  void onModifiedStateChanged(pqServerManagerModelItem *item);
  void onPropertyPushed(vtkObject *proxy, unsigned long event, void *name);
  void onAbort();
  void onBeginPlay();
  void onEndPlay();
  void onTimeout();

private:
  struct Follow {
    QPointer<pqPipelineSource> source;
    QTimer *timer = nullptr;
    unsigned long observer = 0;
    bool held = false;       // stopped by Abort or for lack of progress, until the user asks
    bool stepped = false;    // coreTime and particleTime hold the state of our last request
    double coreTime = 0.0;   // the requested time (the Core's field data Time)
    double particleTime = 0.0;
    double progress = 0.0;   // the Particles' field data ParticleProgress (in parts, how far)
  };
  void step(Follow &follow);
  void reset(Follow &follow);
  void updateAbort();
  void onPlaying(bool playing);
  void message(const QString &text, int milliseconds = 0);

  std::map<pqPipelineSource *, Follow> Follows;
  bool Resuming = false; // inside our own Resume Particles request
  bool Playing = false;

  Q_DISABLE_COPY(pqTwisterForgeParticleFollower)
};
