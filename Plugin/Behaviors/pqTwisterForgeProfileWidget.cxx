// The engine's scene rules first: its settings have a member named emit, Qt's keyword macro.
#include "Scene/Scene.h"

#include "pqTwisterForgeProfileWidget.h"

#include "pqActiveObjects.h"
#include "pqPropertiesPanel.h"
#include "pqScalarValueListPropertyWidget.h"
#include "pqServer.h"
#include "pqTimeKeeper.h"

#include "vtkCommand.h"
#include "vtkEventQtSlotConnect.h"
#include "vtkSMIntVectorProperty.h"
#include "vtkSMPropertyHelper.h"
#include "vtkSMProxy.h"

#include "Error.h"
#include "Funnel/ProfilePresets.h"
#include "Funnel/ProfileSpline.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QKeyEvent>
#include <QLabel>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QPushButton>
#include <QStringList>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>
#include <limits>

namespace {

constexpr int kCurveSamples = 201;  ///< samples of each drawn curve over the plot's z range
constexpr double kPickPixels = 8.0; ///< how near a click must be to a point to take it
constexpr int kBisections = 40;     ///< steps of the search for the limit of a drag

const QColor kKeyframeColour(31, 119, 180);
const QColor kBlendColour(230, 120, 20);
const QColor kGhostColour(120, 120, 120, 90);
const QColor kProblemColour(190, 30, 30);

QString metres(double v) { return QString::number(v, 'g', 4) + " m"; }
QString seconds(double v) { return QString::number(v, 'g', 4) + " s"; }

/// A step of 1, 2 or 5 × 10^k giving about `count` intervals over `span`.
double niceStep(double span, int count) {
  if (!(span > 0.0) || !std::isfinite(span))
    return 1.0;
  const double raw = span / std::max(1, count);
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / power;
  return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * power;
}

/// Samples (z, f(z)) of a function over [z0, z1].
template <class F> std::vector<tf::Vec2> sampleCurve(double z0, double z1, F f) {
  std::vector<tf::Vec2> out;
  out.reserve(kCurveSamples);
  for (int k = 0; k < kCurveSamples; ++k) {
    const double z = k + 1 == kCurveSamples ? z1 : z0 + (z1 - z0) * k / (kCurveSamples - 1);
    out.emplace_back(z, f(z));
  }
  return out;
}

} // namespace

// ---------------------------------------------------------------------------------------------
// The plot: r horizontal, z vertical.
class pqTwisterForgeProfilePlot : public QWidget {
public:
  explicit pqTwisterForgeProfilePlot(pqTwisterForgeProfileWidget *owner)
      : QWidget(owner), Owner(owner) {
    this->setObjectName("TwisterForgeProfilePlot");
    this->setMinimumHeight(320);
    this->setFocusPolicy(Qt::ClickFocus);
    this->setMouseTracking(false);
    this->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
    this->setToolTip(tr("Drag a point; click to add one; right-click or Delete removes one"));
  }

  QRectF area() const {
    return QRectF(54.0, 10.0, std::max(10.0, this->width() - 64.0),
                  std::max(10.0, this->height() - 46.0));
  }

  /// Pixels per metre along r and z, and the z at the plot's vertical centre.
  void scales(double &sr, double &sz, double &zMid) const {
    const QRectF a = this->area();
    const pqTwisterForgeProfileWidget *o = this->Owner;
    sr = a.width() / o->RHi;
    sz = a.height() / (o->ZHi - o->ZLo);
    if (o->EqualAspect && o->EqualAspect->isChecked())
      sr = sz = std::min(sr, sz);
    zMid = 0.5 * (o->ZLo + o->ZHi);
  }

  QPointF pixelOf(double z, double r) const {
    double sr, sz, zMid;
    this->scales(sr, sz, zMid);
    const QRectF a = this->area();
    return QPointF(a.left() + r * sr, a.center().y() - (z - zMid) * sz);
  }

  tf::Vec2 valueAt(const QPointF &p) const {
    double sr, sz, zMid;
    this->scales(sr, sz, zMid);
    const QRectF a = this->area();
    return tf::Vec2(zMid + (a.center().y() - p.y()) / sz, (p.x() - a.left()) / sr);
  }

  /// The point of the picked keyframe under the pixel, or -1.
  int pointAt(const QPointF &p) const {
    const auto &kf = this->Owner->Keyframes;
    if (kf.empty())
      return -1;
    const auto &points = kf[static_cast<std::size_t>(this->Owner->Picked)].points;
    int best = -1;
    double bestDistance = kPickPixels;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const QPointF q = this->pixelOf(points[i].x, points[i].y);
      const double d = std::hypot(q.x() - p.x(), q.y() - p.y());
      if (d <= bestDistance) {
        bestDistance = d;
        best = static_cast<int>(i);
      }
    }
    return best;
  }

