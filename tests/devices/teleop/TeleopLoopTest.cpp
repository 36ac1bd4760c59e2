// The threaded teleoperation loop against the simulated studio in real time.
#include "pamc/devices/teleop/TeleopLoop.h"

#include "DeadmanHolder.h"

#include "pamc/core/Deviation.h"
#include "pamc/devices/sim/SimulatedDevices.h"

#include "TeleopRig.h"
#include "TestTiming.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <numbers>
#include <thread>
#include "pamc/core/Units.h"

using pamc::core::kRadPerDeg;

using namespace pamc;
using namespace pamc::devices;

namespace {

using Rig = pamc::testing::TeleopRig;

// A quiet studio unless a test asks for faults, watched for drift on the CRBM.
Rig makeRig(GripperMotion motion, bool faults = false) {
  Rig rig = pamc::testing::makeTeleopRig(motion, faults);
  rig.config.drift_body = kCrbmBody;
  // These tests run in real time: the real time limits, widened only in a sanitized build
  // (TestTiming.h), where the loop runs several times slower. The drift watch's timing allowance
  // covers robot states that lag behind a moving arm.
  core::SafetyLimits& safety = rig.config.safety;
  safety.max_data_age_ms = pamc::testing::timeLimit(safety.max_data_age_ms);
  safety.robot_ack_timeout_ms = pamc::testing::timeLimit(safety.robot_ack_timeout_ms);
  safety.deadman_timeout_ms = pamc::testing::timeLimit(safety.deadman_timeout_ms);
  safety.drift_timing_ms = pamc::testing::timeLimit(safety.drift_timing_ms);
  return rig;
}

using pamc::testing::kRealTime;  // rates and latencies are judged in the plain build only

void runFor(double seconds) { std::this_thread::sleep_for(std::chrono::duration<double>(seconds)); }

// A robot whose states reach the software in bursts, each held back up to hold_s (a starved
// driver thread or a congested link): every state keeps its measurement time, but the newest
// state the loop has is often hold_s behind the arm.
class BurstyRobot final : public Robot {
 public:
  BurstyRobot(std::shared_ptr<Robot> inner, double hold_s) : inner_(std::move(inner)), hold_s_(hold_s) {}
  std::string describe() const override { return "bursty " + inner_->describe(); }
  void start(StateHandler handler) override {
    inner_->start([this, handler = std::move(handler)](const RobotState& state) {
      std::vector<RobotState> release;
      {
        std::lock_guard lock(mutex_);
        held_.push_back(state);
        const double now = clock_.now();
        if (now - last_release_ < hold_s_) return;
        last_release_ = now;
        release.swap(held_);
        latest_ = release.back();
      }
      for (const RobotState& s : release) handler(s);
    });
  }
  void stop() override { inner_->stop(); }
  DeviceStatus status() const override { return inner_->status(); }
  std::optional<RobotState> latestState() const override {
    std::lock_guard lock(mutex_);
    return latest_;
  }
  bool moveJoints(const std::vector<double>& q, double f) override { return inner_->moveJoints(q, f); }
  bool streamJoints(const std::vector<double>& q) override { return inner_->streamJoints(q); }
  bool stopMotion(StopKind kind) override { return inner_->stopMotion(kind); }
  void enableStreaming() override { inner_->enableStreaming(); }
  bool clearError() override { return inner_->clearError(); }

 private:
  std::shared_ptr<Robot> inner_;
  const double hold_s_;
  const SteadyClock clock_;
  mutable std::mutex mutex_;
  std::vector<RobotState> held_;
  std::optional<RobotState> latest_;
  double last_release_ = 0.0;
};

// A tracker that, once told, reports one body displaced in the camera frame: to the drift
// watchdog this is what a robot base moved after calibration looks like.
class DisplacingTracker final : public Tracker {
 public:
  DisplacingTracker(std::shared_ptr<Tracker> inner, std::string body) : inner_(std::move(inner)), body_(std::move(body)) {}
  std::string describe() const override { return inner_->describe(); }
  void start(FrameHandler handler) override {
    inner_->start([this, handler = std::move(handler)](const TrackerFrame& frame) {
      if (!displaced_) return handler(frame);
      TrackerFrame moved = frame;
      auto it = moved.bodies.find(body_);
      if (it != moved.bodies.end() && it->second) it->second->X_KBody = it->second->X_KBody * *displacement_;
      handler(moved);
    });
  }
  void stop() override { inner_->stop(); }
  DeviceStatus status() const override { return inner_->status(); }
  void displace(const core::Pose& by) {
    displacement_ = by;
    displaced_ = true;
  }

 private:
  std::shared_ptr<Tracker> inner_;
  std::string body_;
  std::optional<core::Pose> displacement_;
  std::atomic<bool> displaced_{false};
};

}  // namespace

