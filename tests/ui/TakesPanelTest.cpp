// The Takes panel (issue 15) on the simulated studio, offscreen: saving a take never replaces a
// file (the same name and time twice, a name taken by someone else, and writers racing on one
// name); an unreadable take file is listed with its error and cannot be played; keyframes make a
// take that scrubs as a ghost arm in the scene and plays to Done with the dead-man held; a speed
// the take cannot keep is refused before anything moves; the emergency stop and letting go of the
// dead-man end a play; a recording during teleoperation is a valid take; teleoperation and a
// take never drive the robot together; everything is in the session's event log.

#include "pamc/core/CalibrationResult.h"
#include "pamc/core/Units.h"
#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/devices/EventLog.h"
#include "pamc/devices/sim/SimulatedDevices.h"
#include "pamc/ui/CalibrationStore.h"
#include "pamc/ui/DeadmanHold.h"
#include "pamc/ui/DeviceSession.h"
#include "pamc/ui/MainWindow.h"
#include "pamc/ui/NewFile.h"
#include "pamc/ui/SceneModel.h"
#include "pamc/ui/SceneModelUpdater.h"
#include "pamc/ui/Studio.h"
#include "pamc/ui/TakeTimeline.h"
#include "pamc/ui/TakesPanel.h"
#include "pamc/ui/TeleopPanel.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QPushButton>
#include <QTemporaryDir>
#include <QTest>
#include <QTreeWidget>

#include "UiTestSupport.h"

#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <set>
#include <thread>

namespace pamc::ui {
namespace {

using namespace pamc::ui::test_support;

core::Take smallTake(const std::string& name, const std::string& created) {
  const auto chain = core::robotModelByName("rm65b");
  core::Take take;
  take.name = name;
  take.created = created;
  take.interpolation = core::TakeInterpolation::Linear;
  core::JointVector q = core::JointVector::Zero(chain->dof());
  q[1] = 0.3;
  q[2] = 1.2;
  take.points = {{0.0, q}, {1.0, q + core::JointVector::Constant(chain->dof(), 0.01)}};
  return take;
}

QStringList takeFiles(const QString& folder) {
  return QDir(folder).entryList({QStringLiteral("*")}, QDir::Files | QDir::Hidden, QDir::Name);
}

TEST(NewFile, WritersRacingOnOneNameEachGetTheirOwnFile) {
  QTemporaryDir dir;
  constexpr int kWriters = 8;
  std::vector<QString> paths(kWriters);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < kWriters; ++i)
    threads.emplace_back([&, i] {
      ++ready;
      while (ready.load() < kWriters) std::this_thread::yield();
      paths[static_cast<std::size_t>(i)] =
          writeNewFile(dir.path(), QStringLiteral("20261218T140000Z-race"), QStringLiteral(".json"),
                       [i](const std::filesystem::path& tmp) { std::ofstream(tmp) << "writer " << i << "\n"; });
    });
  for (auto& t : threads) t.join();
  std::set<QString> distinct(paths.begin(), paths.end());
  EXPECT_EQ(distinct.size(), static_cast<std::size_t>(kWriters));
  EXPECT_EQ(takeFiles(dir.path()).size(), kWriters) << takeFiles(dir.path()).join(' ').toStdString();  // no temp left
  for (int i = 0; i < kWriters; ++i) {
    QFile f(paths[static_cast<std::size_t>(i)]);
    ASSERT_TRUE(f.open(QIODevice::ReadOnly)) << paths[static_cast<std::size_t>(i)].toStdString();
    EXPECT_EQ(f.readAll().trimmed(), QStringLiteral("writer %1").arg(i).toUtf8());
  }
  EXPECT_EQ(fileSlug(QStringLiteral("Dolly left #2 ")), QStringLiteral("dolly-left-2"));
  EXPECT_EQ(fileSlug(QStringLiteral("***")), QStringLiteral("take"));
}

struct TakesFixture : ::testing::Test {
  QTemporaryDir history;
  MainWindow window;
  Studio* studio = nullptr;
  TakesPanel* takes = nullptr;

