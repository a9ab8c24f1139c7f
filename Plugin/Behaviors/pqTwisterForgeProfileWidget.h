// TwisterForge GUI: the profile-curve editor of the funnel keyframes (the Properties panel's
// widget of FunnelKeyframes, panel_widget="twisterforge_profile_editor").
//
// It edits the same property as the table of (time, z, r) rows (rows of one time are one
// keyframe's profile r = f(z), Documentation/theory.md §3.1, §3.2): the table stays, below the
// plot, as the advanced view (shown with the panel's gear or the Table button), so Apply, Save
// Scene, pvpython and ParaView's undo see one value. The plot draws what the ENGINE evaluates:
// the picked keyframe's curve is tf::ProfileSpline::radius (its C¹ continuation beyond the end
// points dashed), the blend at the current animation time tf::ProfileKeyframes::radius, the
// neighbouring keyframe as a faint ghost; z vertical, r horizontal, in metres, equal aspect
// optional. Every edit is checked with the engine's rules (tf::validateFunnelKeyframes): a drag
// that would break one stops at the limit (bisection between the last valid position and the
// mouse) and the widget shows the engine's message. The presets are tf::presetProfile's.
// Only the editor is linked to the property; the table edits the editor's rows.
#pragma once

#include "pqPropertyWidget.h"

#include "Funnel/ProfileKeyframes.h"
#include "Vec.h"

#include <QPointer>
#include <QVariantList>

#include <vector>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;
class pqScalarValueListPropertyWidget;
class pqTwisterForgeKeyframeStrip;
class pqTwisterForgeProfilePlot;
class vtkEventQtSlotConnect;
class vtkSMProperty;

class pqTwisterForgeProfileWidget : public pqPropertyWidget {
  Q_OBJECT
  Q_PROPERTY(QVariantList rows READ rows WRITE setRows NOTIFY rowsChanged)
  typedef pqPropertyWidget Superclass;

public:
  using Keyframe = tf::ProfileKeyframes::Keyframe;

  pqTwisterForgeProfileWidget(vtkSMProxy *proxy, vtkSMProperty *property,
                              QWidget *parent = nullptr);
  ~pqTwisterForgeProfileWidget() override;

  /// The property's value: (time, z, r) rows, flattened.
  QVariantList rows() const;
  void setRows(const QVariantList &rows);

  void updateWidget(bool showingAdvanced) override;

  // What the editor shows (used by the plot and the strip, and by the GUI tests through
  // TwisterForgeGuiAutomation.cxx).
  const std::vector<Keyframe> &keyframes() const { return this->Keyframes; }
  int pickedKeyframe() const { return this->Picked; }
  int selectedPoint() const { return this->Selected; }
  QString message() const;
  /// The current animation time (the time keeper's).
  double currentTime() const;
  /// The curves last drawn, as (z, r) samples in metres: 0 the picked keyframe's, 1 the blend
  /// at the current time, 2 the ghost (empty when not drawn).
  const std::vector<tf::Vec2> &drawnCurve(int which) const;
  /// The plot's pixel of (z, r) in the plot widget's coordinates, and the inverse.
  QPointF pixelOf(double z, double r) const;
  tf::Vec2 valueAt(const QPointF &pixel) const;
  QWidget *plotWidget() const;
  QWidget *stripWidget() const;
  /// The strip's pixel of keyframe time t.
  QPointF stripPixelOf(double t) const;

public Q_SLOTS:
  void pickKeyframe(int index);
  /// A keyframe at the current animation time (its points the blend there), or after the last.
  void addKeyframe();
  void duplicateKeyframe();
  void deleteKeyframe();
  /// Moves the picked keyframe to time t (refused, with the reason, when the times would not
  /// increase).
  void setKeyframeTime(double t);
  /// The picked keyframe's points become the preset's (tf::presetProfile).
  void applyPreset();

Q_SIGNALS:
  void rowsChanged();

private:
  friend class pqTwisterForgeProfilePlot;
  friend class pqTwisterForgeKeyframeStrip;

  /// The engine's verdict on a set of keyframes: empty when valid, else its message.
  static QString check(const std::vector<Keyframe> &keyframes);
  /// Replaces the keyframes when valid (then emits rowsChanged); else keeps them and says why.
  bool tryEdit(const std::vector<Keyframe> &edited, const QString &what);
  /// Moves point `point` of the picked keyframe toward `target`, stopping at the last valid
  /// position on the way (bisection); returns false when it stopped short.
  bool dragPointTo(int point, const tf::Vec2 &target);
  bool dragTimeTo(double t);
  void setMessage(const QString &text, bool problem);
  void updateViewRange();
  void updateControls();
  /// The table shows the editor's rows.
  void updateTable();

private Q_SLOTS:
  void updatePresetNotice();
  void onTimeChanged();

private:

  std::vector<Keyframe> Keyframes;
  int Picked = 0;
  int Selected = -1;  ///< the selected point of the picked keyframe (Delete removes it)
  bool Dragging = false;
  double ZLo = 0.0, ZHi = 1.0, RHi = 1.0; ///< the plot's range (m)
  mutable std::vector<tf::Vec2> Drawn[3];

  pqTwisterForgeProfilePlot *Plot = nullptr;
  pqTwisterForgeKeyframeStrip *Strip = nullptr;
  QLabel *Message = nullptr;
  QLabel *Legend = nullptr;
  QLabel *PresetNotice = nullptr;
  QCheckBox *EqualAspect = nullptr;
  QComboBox *Preset = nullptr;
  QDoubleSpinBox *PresetHeight = nullptr;
  QDoubleSpinBox *PresetRadius = nullptr;
  QDoubleSpinBox *Time = nullptr;
  QPushButton *TableButton = nullptr;
  pqScalarValueListPropertyWidget *Table = nullptr;
  bool ShowingAdvanced = false;
  vtkEventQtSlotConnect *Observer = nullptr;
};