TEST(TeleopLoop, FollowsTheOperatorAndStreamsAtTheRobotRate) {
  Rig rig = makeRig(GripperMotion::Circle);
  TeleopLoop loop(rig.runner->tracker(), rig.runner->robot(), rig.config, rig.X_WB);
  loop.start();
  runFor(0.3);
  loop.arm();
  loop.engage(core::TeleopMode::Relative, 1.0);
  pamc::testing::DeadmanHolder hand(loop);
  runFor(2.0);
  const TeleopStatus status = loop.status();
  EXPECT_EQ(status.state, core::TeleopState::Engaged) << status.halt_reason << status.notice;
  for (const HaltEvent& halt : loop.takeHalts()) ADD_FAILURE() << "halt at " << halt.t_s << ": " << halt.reason;
  if (kRealTime) {
    EXPECT_GT(status.cycle_rate_hz, 250.0);  // the tracker's 300 Hz
    EXPECT_GT(status.streamed, 80u);         // 50 Hz for 2 s
  }
  EXPECT_GT(status.streamed, 10u);
  EXPECT_LT(status.streamed, 110u);
  EXPECT_GT(status.usage.linear_speed, 0.0);  // the circle moves the camera
  // The robot really moved with the gripper.
  const core::JointVector q = rig.runner->withStudio([](SimulatedStudio& s) { return s.trueJoints(); });
  ASSERT_TRUE(status.last_command.has_value());
  EXPECT_LT((q - *status.last_command).cwiseAbs().maxCoeff(), 0.05);
  loop.stop();
}

TEST(TeleopLoop, EmergencyStopHaltsAndStopsTheRobot) {
  Rig rig = makeRig(GripperMotion::Circle);
  TeleopLoop loop(rig.runner->tracker(), rig.runner->robot(), rig.config, rig.X_WB);
  loop.start();
  runFor(0.2);
  loop.arm();
  loop.engage(core::TeleopMode::Relative, 1.0);
  pamc::testing::DeadmanHolder hand(loop);
  runFor(0.5);
  loop.emergencyStop();
  runFor(0.1);
  const TeleopStatus status = loop.status();
  EXPECT_EQ(status.state, core::TeleopState::Halted);
  EXPECT_EQ(status.halt_reason, "emergency stop");
  const std::uint64_t streamed = status.streamed;
  runFor(0.3);
  EXPECT_EQ(loop.status().streamed, streamed);  // nothing more is sent
  const bool moving = rig.runner->withStudio([](SimulatedStudio& s) { return s.moving(); });
  EXPECT_FALSE(moving);
  loop.stop();
}

TEST(TeleopLoop, AnOccludedGripperHaltsAndTheReasonIsPublished) {
  Rig rig = makeRig(GripperMotion::Still);
  TeleopLoop loop(rig.runner->tracker(), rig.runner->robot(), rig.config, rig.X_WB);
  loop.start();
  runFor(0.2);
  loop.arm();
  loop.engage(core::TeleopMode::Relative, 1.0);
  pamc::testing::DeadmanHolder hand(loop);
  runFor(0.3);
  ASSERT_EQ(loop.status().state, core::TeleopState::Engaged) << loop.status().notice;
  // The operator's gripper leaves the tracker's view: the reference is renamed away so the
  // loop never sees both bodies in one frame.
  loop.stop();
  core::StudioConfig blind = rig.config;
  blind.gripper_body = "no-such-body";
  TeleopLoop blind_loop(rig.runner->tracker(), rig.runner->robot(), blind, rig.X_WB);
  blind_loop.start();
  runFor(0.2);
  blind_loop.arm();
  blind_loop.engage(core::TeleopMode::Relative, 1.0);
  pamc::testing::DeadmanHolder blind_hand(blind_loop);
  runFor(0.3);
  EXPECT_NE(blind_loop.status().state, core::TeleopState::Engaged);
  EXPECT_NE(blind_loop.status().notice.find("cannot engage"), std::string::npos) << blind_loop.status().notice;
  blind_loop.stop();
}

