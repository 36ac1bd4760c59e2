// The operator's flows on the simulated studio, clicked through the real widgets offscreen: connect
// sim://, one-click PAMC calibration checked against the simulated truth, save (history, never
// overwritten) and apply; the teleoperation state machine through the Arm button, the Space key
// (dead-man) and Esc (emergency stop); a failing device that shows its error and leaves the app
// usable.

#include "pamc/core/Deviation.h"
#include "pamc/core/Formats.h"
#include "pamc/devices/sim/SimulatedDevices.h"
#include "pamc/ui/CalibrationPanel.h"
#include "pamc/ui/CalibrationStore.h"
#include "pamc/ui/DevicePanel.h"
#include "pamc/ui/DeviceSession.h"
#include "pamc/ui/MainWindow.h"
#include "pamc/ui/MultiPosePanel.h"
#include "pamc/ui/SceneModel.h"
#include "pamc/ui/Studio.h"
#include "pamc/ui/TeleopPanel.h"

#include <QComboBox>
#include <QDir>
#include <QElapsedTimer>
#include <QLabel>
#include <QListWidget>
#include <QProgressBar>
#include <QPushButton>
#include <QStatusBar>
#include <QTcpServer>
#include <QTemporaryDir>
#include <QTest>

#include "UiTestSupport.h"

#include <gtest/gtest.h>

#include <functional>
#include <numbers>
#include "pamc/core/Units.h"

using pamc::core::kDegPerRad;

namespace pamc::ui {
namespace {

using namespace pamc::ui::test_support;




struct StudioFixture : ::testing::Test {
  QTemporaryDir history;
  MainWindow window;
  Studio* studio = nullptr;

  void SetUp() override {
    ASSERT_TRUE(history.isValid());
    studio = new Studio(&window, simulatedStartup(history.path()));
    studio->start();
    window.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
    ASSERT_TRUE(studio->session()->hasTracker());
    ASSERT_TRUE(studio->session()->hasRobot());
    ASSERT_TRUE(waitFor([&] {
      return studio->session()->latestFrame() && studio->session()->latestRobotState();
    })) << "no data from the simulated studio";
  }

  core::Pose trueX_WB() {
    return studio->session()->simulatedStudio()->withStudio([](devices::SimulatedStudio& s) { return s.truth().X_WB; });
  }

