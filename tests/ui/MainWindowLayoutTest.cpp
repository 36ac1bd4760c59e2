// The studio's layout on small laptop screens (issue 14): at 1366x768 and 1280x720 the window
// keeps that size (no panel's minimum size pushes it wider or taller than the screen), no two
// visible docks overlap, every visible dock lies inside the window, and the emergency stop is
// inside the window at its full size, outside every dock, in the same place whatever the docks
// do. The window opens inside the screen; View > Reset Layout puts back every panel; the theme
// is dark by default and switches to light and back. Offscreen, with the studio's settings
// neither read nor written (StudioSettingsTest has the layout's and the theme's round trip).

#include "pamc/ui/DeviationChart.h"
#include "pamc/ui/MainWindow.h"
#include "pamc/ui/Studio.h"
#include "pamc/ui/TeleopPanel.h"
#include "pamc/ui/Theme.h"

#include <QAction>
#include <QApplication>
#include <QChart>
#include <QDockWidget>
#include <QLabel>
#include <QListWidget>
#include <QMenuBar>
#include <QPushButton>
#include <QScreen>
#include <QScrollArea>
#include <QStyle>
#include <QToolBar>
#include <QTemporaryDir>
#include <QSignalSpy>
#include <QTest>

#include "UiTestSupport.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace pamc::ui {
namespace {

using namespace pamc::ui::test_support;

QRect inWindow(const QWidget* widget, const QWidget* window) {
  return QRect(widget->mapTo(window, QPoint(0, 0)), widget->size());
}

// The docks shown in the window: of a tab group only the tab in front (Qt parks the others,
// "visible", outside the window), and exactly one of each group.
QList<QDockWidget*> dockedAndVisible(const QMainWindow& window) {
  QList<QDockWidget*> docks;
  for (QDockWidget* dock : window.findChildren<QDockWidget*>()) {
    if (!dock->isVisible() || dock->isFloating()) continue;
    const QList<QDockWidget*> tabs = window.tabifiedDockWidgets(dock);
    if (!tabs.isEmpty()) {
      int shown = dock->visibleRegion().isEmpty() ? 0 : 1;
      for (QDockWidget* other : tabs) shown += other->isVisible() && !other->visibleRegion().isEmpty();
      EXPECT_EQ(shown, 1) << "tab group of " << dock->objectName().toStdString();
      if (dock->visibleRegion().isEmpty()) continue;
    }
    docks << dock;
  }
  return docks;
}

// What a user sees at this window size: every visible dock inside the window and apart from
// the others, and the emergency stop whole, inside the window and in no dock.
void expectUsable(QMainWindow& window, const QSize& size) {
  SCOPED_TRACE(testing::Message() << size.width() << "x" << size.height());
  window.resize(size);
  QTest::qWait(50);
  EXPECT_EQ(window.size(), size) << "the panels' minimum sizes make the window " << window.width() << "x"
                                 << window.height();
  const QRect all = window.rect();
  const QList<QDockWidget*> docks = dockedAndVisible(window);
  EXPECT_GE(docks.size(), 4);
  for (int i = 0; i < docks.size(); ++i) {
    const QRect a = inWindow(docks[i], &window);
    EXPECT_TRUE(all.contains(a)) << docks[i]->objectName().toStdString() << " is not inside the window";
    for (int j = i + 1; j < docks.size(); ++j)
      EXPECT_FALSE(a.intersects(inWindow(docks[j], &window)))
          << docks[i]->objectName().toStdString() << " overlaps " << docks[j]->objectName().toStdString();
  }
  auto* estop = child<QPushButton>(&window, "emergencyStop");
  ASSERT_NE(estop, nullptr);
  EXPECT_TRUE(estop->isVisible());
  const QRect stop = inWindow(estop, &window);
  EXPECT_TRUE(all.contains(stop)) << "the emergency stop is (partly) outside the window";
  EXPECT_GE(estop->width(), estop->sizeHint().width());
  EXPECT_GE(estop->height(), estop->sizeHint().height());
  for (QDockWidget* dock : window.findChildren<QDockWidget*>()) {
    EXPECT_FALSE(dock->isAncestorOf(estop)) << "the emergency stop is inside " << dock->objectName().toStdString();
    if (dock->isVisible() && !dock->isFloating()) {
      EXPECT_FALSE(stop.intersects(inWindow(dock, &window))) << dock->objectName().toStdString();
    }
  }
}

class MainWindowLayout : public testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(dir_.isValid());
    StudioStartup startup;
    startup.useSettings = false;
    startup.historyFolder = dir_.filePath(QStringLiteral("history"));
    studio_ = new Studio(&window_, startup);
    studio_->start();
    window_.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&window_));
  }

  QTemporaryDir dir_;
  MainWindow window_;
  Studio* studio_ = nullptr;  // owned by the window
};

