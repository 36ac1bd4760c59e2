// The dead-man as a heartbeat, through the real teleoperation panel on the simulated studio: a
// GUI thread that stalls while the operator holds engage lets go of the robot within the
// dead-man timeout (and a late heartbeat does not take it back); a modal dialog, a window
// deactivation and the loss of the application's focus let go at once; Esc stops the robot from
// inside a modal dialog; reduced speed is on at the first engagement; the session's event log is
// written by the studio and the halts list is read back from it; a log that cannot be opened is
// said in the status bar and the app goes on.

#include "pamc/core/Formats.h"
#include "pamc/devices/EventLog.h"
#include "pamc/devices/sim/SimulatedDevices.h"
#include "pamc/ui/CalibrationStore.h"
#include "pamc/ui/DeviceSession.h"
#include "pamc/ui/MainWindow.h"
#include "pamc/ui/Studio.h"
#include "pamc/ui/TeleopPanel.h"

#include <QApplication>
#include <QCheckBox>
#include <QDialog>
#include <QFile>
#include <QLabel>
#include <QListWidget>
#include <QMessageBox>
#include <QPushButton>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>

#include "TestTiming.h"
#include "UiTestSupport.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <mutex>
#include <thread>

namespace pamc::ui {
namespace {

using namespace pamc::ui::test_support;
using Clock = std::chrono::steady_clock;

// The simulated robot, with the time of every streamJoints() call written down.
class StreamRecordingRobot final : public devices::Robot {
 public:
  explicit StreamRecordingRobot(std::shared_ptr<devices::Robot> robot) : robot_(std::move(robot)) {}
  std::string describe() const override { return robot_->describe(); }
  void start(devices::StateHandler handler) override { robot_->start(std::move(handler)); }
  void stop() override { robot_->stop(); }
  devices::DeviceStatus status() const override { return robot_->status(); }
  std::optional<devices::RobotState> latestState() const override { return robot_->latestState(); }
  bool moveJoints(const std::vector<double>& q, double speed) override { return robot_->moveJoints(q, speed); }
  bool streamJoints(const std::vector<double>& q) override {
    {
      std::lock_guard lock(mutex_);
      streams_.push_back(Clock::now());
    }
    return robot_->streamJoints(q);
  }
  bool stopMotion(devices::StopKind kind) override { return robot_->stopMotion(kind); }
  void enableStreaming() override { robot_->enableStreaming(); }
  bool clearError() override { return robot_->clearError(); }

  std::vector<Clock::time_point> streams() const {
    std::lock_guard lock(mutex_);
    return streams_;
  }

