// Tracking quality in the simulated studio, with its tracker noise and latency and its robot:
// how closely the camera follows the operator's smooth motion, with the input conditioning the
// teleoperation loop uses (the reference W averaged by core::ReferenceFilter, the gripper pose
// through core::GripperFilter with the loop's settings).
//
// Tracking error, per cycle after a 2 s transient: the camera pose of the commanded joints (and,
// separately, of the simulated robot's true joints) against where the mapping puts the camera for
// the TRUE gripper pose at that same instant, X_BT_ideal = mapping(X_WC_true(now)) * X_FT, with
// the offset X_TC the governor captured at engagement. It includes the tracker's latency, the
// frame phase, the filters' lag, IK and the governor's caps; nothing is compensated afterwards.
// Every streamed target also goes through StreamAudit: following smooth motion breaks no limit.
#include "pamc/core/teleop/SafetyGovernor.h"
#include "pamc/devices/sim/SimulatedStudio.h"
#include "pamc/devices/teleop/TeleopLoop.h"

#include "StreamAudit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include "pamc/core/Units.h"

using pamc::core::kRadPerDeg;

using namespace pamc;
using namespace pamc::devices;

namespace {


struct Conditioning {
  bool noise = true;
  bool average_reference = true;
  double gripper_window_s = TeleopLoop::kGripperFilterWindowS;
  double follow_hz = TeleopLoop::kGripperFilterFollowHz;
  core::SafetyLimits limits{};
};

struct Tracking {
  double rms_mm = 0.0, rms_deg = 0.0, worst_mm = 0.0, worst_deg = 0.0;  // commanded
  double robot_rms_mm = 0.0, robot_rms_deg = 0.0;                     // the robot's true pose
  int samples = 0, capped = 0, accel_capped = 0;  // cycles after the transient, and those at a speed cap
  int commands = 0, violations = 0;               // StreamAudit, over the whole run
  std::string first_violation;
};

Tracking track(const Conditioning& c) {
  constexpr double kDt = 1.0 / 300.0;
  devices::SimulatedStudioConfig scene;
  scene.tracker.occlusions_per_s = 0.0;
  scene.tracker.glitches_per_s = 0.0;
  // This rig streams every governor cycle (the tracker's 300 Hz) straight to the studio, not at
  // the loop's 50 Hz: its simulated controller interpolates each target over that period.
  scene.robot.stream_interpolation_s = kDt;
  if (!c.noise) {
    scene.tracker.noise_mm = 0.0;
    scene.tracker.noise_rad = 0.0;
    scene.robot.encoder_noise_rad = 0.0;
  }
  SimulatedStudio studio(scene);
  const StudioTruth truth = studio.truth();
  core::SafetyGovernor governor(studio.robotModel(), c.limits, truth.X_WB, truth.X_FT);
  governor.setInputFilter(core::GripperFilter(c.gripper_window_s, c.follow_hz));
  core::ReferenceFilter reference;
  pamc::testing::StreamAudit audit(governor.chain(), c.limits, truth.X_FT);
  const auto joints = [&] {
    const RobotState s = studio.robotState();
    return core::JointVector(Eigen::Map<const core::JointVector>(s.joints_rad.data(), static_cast<Eigen::Index>(s.joints_rad.size())));
  };
  const core::Pose X_WC0 = truth.X_WB * studio.robotModel().forward(joints()) * truth.X_FT *
                           core::makePose(Eigen::Matrix3d::Identity(), {0, 0, 300});
  // A slow figure of eight, 60 x 30 mm, 0.1 Hz, with a gentle tilt (up to 0.1 rad).
  const auto hand = [&](double t) {
    const double w = 2 * std::numbers::pi * 0.1;
    core::Pose X = X_WC0;
    X.translation() += truth.X_WB.linear() * Eigen::Vector3d(60 * std::sin(w * t), 30 * std::sin(2 * w * t), 0);
    X.linear() = core::expSO3(truth.X_WB.linear() * Eigen::Vector3d(0.1 * std::sin(w * t), 0, 0)) * X_WC0.linear();
    return X;
  };
  // The hand is set for the end of each step, so a frame acquired then sees the pose of its time.
  studio.setGripperPose(hand(0.0));
  studio.step(0.05);
  studio.takeFrames();
  governor.arm(joints());
  governor.engage(core::TeleopMode::Relative, 1.0);

  std::optional<core::GripperInput> gripper;
  Tracking r;
  double sq_mm = 0.0, sq_deg = 0.0, robot_sq_mm = 0.0, robot_sq_deg = 0.0;
  const double t0 = studio.time();
  for (int i = 1; i <= 3000; ++i) {
    studio.setGripperPose(hand(studio.time() + kDt));
    studio.step(kDt);
    for (const TrackerFrame& frame : studio.takeFrames()) {
      const auto& W = frame.bodies.at(kReferenceBody);
      const auto& C = frame.bodies.at(kGripperBody);
      if (!W || !C) continue;
      const core::Pose X_KW = c.average_reference ? reference.update(frame.t_s, W->X_KBody).X_KW : W->X_KBody;
      gripper = core::GripperInput{X_KW.inverse() * C->X_KBody, studio.time(), frame.t_s};
    }
    core::RobotFeedback robot;
    robot.connected = true;
    robot.joints = joints();
    robot.last_ack_t_s = studio.time();
    governor.refreshDeadman(studio.time());  // the operator holds engage throughout
    const core::GovernorOutput out = governor.cycle(studio.time(), gripper, robot);
    audit.check(studio.time(), out.joints);
    if (out.send_stop) audit.stopSent(studio.time(), pamc::testing::StopCommand::Immediate);
    if (out.send_slow_stop) audit.stopSent(studio.time(), pamc::testing::StopCommand::Slow);
    EXPECT_NE(out.state, core::TeleopState::Halted) << out.halt_reason;
    if (out.state == core::TeleopState::Halted) break;
    if (!out.joints) continue;
    const std::vector<double> target(out.joints->data(), out.joints->data() + out.joints->size());
    EXPECT_TRUE(studio.streamJoints(target));
    if (studio.time() - t0 < 2.0) continue;  // the transient

    const core::Pose X_BT_ideal = governor.mapping().command(hand(studio.time())) * truth.X_FT;
    const auto error = [&](const core::JointVector& q, double& sq_mm_acc, double& sq_deg_acc) {
      const core::Pose X_BT = studio.robotModel().forward(q) * truth.X_FT;
      const double e_mm = (X_BT.translation() - X_BT_ideal.translation()).norm();
      const double e_deg = core::rotationAngle(X_BT_ideal.linear().transpose() * X_BT.linear()) / kRadPerDeg;
      sq_mm_acc += e_mm * e_mm;
      sq_deg_acc += e_deg * e_deg;
      return std::pair{e_mm, e_deg};
    };
    const auto [e_mm, e_deg] = error(*out.joints, sq_mm, sq_deg);
    error(studio.trueJoints(), robot_sq_mm, robot_sq_deg);
    r.worst_mm = std::max(r.worst_mm, e_mm);
    r.worst_deg = std::max(r.worst_deg, e_deg);
    const core::LimitUsage& u = out.usage;
    if (std::max({u.linear_speed, u.angular_speed, u.joint_speed, u.joint_acceleration}) >= 0.99) ++r.capped;
    if (u.joint_acceleration >= 0.99) ++r.accel_capped;
    ++r.samples;
  }
  r.commands = audit.commands;
  r.violations = audit.violations;
  if (!audit.what.empty()) r.first_violation = audit.what.front();
  if (r.samples > 0) {
    r.rms_mm = std::sqrt(sq_mm / r.samples);
    r.rms_deg = std::sqrt(sq_deg / r.samples);
    r.robot_rms_mm = std::sqrt(robot_sq_mm / r.samples);
    r.robot_rms_deg = std::sqrt(robot_sq_deg / r.samples);
  }
  return r;
}

void print(const char* what, const Tracking& r) {
  std::printf("%-44s commanded RMS %.3f mm %.4f deg (worst %.3f mm %.4f deg), robot RMS %.3f mm %.4f deg, "
              "%d cycles, %d at a cap (%d acceleration)\n",
              what, r.rms_mm, r.rms_deg, r.worst_mm, r.worst_deg, r.robot_rms_mm, r.robot_rms_deg, r.samples, r.capped, r.accel_capped);
}

}  // namespace

