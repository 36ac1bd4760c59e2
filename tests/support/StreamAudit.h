#pragma once
// Checks every joint target a teleoperation loop streams against the safety limits, from the
// outside: joint limits, workspace box and floor, joint speed and acceleration, and the camera's
// Cartesian speeds. A stop (the same target again after motion) is counted, not judged: it is
// the governor refusing to move on, which the acceleration cap does not apply to.

#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/core/teleop/SafetyLimits.h"

#include <algorithm>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace pamc::testing {

inline constexpr double kDeg = std::numbers::pi / 180.0;

class StreamAudit {
 public:
  StreamAudit(const core::SerialChain& chain, const core::SafetyLimits& limits, const core::Pose& X_FT)
      : chain_(chain), limits_(limits), X_FT_(X_FT) {}

  int commands = 0;
  int violations = 0;
  int stops = 0;
  std::vector<std::string> what;  // the first few violations, described
  double max_joint_speed_ratio = 0.0;

  // One cycle's output at time t: the streamed target, or nullopt when nothing was sent.
  void check(double t, const std::optional<core::JointVector>& target) {
    if (!target) {
      has_prev_ = false;
      return;
    }
    const core::JointVector& q = *target;
    ++commands;
    for (int j = 0; j < chain_.dof(); ++j) {
      const core::DhJoint& joint = chain_.joints()[j];
      if (q[j] < joint.min_rad || q[j] > joint.max_rad) note("joint limit J" + std::to_string(j + 1), t);
    }
    const core::Pose X_BT = chain_.forward(q) * X_FT_;
    const Eigen::Vector3d p = X_BT.translation();
    const double floor = std::max(limits_.workspace_min_mm.z(), limits_.floor_z_mm + limits_.floor_clearance_mm);
    if ((p.array() < limits_.workspace_min_mm.array() - 1e-6).any() ||
        (p.array() > limits_.workspace_max_mm.array() + 1e-6).any() || p.z() < floor - 1e-6)
      note("workspace", t);
    if (has_prev_) {
      const double dt = t - prev_t_;
      const core::JointVector v = (q - prev_q_) / dt;
      const core::JointVector v_max = limits_.joint_speed_fraction * chain_.maxSpeeds();
      const double ratio = v.cwiseAbs().cwiseQuotient(v_max).maxCoeff();
      max_joint_speed_ratio = std::max(max_joint_speed_ratio, ratio);
      if (ratio > 1.0 + 1e-9) note("joint speed x" + std::to_string(ratio), t);
      const bool stop = v.isZero();
      if (stop && has_prev_v_ && !prev_v_.isZero()) ++stops;
      if (has_prev_v_ && !stop &&
          (v - prev_v_).cwiseAbs().maxCoeff() / dt > limits_.max_joint_acceleration_deg_s2 * kDeg * (1 + 1e-6))
        note("joint acceleration", t);
      const core::Pose X_BT_prev = chain_.forward(prev_q_) * X_FT_;
      if ((X_BT.translation() - X_BT_prev.translation()).norm() / dt > limits_.max_linear_speed_mm_s * (1 + 1e-6))
        note("linear speed", t);
      if (core::rotationAngle(X_BT_prev.linear().transpose() * X_BT.linear()) / dt >
          limits_.max_angular_speed_deg_s * kDeg * (1 + 1e-6))
        note("angular speed", t);
      prev_v_ = v;
      has_prev_v_ = true;
    } else {
      has_prev_v_ = false;
    }
    prev_q_ = q;
    prev_t_ = t;
    has_prev_ = true;
  }

 private:
  void note(const std::string& text, double t) {
    ++violations;
    if (what.size() < 10) what.push_back(text + " at t=" + std::to_string(t));
  }

  const core::SerialChain& chain_;
  core::SafetyLimits limits_;
  core::Pose X_FT_;
  bool has_prev_ = false, has_prev_v_ = false;
  core::JointVector prev_q_, prev_v_;
  double prev_t_ = 0.0;
};

}  // namespace pamc::testing