 private:
  std::shared_ptr<devices::Robot> robot_;
  mutable std::mutex mutex_;
  std::vector<Clock::time_point> streams_;
};

double msBetween(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

struct TeleopSafety : ::testing::Test {
  QTemporaryDir history;
  MainWindow window;
  Studio* studio = nullptr;
  TeleopPanel* teleop = nullptr;
  std::shared_ptr<StreamRecordingRobot> robot;

  void SetUp() override {
    ASSERT_TRUE(history.isValid());
    studio = new Studio(&window, simulatedStartup(history.path()));
    studio->start();
    // The studio's own robot replaced by the same simulated arm, its stream calls timed.
    robot = std::make_shared<StreamRecordingRobot>(studio->session()->simulatedStudio()->robot());
    studio->session()->connectRobot(robot, QStringLiteral("sim://"));
    ASSERT_NO_FATAL_FAILURE(showActiveWithData(window, *studio));
    teleop = studio->teleopPanel();
    core::CalibrationResult truth;
    truth.method = "pamc";
    truth.X_WB = studio->session()->simulatedStudio()->withStudio([](devices::SimulatedStudio& s) { return s.truth().X_WB; });
    truth.created = core::utcTimestampNow();
    studio->calibrations()->apply(truth);
  }

  core::TeleopState state() const { return teleop->status().state; }

  void armAndEngageWithSpace() {
    ASSERT_TRUE(teleop->arm());
    ASSERT_TRUE(waitFor([&] { return state() == core::TeleopState::Armed; }, 5000)) << teleop->stateText().toStdString();
    QTest::keyPress(&window, Qt::Key_Space);
    ASSERT_TRUE(teleop->deadmanHeld());
    ASSERT_TRUE(waitFor([&] { return state() == core::TeleopState::Engaged; }, 5000)) << teleop->stateText().toStdString();
    const auto streamed = teleop->status().streamed;
    ASSERT_TRUE(waitFor([&] { return teleop->status().streamed > streamed + 5; }, 5000)) << "engaged but nothing streamed";
  }

  bool logged(const QString& text) const { return teleop->haltLog().join('\n').contains(text); }
};

TEST_F(TeleopSafety, AStalledGuiThreadLetsGoOfTheRobotWithinTheDeadmanTimeout) {
  const double timeout_ms = studio->config().safety.deadman_timeout_ms;
  armAndEngageWithSpace();

  // The GUI thread blocked for a second inside a slot, the dead-man still held.
  Clock::time_point blockStart, blockEnd;
  bool blocked = false;
  QTimer::singleShot(0, &window, [&] {
    blockStart = Clock::now();
    std::this_thread::sleep_for(std::chrono::seconds(1));
    blockEnd = Clock::now();
    blocked = true;
  });
  ASSERT_TRUE(waitFor([&] { return blocked; }, 5000));
  QTest::qWait(300);  // the GUI turns again, Space still held

  const std::vector<Clock::time_point> streams = robot->streams();
  const auto before = std::count_if(streams.begin(), streams.end(), [&](Clock::time_point t) {
    return t <= blockStart && msBetween(t, blockStart) < 200.0;
  });
  EXPECT_GT(before, 3) << "the robot was not being streamed to when the GUI stalled";
  double latest_ms = -1.0;
  for (const Clock::time_point& t : streams)
    if (t > blockStart) latest_ms = std::max(latest_ms, msBetween(blockStart, t));
  const double limit_ms = testing::timeLimit(timeout_ms + 20.0);  // one 50 Hz stream period
  std::printf("GUI blocked 1 s while engaged: last target %.1f ms after the block began (limit %.0f ms, dead-man "
              "timeout %.0f ms)\n",
              latest_ms, limit_ms, timeout_ms);
  EXPECT_LE(latest_ms, limit_ms);

  // After the stall the hold is over: the heartbeat that was late does not engage again.
  EXPECT_FALSE(teleop->deadmanHeld());
  EXPECT_NE(state(), core::TeleopState::Engaged);
  const auto after = robot->streams();
  EXPECT_TRUE(std::none_of(after.begin(), after.end(), [&](Clock::time_point t) { return t > blockEnd; }))
      << "targets streamed again after the stall, with no new press";
  EXPECT_TRUE(logged(QStringLiteral("did not respond"))) << teleop->haltLog().join('\n').toStdString();
  QTest::keyRelease(&window, Qt::Key_Space);
}

TEST_F(TeleopSafety, AModalDialogOpeningLetsGoAtOnce) {
  ASSERT_TRUE(teleop->arm());
  ASSERT_TRUE(waitFor([&] { return state() == core::TeleopState::Armed; }, 5000));
  auto* engage = child<QPushButton>(&window, "teleopEngage");
  QTest::mousePress(engage, Qt::LeftButton);
  ASSERT_TRUE(waitFor([&] { return state() == core::TeleopState::Engaged; }, 5000)) << teleop->stateText().toStdString();

  // A dialog that does not block the event loop: without the release the heartbeat would go on
  // and the robot would follow the hand behind it.
  QDialog dialog(&window);
  dialog.setWindowTitle(QStringLiteral("a question"));
  dialog.open();
  EXPECT_FALSE(teleop->deadmanHeld()) << "the dialog opened and the hold went on";
  ASSERT_TRUE(waitFor([&] { return state() == core::TeleopState::Armed; }, 1000)) << teleop->stateText().toStdString();
  const auto streamed = teleop->status().streamed;
  QTest::qWait(300);
  EXPECT_EQ(teleop->status().streamed, streamed) << "released, yet targets kept flowing";
  EXPECT_TRUE(logged(QStringLiteral("released: a dialog opened"))) << teleop->haltLog().join('\n').toStdString();
  dialog.close();
  QTest::mouseRelease(engage, Qt::LeftButton);
}

TEST_F(TeleopSafety, EscStopsTheRobotFromInsideAModalDialog) {
  armAndEngageWithSpace();
  bool stopped = false;
  QObject::connect(teleop, &TeleopPanel::emergencyStopped, [&] { stopped = true; });
  QMessageBox box(QMessageBox::Question, QStringLiteral("Drive the robot"), QStringLiteral("Start moving?"),
                  QMessageBox::Yes | QMessageBox::No, &window);
  box.open();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&box));
  QTest::keyClick(&box, Qt::Key_Escape);
  EXPECT_TRUE(stopped) << "Esc in a dialog did not reach the emergency stop";
  ASSERT_TRUE(waitFor([&] { return state() == core::TeleopState::Halted; }, 2000)) << teleop->stateText().toStdString();
  EXPECT_TRUE(teleop->stateText().contains(QStringLiteral("emergency stop"))) << teleop->stateText().toStdString();
  EXPECT_FALSE(box.isVisible()) << "the dialog kept its own Esc (closing) as well";
  QTest::keyRelease(&window, Qt::Key_Space);
}

TEST_F(TeleopSafety, WindowDeactivationLetsGoAtOnce) {
  armAndEngageWithSpace();
  QWidget other;
  other.setWindowTitle(QStringLiteral("another window"));
  other.resize(200, 100);
  other.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&other));
  other.activateWindow();
  ASSERT_TRUE(QTest::qWaitForWindowActive(&other));
  EXPECT_FALSE(teleop->deadmanHeld()) << "the main window lost the focus and the hold went on";
  ASSERT_TRUE(waitFor([&] { return state() == core::TeleopState::Armed; }, 1000)) << teleop->stateText().toStdString();
  EXPECT_TRUE(logged(QStringLiteral("released: the window lost focus"))) << teleop->haltLog().join('\n').toStdString();
  // The key's release, in the other window, changes nothing more.
  QTest::keyRelease(&other, Qt::Key_Space);
  EXPECT_EQ(state(), core::TeleopState::Armed);
}