  // Clicks Calibrate and waits for the capture to end; true when a result came out.
  bool calibrate() {
    auto* panel = studio->calibrationPanel();
    bool done = false, ok = false;
    auto connection = QObject::connect(panel, &CalibrationPanel::finished, [&](bool success) {
      done = true;
      ok = success;
    });
    QTest::mouseClick(child<QPushButton>(&window, "calibrateButton"), Qt::LeftButton);
    const bool ended = waitFor([&] { return done; }, 20000);
    QObject::disconnect(connection);
    return ended && ok;
  }
};

using StudioFlow = StudioFixture;

TEST_F(StudioFlow, SimStartsConnectedAndFeedsTheScene) {
  auto* trackerLink = child<QLabel>(&window, "trackerLink");
  auto* robotLink = child<QLabel>(&window, "robotLink");
  ASSERT_TRUE(waitFor([&] { return trackerLink->text().contains(QStringLiteral("connected")); }));
  EXPECT_TRUE(robotLink->text().contains(QStringLiteral("connected")));
  // The scene shows the tracker's bodies relative to W and the robot from its joint state.
  const SceneModel& model = *window.sceneModel();
  ASSERT_TRUE(waitFor([&] { return model.trackedBodies().count("gripper") && model.frame("C"); }));
  EXPECT_TRUE(model.trackedBodies().count("reference"));
  EXPECT_TRUE(model.trackedBodies().count("crbm"));
  EXPECT_EQ(model.robotJointFrames().size(), 7u);  // base + six links of the RM65
  // No calibration yet: the base is not placed, the status bar says so.
  EXPECT_FALSE(model.frame("B"));
  EXPECT_TRUE(window.statusBar()->findChild<QLabel*>(QStringLiteral("SceneDescription"))->text().contains(
      QStringLiteral("not calibrated")));
  // 300 tracker frames a second reach the GUI as at most ~30 coalesced updates.
  int updates = 0;
  auto counting = QObject::connect(studio->session(), &DeviceSession::updated, [&] { ++updates; });
  const auto firstSequence = studio->session()->lastSequence();
  QTest::qWait(1000);
  QObject::disconnect(counting);
  const auto frames = studio->session()->lastSequence() - firstSequence;
  std::printf("in 1 s: %llu tracker frames, %d GUI updates\n", static_cast<unsigned long long>(frames), updates);
  EXPECT_GT(frames, 200u);
  EXPECT_GE(updates, 5);
  EXPECT_LE(updates, 35);
  auto* rate = child<QLabel>(&window, "trackerRate");
  ASSERT_TRUE(waitFor([&] { return rate->text().split(' ').first().toDouble() > 100.0; }, 5000)) << rate->text().toStdString();
}

TEST_F(StudioFlow, OneClickPamcFindsTheSimulatedBaseThenSavesWithoutOverwritingAndApplies) {
  auto* panel = studio->calibrationPanel();
  EXPECT_EQ(panel->frameCount(), 30);
  ASSERT_TRUE(calibrate()) << panel->message().toStdString();
  ASSERT_TRUE(panel->result());
  const core::CalibrationResult first = *panel->result();
  EXPECT_EQ(first.method, "pamc");
  EXPECT_GE(first.samples_used, 25);
  EXPECT_EQ(child<QProgressBar>(&window, "calibrationProgress")->value(), 30);

  const core::Deviation error = core::deviationBetween(first.X_WB, trueX_WB());
  std::printf("PAMC via the panel: |dp| = %.3f mm, dtheta = %.4f deg from the simulated truth; residual %.3f mm, "
              "uncertainty %.3f mm\n",
              error.position_mm, error.rotation_rad * kDegPerRad, first.residual_position_rms_mm,
              first.uncertainty_position_mm);
  EXPECT_LT(error.position_mm, 3.0);
  EXPECT_LT(error.rotation_rad * kDegPerRad, 0.2);
  const QString shown = child<QLabel>(&window, "calibrationResult")->text();
  EXPECT_TRUE(shown.contains(QStringLiteral("Residual"))) << shown.toStdString();
  EXPECT_TRUE(shown.contains(QStringLiteral("Uncertainty")));
  EXPECT_TRUE(shown.contains(QStringLiteral("No previous calibration")));

  auto* save = child<QPushButton>(&window, "calibrationSave");
  ASSERT_TRUE(save->isEnabled());
  QTest::mouseClick(save, Qt::LeftButton);
  EXPECT_FALSE(save->isEnabled()) << "saved once: a second click would duplicate the file";
  QDir dir(history.path());
  QStringList files = dir.entryList({QStringLiteral("*.json")}, QDir::Files);
  ASSERT_EQ(files.size(), 1);
  const core::CalibrationResult reread = core::readResult(dir.filePath(files.first()).toStdString());
  EXPECT_LT(core::deviationBetween(reread.X_WB, first.X_WB).position_mm, 1e-6);

  // A second calibration shows its deviation from the first (the newest saved) and saves a new file.
  ASSERT_TRUE(calibrate()) << panel->message().toStdString();
  const QString second = child<QLabel>(&window, "calibrationResult")->text();
  EXPECT_TRUE(second.contains(QStringLiteral("Deviation from"))) << second.toStdString();
  EXPECT_TRUE(second.contains(files.first())) << second.toStdString();
  QTest::mouseClick(save, Qt::LeftButton);
  files = dir.entryList({QStringLiteral("*.json")}, QDir::Files);
  ASSERT_EQ(files.size(), 2) << "the history keeps every save";
  const core::CalibrationResult firstAgain = core::readResult(dir.filePath(files.first()).toStdString());
  EXPECT_EQ(firstAgain.created, reread.created) << "the first file was rewritten";

  // Apply: the base moves in the scene, the status bar names the active calibration and its age.
  QTest::mouseClick(child<QPushButton>(&window, "calibrationApply"), Qt::LeftButton);
  ASSERT_TRUE(studio->calibrations()->active());
  const auto X_WB = window.sceneModel()->frame("B");
  ASSERT_TRUE(X_WB);
  EXPECT_LT(core::deviationBetween(*X_WB, panel->result()->X_WB).position_mm, 1e-9);
  const QString status = window.statusBar()->findChild<QLabel*>(QStringLiteral("CalibrationStatus"))->text();
  EXPECT_TRUE(status.contains(QStringLiteral("Active: X_WB from pamc"))) << status.toStdString();
  EXPECT_TRUE(status.contains(QStringLiteral("made just now"))) << status.toStdString();
}

TEST_F(StudioFlow, CalibrationRefusesAMovingRobotAndCanBeCancelled) {
  auto* panel = studio->calibrationPanel();
  auto runner = studio->session()->simulatedStudio();
  const auto q = runner->withStudio([](devices::SimulatedStudio& s) { return s.trueJoints(); });
  std::vector<double> target(q.data(), q.data() + q.size());
  target[0] += 0.5;
  ASSERT_TRUE(studio->session()->sharedRobot()->moveJoints(target, 0.05));
  ASSERT_TRUE(waitFor([&] { return studio->session()->latestRobotState()->moving; }, 3000));
  EXPECT_FALSE(panel->startCalibration());
  EXPECT_TRUE(panel->message().contains(QStringLiteral("moving"))) << panel->message().toStdString();
  EXPECT_FALSE(panel->result());
  studio->session()->sharedRobot()->stopMotion(devices::StopKind::Immediate);
  ASSERT_TRUE(waitFor([&] { return !studio->session()->latestRobotState()->moving; }, 3000));
  QTest::qWait(100);

  panel->setFrameCount(3000);  // 10 s of frames: long enough to cancel
  ASSERT_TRUE(panel->startCalibration()) << panel->message().toStdString();
  EXPECT_TRUE(panel->isCapturing());
  auto* cancel = child<QPushButton>(&window, "calibrationCancel");
  EXPECT_TRUE(cancel->isEnabled());
  QTest::qWait(200);
  QTest::mouseClick(cancel, Qt::LeftButton);
  EXPECT_FALSE(panel->isCapturing());
  EXPECT_TRUE(panel->message().contains(QStringLiteral("Cancelled")));
  EXPECT_FALSE(panel->result());
  EXPECT_FALSE(child<QPushButton>(&window, "calibrationSave")->isEnabled());
}

// One source of the robot pose: the configuration says the controller has a 30 mm tool frame
// set, the simulated controller reports its flange. Both captures (PAMC and the multi-pose
// wizard's "Capture here") refuse, naming the controller's pose and the model's; with the
// configuration right again the PAMC capture works.
TEST_F(StudioFlow, CapturesRefuseAControllerPoseThatDisagreesWithTheModel) {
  const core::StudioConfig right = studio->config();
  core::StudioConfig wrong = right;
  wrong.X_F_tool = core::makePose(Eigen::Matrix3d::Identity(), {0.0, 0.0, 30.0});
  studio->setConfig(wrong);
  auto* panel = studio->calibrationPanel();
  panel->setFrameCount(10);
  EXPECT_FALSE(calibrate());
  const QString why = panel->message();
  std::printf("PAMC capture refused: %s\n", why.toUtf8().constData());
  EXPECT_TRUE(why.contains(QStringLiteral("controller's flange pose ("))) << why.toStdString();
  EXPECT_TRUE(why.contains(QStringLiteral("the model's ("))) << why.toStdString();
  EXPECT_TRUE(why.contains(QStringLiteral("robot_tool_in_flange"))) << why.toStdString();
  EXPECT_FALSE(panel->result());

  MultiPosePanel* multi = studio->multiPosePanel();
  multi->setSettleMs(100);
  ASSERT_TRUE(multi->captureHere()) << multi->message().toStdString();
  ASSERT_TRUE(waitFor([&] { return !multi->isBusy(); }, 10000));
  EXPECT_TRUE(multi->samples().samples.empty());
  EXPECT_TRUE(multi->message().contains(QStringLiteral("controller's flange pose ("))) << multi->message().toStdString();

  studio->setConfig(right);
  ASSERT_TRUE(calibrate()) << panel->message().toStdString();
  EXPECT_LT(core::deviationBetween(panel->result()->X_WB, trueX_WB()).position_mm, 3.0);
}

TEST_F(StudioFlow, TeleoperationFollowsTheStateMachine) {
  TeleopPanel* teleop = studio->teleopPanel();
  auto* arm = child<QPushButton>(&window, "teleopArm");
  auto* engage = child<QPushButton>(&window, "teleopEngage");
  auto state = [&] { return teleop->status().state; };

  // Without a calibration, Arm is refused and says why.
  QTest::mouseClick(arm, Qt::LeftButton);
  EXPECT_FALSE(teleop->loopRunning());
  ASSERT_FALSE(teleop->haltLog().isEmpty());
  EXPECT_TRUE(teleop->haltLog().first().contains(QStringLiteral("no active calibration")));
  EXPECT_FALSE(engage->isEnabled());

  core::CalibrationResult truth;
  truth.method = "pamc";
  truth.X_WB = trueX_WB();
  truth.created = core::utcTimestampNow();
  studio->calibrations()->apply(truth);

  QTest::mouseClick(arm, Qt::LeftButton);
  ASSERT_TRUE(teleop->loopRunning());
  ASSERT_TRUE(waitFor([&] { return state() == core::TeleopState::Armed; }, 5000)) << teleop->stateText().toStdString();
  EXPECT_EQ(child<QLabel>(&window, "teleopState")->text().contains(QStringLiteral("ARMED")), true);
  EXPECT_TRUE(engage->isEnabled());

  // Space held engages (the dead-man), its release disengages.
  QTest::keyPress(&window, Qt::Key_Space);
  ASSERT_TRUE(waitFor([&] { return state() == core::TeleopState::Engaged; }, 5000)) << teleop->stateText().toStdString();
  ASSERT_TRUE(waitFor([&] { return teleop->status().streamed > 5; }, 5000)) << "engaged but nothing streamed";
  QTest::keyRelease(&window, Qt::Key_Space);
  ASSERT_TRUE(waitFor([&] { return state() == core::TeleopState::Armed; }, 5000)) << teleop->stateText().toStdString();
  const auto streamed = teleop->status().streamed;
  QTest::qWait(200);
  EXPECT_EQ(teleop->status().streamed, streamed) << "released, yet targets kept flowing";

  // The hold button engages too; Esc halts with the emergency stop, which engage cannot undo.
  QTest::mousePress(engage, Qt::LeftButton);
  ASSERT_TRUE(waitFor([&] { return state() == core::TeleopState::Engaged; }, 5000)) << teleop->stateText().toStdString();
  QTest::keyPress(&window, Qt::Key_Escape);
  ASSERT_TRUE(waitFor([&] { return state() == core::TeleopState::Halted; }, 2000)) << teleop->stateText().toStdString();
  QTest::mouseRelease(engage, Qt::LeftButton);
  EXPECT_TRUE(teleop->stateText().startsWith(QStringLiteral("HALTED: emergency stop"))) << teleop->stateText().toStdString();
  ASSERT_TRUE(waitFor([&] { return teleop->haltLog().join('\n').contains(QStringLiteral("HALT: emergency stop")); }, 2000));
  const auto afterStop = teleop->status().streamed;
  teleop->engage();
  QTest::qWait(300);
  EXPECT_EQ(state(), core::TeleopState::Halted);
  EXPECT_EQ(teleop->status().streamed, afterStop);
  teleop->release();

  // The big button works like Esc; Arm clears the halt.
  QTest::mouseClick(arm, Qt::LeftButton);
  ASSERT_TRUE(waitFor([&] { return state() == core::TeleopState::Armed; }, 5000)) << teleop->stateText().toStdString();
  QTest::mouseClick(teleop->emergencyStopButton(), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&] { return state() == core::TeleopState::Halted; }, 2000));

