// TwisterForge GUI: the TwisterForge toolbar (object name "TwisterForge"; Documentation/
// user-guide.md, "Funnel profiles"), its button showing its text.
//
// Apply Profile Preset (object name "TwisterForgeApplyProfilePreset") fills the selected
// Tornado's Keyframes table with the points of the Funnel Profile Preset picked in its
// Properties panel (with its Funnel Preset Height and Funnel Preset Base Radius; picked
// values count before Apply), then sets Funnel Profile Preset back to keyframes, so that the
// table's rows are in effect and can be edited. The rows are the engine's own for that preset
// (tf::presetProfile: one keyframe at t = 0), so the funnel looks the same before and after.
#pragma once

#include <QToolBar>

class pqPipelineSource;
class QAction;

class pqTwisterForgeToolBar : public QToolBar {
  Q_OBJECT

public:
  explicit pqTwisterForgeToolBar(QWidget *parent = nullptr);

  /// Apply Profile Preset on this Tornado: returns the number of Keyframes rows written, or
  /// 0 (with a warning in the Output Messages) when the Profile Preset is keyframes or the
  /// preset's height or base radius is out of range.
  static int applyProfilePreset(pqPipelineSource *tornado);

private Q_SLOTS:
  void onApplyProfilePreset();
  void updateEnabled();

private:
  QAction *ApplyProfilePreset;
  Q_DISABLE_COPY(pqTwisterForgeToolBar)
};
