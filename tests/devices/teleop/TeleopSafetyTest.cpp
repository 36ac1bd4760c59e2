// The hazards of issue 12 at the threaded loop, in real time against the simulated studio: a
// stalled operator (GUI) thread, an e-stop racing a stream, a stalled tracker, bodies arriving
// in separate messages, and a controller whose pose disagrees with the model.
#include "pamc/devices/teleop/TeleopLoop.h"

#include "pamc/core/Units.h"
#include "pamc/devices/sim/SimulatedDevices.h"

#include "DeadmanHolder.h"
#include "TeleopRig.h"
#include "TestTiming.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <thread>

using namespace pamc;
using namespace pamc::devices;

namespace {

void runFor(double seconds) { std::this_thread::sleep_for(std::chrono::duration<double>(seconds)); }
double now() { return SteadyClock().now(); }

using Rig = pamc::testing::TeleopRig;

Rig makeRig(GripperMotion motion = GripperMotion::Circle) {
  Rig rig = pamc::testing::makeTeleopRig(motion);
  rig.config.drift_body.reset();
  // These tests judge the dead-man, the stop and the frame handling, with the dead-man at its
  // real timeout. The data-age and acknowledgement halts are not under test here (TeleopLoopTest
  // judges them at their real limits): set loose so that a loaded machine's scheduling cannot
  // halt the loop before the hazard a test stages.
  rig.config.safety.max_data_age_ms = 300.0;
  rig.config.safety.robot_ack_timeout_ms = 1000.0;
  return rig;
}

// Every command the loop gives the robot, in order, with its time; optionally a tool frame the
// "controller" applies to the pose it reports, or no pose at all.
class RecordingRobot final : public Robot {
 public:
  struct Command {
    enum Kind { Stream, ImmediateStop, SlowStop } kind;
    double t_s;
  };
  explicit RecordingRobot(std::shared_ptr<Robot> inner) : inner_(std::move(inner)) {}
  std::string describe() const override { return inner_->describe(); }
  void start(StateHandler handler) override { inner_->start(std::move(handler)); }
  void stop() override { inner_->stop(); }
  DeviceStatus status() const override { return inner_->status(); }
  std::optional<RobotState> latestState() const override {
    std::optional<RobotState> state = inner_->latestState();
    std::lock_guard lock(mutex_);
    if (state && report_no_pose_) state->X_BF.reset();
    else if (state && state->X_BF) state->X_BF = *state->X_BF * X_F_tool_;
    return state;
  }
  bool moveJoints(const std::vector<double>& q, double f) override { return inner_->moveJoints(q, f); }
  bool streamJoints(const std::vector<double>& q) override {
    std::lock_guard lock(mutex_);
    const bool sent = inner_->streamJoints(q);
    if (sent) commands_.push_back({Command::Stream, now()});
    return sent;
  }
  bool stopMotion(StopKind kind) override {
    std::lock_guard lock(mutex_);
    commands_.push_back({kind == StopKind::Immediate ? Command::ImmediateStop : Command::SlowStop, now()});
    return inner_->stopMotion(kind);
  }
  void enableStreaming() override { inner_->enableStreaming(); }
  bool clearError() override { return inner_->clearError(); }

  std::vector<Command> commands() const {
    std::lock_guard lock(mutex_);
    return commands_;
  }
  void reportTool(const core::Pose& X_F_tool) {
    std::lock_guard lock(mutex_);
    X_F_tool_ = X_F_tool;
  }
  void reportNoPose() {
    std::lock_guard lock(mutex_);
    report_no_pose_ = true;
  }

 private:
  std::shared_ptr<Robot> inner_;
  mutable std::mutex mutex_;
  std::vector<Command> commands_;
  core::Pose X_F_tool_ = core::Pose::Identity();
  bool report_no_pose_ = false;
};

// A tracker whose frames can be held back (a stalled driver or network) and then delivered in
// one burst, or split so that every body arrives in a message of its own with its own time.
class UnrulyTracker final : public Tracker {
 public:
  explicit UnrulyTracker(std::shared_ptr<Tracker> inner) : inner_(std::move(inner)) {}
  std::string describe() const override { return inner_->describe(); }
  void start(FrameHandler handler) override {
    inner_->start([this, handler = std::move(handler)](const TrackerFrame& frame) {
      std::vector<TrackerFrame> deliver;
      {
        std::lock_guard lock(mutex_);
        TrackerFrame f = frame;
        if (!hidden_.empty()) f.bodies.erase(hidden_);
        held_.push_back(std::move(f));
        if (stalled_) return;
        deliver.swap(held_);
      }
      for (const TrackerFrame& f : deliver) {
        if (!split_) {
          handler(f);
          continue;
        }
        double offset = 0.0;
        for (const auto& [name, observation] : f.bodies) {
          TrackerFrame single;
          single.t_s = f.t_s;
          single.bodies[name] = observation;
          if (observation) single.bodies[name]->t_s = f.t_s - (offset += 0.0005);  // its own acquisition
          handler(single);
        }
      }
    });
  }
  void stop() override { inner_->stop(); }
  DeviceStatus status() const override { return inner_->status(); }
  void stall(bool on) {
    std::lock_guard lock(mutex_);
    stalled_ = on;
  }
  void split() { split_ = true; }
  void hide(const std::string& body) {
    std::lock_guard lock(mutex_);
    hidden_ = body;
  }

