// What pamc-studio keeps between runs (QSettings: layout, theme, last URIs, frame count, the
// active calibration; a layout of another version or larger than the screen is not taken as it is) and the studio configuration file: opened, saved, and refused with the key's name.

#include "pamc/core/Formats.h"
#include "pamc/core/StudioConfig.h"
#include "pamc/ui/CalibrationPanel.h"
#include "pamc/ui/CalibrationStore.h"
#include "pamc/ui/DevicePanel.h"
#include "pamc/ui/DeviceSession.h"
#include "pamc/ui/DeviationChart.h"
#include "pamc/ui/MainWindow.h"
#include "pamc/ui/SceneModel.h"
#include "pamc/ui/Studio.h"
#include "pamc/ui/TeleopPanel.h"

#include <QAction>
#include <QApplication>
#include <QCoreApplication>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QLabel>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QTest>

#include <gtest/gtest.h>

namespace pamc::ui {
namespace {

// QSettings of this test process go to a temporary folder under names of their own.
struct SettingsSandbox {
  QTemporaryDir dir;
  SettingsSandbox() {
    QCoreApplication::setOrganizationName(QStringLiteral("pamc-ui-tests"));
    QCoreApplication::setApplicationName(QStringLiteral("studio-settings"));
    QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, dir.filePath(QStringLiteral("config")));
    QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, dir.filePath(QStringLiteral("config")));
    QSettings().clear();
  }
  ~SettingsSandbox() { QSettings().clear(); }
};

TEST(StudioSettings, LayoutSourcesFrameCountAndActiveCalibrationSurviveARestart) {
  SettingsSandbox sandbox;
  ASSERT_TRUE(sandbox.dir.isValid());
  const QString history = sandbox.dir.filePath(QStringLiteral("history"));
  QString savedPath;
  QSize size;
  {
    MainWindow window;
    StudioStartup startup;
    startup.historyFolder = history;
    auto* studio = new Studio(&window, startup);
    studio->start();  // nothing configured yet: the simulated studio
    EXPECT_EQ(studio->session()->trackerUri(), QStringLiteral("sim://"));
    EXPECT_EQ(studio->session()->robotUri(), QStringLiteral("sim://"));
    window.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
    studio->calibrationPanel()->setFrameCount(12);
    // Smaller than the screen it opened on (it opens on all of a small one).
    window.resize(window.screen()->availableGeometry().size() - QSize(120, 80));
    size = window.size();
    studio->teleopPanel()->hide();
    window.addDockWidget(Qt::RightDockWidgetArea, studio->deviationChart());
    window.safetyStrip()->hide();  // not possible from the UI; the next start shows it anyway
    window.setTheme(Theme::Light);

    core::CalibrationResult result;
    result.method = "pamc";
    result.X_WB = core::makePose(core::expSO3({0.0, 0.0, 0.3}), {400.0, -20.0, 15.0});
    result.created = core::utcTimestampNow();
    savedPath = studio->calibrations()->save(result);
    ASSERT_FALSE(savedPath.isEmpty());
    studio->calibrations()->apply(result, savedPath);
    window.close();  // writes the settings
  }
  {
    MainWindow window;
    StudioStartup startup;
    auto* studio = new Studio(&window, startup);
    studio->start();
    window.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
    EXPECT_EQ(studio->calibrationPanel()->frameCount(), 12);
    EXPECT_EQ(studio->calibrations()->historyFolder(), history);
    EXPECT_EQ(studio->session()->trackerUri(), QStringLiteral("sim://"));
    EXPECT_EQ(window.size(), size);
    EXPECT_FALSE(studio->teleopPanel()->isVisible()) << "dock state not restored";
    EXPECT_EQ(window.dockWidgetArea(studio->deviationChart()), Qt::RightDockWidgetArea) << "dock state not restored";
    EXPECT_TRUE(window.safetyStrip()->isVisible()) << "the emergency stop's strip was restored hidden";
    EXPECT_TRUE(studio->teleopPanel()->emergencyStopButton()->isVisible());
    EXPECT_EQ(window.theme(), Theme::Light) << "the theme chosen was not kept";
    EXPECT_GT(QApplication::palette().color(QPalette::Window).lightness(), 180);
    // View > Reset Layout: the default arrangement again (the size stays).
    window.findChild<QAction*>(QStringLiteral("actionResetLayout"))->trigger();
    EXPECT_TRUE(studio->teleopPanel()->isVisible());
    EXPECT_EQ(window.dockWidgetArea(studio->deviationChart()), Qt::BottomDockWidgetArea);
    EXPECT_EQ(window.size(), size);
    window.setTheme(Theme::Dark);
    ASSERT_TRUE(studio->calibrations()->active());
    EXPECT_EQ(studio->calibrations()->active()->path, savedPath);
    const auto X_WB = window.sceneModel()->frame("B");
    ASSERT_TRUE(X_WB);
    EXPECT_NEAR(X_WB->translation().x(), 400.0, 1e-6);
    EXPECT_TRUE(window.statusBar()->findChild<QLabel*>(QStringLiteral("CalibrationStatus"))->text().contains(
        QFileInfo(savedPath).fileName()));
  }
}

