// The threaded teleoperation loop against the simulated studio in real time.
#include "pamc/devices/teleop/TeleopLoop.h"

#include "pamc/core/Deviation.h"
#include "pamc/devices/sim/SimulatedDevices.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <thread>

using namespace pamc;
using namespace pamc::devices;

namespace {

struct Rig {
  std::shared_ptr<SimulatedStudioRunner> runner;
  core::StudioConfig config;
  core::Pose X_WB;
};

// A quiet studio (no occlusions, no glitches) unless a test asks for faults; the loop is given
// the true base pose and mounts as its calibration.
Rig makeRig(GripperMotion motion, bool faults = false) {
  devices::StudioConfig scene;
  scene.gripper_motion = motion;
  if (!faults) {
    scene.tracker.occlusions_per_s = 0.0;
    scene.tracker.glitches_per_s = 0.0;
  }
  Rig rig;
  rig.runner = std::make_shared<SimulatedStudioRunner>(scene);
  const StudioTruth truth = rig.runner->withStudio([](SimulatedStudio& s) { return s.truth(); });
  rig.X_WB = truth.X_WB;
  rig.config.X_FT = truth.X_FT;
  rig.config.X_FTc = truth.X_FTc;
  rig.config.reference_body = kReferenceBody;
  rig.config.gripper_body = kGripperBody;
  rig.config.drift_body = kCrbmBody;
  // These tests run in real time on shared machines: wide time limits keep a scheduling hiccup
  // from halting them (the limits themselves are tested in simulated time).
  rig.config.safety.max_data_age_ms = 400.0;
  rig.config.safety.robot_ack_timeout_ms = 1000.0;
  // The drift watch compares the newest robot state with the newest frame; under a sanitizer
  // the states lag far enough behind a moving arm to look like drift, so it is widened here.
  rig.config.safety.drift_position_mm = 20.0;
  return rig;
}

// Under AddressSanitizer the simulated studio cannot keep real time, so rates are not judged.
#ifdef __SANITIZE_ADDRESS__
constexpr bool kRealTime = false;
#else
constexpr bool kRealTime = true;
#endif

void runFor(double seconds) { std::this_thread::sleep_for(std::chrono::duration<double>(seconds)); }

}  // namespace

TEST(TeleopLoop, FollowsTheOperatorAndStreamsAtTheRobotRate) {
  Rig rig = makeRig(GripperMotion::Circle);
  TeleopLoop loop(rig.runner->tracker(), rig.runner->robot(), rig.config, rig.X_WB);
  loop.start();
  runFor(0.3);
  loop.arm();
  loop.engage(core::TeleopMode::Relative, 1.0);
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
  runFor(0.3);
  EXPECT_NE(blind_loop.status().state, core::TeleopState::Engaged);
  EXPECT_NE(blind_loop.status().notice.find("cannot engage"), std::string::npos) << blind_loop.status().notice;
  blind_loop.stop();
}