 private:
  std::shared_ptr<Tracker> inner_;
  std::mutex mutex_;
  std::vector<TrackerFrame> held_;
  bool stalled_ = false;
  std::atomic<bool> split_{false};
  std::string hidden_;
};

bool engageAndWait(TeleopLoop& loop) {
  loop.arm();
  loop.engage(core::TeleopMode::Relative, 1.0);
  for (int i = 0; i < 200 && loop.status().state != core::TeleopState::Engaged; ++i) {
    loop.heartbeat();
    runFor(0.01);
  }
  return loop.status().state == core::TeleopState::Engaged;
}

}  // namespace

// Hazard: engage was a latched state, so a stalled GUI thread kept the robot following the hand.
TEST(TeleopSafety, AStalledOperatorThreadReleasesWithinTheDeadmanTimeout) {
  Rig rig = makeRig();
  auto robot = std::make_shared<RecordingRobot>(rig.runner->robot());
  TeleopLoop loop(rig.runner->tracker(), robot, rig.config, rig.X_WB);
  const auto events_path = std::filesystem::path(::testing::TempDir()) / "deadman-events.jsonl";
  std::filesystem::remove(events_path);
  auto events = std::make_shared<EventLog>(events_path);
  loop.setEventLog(events);
  loop.start();
  runFor(0.3);
  {
    pamc::testing::DeadmanHolder hand(loop);  // the GUI refreshing at 50 Hz
    ASSERT_TRUE(engageAndWait(loop)) << loop.status().notice << loop.status().halt_reason;
    runFor(0.5);
  }
  const double stalled_at = now();  // the GUI thread blocks for 1 s: no more heartbeats
  runFor(1.0);
  const double timeout_s = rig.config.safety.deadman_timeout_ms * 1e-3;
  const double stream_period_s = 0.02;
  double last_stream = 0.0;
  bool slow_stop = false;
  for (const auto& c : robot->commands()) {
    if (c.kind == RecordingRobot::Command::Stream) last_stream = std::max(last_stream, c.t_s);
    if (c.kind == RecordingRobot::Command::SlowStop && c.t_s > stalled_at) slow_stop = true;
  }
  EXPECT_GT(last_stream, stalled_at - 0.1) << "it was streaming before the stall";
  EXPECT_LE(last_stream, stalled_at + timeout_s + stream_period_s + pamc::testing::kSchedulingSlackS)
      << "streamed " << (last_stream - stalled_at) * 1e3 << " ms into the stall";
  EXPECT_TRUE(slow_stop) << "the moving arm was told to stop";
  EXPECT_EQ(loop.status().state, core::TeleopState::Armed);
  bool release_logged = false;
  for (const Event& e : readEventLog(events_path))
    release_logged = release_logged || (e.kind == EventKind::Release && e.detail.find("no heartbeat") != std::string::npos);
  EXPECT_TRUE(release_logged) << "the lapse is in the event log";
  loop.stop();
}

// Hazard: the e-stop was sent, then latched at the next cycle; a cycle already running could
// still stream a target after it.
TEST(TeleopSafety, NoTargetIsStreamedAfterTheEmergencyStop) {
  for (int attempt = 0; attempt < 5; ++attempt) {
    Rig rig = makeRig();
    auto robot = std::make_shared<RecordingRobot>(rig.runner->robot());
    TeleopLoop loop(rig.runner->tracker(), robot, rig.config, rig.X_WB);
    loop.start();
    runFor(0.2);
    pamc::testing::DeadmanHolder hand(loop);
    ASSERT_TRUE(engageAndWait(loop));
    runFor(0.2 + 0.0037 * attempt);  // a different phase of the stream cadence each time
    loop.emergencyStop();
    runFor(0.3);
    const auto commands = robot->commands();
    std::size_t stop_at = commands.size();
    for (std::size_t i = 0; i < commands.size() && stop_at == commands.size(); ++i)
      if (commands[i].kind == RecordingRobot::Command::ImmediateStop) stop_at = i;
    ASSERT_LT(stop_at, commands.size()) << "no stop was sent";
    for (std::size_t i = stop_at; i < commands.size(); ++i)
      EXPECT_NE(commands[i].kind, RecordingRobot::Command::Stream) << "a target after the stop, attempt " << attempt;
    EXPECT_EQ(loop.status().state, core::TeleopState::Halted);
    // Re-armed, it streams again.
    ASSERT_TRUE(engageAndWait(loop)) << loop.status().halt_reason;
    runFor(0.2);
    EXPECT_EQ(robot->commands().back().kind, RecordingRobot::Command::Stream) << loop.status().halt_reason;
    loop.stop();
  }
}