// The drift watchdog pairs each tracked robot body with the robot's joints at that frame's
// acquisition time: robot states held back up to 60 ms while the camera moves at its 250 mm/s
// and 45 deg/s caps (a disagreement of up to 15 mm and 2.7 deg against the newest state, beyond
// the default 2 mm + 20 ms of motion and 1 deg) do not halt; a robot body displaced by 10 mm and
// 2 deg still does, within 0.4 s (the 0.2 s average of the watchdog, plus up to 60 ms waiting for
// the robot state after the frame).
TEST(TeleopLoop, DriftWatchIgnoresLaggingRobotStatesButCatchesAMovedBase) {
  // Moving at the speed caps with states held back 60 ms needs the loop in real time; under the
  // sanitizers it is not (the pairing itself is JointHistory's unit test, run there too).
  if (!kRealTime) GTEST_SKIP() << "needs real time";
  Rig rig = makeRig(GripperMotion::FastSweep);
  rig.config.safety.drift_position_mm = core::SafetyLimits{}.drift_position_mm;
  rig.config.safety.drift_rotation_deg = core::SafetyLimits{}.drift_rotation_deg;
  auto robot = std::make_shared<BurstyRobot>(rig.runner->robot(), 0.06);
  auto tracker = std::make_shared<DisplacingTracker>(rig.runner->tracker(), kCrbmBody);
  TeleopLoop loop(tracker, robot, rig.config, rig.X_WB);
  loop.start();
  runFor(0.3);
  loop.arm();
  loop.engage(core::TeleopMode::Relative, 1.0);
  pamc::testing::DeadmanHolder hand(loop);
  runFor(3.0);
  const TeleopStatus moving = loop.status();
  EXPECT_EQ(moving.state, core::TeleopState::Engaged) << moving.halt_reason;
  for (const HaltEvent& halt : loop.takeHalts()) ADD_FAILURE() << "halt at " << halt.t_s << ": " << halt.reason;
  EXPECT_GT(moving.drift_checks, 40u);   // judging all along (a state burst each 60 ms)
  EXPECT_GT(moving.usage.linear_speed, 0.5);                // at a good fraction of the speed cap

  const double displaced_at = SteadyClock().now();
  tracker->displace(core::makePose(core::expSO3({0.0, 2.0 * kRadPerDeg, 0.0}), {10.0, 0.0, 0.0}));
  std::optional<HaltEvent> drift;
  while (!drift && SteadyClock().now() - displaced_at < 3.0) {
    runFor(0.005);
    for (const HaltEvent& halt : loop.takeHalts())
      if (!drift) drift = halt;
  }
  ASSERT_TRUE(drift.has_value()) << "a moved base was not caught";
  EXPECT_NE(drift->reason.find("calibration drift"), std::string::npos) << drift->reason;
  if (kRealTime) {
    EXPECT_LT(drift->t_s - displaced_at, 0.4);
  }
  std::printf("drift halt %.0f ms after the displacement: %s\n", (drift->t_s - displaced_at) * 1e3, drift->reason.c_str());
  loop.stop();
}

// The reference W seen to move against the tracker (bumped tracker, or W itself moved, which
// voids X_WB): teleoperation halts with the reason and the stop is sent; re-engaging works.
TEST(TeleopLoop, AMovedReferenceHaltsUntilTheOperatorReengages) {
  Rig rig = makeRig(GripperMotion::Circle);
  rig.config.drift_body.reset();  // the reference filter alone must catch it
  auto tracker = std::make_shared<DisplacingTracker>(rig.runner->tracker(), kReferenceBody);
  TeleopLoop loop(tracker, rig.runner->robot(), rig.config, rig.X_WB);
  loop.start();
  runFor(0.3);
  loop.arm();
  loop.engage(core::TeleopMode::Relative, 1.0);
  pamc::testing::DeadmanHolder hand(loop);
  runFor(1.0);
  ASSERT_EQ(loop.status().state, core::TeleopState::Engaged) << loop.status().halt_reason;
  for (const HaltEvent& halt : loop.takeHalts()) ADD_FAILURE() << "halt at " << halt.t_s << ": " << halt.reason;

  tracker->displace(core::makePose(Eigen::Matrix3d::Identity(), {5.0, 0.0, 0.0}));
  const double displaced_at = SteadyClock().now();
  std::optional<HaltEvent> moved;
  while (!moved && SteadyClock().now() - displaced_at < 3.0) {
    runFor(0.005);
    for (const HaltEvent& halt : loop.takeHalts())
      if (!moved) moved = halt;
  }
  ASSERT_TRUE(moved.has_value()) << "a moved reference was not caught";
  double moved_mm = 0.0;
  ASSERT_EQ(std::sscanf(moved->reason.c_str(), "reference W moved %lf mm", &moved_mm), 1) << moved->reason;
  EXPECT_NEAR(moved_mm, 5.0, 0.5) << moved->reason;  // the step, seen against the average W
  EXPECT_NE(moved->reason.find("recalibrate if W itself was moved"), std::string::npos) << moved->reason;
  EXPECT_EQ(loop.status().state, core::TeleopState::Halted);
  EXPECT_EQ(loop.status().reference_relatches, 1u);

  loop.arm();
  loop.engage(core::TeleopMode::Relative, 1.0);
  pamc::testing::DeadmanHolder hand_again(loop);
  runFor(0.5);
  EXPECT_EQ(loop.status().state, core::TeleopState::Engaged) << loop.status().halt_reason;
  loop.stop();
}