protected:
  void paintEvent(QPaintEvent *) override;

  void mousePressEvent(QMouseEvent *event) override {
    pqTwisterForgeProfileWidget *o = this->Owner;
    if (o->Keyframes.empty())
      return;
    const int hit = this->pointAt(event->localPos());
    auto edited = o->Keyframes;
    auto &points = edited[static_cast<std::size_t>(o->Picked)].points;
    if (event->button() == Qt::RightButton) {
      if (hit >= 0)
        this->removePoint(hit);
      return;
    }
    if (event->button() != Qt::LeftButton)
      return;
    if (hit >= 0) {
      o->Selected = hit;
      o->Dragging = true;
      o->setMessage(pqTwisterForgeProfileWidget::tr("Point %1: z = %2, r = %3")
                      .arg(hit)
                      .arg(metres(points[static_cast<std::size_t>(hit)].x))
                      .arg(metres(points[static_cast<std::size_t>(hit)].y)),
                    false);
      this->update();
      return;
    }
    // A click off the points adds one there, in z order.
    const tf::Vec2 v = this->valueAt(event->localPos());
    const auto at = std::lower_bound(points.begin(), points.end(), v.x,
                                     [](const tf::Vec2 &p, double z) { return p.x < z; });
    const int index = static_cast<int>(at - points.begin());
    points.insert(at, v);
    if (o->tryEdit(edited, pqTwisterForgeProfileWidget::tr("Point %1 added at z = %2, r = %3")
                             .arg(index)
                             .arg(metres(v.x))
                             .arg(metres(v.y)))) {
      o->Selected = index;
      o->Dragging = true;
    }
    this->update();
  }

  void mouseMoveEvent(QMouseEvent *event) override {
    pqTwisterForgeProfileWidget *o = this->Owner;
    if (o->Dragging && o->Selected >= 0)
      o->dragPointTo(o->Selected, this->valueAt(event->localPos()));
  }

  void mouseReleaseEvent(QMouseEvent *) override {
    pqTwisterForgeProfileWidget *o = this->Owner;
    if (o->Dragging) {
      o->Dragging = false;
      o->updateViewRange();
      o->onTimeChanged(); // redraws the plot and the strip
    }
  }

  bool event(QEvent *event) override {
    // Delete and Backspace remove the selected point, before any shortcut of the GUI on those
    // keys (Edit > Delete would delete the Tornado).
    if (event->type() == QEvent::ShortcutOverride) {
      const int key = static_cast<QKeyEvent *>(event)->key();
      if ((key == Qt::Key_Delete || key == Qt::Key_Backspace) && this->Owner->Selected >= 0) {
        event->accept();
        return true;
      }
    }
    return QWidget::event(event);
  }

  void keyPressEvent(QKeyEvent *event) override {
    if ((event->key() == Qt::Key_Delete || event->key() == Qt::Key_Backspace) &&
        this->Owner->Selected >= 0) {
      this->removePoint(this->Owner->Selected);
      return;
    }
    QWidget::keyPressEvent(event);
  }

private:
  void removePoint(int index) {
    pqTwisterForgeProfileWidget *o = this->Owner;
    auto edited = o->Keyframes;
    auto &points = edited[static_cast<std::size_t>(o->Picked)].points;
    if (index < 0 || index >= static_cast<int>(points.size()))
      return;
    points.erase(points.begin() + index);
    if (o->tryEdit(edited, pqTwisterForgeProfileWidget::tr("Point %1 removed").arg(index))) {
      o->Selected = -1;
      o->updateViewRange();
    }
    this->update();
  }

  pqTwisterForgeProfileWidget *Owner;
};