TEST_F(TeleopSafety, ReducedSpeedIsOnAtTheFirstEngagementAndSwitchable) {
  auto* reduced = child<QCheckBox>(&window, "teleopReducedSpeed");
  EXPECT_TRUE(reduced->isChecked());
  armAndEngageWithSpace();
  ASSERT_TRUE(waitFor([&] { return teleop->status().reduced_speed; }, 2000));
  reduced->setChecked(false);
  ASSERT_TRUE(waitFor([&] { return !teleop->status().reduced_speed; }, 2000)) << "the switch did not reach the loop";
  QTest::keyRelease(&window, Qt::Key_Space);
  // Reconnecting a device starts at reduced speed again.
  studio->session()->connectRobot(robot, QStringLiteral("sim://"));
  EXPECT_TRUE(reduced->isChecked());
}

TEST_F(TeleopSafety, TheStudioWritesTheSessionsEventLogAndTheHaltsAreReadFromIt) {
  const std::shared_ptr<devices::EventLog> log = studio->eventLog();
  ASSERT_TRUE(log) << studio->eventLogError().toStdString();
  const QString path = QString::fromStdString(log->path().string());
  const QString state = qEnvironmentVariable("XDG_STATE_HOME");
  EXPECT_TRUE(path.startsWith(state + QStringLiteral("/pamc-studio/events-"))) << path.toStdString();
  EXPECT_TRUE(path.endsWith(QStringLiteral(".jsonl")));
  EXPECT_TRUE(child<QLabel>(&window, "EventLogStatus")->text().contains(QStringLiteral("events-")));

  auto details = [&](devices::EventKind kind) {
    QStringList found;
    for (const devices::Event& e : devices::readEventLog(log->path()))
      if (e.kind == kind) found << QString::fromStdString(e.detail);
    return found.join('\n');
  };
  const QString device = details(devices::EventKind::Device);
  EXPECT_TRUE(device.contains(QStringLiteral("tracker connected: sim://"))) << device.toStdString();
  EXPECT_TRUE(device.contains(QStringLiteral("robot disconnected: sim://"))) << device.toStdString();
  EXPECT_TRUE(device.contains(QStringLiteral("robot connected: sim://"))) << device.toStdString();
  EXPECT_TRUE(details(devices::EventKind::Calibration).contains(QStringLiteral("applied X_WB from pamc")))
      << details(devices::EventKind::Calibration).toStdString();
  QString error;
  EXPECT_FALSE(studio->session()->connectRobot(QStringLiteral("bogus://nowhere"), &error));
  EXPECT_TRUE(details(devices::EventKind::Device).contains(QStringLiteral("robot not connected: bogus://nowhere")))
      << details(devices::EventKind::Device).toStdString();

  // A halt that only the file knows (neither the loop nor the panel produced it) is listed.
  log->record(devices::EventKind::Halt, "tracker data stale (written by the test)");
  ASSERT_TRUE(waitFor([&] { return teleop->haltLog().join('\n').contains(QStringLiteral("HALT: tracker data stale (written by the test)")); }, 2000))
      << teleop->haltLog().join('\n').toStdString();

  // A long reason wraps at word breaks inside the list instead of running off its edge.
  const std::string longReason =
      "the controller reports a flange pose 3.2 mm and 0.8 deg away from the model's pose of its joints times "
      "robot_tool_in_flange, beyond robot_pose_tolerance: check the tool frame set on the controller";
  log->record(devices::EventKind::Halt, longReason);
  auto* halts = child<QListWidget>(&window, "teleopHalts");
  ASSERT_TRUE(waitFor([&] { return halts->count() > 0 && halts->item(0)->text().contains(QString::fromStdString(longReason)); }, 2000));
  halts->doItemsLayout();
  const QRect shown = halts->visualItemRect(halts->item(0));
  EXPECT_LE(shown.width(), halts->viewport()->width());
  EXPECT_GE(shown.height(), 2 * halts->fontMetrics().height()) << "one line, cut at the list's edge";
  EXPECT_EQ(halts->item(0)->toolTip(), halts->item(0)->text()) << "the full line is not in the tooltip";

  // The loop records into the same file: an emergency stop while armed is there, and listed.
  ASSERT_TRUE(studio->session()->connectRobot(QStringLiteral("sim://")));
  ASSERT_TRUE(waitFor([&] { return studio->session()->latestRobotState().has_value(); }));
  ASSERT_TRUE(teleop->arm());
  ASSERT_TRUE(waitFor([&] { return teleop->status().state == core::TeleopState::Armed; }, 5000));
  QTest::keyClick(&window, Qt::Key_Escape);
  ASSERT_TRUE(waitFor([&] { return !details(devices::EventKind::EStop).isEmpty(); }, 2000)) << "no e-stop in the log";
  EXPECT_TRUE(waitFor([&] { return teleop->haltLog().join('\n').contains(QStringLiteral("E-STOP")); }, 2000))
      << teleop->haltLog().join('\n').toStdString();
}