  void SetUp() override {
    ASSERT_TRUE(history.isValid());
    studio = new Studio(&window, simulatedStartup(history.path()));
    studio->start();
    takes = studio->takesPanel();
    ASSERT_NE(takes, nullptr);
    takes->setMoveConfirmation([this](const QString& question) {
      questions << question;
      return true;
    });
    ASSERT_NO_FATAL_FAILURE(showActiveWithData(window, *studio));
    core::CalibrationResult truth;
    truth.method = "pamc";
    truth.X_WB = studio->session()->simulatedStudio()->withStudio([](devices::SimulatedStudio& s) { return s.truth().X_WB; });
    truth.created = core::utcTimestampNow();
    studio->calibrations()->apply(truth);
  }

  core::JointVector joints() const {
    const auto state = studio->session()->latestRobotState();
    EXPECT_TRUE(state.has_value());
    return Eigen::Map<const core::JointVector>(state->joints_rad.data(), static_cast<Eigen::Index>(state->joints_rad.size()));
  }

  // Keyframes at the robot's posture (through Add keyframe) and `moves` offsets of J1 (deg), 2 s apart.
  void keyframes(std::initializer_list<double> j1_deg) {
    takes->clearKeyframes();
    ASSERT_TRUE(takes->addKeyframe()) << takes->message().toStdString();
    const core::JointVector q0 = takes->keyframes().front().joints_rad;
    double t = 0.0;
    for (double d : j1_deg) {
      core::JointVector q = q0;
      q[0] += d * core::kRadPerDeg;
      t += 2.0;
      ASSERT_TRUE(takes->addKeyframeAt(t, q)) << takes->message().toStdString();
    }
  }

  std::vector<devices::Event> takeEvents() const {
    std::vector<devices::Event> out;
    for (const devices::Event& e : devices::readEventLog(studio->eventLog()->path()))
      if (e.kind == devices::EventKind::Take) out.push_back(e);
    return out;
  }
  bool logged(const std::string& text) const {
    for (const devices::Event& e : takeEvents())
      if (e.detail.find(text) != std::string::npos) return true;
    return false;
  }

  void holdSpace() { QTest::keyPress(&window, Qt::Key_Space); }
  void releaseSpace() { QTest::keyRelease(&window, Qt::Key_Space); }