void pqTwisterForgeProfilePlot::paintEvent(QPaintEvent *) {
  pqTwisterForgeProfileWidget *o = this->Owner;
  QPainter painter(this);
  painter.setRenderHint(QPainter::Antialiasing, true);
  painter.fillRect(this->rect(), this->palette().base());
  const QRectF a = this->area();

  // Axes and grid, in metres: what is visible (equal aspect widens one of the ranges).
  const tf::Vec2 lo = this->valueAt(a.bottomLeft()), hi = this->valueAt(a.topRight());
  QPen grid(this->palette().color(QPalette::Mid));
  grid.setWidthF(0.5);
  QPen axis(this->palette().color(QPalette::Text));
  painter.setFont(this->font());
  const QFontMetrics metrics(this->font());
  const double rStep = niceStep(hi.y - lo.y, 5);
  for (double r = std::ceil(lo.y / rStep) * rStep; r <= hi.y + 1e-9 * rStep; r += rStep) {
    const double x = this->pixelOf(0.0, r).x();
    painter.setPen(grid);
    painter.drawLine(QPointF(x, a.top()), QPointF(x, a.bottom()));
    painter.setPen(axis);
    const QString label = QString::number(r, 'g', 4);
    painter.drawText(QPointF(x - metrics.horizontalAdvance(label) / 2.0,
                             a.bottom() + metrics.ascent() + 3),
                     label);
  }
  const double zStep = niceStep(hi.x - lo.x, 6);
  for (double z = std::ceil(lo.x / zStep) * zStep; z <= hi.x + 1e-9 * zStep; z += zStep) {
    const double y = this->pixelOf(z, 0.0).y();
    painter.setPen(grid);
    painter.drawLine(QPointF(a.left(), y), QPointF(a.right(), y));
    painter.setPen(axis);
    const QString label = QString::number(z, 'g', 4);
    painter.drawText(QPointF(a.left() - metrics.horizontalAdvance(label) - 4,
                             y + metrics.ascent() / 2.0 - 1),
                     label);
  }
  painter.setPen(axis);
  painter.drawRect(a);
  const QString rTitle = pqTwisterForgeProfileWidget::tr("r (m)");
  painter.drawText(QPointF(a.center().x() - metrics.horizontalAdvance(rTitle) / 2.0,
                           this->height() - 4.0),
                   rTitle);
  painter.save();
  painter.translate(12.0, a.center().y());
  painter.rotate(-90.0);
  const QString zTitle = pqTwisterForgeProfileWidget::tr("z (m)");
  painter.drawText(QPointF(-metrics.horizontalAdvance(zTitle) / 2.0, 0.0), zTitle);
  painter.restore();

  if (o->Keyframes.empty())
    return;
  painter.setClipRect(a);
  auto polyline = [this](const std::vector<tf::Vec2> &curve, std::size_t from, std::size_t to) {
    QPainterPath path;
    for (std::size_t i = from; i < to; ++i) {
      const QPointF p = this->pixelOf(curve[i].x, curve[i].y);
      if (i == from)
        path.moveTo(p);
      else
        path.lineTo(p);
    }
    return path;
  };
  auto stroke = [&painter](const QPainterPath &path, const QColor &colour, double width,
                           Qt::PenStyle style) {
    QPen pen(colour);
    pen.setWidthF(width);
    pen.setStyle(style);
    painter.setPen(pen);
    painter.setBrush(Qt::NoBrush);
    painter.drawPath(path);
  };

  // The ghost (the neighbouring keyframe), the blend at the current time, the picked keyframe.
  const std::vector<tf::Vec2> &ghost = o->drawnCurve(2);
  if (!ghost.empty())
    stroke(polyline(ghost, 0, ghost.size()), kGhostColour, 1.5, Qt::SolidLine);
  const std::vector<tf::Vec2> &blend = o->drawnCurve(1);
  if (!blend.empty())
    stroke(polyline(blend, 0, blend.size()), kBlendColour, 2.0, Qt::DashLine);
  const std::vector<tf::Vec2> &curve = o->drawnCurve(0);
  const auto &points = o->Keyframes[static_cast<std::size_t>(o->Picked)].points;
  if (!curve.empty()) {
    // Solid over the control points' span, dashed where the engine continues it (theory.md
    // §3.1: the C¹ extension beyond the end points).
    const double z0 = points.front().x, z1 = points.back().x;
    std::size_t first = 0, last = curve.size();
    while (first < curve.size() && curve[first].x < z0)
      ++first;
    while (last > first && curve[last - 1].x > z1)
      --last;
    if (first > 0)
      stroke(polyline(curve, 0, std::min(first + 1, curve.size())), kKeyframeColour, 1.5,
             Qt::DotLine);
    if (last < curve.size())
      stroke(polyline(curve, last > 0 ? last - 1 : 0, curve.size()), kKeyframeColour, 1.5,
             Qt::DotLine);
    if (last > first)
      stroke(polyline(curve, first, last), kKeyframeColour, 2.5, Qt::SolidLine);
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const bool selected = static_cast<int>(i) == o->Selected;
    painter.setPen(QPen(selected ? kProblemColour : kKeyframeColour, selected ? 2.5 : 1.5));
    painter.setBrush(selected ? QColor(255, 220, 200) : QColor(Qt::white));
    painter.drawEllipse(this->pixelOf(points[i].x, points[i].y), 5.0, 5.0);
  }

  // The legend, under the plot (a label: it hides nothing of the curves).
  auto entry = [](const QColor &colour, const char *line, const QString &text) {
    return QString("<span style=\"color:%1\"><b>%2</b></span>&nbsp;%3")
      .arg(colour.name(), line, text.toHtmlEscaped().replace(" ", "&nbsp;"));
  };
  const auto &picked = o->Keyframes[static_cast<std::size_t>(o->Picked)];
  QStringList legend;
  legend << entry(kKeyframeColour, "&#9473;&#9473;",
                  pqTwisterForgeProfileWidget::tr("keyframe %1, t = %2")
                    .arg(o->Picked)
                    .arg(seconds(picked.time)));
  if (!blend.empty())
    legend << entry(kBlendColour, "&#9548;&#9548;",
                    pqTwisterForgeProfileWidget::tr("blend, t = %1")
                      .arg(seconds(o->currentTime())));
  if (!ghost.empty()) {
    const int g = o->Picked + 1 < static_cast<int>(o->Keyframes.size()) ? o->Picked + 1
                                                                          : o->Picked - 1;
    legend << entry(kGhostColour.darker(150), "&#9473;&#9473;",
                    pqTwisterForgeProfileWidget::tr("keyframe %1, t = %2")
                      .arg(g)
                      .arg(seconds(o->Keyframes[static_cast<std::size_t>(g)].time)));
  }
  const QString text = legend.join(" &nbsp; ");
  if (o->Legend->text() != text)
    o->Legend->setText(text);
}

// ---------------------------------------------------------------------------------------------
// The strip of keyframe times under the plot.
class pqTwisterForgeKeyframeStrip : public QWidget {
public:
  explicit pqTwisterForgeKeyframeStrip(pqTwisterForgeProfileWidget *owner)
      : QWidget(owner), Owner(owner) {
    this->setObjectName("TwisterForgeKeyframeStrip");
    this->setFixedHeight(44);
    this->setToolTip(tr("The keyframe times: click one to edit it, drag it to move it in time; "
                        "the red line is the current animation time"));
  }

  void range(double &t0, double &t1) const {
    if (this->Frozen) {
      t0 = this->T0;
      t1 = this->T1;
      return;
    }
    const auto &kf = this->Owner->Keyframes;
    t0 = kf.empty() ? 0.0 : kf.front().time;
    t1 = kf.empty() ? 1.0 : kf.back().time;
    const double now = this->Owner->currentTime();
    if (std::isfinite(now)) {
      t0 = std::min(t0, now);
      t1 = std::max(t1, now);
    }
    const double pad = t1 > t0 ? 0.08 * (t1 - t0) : 1.0;
    t0 -= pad;
    t1 += pad;
  }

  QPointF pixelOf(double t) const {
    double t0, t1;
    this->range(t0, t1);
    return QPointF(54.0 + (t - t0) / (t1 - t0) * (this->width() - 64.0), 14.0);
  }