TEST_F(MainWindowLayout, EveryPanelFitsWithoutOverlapOnLaptopScreens) {
  expectUsable(window_, QSize(1366, 768));
  expectUsable(window_, QSize(1280, 720));
}

TEST_F(MainWindowLayout, TheEmergencyStopStaysInPlaceWhateverTheDocksDo) {
  window_.resize(1366, 768);
  QTest::qWait(50);
  auto* estop = child<QPushButton>(&window_, "emergencyStop");
  ASSERT_NE(estop, nullptr);
  // Measured from the window's top-right corner, where it is.
  auto place = [&] {
    const QRect r = inWindow(estop, &window_);
    return QRect(QPoint(window_.width() - r.left(), r.top()), r.size());
  };
  const QRect before = place();
  for (QDockWidget* dock : window_.findChildren<QDockWidget*>()) dock->hide();
  QTest::qWait(50);
  EXPECT_TRUE(estop->isVisible());
  EXPECT_EQ(place(), before) << "hiding the panels moved the emergency stop";
  for (QDockWidget* dock : window_.findChildren<QDockWidget*>()) dock->show();
  studio_->teleopPanel()->setFloating(true);
  QTest::qWait(50);
  EXPECT_TRUE(estop->isVisible());
  EXPECT_EQ(place(), before) << "floating the teleoperation panel moved the emergency stop";
  studio_->teleopPanel()->setFloating(false);
  window_.resize(1280, 720);
  QTest::qWait(50);
  EXPECT_EQ(place(), before) << "a smaller window moved the emergency stop";
}

TEST(MainWindowGeometry, TheDefaultGeometryLiesInTheAvailableScreen) {
  for (const QRect available : {QRect(0, 0, 1366, 728), QRect(0, 0, 1280, 720), QRect(1920, 24, 1366, 744),
                                QRect(0, 0, 800, 600)}) {
    const QRect rect = MainWindow::defaultGeometry(available);
    EXPECT_TRUE(available.contains(rect)) << available.width() << "x" << available.height();
    EXPECT_EQ(rect.size(), available.size()) << "a small screen is used whole";
  }
  const QRect big(0, 0, 2560, 1400);
  const QRect rect = MainWindow::defaultGeometry(big);
  EXPECT_EQ(rect.size(), QSize(1600, 1000));
  EXPECT_EQ(rect.center(), big.center());
}

TEST_F(MainWindowLayout, TheWindowOpensInsideTheScreen) {
  QTest::qWait(50);
  const QRect available = window_.screen()->availableGeometry();
  EXPECT_TRUE(available.contains(window_.frameGeometry()))
      << window_.frameGeometry().width() << "x" << window_.frameGeometry().height() << " on " << available.width()
      << "x" << available.height();
  // A window made larger than the screen comes back into it.
  window_.resize(available.size() + QSize(600, 400));
  window_.fitToScreen(false);
  QTest::qWait(50);
  EXPECT_TRUE(available.contains(window_.frameGeometry()));
}