  QStringList questions;
};

TEST_F(TakesFixture, SavingTheSameTakeTwiceWritesTwoFilesAndNeverReplacesOne) {
  const QString folder = takes->takesFolder();
  EXPECT_EQ(folder, QDir(history.path()).filePath(QStringLiteral("takes")));
  const core::Take take = smallTake("Dolly left", "2026-12-18T14:00:00Z");
  // Someone else's file under the name the third save would take.
  ASSERT_TRUE(QDir().mkpath(folder));
  const QString foreign = QDir(folder).filePath(QStringLiteral("20261218T140000Z-dolly-left-3.json"));
  {
    QFile f(foreign);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write("not mine\n");
  }
  QString error;
  const QString a = takes->saveTake(take, &error);
  ASSERT_FALSE(a.isEmpty()) << error.toStdString();
  const QString b = takes->saveTake(take, &error);
  ASSERT_FALSE(b.isEmpty()) << error.toStdString();
  const QString c = takes->saveTake(take, &error);
  ASSERT_FALSE(c.isEmpty()) << error.toStdString();
  EXPECT_EQ(QFileInfo(a).fileName(), QStringLiteral("20261218T140000Z-dolly-left.json"));
  EXPECT_EQ(QFileInfo(b).fileName(), QStringLiteral("20261218T140000Z-dolly-left-2.json"));
  EXPECT_EQ(QFileInfo(c).fileName(), QStringLiteral("20261218T140000Z-dolly-left-4.json"));
  QFile f(foreign);
  ASSERT_TRUE(f.open(QIODevice::ReadOnly));
  EXPECT_EQ(f.readAll(), QByteArray("not mine\n"));
  EXPECT_EQ(takeFiles(folder).size(), 4) << takeFiles(folder).join(' ').toStdString();  // no temporary left behind
  for (const QString& path : {a, b, c}) EXPECT_EQ(core::readTake(path.toStdString()).name, "Dolly left");
  // Listed, newest first by name, each with its figures; the foreign file as unreadable.
  ASSERT_EQ(takes->entries().size(), 4u);
  int readable = 0;
  for (const TakeEntry& e : takes->entries()) readable += e.playable();
  EXPECT_EQ(readable, 3);
  EXPECT_TRUE(logged("saved take \"Dolly left\""));
  // The calibration history never lists the takes folder's files.
  EXPECT_EQ(studio->calibrations()->savedCount(), 0);
}

TEST_F(TakesFixture, AnUnreadableTakeIsListedWithItsErrorAndCannotBePlayed) {
  const QString folder = takes->takesFolder();
  ASSERT_TRUE(QDir().mkpath(folder));
  ASSERT_FALSE(takes->saveTake(smallTake("good", "2026-12-18T14:00:00Z")).isEmpty());
  const QString bad = QDir(folder).filePath(QStringLiteral("20261218T150000Z-bad.json"));
  {
    QFile f(bad);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write(R"({"format": "pamc-take/1", "robot_model": "rm65b", "points": [)"
            R"({"t": 0, "joints_deg": [0, 20, 70, 0, 0, 0]}, {"t": 0, "joints_deg": [0, 21, 70, 0, 0, 0]}]})");
  }
  takes->refreshList();
  ASSERT_EQ(takes->entries().size(), 2u);
  const TakeEntry& first = takes->entries().front();  // newest first: the bad one's stamp is later
  EXPECT_EQ(first.path, bad);
  EXPECT_FALSE(first.playable());
  EXPECT_NE(first.error.indexOf(QStringLiteral("20261218T150000Z-bad.json")), -1) << first.error.toStdString();
  EXPECT_NE(first.error.indexOf(QStringLiteral("points[1].t")), -1) << first.error.toStdString();
  auto* list = child<QTreeWidget>(takes, "takesList");
  ASSERT_NE(list, nullptr);
  EXPECT_NE(list->topLevelItem(0)->text(0).indexOf(QStringLiteral("points[1].t")), -1);
  EXPECT_FALSE(takes->selectEntry(0));
  EXPECT_FALSE(takes->selectedTake().has_value());
  EXPECT_FALSE(takes->play());
  EXPECT_FALSE(takes->playActive());
  EXPECT_TRUE(takes->selectEntry(1));
  EXPECT_EQ(takes->selectedTake()->name, "good");
}

TEST_F(TakesFixture, KeyframesMakeATakeThatScrubsAsAGhostAndPlaysToDone) {
  ASSERT_NO_FATAL_FAILURE(keyframes({4.0, 8.0}));
  ASSERT_EQ(takes->keyframes().size(), 3u);
  EXPECT_DOUBLE_EQ(takes->keyframes().front().t_s, 0.0);
  takes->setName(QStringLiteral("pan right"));
  takes->setKeyframePath(core::KeyframePath::Joint);
  ASSERT_TRUE(takes->makeTake()) << takes->message().toStdString();
  const core::Take made = *takes->madeTake();
  EXPECT_EQ(made.interpolation, core::TakeInterpolation::Smooth);
  EXPECT_GE(made.duration(), 4.0 - 1e-9);
  EXPECT_EQ(takes->timeline()->ticks().size(), 3u);  // the keyframes
  EXPECT_NEAR(takes->timeline()->ticks().back(), made.duration(), 1e-9);

  // Scrubbing: the ghost arm at the take's posture there, in the scene model.
  SceneModel& scene = *window.sceneModel();
  EXPECT_TRUE(scene.ghostArm().empty());
  takes->timeline()->setScrubTime(made.duration() / 2);
  ASSERT_TRUE(takes->ghostPosture().has_value());
  const core::TakePath path(made);
  EXPECT_LT((*takes->ghostPosture() - path.at(made.duration() / 2)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_FALSE(scene.ghostArm().empty());
  const auto chain = core::robotModelByName("rm65b");
  ASSERT_TRUE(scene.ghostFlange().has_value());
  EXPECT_LT((scene.ghostFlange()->translation() - chain->forward(path.at(made.duration() / 2)).translation()).norm(), 1e-9);
  const Eigen::Vector3d middle = scene.ghostFlange()->translation();
  // The ghost arm is the take's posture, not the robot's: its last link stands elsewhere.
  ASSERT_FALSE(scene.robotLinks().empty());
  EXPECT_GT((scene.ghostArm().back().b_mm - scene.robotLinks().back().b_mm).norm(), 5.0);
  // Dragging on the timeline scrubs: the end of the bar is the end of the take.
  auto* timeline = takes->timeline();
  QTest::mousePress(timeline, Qt::LeftButton, {}, QPoint(timeline->xAt(made.duration() * 0.25), timeline->height() / 2));
  QTest::mouseMove(timeline, QPoint(timeline->width() - 1, timeline->height() / 2));
  QTest::mouseRelease(timeline, Qt::LeftButton, {}, QPoint(timeline->width() - 1, timeline->height() / 2));
  ASSERT_TRUE(timeline->scrubTime().has_value());
  EXPECT_NEAR(*timeline->scrubTime(), made.duration(), 1e-9);
  EXPECT_GT((scene.ghostFlange()->translation() - middle).norm(), 1.0) << "the ghost did not follow the scrub";

  // Saved, then played: ready after the confirmation, moving only while Space is held.
  const QString file = takes->saveMadeTake();
  ASSERT_FALSE(file.isEmpty()) << takes->message().toStdString();
  EXPECT_EQ(core::readTake(file.toStdString()).interpolation, core::TakeInterpolation::Smooth);
  takes->setSpeed(1.5);
  ASSERT_TRUE(takes->play()) << takes->message().toStdString();
  ASSERT_EQ(questions.size(), 1);
  EXPECT_NE(questions.front().indexOf(QStringLiteral("reduced speed")), -1);
  EXPECT_TRUE(takes->playActive());
  EXPECT_FALSE(takes->playStarted());
  QTest::qWait(300);
  EXPECT_LT((joints() - made.points.front().joints_rad).cwiseAbs().maxCoeff(), 0.2 * core::kRadPerDeg)
      << "the robot moved before the dead-man was held";
  holdSpace();
  EXPECT_TRUE(takes->deadman()->held());
  ASSERT_TRUE(waitFor([&] { return takes->playStarted(); }, 2000));
  EXPECT_TRUE(scene.ghostArm().empty()) << "the ghost stays while the robot itself plays";
  bool sawPlaying = false, sawPlayhead = false;
  ASSERT_TRUE(waitFor([&] {
    sawPlaying |= takes->playStatus().phase == devices::TakePhase::Playing;
    sawPlayhead |= takes->timeline()->playhead().has_value();
    return !takes->playActive();
  }, 20000)) << takes->phaseText().toStdString();
  releaseSpace();
  EXPECT_EQ(takes->playStatus().phase, devices::TakePhase::Done) << takes->phaseText().toStdString();
  EXPECT_TRUE(sawPlaying);
  EXPECT_TRUE(sawPlayhead);
  EXPECT_DOUBLE_EQ(takes->playStatus().progress, 1.0);
  ASSERT_TRUE(waitFor([&] {
    return (joints() - made.points.back().joints_rad).cwiseAbs().maxCoeff() < 0.1 * core::kRadPerDeg;
  }, 3000)) << "the robot is not at the take's end";
  EXPECT_FALSE(scene.ghostArm().empty()) << "the scrub's ghost is back after the play";
  EXPECT_TRUE(logged("saved take \"pan right\""));
  EXPECT_TRUE(logged("play take \"pan right\" at 1.50x"));

  // Go to start: back to the first point, through the same player and dead-man.
  ASSERT_TRUE(takes->goToStart()) << takes->message().toStdString();
  holdSpace();
  ASSERT_TRUE(waitFor([&] { return !takes->playActive(); }, 20000)) << takes->phaseText().toStdString();
  releaseSpace();
  EXPECT_EQ(takes->phaseText(), QStringLiteral("AT THE START"));
  EXPECT_LT((joints() - made.points.front().joints_rad).cwiseAbs().maxCoeff(), 0.15 * core::kRadPerDeg);
}

TEST_F(TakesFixture, TheCameraPathIsMadeOrRefusedWithItsReasonAndNoGhostWithoutATake) {
  ASSERT_NO_FATAL_FAILURE(keyframes({6.0, 12.0}));
  takes->setKeyframePath(core::KeyframePath::Camera);
  EXPECT_EQ(takes->keyframePath(), core::KeyframePath::Camera);
  auto* save = child<QPushButton>(takes, "takeSave");
  ASSERT_NE(save, nullptr);
  // A smooth take through the camera poses: densely sampled postures, the keyframes among them.
  ASSERT_TRUE(takes->makeTake()) << takes->message().toStdString();
  EXPECT_EQ(takes->madeTake()->interpolation, core::TakeInterpolation::Smooth);
  EXPECT_GT(takes->madeTake()->points.size(), 3u * takes->keyframes().size());
  EXPECT_TRUE(save->isEnabled());
  // A keyframe by the wrist singularity (J5 near 0): refused like any other, the path named,
  // the reason core gives, nothing to save or play.
  core::JointVector near_singular = takes->keyframes().back().joints_rad;
  near_singular[4] = 2.0 * core::kRadPerDeg;
  ASSERT_TRUE(takes->addKeyframeAt(takes->keyframes().back().t_s + 2.0, near_singular)) << takes->message().toStdString();
  EXPECT_FALSE(takes->makeTake());
  EXPECT_TRUE(takes->message().startsWith(QStringLiteral("No take made (Camera path): "))) << takes->message().toStdString();
  EXPECT_TRUE(takes->message().contains(QStringLiteral("singular"))) << takes->message().toStdString();
  EXPECT_FALSE(takes->madeTake().has_value());
  EXPECT_FALSE(save->isEnabled());
  takes->removeKeyframe(static_cast<int>(takes->keyframes().size()) - 1);
  // The joint path from the same keyframes is made.
  takes->setKeyframePath(core::KeyframePath::Joint);
  ASSERT_TRUE(takes->makeTake()) << takes->message().toStdString();
  takes->timeline()->setScrubTime(1.0);
  EXPECT_FALSE(window.sceneModel()->ghostArm().empty());
  // Another, unreadable, selection: no take on the timeline, no ghost.
  const QString folder = takes->takesFolder();
  ASSERT_TRUE(QDir().mkpath(folder));
  QFile bad(QDir(folder).filePath(QStringLiteral("20261218T150000Z-bad.json")));
  ASSERT_TRUE(bad.open(QIODevice::WriteOnly));
  bad.write("{not json");
  bad.close();
  takes->refreshList();
  EXPECT_FALSE(takes->selectEntry(0));
  EXPECT_TRUE(window.sceneModel()->ghostArm().empty());
  EXPECT_FALSE(takes->timeline()->scrubTime().has_value());
}

TEST_F(TakesFixture, ASpeedTheTakeCannotKeepIsRefusedBeforeAnythingMoves) {
  ASSERT_NO_FATAL_FAILURE(keyframes({30.0}));
  ASSERT_TRUE(takes->makeTake()) << takes->message().toStdString();
  const core::JointVector before = joints();
  takes->setSpeed(4.0);
  EXPECT_FALSE(takes->play());
  EXPECT_TRUE(questions.isEmpty()) << "asked to confirm a move that is refused";
  EXPECT_FALSE(takes->playActive());
  const QString message = takes->message();
  EXPECT_NE(message.indexOf(QStringLiteral("at 4.00x the take would exceed")), -1) << message.toStdString();
  EXPECT_NE(message.indexOf(QStringLiteral("the fastest speed factor that fits is")), -1) << message.toStdString();
  holdSpace();
  EXPECT_FALSE(takes->deadman()->held());
  QTest::qWait(400);
  releaseSpace();
  EXPECT_LT((joints() - before).cwiseAbs().maxCoeff(), 0.05 * core::kRadPerDeg) << "the robot moved";
  EXPECT_TRUE(logged("refused take"));
}

TEST_F(TakesFixture, TheEmergencyStopAndLettingGoEndAPlay) {
  ASSERT_NO_FATAL_FAILURE(keyframes({20.0}));
  ASSERT_TRUE(takes->makeTake()) << takes->message().toStdString();
  // Letting go of the dead-man stops the play where it is.
  ASSERT_TRUE(takes->play()) << takes->message().toStdString();
  holdSpace();
  ASSERT_TRUE(waitFor([&] { return takes->playStatus().phase == devices::TakePhase::Playing; }, 10000))
      << takes->phaseText().toStdString();
  QTest::qWait(300);
  releaseSpace();
  ASSERT_TRUE(waitFor([&] { return !takes->playActive(); }, 3000));
  EXPECT_EQ(takes->playStatus().phase, devices::TakePhase::Stopped);
  EXPECT_NE(takes->phaseText().indexOf(QStringLiteral("dead-man was released")), -1) << takes->phaseText().toStdString();

  // The window's emergency stop halts a play at once.
  ASSERT_TRUE(takes->play()) << takes->message().toStdString();
  holdSpace();
  ASSERT_TRUE(waitFor([&] { return takes->playStatus().phase == devices::TakePhase::Playing; }, 10000))
      << takes->phaseText().toStdString();
  auto* estop = child<QPushButton>(&window, "emergencyStop");
  ASSERT_NE(estop, nullptr);
  estop->click();
  EXPECT_FALSE(takes->deadman()->held());
  ASSERT_TRUE(waitFor([&] { return !takes->playActive(); }, 2000));
  releaseSpace();
  EXPECT_EQ(takes->playStatus().phase, devices::TakePhase::Halted) << takes->phaseText().toStdString();
  EXPECT_NE(takes->phaseText().indexOf(QStringLiteral("emergency stop")), -1) << takes->phaseText().toStdString();
  // Still after it: the robot no longer moves.
  QTest::qWait(300);
  const core::JointVector stopped = joints();
  QTest::qWait(300);
  EXPECT_LT((joints() - stopped).cwiseAbs().maxCoeff(), 0.02 * core::kRadPerDeg) << "still moving after the e-stop";
}

TEST_F(TakesFixture, RecordingDuringTeleoperationSavesAValidTakeAndTheTwoNeverDriveTogether) {
  TeleopPanel* teleop = studio->teleopPanel();
  EXPECT_FALSE(takes->startRecording()) << "recorded without teleoperation";
  // A take ready to play keeps teleoperation from arming.
  ASSERT_NO_FATAL_FAILURE(keyframes({5.0}));
  ASSERT_TRUE(takes->makeTake());
  ASSERT_TRUE(takes->play()) << takes->message().toStdString();
  EXPECT_FALSE(teleop->arm());
  EXPECT_NE(teleop->haltLog().join('\n').indexOf(QStringLiteral("a take is playing")), -1);
  takes->stopPlay();
  EXPECT_FALSE(takes->playActive());

  ASSERT_TRUE(teleop->arm()) << teleop->haltLog().join('\n').toStdString();
  ASSERT_TRUE(waitFor([&] { return teleop->status().state == core::TeleopState::Armed; }, 5000))
      << teleop->stateText().toStdString();
  // Teleoperation armed: no take plays.
  EXPECT_FALSE(takes->play());
  EXPECT_NE(takes->message().indexOf(QStringLiteral("teleoperation is armed")), -1) << takes->message().toStdString();
  takes->setName(QStringLiteral("live move"));
  ASSERT_TRUE(takes->startRecording()) << takes->message().toStdString();
  QTest::keyPress(&window, Qt::Key_Space);
  ASSERT_TRUE(waitFor([&] { return teleop->status().state == core::TeleopState::Engaged; }, 5000))
      << teleop->stateText().toStdString();
  ASSERT_TRUE(waitFor([&] { return takes->recorder()->points() > 30; }, 5000)) << "no targets recorded";
  QTest::keyRelease(&window, Qt::Key_Space);
  const QString file = takes->stopRecording();
  ASSERT_FALSE(file.isEmpty()) << takes->message().toStdString();
  const core::Take take = core::readTake(file.toStdString());  // validated
  EXPECT_EQ(take.name, "live move");
  EXPECT_EQ(take.interpolation, core::TakeInterpolation::Linear);
  EXPECT_GT(take.points.size(), 30u);
  EXPECT_GT(take.duration(), 0.4);
  EXPECT_TRUE(logged("recording take \"live move\""));
  EXPECT_TRUE(logged("recorded take \"live move\""));
  EXPECT_TRUE(logged("saved take \"live move\" (linear"));
  teleop->disarm();
  // Listed and playable after teleoperation ended.
  ASSERT_FALSE(takes->entries().empty());
  EXPECT_TRUE(takes->entries().front().playable()) << takes->entries().front().error.toStdString();
}

}  // namespace
}  // namespace pamc::ui
