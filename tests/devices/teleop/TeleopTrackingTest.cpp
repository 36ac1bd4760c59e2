// Tracking quality in the simulated studio: with the default tracker noise and the simulated
// robot's dynamics, how closely the camera follows the operator's smooth motion.
#include "pamc/core/teleop/SafetyGovernor.h"
#include "pamc/devices/sim/SimulatedStudio.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

using namespace pamc;
using namespace pamc::devices;

TEST(TeleopTracking, TheCameraFollowsSmoothMotionInTheSimulatedStudio) {
  constexpr double kDt = 1.0 / 300.0;
  devices::StudioConfig scene;
  scene.tracker.occlusions_per_s = 0.0;
  scene.tracker.glitches_per_s = 0.0;
  SimulatedStudio studio(scene);
  const StudioTruth truth = studio.truth();
  core::SafetyGovernor governor(studio.robotModel(), core::SafetyLimits{}, truth.X_WB, truth.X_FT);
  const auto joints = [&] {
    const RobotState s = studio.robotState();
    return core::JointVector(Eigen::Map<const core::JointVector>(s.joints_rad.data(), static_cast<Eigen::Index>(s.joints_rad.size())));
  };
  const core::Pose X_WC0 = truth.X_WB * studio.robotModel().forward(joints()) * truth.X_FT *
                           core::makePose(Eigen::Matrix3d::Identity(), {0, 0, 300});
  // A slow figure of eight, 60 x 30 mm, 0.1 Hz, with a gentle tilt.
  const auto hand = [&](double t) {
    const double w = 2 * std::numbers::pi * 0.1;
    core::Pose X = X_WC0;
    X.translation() += truth.X_WB.linear() * Eigen::Vector3d(60 * std::sin(w * t), 30 * std::sin(2 * w * t), 0);
    X.linear() = core::expSO3(truth.X_WB.linear() * Eigen::Vector3d(0.1 * std::sin(w * t), 0, 0)) * X_WC0.linear();
    return X;
  };
  studio.setGripperPose(hand(0.0));
  studio.step(0.05);
  studio.takeFrames();
  governor.arm(joints());
  governor.engage(core::TeleopMode::Relative, 1.0);

  std::optional<core::GripperInput> gripper;
  std::optional<core::TeleopMapping> ideal;  // the same anchor, fed the true hand pose
  double sq_mm = 0.0, sq_deg = 0.0, worst_mm = 0.0, worst_deg = 0.0;
  int samples = 0;
  for (int i = 1; i <= 3000; ++i) {
    const double t = i * kDt;
    studio.setGripperPose(hand(studio.time()));
    studio.step(kDt);
    for (const TrackerFrame& frame : studio.takeFrames())
      if (const auto X_WC = bodyInReference(frame, kGripperBody, kReferenceBody))
        gripper = core::GripperInput{*X_WC, studio.time()};
    core::RobotFeedback robot;
    robot.connected = true;
    robot.joints = joints();
    robot.last_ack_t_s = studio.time();
    const bool anchoring = governor.state() != core::TeleopState::Engaged;
    const core::GovernorOutput out = governor.cycle(studio.time(), gripper, robot);
    ASSERT_NE(out.state, core::TeleopState::Halted) << out.halt_reason;
    if (anchoring && out.state == core::TeleopState::Engaged) {
      ideal.emplace(truth.X_WB, truth.X_FT);
      ideal->engage(core::TeleopMode::Relative, 1.0, gripper->X_WC, studio.robotModel().forward(robot.joints));
    }
    if (out.joints) {
      const std::vector<double> target(out.joints->data(), out.joints->data() + out.joints->size());
      ASSERT_TRUE(studio.streamJoints(target));
    }
    if (t < 2.0 || !ideal) continue;  // steady state
    const core::Pose X_BT = studio.robotModel().forward(studio.trueJoints()) * truth.X_FT;
    const core::Pose X_BT_ideal = ideal->command(hand(studio.time() - scene.tracker.latency_s)) * truth.X_FT;
    const double e_mm = (X_BT.translation() - X_BT_ideal.translation()).norm();
    const double e_deg = core::rotationAngle(X_BT_ideal.linear().transpose() * X_BT.linear()) * 180 / std::numbers::pi;
    sq_mm += e_mm * e_mm;
    sq_deg += e_deg * e_deg;
    worst_mm = std::max(worst_mm, e_mm);
    worst_deg = std::max(worst_deg, e_deg);
    ++samples;
  }
  const double rms_mm = std::sqrt(sq_mm / samples), rms_deg = std::sqrt(sq_deg / samples);
  std::printf("camera vs hand over %d cycles: RMS %.3f mm %.4f deg, worst %.3f mm %.4f deg\n", samples, rms_mm, rms_deg,
              worst_mm, worst_deg);
  // Measured: 0.87 mm and 0.113 deg RMS (0.37 mm, 0.023 deg without tracker noise). The goal is
  // under 0.1 deg: the 0.05 deg per-frame noise of the gripper and the reference passes
  // unfiltered into the camera's attitude. These bounds guard what is achieved today.
  EXPECT_LT(rms_mm, 1.0);
  EXPECT_LT(rms_deg, 0.13);
}