  double timeAt(double x) const {
    double t0, t1;
    this->range(t0, t1);
    return t0 + (x - 54.0) / (this->width() - 64.0) * (t1 - t0);
  }

protected:
  void paintEvent(QPaintEvent *) override {
    QPainter painter(this);
    painter.setRenderHint(QPainter::Antialiasing, true);
    const double left = 54.0, right = this->width() - 10.0, y = 14.0;
    painter.setPen(this->palette().color(QPalette::Text));
    painter.drawLine(QPointF(left, y), QPointF(right, y));
    double t0, t1;
    this->range(t0, t1);
    const QFontMetrics metrics(this->font());
    const double step = niceStep(t1 - t0, 6);
    for (double t = std::ceil(t0 / step) * step; t <= t1; t += step) {
      const double x = this->pixelOf(t).x();
      painter.drawLine(QPointF(x, y), QPointF(x, y + 4));
      const QString label = QString::number(t, 'g', 4);
      painter.drawText(
        QPointF(x - metrics.horizontalAdvance(label) / 2.0, y + 6 + metrics.ascent()), label);
    }
    painter.drawText(QPointF(4.0, y + 6 + metrics.ascent()),
                     pqTwisterForgeProfileWidget::tr("t (s)"));
    const double now = this->Owner->currentTime();
    if (std::isfinite(now)) {
      painter.setPen(QPen(kProblemColour, 1.5));
      const double x = this->pixelOf(now).x();
      painter.drawLine(QPointF(x, 2.0), QPointF(x, y + 6));
    }
    const auto &kf = this->Owner->Keyframes;
    for (std::size_t i = 0; i < kf.size(); ++i) {
      const QPointF c = this->pixelOf(kf[i].time);
      QPolygonF diamond;
      diamond << c + QPointF(0, -7) << c + QPointF(7, 0) << c + QPointF(0, 7) << c + QPointF(-7, 0);
      const bool picked = static_cast<int>(i) == this->Owner->Picked;
      painter.setPen(QPen(picked ? kKeyframeColour.darker(130) : QColor(90, 90, 90), 1.2));
      painter.setBrush(picked ? kKeyframeColour : QColor(200, 200, 200));
      painter.drawPolygon(diamond);
    }
  }

  void mousePressEvent(QMouseEvent *event) override {
    const auto &kf = this->Owner->Keyframes;
    int best = -1;
    double bestDistance = 10.0;
    for (std::size_t i = 0; i < kf.size(); ++i) {
      const double d = std::abs(this->pixelOf(kf[i].time).x() - event->localPos().x());
      if (d <= bestDistance) {
        bestDistance = d;
        best = static_cast<int>(i);
      }
    }
    if (best < 0)
      return;
    this->Owner->pickKeyframe(best);
    if (event->button() == Qt::LeftButton) {
      this->range(this->T0, this->T1);
      this->Frozen = true;
    }
  }

  void mouseMoveEvent(QMouseEvent *event) override {
    if (this->Frozen)
      this->Owner->dragTimeTo(this->timeAt(event->localPos().x()));
  }

  void mouseReleaseEvent(QMouseEvent *) override {
    this->Frozen = false;
    this->update();
    this->Owner->Plot->update();
  }

private:
  pqTwisterForgeProfileWidget *Owner;
  bool Frozen = false;
  double T0 = 0.0, T1 = 1.0;
};

// ---------------------------------------------------------------------------------------------

