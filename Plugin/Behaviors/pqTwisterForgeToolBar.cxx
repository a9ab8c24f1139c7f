#include "pqTwisterForgeToolBar.h"

#include "pqTwisterForgeDisplayBehavior.h"

#include "pqActiveObjects.h"
#include "pqApplicationCore.h"
#include "pqPipelineSource.h"
#include "pqServerManagerModel.h"
#include "pqUndoStack.h"

#include "vtkLogger.h"
#include "vtkOutputWindow.h"
#include "vtkSMPropertyHelper.h"
#include "vtkSMProxy.h"

#include "Error.h"
#include "Funnel/ProfilePresets.h"

#include <QAction>
#include <QApplication>
#include <QStyle>

#include <string>
#include <vector>

namespace {

void warn(const std::string &text) {
  vtkOutputWindow::GetInstance()->DisplayWarningText(("Apply Profile Preset: " + text).c_str());
}

// The Tornado to act on: the active source, or the only Tornado of the pipeline.
pqPipelineSource *currentTornado() {
  pqPipelineSource *active = pqActiveObjects::instance().activeSource();
  if (pqTwisterForgeDisplayBehavior::isTornado(active))
    return active;
  pqPipelineSource *found = nullptr;
  for (pqPipelineSource *source :
       pqApplicationCore::instance()->getServerManagerModel()->findItems<pqPipelineSource *>())
    if (pqTwisterForgeDisplayBehavior::isTornado(source)) {
      if (found)
        return nullptr;
      found = source;
    }
  return found;
}

} // namespace

pqTwisterForgeToolBar::pqTwisterForgeToolBar(QWidget *parent)
    : QToolBar(tr("TwisterForge"), parent) {
  this->setObjectName("TwisterForge");
  this->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
  this->ApplyProfilePreset =
    new QAction(qApp->style()->standardIcon(QStyle::SP_FileDialogDetailedView),
                tr("Apply Profile Preset"), this);
  this->ApplyProfilePreset->setObjectName("TwisterForgeApplyProfilePreset");
  this->ApplyProfilePreset->setToolTip(
    tr("Fill the Tornado's Keyframes table with the picked Funnel Profile Preset, for editing"));
  this->ApplyProfilePreset->setStatusTip(this->ApplyProfilePreset->toolTip());
  this->addAction(this->ApplyProfilePreset);
  QObject::connect(this->ApplyProfilePreset, &QAction::triggered, this,
                   &pqTwisterForgeToolBar::onApplyProfilePreset);
  QObject::connect(&pqActiveObjects::instance(), &pqActiveObjects::sourceChanged, this,
                   &pqTwisterForgeToolBar::updateEnabled);
  pqServerManagerModel *model = pqApplicationCore::instance()->getServerManagerModel();
  QObject::connect(model, &pqServerManagerModel::sourceAdded, this,
                   &pqTwisterForgeToolBar::updateEnabled);
  QObject::connect(model, &pqServerManagerModel::sourceRemoved, this,
                   &pqTwisterForgeToolBar::updateEnabled);
  this->updateEnabled();
}

void pqTwisterForgeToolBar::updateEnabled() {
  this->ApplyProfilePreset->setEnabled(currentTornado() != nullptr);
}

void pqTwisterForgeToolBar::onApplyProfilePreset() {
  pqPipelineSource *tornado = currentTornado();
  if (!tornado) {
    warn("select a Tornado in the Pipeline Browser first");
    return;
  }
  if (applyProfilePreset(tornado) > 0)
    pqApplicationCore::instance()->render();
}

int pqTwisterForgeToolBar::applyProfilePreset(pqPipelineSource *tornado) {
  vtkSMProxy *proxy = tornado->getProxy();
  // The values the Properties panel shows: unchecked ones, applied or not.
  auto picked = [proxy](const char *name) {
    vtkSMPropertyHelper helper(proxy, name);
    helper.SetUseUnchecked(true);
    return helper.GetAsDouble();
  };
  const int preset = static_cast<int>(picked("FunnelProfilePreset"));
  const double height = picked("FunnelPresetHeight");
  const double radius = picked("FunnelPresetBaseRadius");
  const std::vector<tf::ProfilePreset> &presets = tf::allProfilePresets();
  if (preset < 1 || preset > static_cast<int>(presets.size())) {
    warn("pick a Funnel Profile Preset other than keyframes first (cone, v, wedge, cylinder, "
         "hourglass, c_shape, shtern)");
    return 0;
  }
  std::vector<tf::Vec2> points;
  try {
    points = tf::presetProfile(presets[static_cast<std::size_t>(preset - 1)], height, radius);
  } catch (const tf::Error &e) {
    warn(std::string(e.what()) + " (properties FunnelPresetHeight, FunnelPresetBaseRadius)");
    return 0;
  }
  std::vector<double> rows;
  rows.reserve(3 * points.size());
  for (const tf::Vec2 &p : points) {
    rows.push_back(0.0); // one keyframe, at t = 0
    rows.push_back(p[0]);
    rows.push_back(p[1]);
  }
  BEGIN_UNDO_SET(tr("Apply Profile Preset"));
  vtkSMPropertyHelper(proxy, "FunnelPresetHeight").Set(height);
  vtkSMPropertyHelper(proxy, "FunnelPresetBaseRadius").Set(radius);
  vtkSMPropertyHelper(proxy, "FunnelProfilePreset").Set(0);
  vtkSMPropertyHelper(proxy, "FunnelKeyframes")
    .Set(rows.data(), static_cast<unsigned int>(rows.size()));
  proxy->UpdateVTKObjects();
  END_UNDO_SET();
  return static_cast<int>(points.size());
}
