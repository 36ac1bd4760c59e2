#include "pamc/ui/DemoScene.h"
#include "pamc/ui/MainWindow.h"
#include "pamc/ui/SceneModel.h"
#include "pamc/ui/SceneView.h"

#include <QAction>
#include <QDockWidget>
#include <QImage>
#include <QLabel>
#include <QMenu>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QTest>

#include <gtest/gtest.h>

namespace pamc::ui {
namespace {

TEST(MainWindowOffscreen, ConstructsWithTheSceneViewFallingBackAndAStatusBar) {
  MainWindow window;
  window.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
  EXPECT_EQ(window.centralWidget(), window.sceneView());
  EXPECT_FALSE(window.sceneView()->is3DActive());
  auto* calibration = window.statusBar()->findChild<QLabel*>(QStringLiteral("CalibrationStatus"));
  auto* viewStatus = window.statusBar()->findChild<QLabel*>(QStringLiteral("ViewStatus"));
  ASSERT_NE(calibration, nullptr);
  ASSERT_NE(viewStatus, nullptr);
  EXPECT_EQ(calibration->text(), QStringLiteral("No calibration active"));
  EXPECT_EQ(viewStatus->text(), QStringLiteral("3D view off"));
  EXPECT_NE(viewStatus->toolTip().indexOf(QStringLiteral("offscreen")), -1);
  // Camera actions make no sense without the 3D view.
  for (const char* name : {"actionFrontView", "actionTopView", "actionObliqueView", "actionFollowCamera"}) {
    auto* action = window.findChild<QAction*>(QString::fromLatin1(name));
    ASSERT_NE(action, nullptr) << name;
    EXPECT_FALSE(action->isEnabled()) << name;
  }
  auto* show = window.findChild<QMenu*>(QStringLiteral("menuShow"));
  ASSERT_NE(show, nullptr);
  EXPECT_FALSE(show->isEnabled());
  window.setCalibrationStatus(QStringLiteral("X_WB from pamc, just now"));
  EXPECT_EQ(calibration->text(), QStringLiteral("X_WB from pamc, just now"));
}

TEST(MainWindowOffscreen, ShowTogglesChangeTheViewStyleOnly) {
  MainWindow window;
  window.sceneModel()->setFrame("Tc", core::Pose::Identity());
  auto* tc = window.findChild<QAction*>(QStringLiteral("actionShowFrameTc"));
  auto* workspace = window.findChild<QAction*>(QStringLiteral("actionShowWorkspace"));
  ASSERT_NE(tc, nullptr);
  ASSERT_NE(workspace, nullptr);
  EXPECT_TRUE(tc->isChecked());
  tc->setChecked(false);
  workspace->setChecked(false);
  EXPECT_FALSE(window.sceneView()->sceneStyle().frameStyle("Tc").visible);
  EXPECT_TRUE(window.sceneView()->sceneStyle().frameStyle("W").visible);
  EXPECT_FALSE(window.sceneView()->sceneStyle().workspaceVisible);
  EXPECT_TRUE(window.sceneModel()->frame("Tc"));
  tc->setChecked(true);
  EXPECT_TRUE(window.sceneView()->sceneStyle().frameStyle("Tc").visible);
}

TEST(MainWindowOffscreen, PanelsDockAndAppearUnderViewPanels) {
  MainWindow window;
  auto* panels = window.findChild<QMenu*>(QStringLiteral("menuPanels"));
  ASSERT_NE(panels, nullptr);
  EXPECT_FALSE(panels->isEnabled());
  auto* dock = new QDockWidget(QStringLiteral("Devices"), &window);
  dock->setWidget(new QLabel(QStringLiteral("tracker: simulated"), dock));
  window.addPanel(dock, Qt::LeftDockWidgetArea);
  window.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
  EXPECT_TRUE(panels->isEnabled());
  EXPECT_EQ(window.dockWidgetArea(dock), Qt::LeftDockWidgetArea);
  ASSERT_EQ(panels->actions().size(), 1);
  QAction* toggle = panels->actions().first();
  EXPECT_TRUE(dock->isVisible());
  toggle->trigger();
  EXPECT_FALSE(dock->isVisible());
}

TEST(MainWindowOffscreen, ShowsTheDemoSceneAndWritesAScreenshot) {
  MainWindow window;
  const DemoSceneInfo info = loadDemoScene(*window.sceneModel());
  window.setSceneDescription(info.description);
  window.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
  for (const char* frame : {"W", "B", "F", "Tc", "T"}) EXPECT_TRUE(window.sceneModel()->frame(frame)) << frame;

  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  const QString path = dir.filePath(QStringLiteral("window.png"));
  QString error;
  ASSERT_TRUE(window.saveScreenshot(path, &error)) << error.toStdString();
  const QImage image(path);
  ASSERT_FALSE(image.isNull());
  EXPECT_EQ(image.size(), window.size() * window.devicePixelRatio());

  const QString unwritable = dir.filePath(QStringLiteral("no-such-folder/window.png"));
  EXPECT_FALSE(window.saveScreenshot(unwritable, &error));
  EXPECT_NE(error.indexOf(unwritable), -1) << error.toStdString();
}

}  // namespace
}  // namespace pamc::ui