pqTwisterForgeProfileWidget::pqTwisterForgeProfileWidget(vtkSMProxy *proxy,
                                                         vtkSMProperty *property,
                                                         QWidget *parent)
    : Superclass(proxy, parent) {
  // The panel names it after the property (FunnelKeyframes).
  this->setShowLabel(false);
  this->setProperty(property);

  auto *layout = new QVBoxLayout(this);
  layout->setMargin(pqPropertiesPanel::suggestedMargin());
  layout->setSpacing(pqPropertiesPanel::suggestedVerticalSpacing());

  this->PresetNotice = new QLabel(this);
  this->PresetNotice->setObjectName("TwisterForgeProfilePresetNotice");
  this->PresetNotice->setWordWrap(true);
  this->PresetNotice->setStyleSheet("color: rgb(150, 90, 0);");
  layout->addWidget(this->PresetNotice);

  this->Plot = new pqTwisterForgeProfilePlot(this);
  layout->addWidget(this->Plot, 1);
  this->Legend = new QLabel(this);
  this->Legend->setObjectName("TwisterForgeProfileLegend");
  this->Legend->setWordWrap(true);
  this->Legend->setTextFormat(Qt::RichText);
  layout->addWidget(this->Legend);
  this->Strip = new pqTwisterForgeKeyframeStrip(this);
  layout->addWidget(this->Strip);

  // The keyframe of the strip: its time, add, duplicate, delete.
  auto *keys = new QHBoxLayout();
  this->Time = new QDoubleSpinBox(this);
  this->Time->setObjectName("TwisterForgeProfileKeyframeTime");
  this->Time->setToolTip(tr("The picked keyframe's time"));
  this->Time->setRange(-1e9, 1e9);
  this->Time->setDecimals(3);
  this->Time->setPrefix("t = ");
  this->Time->setSuffix(" s");
  this->Time->setMinimumWidth(60); // narrower than its range's text: the panel is narrow
  this->Time->setKeyboardTracking(false);
  keys->addWidget(this->Time, 1);
  auto button = [this, keys](const QString &name, const QString &text, const QString &tip) {
    auto *b = new QPushButton(text, this);
    b->setObjectName(name);
    b->setToolTip(tip);
    keys->addWidget(b);
    return b;
  };
  QPushButton *add = button("TwisterForgeProfileAddKeyframe", tr("Add"),
                            tr("A keyframe at the current animation time, its points the blend "
                               "there (after the last keyframe when one is at that time)"));
  QPushButton *duplicate = button("TwisterForgeProfileDuplicateKeyframe", tr("Duplicate"),
                                  tr("A copy of the picked keyframe, half way to the next one "
                                     "(1 s after the last)"));
  QPushButton *remove =
    button("TwisterForgeProfileDeleteKeyframe", tr("Delete"), tr("Delete the picked keyframe"));
  layout->addLayout(keys);
  QObject::connect(add, &QPushButton::clicked, this, &pqTwisterForgeProfileWidget::addKeyframe);
  QObject::connect(duplicate, &QPushButton::clicked, this,
                   &pqTwisterForgeProfileWidget::duplicateKeyframe);
  QObject::connect(remove, &QPushButton::clicked, this,
                   &pqTwisterForgeProfileWidget::deleteKeyframe);
  QObject::connect(this->Time, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this,
                   [this](double t) {
                     if (!this->Keyframes.empty() &&
                         t != this->Keyframes[static_cast<std::size_t>(this->Picked)].time)
                       this->setKeyframeTime(t);
                   });

  // Presets: the engine's shapes, into the picked keyframe.
  auto *presets = new QHBoxLayout();
  this->Preset = new QComboBox(this);
  this->Preset->setObjectName("TwisterForgeProfilePreset");
  this->Preset->setMinimumWidth(60);
  for (tf::ProfilePreset p : tf::allProfilePresets())
    this->Preset->addItem(QString::fromStdString(tf::profilePresetName(p)));
  this->Preset->setToolTip(tr("The engine's preset shapes of real tornadoes "
                              "(Documentation/theory.md §3.1)"));
  presets->addWidget(this->Preset);
  auto spin = [this, presets](const QString &name, const QString &label, double value,
                              const QString &tip) {
    auto *s = new QDoubleSpinBox(this);
    s->setObjectName(name);
    s->setRange(0.001, 1e5);
    s->setDecimals(1);
    s->setPrefix(label + " = ");
    s->setSuffix(" m");
    s->setMinimumWidth(60);
    s->setValue(value);
    s->setToolTip(tip);
    presets->addWidget(s, 1);
    return s;
  };
  auto proxyValue = [proxy](const char *name, double fallback) {
    return proxy && proxy->GetProperty(name) ? vtkSMPropertyHelper(proxy, name).GetAsDouble()
                                             : fallback;
  };
  this->PresetHeight = spin("TwisterForgeProfilePresetHeight", tr("h"),
                            proxyValue("FunnelPresetHeight", 1000.0),
                            tr("The height h the preset spans from the ground (m)"));
  this->PresetRadius = spin("TwisterForgeProfilePresetBaseRadius", tr("r0"),
                            proxyValue("FunnelPresetBaseRadius", 40.0),
                            tr("The preset's radius r0 at the ground (m)"));
  auto *applyPreset = new QPushButton(tr("Use"), this);
  applyPreset->setObjectName("TwisterForgeProfileApplyPreset");
  applyPreset->setToolTip(tr("The picked keyframe's points become the preset's (the points "
                             "the engine itself uses for that preset)"));
  presets->addWidget(applyPreset);
  layout->addLayout(presets);
  QObject::connect(applyPreset, &QPushButton::clicked, this,
                   &pqTwisterForgeProfileWidget::applyPreset);

  // Options, the message, the table.
  auto *options = new QHBoxLayout();
  this->EqualAspect = new QCheckBox(tr("Equal aspect"), this);
  this->EqualAspect->setObjectName("TwisterForgeProfileEqualAspect");
  this->EqualAspect->setToolTip(tr("The same metres per pixel along r and z (the funnel's "
                                   "true shape)"));
  options->addWidget(this->EqualAspect);
  options->addStretch(1);
  this->TableButton = new QPushButton(tr("Table"), this);
  this->TableButton->setObjectName("TwisterForgeProfileTableButton");
  this->TableButton->setCheckable(true);
  this->TableButton->setToolTip(tr("The (time, z, r) rows of the same property (always shown "
                                   "with the advanced properties)"));
  options->addWidget(this->TableButton);
  layout->addLayout(options);
  QObject::connect(this->EqualAspect, &QCheckBox::toggled, this, [this]() {
    this->Plot->update();
  });

  this->Message = new QLabel(this);
  this->Message->setObjectName("TwisterForgeProfileMessage");
  this->Message->setWordWrap(true);
  this->Message->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(this->Message);

  this->Table = new pqScalarValueListPropertyWidget(property, proxy, this);
  this->Table->setObjectName("TwisterForgeProfileTable");
  std::vector<const char *> labels = {"time", "z", "r"};
  this->Table->setShowLabels(true);
  this->Table->setLabels(labels);
  layout->addWidget(this->Table);
  QObject::connect(this->TableButton, &QPushButton::toggled, this,
                   [this]() { this->updateWidget(this->ShowingAdvanced); });

  // The editor is linked to the property (unchecked until Apply, like every panel widget); the
  // table shows and edits the editor's rows, so that Apply writes one value.
  this->addPropertyLink(this, "rows", SIGNAL(rowsChanged()), property);
  QObject::connect(this->Table, &pqScalarValueListPropertyWidget::scalarsChanged, this, [this]() {
    const QVariantList edited = this->Table->scalars();
    if (edited == this->rows())
      return;
    this->setRows(edited);
    Q_EMIT this->rowsChanged();
  });

  this->Observer = vtkEventQtSlotConnect::New();
  if (proxy && proxy->GetProperty("FunnelProfilePreset")) {
    this->Observer->Connect(proxy->GetProperty("FunnelProfilePreset"),
                            vtkCommand::UncheckedPropertyModifiedEvent, this,
                            SLOT(updatePresetNotice()));
    this->Observer->Connect(proxy->GetProperty("FunnelProfilePreset"), vtkCommand::ModifiedEvent,
                            this, SLOT(updatePresetNotice()));
  }
  if (pqServer *server = pqActiveObjects::instance().activeServer())
    QObject::connect(server->getTimeKeeper(), &pqTimeKeeper::timeChanged, this,
                     &pqTwisterForgeProfileWidget::onTimeChanged);

  this->updateWidget(false);
  this->updatePresetNotice();
  this->updateViewRange();
  this->updateControls();
}

pqTwisterForgeProfileWidget::~pqTwisterForgeProfileWidget() {
  if (this->Observer)
    this->Observer->Delete();
}