TEST(TeleopTracking, TheCameraFollowsSmoothMotionInTheSimulatedStudio) {
  const Tracking r = track({});
  print("loop conditioning (W averaged, gripper filter)", r);
  ASSERT_GT(r.samples, 2000);
  EXPECT_EQ(r.violations, 0) << r.first_violation;
  EXPECT_EQ(r.capped, 0);
  EXPECT_LT(r.rms_mm, 1.0);
  EXPECT_LT(r.rms_deg, 0.1);
  EXPECT_LT(r.robot_rms_mm, 1.0);
  EXPECT_LT(r.robot_rms_deg, 0.1);
}

// Where the error comes from: each conditioning step removed in turn, and the noise-free scene
// (what is left is lag: the tracker's latency, the frame phase, and the robot one step behind).
TEST(TeleopTracking, ErrorBudget) {
  const Tracking raw = track({true, false, 0.0});
  const Tracking reference_only = track({true, true, 0.0});
  const Tracking both = track({});
  const Tracking noiseless = track({false, false, 0.0});
  print("raw frames", raw);
  print("W averaged only", reference_only);
  print("W averaged, gripper filter", both);
  print("no tracker noise, raw frames", noiseless);
  for (const Tracking* r : {&raw, &reference_only, &both, &noiseless})
    EXPECT_EQ(r->violations, 0) << r->first_violation;
  // Each step must help, and the conditioning must not add lag beyond the noise-free floor's.
  EXPECT_LT(reference_only.rms_mm, raw.rms_mm);
  EXPECT_LT(reference_only.rms_deg, raw.rms_deg);
  EXPECT_LT(both.rms_mm, reference_only.rms_mm);
  EXPECT_LT(both.rms_deg, reference_only.rms_deg);
  EXPECT_LT(noiseless.rms_mm, 1.0);
  EXPECT_LT(noiseless.rms_deg, 0.1);
}