TEST_F(MainWindowLayout, TallPanelsScrollAndLongTextsWrap) {
  window_.resize(1280, 720);
  QTest::qWait(50);
  // Every panel's content is in a scroll area: below its minimum size it scrolls.
  for (QDockWidget* dock : window_.findChildren<QDockWidget*>())
    EXPECT_NE(qobject_cast<QScrollArea*>(dock->widget()), nullptr) << dock->objectName().toStdString();
  for (const char* name : {"teleopState", "teleopNotice", "teleopEngageBlocker", "teleopClearance", "deviationStatus",
                           "trackerError", "robotError"})
    EXPECT_TRUE(child<QLabel>(&window_, name)->wordWrap()) << name;
  auto* halts = child<QListWidget>(&window_, "teleopHalts");
  EXPECT_TRUE(halts->wordWrap());
  EXPECT_EQ(halts->textElideMode(), Qt::ElideNone);
}

TEST_F(MainWindowLayout, ResetLayoutPutsEveryPanelBack) {
  window_.resize(1366, 768);
  QTest::qWait(50);
  QMap<QString, Qt::DockWidgetArea> areas;
  QMap<QString, bool> visible;
  for (QDockWidget* dock : window_.findChildren<QDockWidget*>()) {
    areas[dock->objectName()] = window_.dockWidgetArea(dock);
    visible[dock->objectName()] = dock->isVisible();
  }
  ASSERT_EQ(areas.value(QStringLiteral("DevicePanel")), Qt::LeftDockWidgetArea);
  ASSERT_EQ(areas.value(QStringLiteral("CalibrationPanel")), Qt::RightDockWidgetArea);
  ASSERT_EQ(areas.value(QStringLiteral("TeleopPanel")), Qt::BottomDockWidgetArea);
  ASSERT_EQ(areas.value(QStringLiteral("DeviationChart")), Qt::BottomDockWidgetArea);
  auto* calibration = child<QDockWidget>(&window_, "CalibrationPanel");
  auto* devices = child<QDockWidget>(&window_, "DevicePanel");
  auto* deviation = child<QDockWidget>(&window_, "DeviationChart");
  auto* teleop = child<QDockWidget>(&window_, "TeleopPanel");
  ASSERT_EQ(areas.value(QStringLiteral("TakesPanel")), Qt::RightDockWidgetArea);
  EXPECT_EQ(window_.tabifiedDockWidgets(calibration).size(), 3) << "multi-pose, comparison and takes as its tabs";

  // What an operator may do to the docks: move, float, close, stack into one area.
  window_.addDockWidget(Qt::RightDockWidgetArea, teleop);
  window_.addDockWidget(Qt::LeftDockWidgetArea, deviation);
  devices->setFloating(true);
  calibration->close();
  QTest::qWait(50);
  ASSERT_EQ(window_.dockWidgetArea(teleop), Qt::RightDockWidgetArea);

  QAction* reset = child<QAction>(&window_, "actionResetLayout");
  ASSERT_NE(reset, nullptr);
  reset->trigger();
  QTest::qWait(50);
  for (QDockWidget* dock : window_.findChildren<QDockWidget*>()) {
    const std::string name = dock->objectName().toStdString();
    EXPECT_EQ(window_.dockWidgetArea(dock), areas.value(dock->objectName())) << name;
    EXPECT_EQ(dock->isVisible(), visible.value(dock->objectName())) << name;
    EXPECT_FALSE(dock->isFloating()) << name;
  }
  EXPECT_EQ(window_.tabifiedDockWidgets(calibration).size(), 3);
  EXPECT_TRUE(calibration->isVisible()) << "the first tab is in front";
  expectUsable(window_, QSize(1366, 768));
  expectUsable(window_, QSize(1280, 720));
}