QVariantList pqTwisterForgeProfileWidget::rows() const {
  QVariantList out;
  for (const Keyframe &k : this->Keyframes)
    for (const tf::Vec2 &p : k.points)
      out << k.time << p.x << p.y;
  return out;
}

void pqTwisterForgeProfileWidget::setRows(const QVariantList &rows) {
  if (rows == this->rows())
    return;
  // As the source reads them: consecutive rows of one time are one keyframe.
  std::vector<Keyframe> keyframes;
  for (int i = 0; i + 2 < rows.size(); i += 3) {
    const double t = rows[i].toDouble();
    if (keyframes.empty() || !(keyframes.back().time == t))
      keyframes.push_back({t, {}});
    keyframes.back().points.emplace_back(rows[i + 1].toDouble(), rows[i + 2].toDouble());
  }
  const bool sameShape = keyframes.size() == this->Keyframes.size();
  this->Keyframes = keyframes;
  this->Picked = std::max(0, std::min(this->Picked, static_cast<int>(keyframes.size()) - 1));
  const std::size_t count =
    keyframes.empty() ? 0 : keyframes[static_cast<std::size_t>(this->Picked)].points.size();
  if (!sameShape || this->Selected >= static_cast<int>(count))
    this->Selected = -1;
  const QString problem = check(keyframes);
  this->setMessage(problem, !problem.isEmpty());
  this->updateTable();
  if (!this->Dragging)
    this->updateViewRange();
  this->updateControls();
  this->Plot->update();
  this->Strip->update();
}

void pqTwisterForgeProfileWidget::updateWidget(bool showingAdvanced) {
  this->ShowingAdvanced = showingAdvanced;
  const bool table = showingAdvanced || this->TableButton->isChecked();
  this->Table->setVisible(table);
}

QString pqTwisterForgeProfileWidget::message() const { return this->Message->text(); }

double pqTwisterForgeProfileWidget::currentTime() const {
  pqServer *server = pqActiveObjects::instance().activeServer();
  return server && server->getTimeKeeper() ? server->getTimeKeeper()->getTime()
                                           : std::numeric_limits<double>::quiet_NaN();
}

const std::vector<tf::Vec2> &pqTwisterForgeProfileWidget::drawnCurve(int which) const {
  for (auto &d : this->Drawn)
    d.clear();
  if (this->Keyframes.empty())
    return this->Drawn[std::max(0, std::min(which, 2))];
  const double z0 = this->ZLo, z1 = this->ZHi;
  try {
    const tf::ProfileSpline spline(this->Keyframes[static_cast<std::size_t>(this->Picked)].points);
    this->Drawn[0] = sampleCurve(z0, z1, [&](double z) { return spline.radius(z); });
  } catch (const tf::Error &) {
  }
  const double now = this->currentTime();
  if (std::isfinite(now) && check(this->Keyframes).isEmpty()) {
    const tf::ProfileKeyframes blend(this->Keyframes);
    this->Drawn[1] = blend.sampled(now, z0, z1, kCurveSamples);
  }
  if (this->Keyframes.size() > 1) {
    const int g = this->Picked + 1 < static_cast<int>(this->Keyframes.size()) ? this->Picked + 1
                                                                               : this->Picked - 1;
    try {
      const tf::ProfileSpline spline(this->Keyframes[static_cast<std::size_t>(g)].points);
      this->Drawn[2] = sampleCurve(z0, z1, [&](double z) { return spline.radius(z); });
    } catch (const tf::Error &) {
    }
  }
  return this->Drawn[std::max(0, std::min(which, 2))];
}

QPointF pqTwisterForgeProfileWidget::pixelOf(double z, double r) const {
  return this->Plot->pixelOf(z, r);
}

tf::Vec2 pqTwisterForgeProfileWidget::valueAt(const QPointF &pixel) const {
  return this->Plot->valueAt(pixel);
}

QWidget *pqTwisterForgeProfileWidget::plotWidget() const { return this->Plot; }
QWidget *pqTwisterForgeProfileWidget::stripWidget() const { return this->Strip; }
QPointF pqTwisterForgeProfileWidget::stripPixelOf(double t) const {
  return this->Strip->pixelOf(t);
}

QString pqTwisterForgeProfileWidget::check(const std::vector<Keyframe> &keyframes) {
  tf::FunnelSettings funnel;
  funnel.keyframes.clear();
  for (const Keyframe &k : keyframes)
    funnel.keyframes.push_back({k.time, k.points});
  try {
    tf::validateFunnelKeyframes(funnel);
  } catch (const tf::Error &e) {
    return QString::fromStdString(e.what());
  }
  return QString();
}

bool pqTwisterForgeProfileWidget::tryEdit(const std::vector<Keyframe> &edited,
                                          const QString &what) {
  const QString problem = check(edited);
  if (!problem.isEmpty()) {
    this->setMessage(tr("Not done: %1").arg(problem), true);
    return false;
  }
  this->Keyframes = edited;
  this->Picked = std::max(0, std::min(this->Picked, static_cast<int>(edited.size()) - 1));
  this->setMessage(what, false);
  this->updateControls();
  this->updateTable();
  this->Plot->update();
  this->Strip->update();
  Q_EMIT this->rowsChanged();
  return true;
}