// Hazard: frames queued FIFO were replayed after a stall, a burst of old motion.
TEST(TeleopSafety, AfterATrackerStallOnlyTheNewestFrameIsUsed) {
  Rig rig = makeRig();
  // The scenario: a 150 ms stall that the 300 ms data-age allowance rides through.
  auto tracker = std::make_shared<UnrulyTracker>(rig.runner->tracker());
  TeleopLoop loop(tracker, rig.runner->robot(), rig.config, rig.X_WB);
  loop.start();
  runFor(0.2);
  pamc::testing::DeadmanHolder hand(loop);
  ASSERT_TRUE(engageAndWait(loop));
  runFor(0.3);
  const TeleopStatus before = loop.status();
  tracker->stall(true);
  runFor(0.15);  // about 45 frames held back at 300 Hz
  const TeleopStatus during = loop.status();
  tracker->stall(false);
  runFor(0.1);
  const TeleopStatus after = loop.status();
  EXPECT_EQ(after.state, core::TeleopState::Engaged) << after.halt_reason;
  EXPECT_GE(after.skipped_frames - before.skipped_frames, 30u) << "the burst's old frames were passed over";
  // The burst came in one cycle, not one per frame: cycles in the last 0.1 s stay near the
  // tracker rate instead of jumping by the 45 held frames.
  EXPECT_LT(after.cycles - during.cycles, 55u);
  loop.stop();
}

TEST(TeleopSafety, BodiesArrivingInSeparateMessagesAreCombinedEachJudgedByItsOwnAge) {
  Rig rig = makeRig();
  auto tracker = std::make_shared<UnrulyTracker>(rig.runner->tracker());
  tracker->split();
  TeleopLoop loop(tracker, rig.runner->robot(), rig.config, rig.X_WB);
  loop.start();
  runFor(0.3);
  pamc::testing::DeadmanHolder hand(loop);
  ASSERT_TRUE(engageAndWait(loop)) << loop.status().notice;
  runFor(0.5);
  EXPECT_EQ(loop.status().state, core::TeleopState::Engaged) << loop.status().halt_reason;
  EXPECT_GT(loop.status().streamed, 10u);
  // The gripper leaves the view: the halt and then the blocker say which body.
  tracker->hide(kGripperBody);
  runFor(0.3 + rig.config.safety.max_data_age_ms * 1e-3);
  const TeleopStatus status = loop.status();
  EXPECT_EQ(status.state, core::TeleopState::Halted);
  EXPECT_NE(status.halt_reason.find("gripper frame not seen"), std::string::npos) << status.halt_reason;
  EXPECT_NE(status.engage_blocker.find("gripper body \"" + std::string(kGripperBody) + "\" not seen"), std::string::npos)
      << status.engage_blocker;
  loop.stop();
}

// Hazard: calibration used the controller's pose, teleoperation the model's; a tool frame set on
// the controller went unnoticed.
TEST(TeleopSafety, AControllerPoseThatDisagreesWithTheModelRefusesToArm) {
  const core::Pose X_F_tool = core::makePose(Eigen::Matrix3d::Identity(), {0.0, 0.0, 5.0});
  for (const bool explained : {false, true}) {
    Rig rig = makeRig(GripperMotion::Still);
    if (explained) rig.config.X_F_tool = X_F_tool;
    auto robot = std::make_shared<RecordingRobot>(rig.runner->robot());
    robot->reportTool(X_F_tool);
    TeleopLoop loop(rig.runner->tracker(), robot, rig.config, rig.X_WB);
    loop.start();
    runFor(0.3);
    pamc::testing::DeadmanHolder hand(loop);
    const bool engaged = engageAndWait(loop);
    const TeleopStatus status = loop.status();
    if (explained) {
      EXPECT_TRUE(engaged) << status.engage_blocker;
    } else {
      EXPECT_FALSE(engaged);
      EXPECT_EQ(status.state, core::TeleopState::Disabled);
      EXPECT_NE(status.engage_blocker.find("the controller's flange pose"), std::string::npos) << status.engage_blocker;
      EXPECT_NE(status.engage_blocker.find("and the model's"), std::string::npos) << status.engage_blocker;
    }
    loop.stop();
  }
}

TEST(TeleopSafety, AStateWithoutAFlangePoseIsNeverTakenForIdentity) {
  Rig rig = makeRig(GripperMotion::Still);
  auto robot = std::make_shared<RecordingRobot>(rig.runner->robot());
  robot->reportNoPose();
  TeleopLoop loop(rig.runner->tracker(), robot, rig.config, rig.X_WB);
  loop.start();
  runFor(0.3);
  pamc::testing::DeadmanHolder hand(loop);
  EXPECT_FALSE(engageAndWait(loop));
  EXPECT_NE(loop.status().engage_blocker.find("carries no flange pose"), std::string::npos) << loop.status().engage_blocker;
  loop.stop();
}