  // Disconnecting the robot ends teleoperation and says so.
  studio->session()->disconnectRobot();
  EXPECT_FALSE(teleop->loopRunning());
  EXPECT_TRUE(teleop->haltLog().first().contains(QStringLiteral("device was disconnected")));
}

TEST_F(StudioFlow, AFailingTrackerShowsItsErrorAndTheAppStaysUsable) {
  quint16 port = 0;
  {
    QTcpServer probe;  // a port nobody listens on once the probe closes
    ASSERT_TRUE(probe.listen(QHostAddress::LocalHost, 0));
    port = probe.serverPort();
  }
  auto* devicesPanel = studio->devicePanel();
  auto* button = child<QPushButton>(&window, "trackerConnect");
  auto* error = child<QLabel>(&window, "trackerError");
  auto* link = child<QLabel>(&window, "trackerLink");
  QTest::mouseClick(button, Qt::LeftButton);  // disconnect sim://
  ASSERT_FALSE(studio->session()->hasTracker());
  devicesPanel->setTrackerUri(QStringLiteral("igtl://127.0.0.1:%1").arg(port));
  QElapsedTimer clickTime;
  clickTime.start();
  QTest::mouseClick(button, Qt::LeftButton);
  EXPECT_LT(clickTime.elapsed(), 500) << "connecting waited for the device";
  ASSERT_TRUE(studio->session()->hasTracker());
  ASSERT_TRUE(waitFor([&] { return error->text() != QStringLiteral("none"); }, 5000));
  std::printf("failed tracker shows: link '%s', error '%s'\n", qPrintable(link->text()), qPrintable(error->text()));
  EXPECT_FALSE(link->text().contains(QStringLiteral(">connected<")));

  // Calibration says what is wrong instead of hanging.
  EXPECT_FALSE(studio->calibrationPanel()->startCalibration());
  EXPECT_FALSE(studio->calibrationPanel()->message().isEmpty());

  // A bad URI fails at once with its reason.
  QTest::mouseClick(button, Qt::LeftButton);  // disconnect
  devicesPanel->setTrackerUri(QStringLiteral("bogus://nowhere"));
  QTest::mouseClick(button, Qt::LeftButton);
  EXPECT_FALSE(studio->session()->hasTracker());
  EXPECT_TRUE(error->text().contains(QStringLiteral("bogus"))) << error->text().toStdString();
  EXPECT_TRUE(link->text().contains(QStringLiteral("FAILED")));

  // Reconnecting the simulated studio brings the data back.
  devicesPanel->setTrackerUri(QStringLiteral("sim://"));
  QTest::mouseClick(button, Qt::LeftButton);
  ASSERT_TRUE(studio->session()->hasTracker());
  const auto before = studio->session()->lastSequence();
  ASSERT_TRUE(waitFor([&] { return studio->session()->lastSequence() > before + 30; }, 5000));
  EXPECT_EQ(error->text(), QStringLiteral("none"));
  ASSERT_TRUE(calibrate()) << studio->calibrationPanel()->message().toStdString();
}

}  // namespace
}  // namespace pamc::ui