bool pqTwisterForgeProfileWidget::dragPointTo(int point, const tf::Vec2 &target) {
  const std::size_t k = static_cast<std::size_t>(this->Picked);
  if (this->Keyframes.empty() || point < 0 ||
      point >= static_cast<int>(this->Keyframes[k].points.size()))
    return false;
  std::vector<Keyframe> edited = this->Keyframes;
  tf::Vec2 &p = edited[k].points[static_cast<std::size_t>(point)];
  const tf::Vec2 start = p;
  auto describe = [point](const tf::Vec2 &v) {
    return tr("Point %1: z = %2, r = %3").arg(point).arg(metres(v.x)).arg(metres(v.y));
  };
  p = target;
  const QString problem = check(edited);
  if (problem.isEmpty()) {
    this->tryEdit(edited, describe(target));
    return true;
  }
  // Stop at the limit: the farthest valid position from the start toward the target, first
  // along the straight line, then sliding along z and along r alone. The reason given is the
  // rule the position just past the limit breaks (the engine's message).
  QString reason = problem;
  auto farthest = [&](const tf::Vec2 &from, const tf::Vec2 &to) {
    p = to;
    const QString beyond = check(edited);
    if (beyond.isEmpty())
      return to;
    double lo = 0.0, hi = 1.0;
    QString atHi = beyond;
    for (int i = 0; i < kBisections; ++i) {
      const double mid = 0.5 * (lo + hi);
      p = from + mid * (to - from);
      const QString verdict = check(edited);
      if (verdict.isEmpty())
        lo = mid;
      else {
        hi = mid;
        atHi = verdict;
      }
    }
    if (lo < 1.0)
      reason = atHi;
    return from + lo * (to - from);
  };
  p = start;
  if (!check(edited).isEmpty()) {
    this->setMessage(tr("Not done: %1").arg(problem), true);
    return false;
  }
  tf::Vec2 reached = farthest(start, target);
  const QString first = reason;
  reached = farthest(reached, tf::Vec2(target.x, reached.y));
  reached = farthest(reached, tf::Vec2(reached.x, target.y));
  reason = first;
  p = reached;
  if (reached != start)
    this->tryEdit(edited, QString());
  this->setMessage(tr("%1. Stopped at the limit: %2").arg(describe(reached)).arg(reason), true);
  return false;
}

bool pqTwisterForgeProfileWidget::dragTimeTo(double t) {
  if (this->Keyframes.empty())
    return false;
  std::vector<Keyframe> edited = this->Keyframes;
  double &time = edited[static_cast<std::size_t>(this->Picked)].time;
  const double start = time;
  time = t;
  const QString problem = check(edited);
  const QString what = tr("Keyframe %1 at t = %2").arg(this->Picked);
  if (problem.isEmpty())
    return this->tryEdit(edited, what.arg(seconds(t)));
  double lo = 0.0, hi = 1.0;
  QString reason = problem;
  for (int i = 0; i < kBisections; ++i) {
    const double mid = 0.5 * (lo + hi);
    time = start + mid * (t - start);
    const QString verdict = check(edited);
    if (verdict.isEmpty())
      lo = mid;
    else {
      hi = mid;
      reason = verdict;
    }
  }
  time = start + lo * (t - start);
  if (time != start)
    this->tryEdit(edited, QString());
  this->setMessage(
    tr("%1. Stopped at the limit: %2").arg(what.arg(seconds(time))).arg(reason), true);
  return false;
}

void pqTwisterForgeProfileWidget::setMessage(const QString &text, bool problem) {
  this->Message->setText(text);
  this->Message->setStyleSheet(problem ? "color: rgb(190, 30, 30);" : "");
}

void pqTwisterForgeProfileWidget::updateViewRange() {
  double z0 = std::numeric_limits<double>::infinity(), z1 = -z0, r1 = 0.0;
  for (const Keyframe &k : this->Keyframes)
    for (const tf::Vec2 &p : k.points)
      if (std::isfinite(p.x) && std::isfinite(p.y)) {
        z0 = std::min(z0, p.x);
        z1 = std::max(z1, p.x);
        r1 = std::max(r1, p.y);
      }
  if (!(z1 >= z0)) {
    z0 = 0.0;
    z1 = 1000.0;
  }
  const double pad = z1 > z0 ? 0.06 * (z1 - z0) : std::max(1.0, 0.1 * std::abs(z0));
  this->ZLo = z0 - pad;
  this->ZHi = z1 + pad;
  // The curves can bulge beyond their points (c_shape): take their samples too.
  for (const Keyframe &k : this->Keyframes)
    try {
      const tf::ProfileSpline spline(k.points);
      for (const tf::Vec2 &s :
           sampleCurve(this->ZLo, this->ZHi, [&](double z) { return spline.radius(z); }))
        if (std::isfinite(s.y))
          r1 = std::max(r1, s.y);
    } catch (const tf::Error &) {
    }
  this->RHi = r1 > 0.0 ? 1.15 * r1 : 1.0;
}

void pqTwisterForgeProfileWidget::updateControls() {
  const bool prev = this->Time->blockSignals(true);
  if (!this->Keyframes.empty())
    this->Time->setValue(this->Keyframes[static_cast<std::size_t>(this->Picked)].time);
  this->Time->blockSignals(prev);
}

void pqTwisterForgeProfileWidget::updateTable() {
  const QVariantList rows = this->rows();
  if (this->Table->scalars() == rows)
    return;
  const bool prev = this->Table->blockSignals(true);
  this->Table->setScalars(rows);
  this->Table->blockSignals(prev);
}

void pqTwisterForgeProfileWidget::updatePresetNotice() {
  vtkSMProxy *proxy = this->proxy();
  int preset = 0;
  if (proxy && proxy->GetProperty("FunnelProfilePreset")) {
    vtkSMPropertyHelper helper(proxy, "FunnelProfilePreset");
    helper.SetUseUnchecked(true);
    preset = helper.GetAsInt();
  }
  const auto &presets = tf::allProfilePresets();
  if (preset >= 1 && preset <= static_cast<int>(presets.size())) {
    this->PresetNotice->setText(
      tr("Funnel Profile Preset is %1: the funnel uses that preset, not these keyframes. "
         "Use Preset below (or Funnel Profile Preset = keyframes) to edit it here.")
        .arg(QString::fromStdString(
          tf::profilePresetName(presets[static_cast<std::size_t>(preset - 1)]))));
    this->PresetNotice->show();
  } else
    this->PresetNotice->hide();
}