TEST(StudioSettings, ALayoutOfAnotherVersionOrTooLargeForTheScreenIsNotTakenAsItIs) {
  SettingsSandbox sandbox;
  ASSERT_TRUE(sandbox.dir.isValid());
  const QString history = sandbox.dir.filePath(QStringLiteral("history"));
  QByteArray geometry;
  {
    // A layout as the version before this one saved it, of a window larger than the screen.
    MainWindow old;
    StudioStartup startup;
    startup.useSettings = false;
    startup.historyFolder = history;
    auto* studio = new Studio(&old, startup);
    old.setGeometry(QRect(QPoint(0, 0), old.screen()->availableGeometry().size() + QSize(900, 300)));
    studio->teleopPanel()->hide();
    geometry = old.saveGeometry();
    QSettings settings;
    settings.setValue(QStringLiteral("window/geometry"), geometry);
    settings.setValue(QStringLiteral("window/state"), old.saveState(MainWindow::kLayoutVersion - 1));
  }
  MainWindow window;
  StudioStartup startup;
  startup.historyFolder = history;
  auto* studio = new Studio(&window, startup);
  studio->start();
  window.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
  QTest::qWait(50);
  EXPECT_TRUE(studio->teleopPanel()->isVisible()) << "an old version's layout was restored";
  EXPECT_TRUE(window.screen()->availableGeometry().contains(window.frameGeometry()));
  // The same geometry with a layout of this version: restored, but inside the screen.
  EXPECT_TRUE(window.restoreLayout(geometry, window.saveLayoutState()));
  QTest::qWait(50);
  EXPECT_TRUE(window.screen()->availableGeometry().contains(window.frameGeometry()))
      << window.width() << "x" << window.height();
  EXPECT_FALSE(window.restoreLayout(geometry, QByteArray("not a layout")));
}

TEST(StudioSettings, StudioConfigurationOpensSavesAndRefusesBadFilesByKey) {
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  MainWindow window;
  StudioStartup startup;
  startup.useSettings = false;
  startup.historyFolder = dir.filePath(QStringLiteral("history"));
  auto* studio = new Studio(&window, startup);
  studio->start();
  for (const char* name : {"actionOpenConfig", "actionSaveConfig", "actionEditConfig", "actionLoadCalibration"})
    EXPECT_NE(window.findChild<QAction*>(QString::fromLatin1(name)), nullptr) << name;

  core::StudioConfig config = studio->config();
  config.translation_scale = 0.4;
  config.safety.workspace_max_mm = {500.0, 600.0, 700.0};
  const QString path = dir.filePath(QStringLiteral("studio.json"));
  core::writeStudioConfig(path.toStdString(), config);
  QString error;
  ASSERT_TRUE(studio->openConfig(path, &error)) << error.toStdString();
  EXPECT_DOUBLE_EQ(studio->config().translation_scale, 0.4);
  ASSERT_TRUE(window.sceneModel()->workspaceBox());
  EXPECT_DOUBLE_EQ(window.sceneModel()->workspaceBox()->max_B_mm.y(), 600.0);

  const QString copy = dir.filePath(QStringLiteral("copy.json"));
  ASSERT_TRUE(studio->saveConfig(copy, &error)) << error.toStdString();
  EXPECT_DOUBLE_EQ(core::readStudioConfig(copy.toStdString()).translation_scale, 0.4);
  EXPECT_EQ(studio->configPath(), copy);

  QFile bad(dir.filePath(QStringLiteral("bad.json")));
  ASSERT_TRUE(bad.open(QIODevice::WriteOnly));
  bad.write(R"({"format": "pamc-studio/1", "teleop": {"translation_scale": 50}})");
  bad.close();
  EXPECT_FALSE(studio->openConfig(bad.fileName(), &error));
  EXPECT_TRUE(error.contains(QStringLiteral("translation_scale"))) << error.toStdString();
  EXPECT_DOUBLE_EQ(studio->config().translation_scale, 0.4) << "a refused file changed the configuration";
  EXPECT_FALSE(studio->saveConfig(dir.filePath(QStringLiteral("missing/x.json")), &error));
  EXPECT_TRUE(error.contains(QStringLiteral("missing"))) << error.toStdString();
}

TEST(CalibrationStore, SavesNeverOverwriteAndAgesReadPlainly) {
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  CalibrationStore store(dir.filePath(QStringLiteral("h")));
  EXPECT_FALSE(store.newestSaved());
  core::CalibrationResult a;
  a.method = "pamc";
  a.created = "2026-12-13T18:00:00Z";
  core::CalibrationResult b = a;  // same second: the name must not clash
  b.X_WB.translation() = Eigen::Vector3d(1.0, 2.0, 3.0);
  const QString pa = store.save(a), pb = store.save(b);
  ASSERT_FALSE(pa.isEmpty());
  ASSERT_FALSE(pb.isEmpty());
  EXPECT_NE(pa, pb);
  EXPECT_EQ(store.savedCount(), 2);
  EXPECT_NEAR(core::readResult(pa.toStdString()).X_WB.translation().norm(), 0.0, 1e-12);
  EXPECT_EQ(store.statusText(), QStringLiteral("No calibration active"));
  store.apply(a, pa);
  EXPECT_EQ(store.statusText(QDateTime::fromString(QStringLiteral("2026-12-13T18:03:10Z"), Qt::ISODate)),
            QStringLiteral("Active: X_WB from pamc (%1), made 3 min ago").arg(QFileInfo(pa).fileName()));
  EXPECT_EQ(describeAge(2), QStringLiteral("just now"));
  EXPECT_EQ(describeAge(7500), QStringLiteral("2 h 5 min"));
  QString error;
  EXPECT_FALSE(store.applyFile(dir.filePath(QStringLiteral("none.json")), &error));
  EXPECT_TRUE(error.contains(QStringLiteral("none.json"))) << error.toStdString();
}

}  // namespace
}  // namespace pamc::ui
