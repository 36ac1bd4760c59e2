#pragma once
// A minimal closed loop for the governor's tests: a robot that reaches every streamed target
// by the next cycle, a tracker that reports the operator's gripper pose with optional faults,
// and a recorder that checks every streamed command against the limits.

#include "pamc/core/teleop/SafetyGovernor.h"

#include <functional>
#include <numbers>
#include <vector>

namespace pamc::testing {

using namespace pamc::core;

inline constexpr double kDeg = std::numbers::pi / 180.0;

inline JointVector homeJoints() {
  JointVector q(6);
  q << 0.0, 20 * kDeg, 70 * kDeg, 0.0, 60 * kDeg, 0.0;
  return q;
}

inline Pose studioBase() {  // X_WB: the robot base about 2 m from the reference
  return makePose(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.1, 0.2, 1.0).normalized()).toRotationMatrix(),
                  {1500.0, -900.0, 1200.0});
}
inline Pose cameraMount() { return makePose(Eigen::Matrix3d::Identity(), {0.0, 0.0, 80.0}); }

// Violations of the limits found in a stream of commands.
struct StreamAudit {
  int commands = 0;
  int violations = 0;
  int stops = 0;  // commands that repeat the previous target
  std::vector<std::string> what;
  double max_joint_speed_ratio = 0.0;

  void note(const std::string& text) {
    ++violations;
    if (what.size() < 10) what.push_back(text);
  }
};

class TeleopHarness {
 public:
  TeleopHarness(const SafetyLimits& limits = {}, const Pose& X_WB = studioBase())
      : governor(rm65b(), limits, X_WB, cameraMount()), X_WB_(X_WB) {
    robot.connected = true;
    robot.joints = homeJoints();
  }

  // The gripper frame placed so that, in relative mode, the camera starts where it is.
  Pose gripperAtCamera(const Eigen::Vector3d& offset_in_camera = {0.0, 0.0, 300.0}) const {
    const Pose X_WT = X_WB_ * governor.chain().forward(robot.joints) * cameraMount();
    return X_WT * makePose(Eigen::Matrix3d::Identity(), offset_in_camera);
  }

  // One cycle at t with the gripper pose (or none); the robot then reaches the target.
  GovernorOutput cycle(double t, const std::optional<Pose>& X_WC, const std::optional<Pose>& X_WM = std::nullopt) {
    std::optional<GripperInput> in;
    if (X_WC) {
      last_seen_ = GripperInput{*X_WC, t};
    }
    if (last_seen_) in = last_seen_;
    robot.last_ack_t_s = t;
    const GovernorOutput out = governor.cycle(t, in, robot, X_WM);
    audit(t, out);
    if (out.joints) robot.joints = *out.joints;
    return out;
  }

  void audit(double t, const GovernorOutput& out) {
    if (!out.joints) {
      has_prev_ = false;
      return;
    }
    const SerialChain& chain = governor.chain();
    const SafetyLimits& L = governor.limits();
    const JointVector& q = *out.joints;
    ++stream.commands;
    for (int j = 0; j < chain.dof(); ++j) {
      const DhJoint& joint = chain.joints()[j];
      if (q[j] < joint.min_rad || q[j] > joint.max_rad) stream.note("joint limit J" + std::to_string(j + 1));
    }
    const Pose X_BT = chain.forward(q) * cameraMount();
    const Eigen::Vector3d p = X_BT.translation();
    const double floor = std::max(L.workspace_min_mm.z(), L.floor_z_mm + L.floor_clearance_mm);
    if ((p.array() < L.workspace_min_mm.array() - 1e-6).any() || (p.array() > L.workspace_max_mm.array() + 1e-6).any() ||
        p.z() < floor - 1e-6)
      stream.note("workspace at t=" + std::to_string(t));
    if (has_prev_) {
      const double dt = t - prev_t_;
      const JointVector v = (q - prev_q_) / dt;
      const JointVector v_max = L.joint_speed_fraction * chain.maxSpeeds();
      const double ratio = v.cwiseAbs().cwiseQuotient(v_max).maxCoeff();
      stream.max_joint_speed_ratio = std::max(stream.max_joint_speed_ratio, ratio);
      if (ratio > 1.0 + 1e-9) stream.note("joint speed x" + std::to_string(ratio) + " at t=" + std::to_string(t));
      // A stop (the same target again) is exempt: it is the governor refusing to move on.
      const bool stop = v.isZero();
      if (stop && has_prev_v_ && !prev_v_.isZero()) ++stream.stops;
      if (has_prev_v_ && !stop &&
          ((v - prev_v_).cwiseAbs().maxCoeff() / dt > L.max_joint_acceleration_deg_s2 * kDeg * (1 + 1e-6)))
        stream.note("joint acceleration at t=" + std::to_string(t));
      const Pose X_BT_prev = chain.forward(prev_q_) * cameraMount();
      if ((X_BT.translation() - X_BT_prev.translation()).norm() / dt > L.max_linear_speed_mm_s * (1 + 1e-6))
        stream.note("linear speed at t=" + std::to_string(t));
      if (rotationAngle(X_BT_prev.linear().transpose() * X_BT.linear()) / dt > L.max_angular_speed_deg_s * kDeg * (1 + 1e-6))
        stream.note("angular speed at t=" + std::to_string(t));
      prev_v_ = v;
      has_prev_v_ = true;
    } else {
      has_prev_v_ = false;
    }
    prev_q_ = q;
    prev_t_ = t;
    has_prev_ = true;
  }

  SafetyGovernor governor;
  RobotFeedback robot;
  StreamAudit stream;

 private:
  Pose X_WB_;
  std::optional<GripperInput> last_seen_;
  bool has_prev_ = false, has_prev_v_ = false;
  JointVector prev_q_, prev_v_;
  double prev_t_ = 0.0;
};

}  // namespace pamc::testing