void pqTwisterForgeProfileWidget::onTimeChanged() {
  this->Plot->update();
  this->Strip->update();
}

void pqTwisterForgeProfileWidget::pickKeyframe(int index) {
  if (index < 0 || index >= static_cast<int>(this->Keyframes.size()))
    return;
  if (index != this->Picked)
    this->Selected = -1;
  this->Picked = index;
  this->setMessage(tr("Keyframe %1 of %2 (t = %3): %4 points")
                     .arg(index)
                     .arg(this->Keyframes.size())
                     .arg(seconds(this->Keyframes[static_cast<std::size_t>(index)].time))
                     .arg(this->Keyframes[static_cast<std::size_t>(index)].points.size()),
                   false);
  this->updateControls();
  this->Plot->update();
  this->Strip->update();
}

void pqTwisterForgeProfileWidget::addKeyframe() {
  if (this->Keyframes.empty())
    return;
  double t = this->currentTime();
  const bool taken = std::any_of(this->Keyframes.begin(), this->Keyframes.end(),
                                 [t](const Keyframe &k) { return k.time == t; });
  if (!std::isfinite(t) || taken)
    t = this->Keyframes.back().time + 1.0;
  // Its points: the picked keyframe's heights, with the radius the blend has there at t.
  Keyframe added{t, this->Keyframes[static_cast<std::size_t>(this->Picked)].points};
  if (check(this->Keyframes).isEmpty()) {
    const tf::ProfileKeyframes blend(this->Keyframes);
    Keyframe blended = added;
    for (tf::Vec2 &p : blended.points)
      p.y = blend.radius(t, p.x);
    if (check({blended}).isEmpty())
      added = blended;
  }
  std::vector<Keyframe> edited = this->Keyframes;
  const auto at = std::lower_bound(edited.begin(), edited.end(), t,
                                   [](const Keyframe &k, double time) { return k.time < time; });
  const int index = static_cast<int>(at - edited.begin());
  edited.insert(at, added);
  const int previous = this->Picked;
  this->Picked = index;
  if (this->tryEdit(edited, tr("Keyframe %1 added at t = %2").arg(index).arg(seconds(t))))
    this->Selected = -1;
  else
    this->Picked = previous;
  this->updateControls();
}

void pqTwisterForgeProfileWidget::duplicateKeyframe() {
  if (this->Keyframes.empty())
    return;
  const std::size_t k = static_cast<std::size_t>(this->Picked);
  const double t = k + 1 < this->Keyframes.size()
                     ? 0.5 * (this->Keyframes[k].time + this->Keyframes[k + 1].time)
                     : this->Keyframes[k].time + 1.0;
  std::vector<Keyframe> edited = this->Keyframes;
  edited.insert(edited.begin() + static_cast<std::ptrdiff_t>(k + 1),
                {t, this->Keyframes[k].points});
  const int previous = this->Picked;
  this->Picked = static_cast<int>(k + 1);
  if (!this->tryEdit(edited, tr("Keyframe %1 duplicated at t = %2").arg(k).arg(seconds(t))))
    this->Picked = previous;
  this->updateControls();
}

void pqTwisterForgeProfileWidget::deleteKeyframe() {
  if (this->Keyframes.size() < 2) {
    this->setMessage(tr("Not done: the funnel needs at least one keyframe"), true);
    return;
  }
  std::vector<Keyframe> edited = this->Keyframes;
  const int removed = this->Picked;
  edited.erase(edited.begin() + removed);
  this->Picked = std::min(removed, static_cast<int>(edited.size()) - 1);
  this->Selected = -1;
  this->tryEdit(edited, tr("Keyframe %1 deleted").arg(removed));
  this->updateViewRange();
  this->Plot->update();
}

void pqTwisterForgeProfileWidget::setKeyframeTime(double t) {
  if (this->Keyframes.empty())
    return;
  std::vector<Keyframe> edited = this->Keyframes;
  edited[static_cast<std::size_t>(this->Picked)].time = t;
  this->tryEdit(edited, tr("Keyframe %1 at t = %2").arg(this->Picked).arg(seconds(t)));
  this->updateControls();
}

void pqTwisterForgeProfileWidget::applyPreset() {
  if (this->Keyframes.empty())
    return;
  const auto &presets = tf::allProfilePresets();
  const int index = this->Preset->currentIndex();
  if (index < 0 || index >= static_cast<int>(presets.size()))
    return;
  const tf::ProfilePreset preset = presets[static_cast<std::size_t>(index)];
  std::vector<tf::Vec2> points;
  try {
    points = tf::presetProfile(preset, this->PresetHeight->value(), this->PresetRadius->value());
  } catch (const tf::Error &e) {
    this->setMessage(tr("Not done: %1").arg(QString::fromStdString(e.what())), true);
    return;
  }
  std::vector<Keyframe> edited = this->Keyframes;
  edited[static_cast<std::size_t>(this->Picked)].points = points;
  this->Selected = -1;
  if (!this->tryEdit(edited, tr("Keyframe %1: preset %2 (%3 points)")
                               .arg(this->Picked)
                               .arg(QString::fromStdString(tf::profilePresetName(preset)))
                               .arg(points.size())))
    return;
  this->updateViewRange();
  this->Plot->update();
  // The keyframes are what the funnel uses from now on: Profile Preset back to keyframes.
  vtkSMProxy *proxy = this->proxy();
  if (auto *property =
        vtkSMIntVectorProperty::SafeDownCast(proxy ? proxy->GetProperty("FunnelProfilePreset")
                                                   : nullptr))
    if (property->GetUncheckedElement(0) != 0)
      property->SetUncheckedElement(0, 0);
}