TEST_F(MainWindowLayout, DarkByDefaultAndLightOnRequest) {
  EXPECT_EQ(window_.theme(), Theme::Dark);
  EXPECT_EQ(QApplication::style()->name().toLower(), QStringLiteral("fusion"));
  EXPECT_LT(QApplication::palette().color(QPalette::Window).lightness(), 100);
  EXPECT_GT(QApplication::palette().color(QPalette::WindowText).lightness(), 200);
  QAction* dark = child<QAction>(&window_, "actionDarkTheme");
  ASSERT_NE(dark, nullptr);
  EXPECT_TRUE(dark->isChecked());
  QChart* chart = studio_->deviationChart()->chart();
  EXPECT_EQ(chart->backgroundBrush().color(), studio_->deviationChart()->palette().color(QPalette::Base));

  // A halt's red stays readable on either palette: far enough from the window colour.
  auto contrast = [](const QColor& a, const QColor& b) {
    auto luminance = [](const QColor& c) {
      auto channel = [](double v) { return v <= 0.03928 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); };
      return 0.2126 * channel(c.redF()) + 0.7152 * channel(c.greenF()) + 0.0722 * channel(c.blueF());
    };
    const double la = luminance(a), lb = luminance(b);
    return (std::max(la, lb) + 0.05) / (std::min(la, lb) + 0.05);
  };
  const QPalette darkPalette = QApplication::palette();
  EXPECT_GE(contrast(signalColour(Signal::Danger, darkPalette), darkPalette.color(QPalette::Window)), 4.5);
  EXPECT_GE(contrast(darkPalette.color(QPalette::WindowText), darkPalette.color(QPalette::Window)), 7.0);

  QSignalSpy changed(&window_, &MainWindow::themeChanged);
  dark->trigger();
  EXPECT_EQ(window_.theme(), Theme::Light);
  ASSERT_EQ(changed.size(), 1);
  const QPalette light = QApplication::palette();
  EXPECT_GT(light.color(QPalette::Window).lightness(), 180);
  EXPECT_LT(light.color(QPalette::WindowText).lightness(), 80);
  EXPECT_GE(contrast(signalColour(Signal::Danger, light), light.color(QPalette::Window)), 3.5);
  QTest::qWait(20);
  EXPECT_EQ(chart->backgroundBrush().color(), studio_->deviationChart()->palette().color(QPalette::Base))
      << "the chart did not follow the palette";
  window_.setTheme(Theme::Dark);
  EXPECT_TRUE(dark->isChecked());
  EXPECT_LT(QApplication::palette().color(QPalette::Window).lightness(), 100);
  EXPECT_EQ(themeFromName(QStringLiteral(" Light ")), Theme::Light);
  EXPECT_EQ(themeFromName(QStringLiteral("dark")), Theme::Dark);
  EXPECT_FALSE(themeFromName(QStringLiteral("purple")));
}

TEST_F(MainWindowLayout, TheSafetyStripCannotBeHiddenOrMoved) {
  QWidget* strip = window_.safetyStrip();
  ASSERT_NE(strip, nullptr);
  // The menu bar's corner, in the window (never a desktop's global menu, which has no corner).
  EXPECT_EQ(window_.menuBar()->cornerWidget(Qt::TopRightCorner), strip);
  EXPECT_FALSE(window_.menuBar()->isNativeMenuBar());
  EXPECT_TRUE(strip->isVisible());
  QPushButton* estop = studio_->teleopPanel()->emergencyStopButton();
  EXPECT_TRUE(strip->isAncestorOf(estop));
  EXPECT_TRUE(window_.findChildren<QToolBar*>().isEmpty()) << "a toolbar, which could be hidden or moved";
  // At the top right: its right edge near the window's, above the docks.
  const QRect stop = inWindow(estop, &window_);
  EXPECT_GE(stop.right(), window_.width() - 24);
  for (QDockWidget* dock : dockedAndVisible(window_)) EXPECT_LT(stop.bottom(), inWindow(dock, &window_).top());
}

}  // namespace
}  // namespace pamc::ui