TEST(TeleopSafetyEventLog, ALogThatCannotBeOpenedIsSaidInTheStatusBarAndTheAppGoesOn) {
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  QFile blocker(dir.filePath(QStringLiteral("not-a-folder")));
  ASSERT_TRUE(blocker.open(QIODevice::WriteOnly));
  blocker.close();
  const QByteArray saved = qgetenv("XDG_STATE_HOME");
  qputenv("XDG_STATE_HOME", dir.filePath(QStringLiteral("not-a-folder/state")).toUtf8());
  {
    MainWindow window;
    StudioStartup startup;
    startup.useSettings = false;
    startup.historyFolder = dir.filePath(QStringLiteral("history"));
    Studio studio(&window, startup);
    EXPECT_FALSE(studio.eventLog());
    EXPECT_FALSE(studio.eventLogError().isEmpty());
    auto* label = window.statusBar()->findChild<QLabel*>(QStringLiteral("EventLogStatus"));
    ASSERT_NE(label, nullptr);
    EXPECT_TRUE(label->text().contains(QStringLiteral("OFF"))) << label->text().toStdString();
    EXPECT_TRUE(label->toolTip().contains(QStringLiteral("not-a-folder"))) << label->toolTip().toStdString();
    // Still usable: teleoperation says why it cannot arm, in its list.
    EXPECT_FALSE(studio.teleopPanel()->arm());
    EXPECT_FALSE(studio.teleopPanel()->haltLog().isEmpty());
  }
  qputenv("XDG_STATE_HOME", saved);
}

}  // namespace
}  // namespace pamc::ui
