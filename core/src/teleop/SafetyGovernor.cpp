#include "pamc/core/teleop/SafetyGovernor.h"

#include "pamc/core/Deviation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace pamc::core {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::string format(const char* pattern, double a, double b = 0.0) {
  char text[200];
  std::snprintf(text, sizeof text, pattern, a, b);
  return text;
}

std::string robotErrorText(const RobotFeedback& robot) {
  char code[16];
  std::snprintf(code, sizeof code, "0x%04X", static_cast<unsigned>(robot.error_code));
  return std::string("robot error ") + code + (robot.error.empty() ? "" : ": " + robot.error);
}

std::string jointName(int j) { return std::string("J").append(std::to_string(j + 1)); }

}  // namespace

std::string_view teleopStateName(TeleopState state) {
  switch (state) {
    case TeleopState::Disabled: return "disabled";
    case TeleopState::Armed: return "armed";
    case TeleopState::Aligning: return "aligning";
    case TeleopState::Engaged: return "engaged";
    case TeleopState::Halted: return "halted";
  }
  return "unknown";
}

SafetyGovernor::SafetyGovernor(SerialChain chain, const SafetyLimits& limits, const Pose& X_WB,
                               const Pose& X_FT)
    : chain_(std::move(chain)), limits_(limits), mapping_(X_WB, X_FT), X_FT_(X_FT),
      v_cmd_(JointVector::Zero(chain_.dof())) {}

void SafetyGovernor::arm(const JointVector& current_joints) {
  if (current_joints.size() != chain_.dof() || !current_joints.allFinite()) return;
  state_ = TeleopState::Armed;
  halt_reason_.clear();
  estop_latched_ = false;
  engage_pending_ = false;
  q_cmd_ = current_joints;
  v_cmd_.setZero();
}

void SafetyGovernor::disarm() {
  state_ = TeleopState::Disabled;
  engage_pending_ = false;
  mapping_.release();
}

void SafetyGovernor::engage(TeleopMode mode, double translation_scale) {
  if (estop_latched_ || state_ == TeleopState::Disabled) return;
  if (!(translation_scale > 0.0 && translation_scale <= 10.0)) return;
  mode_ = mode;
  scale_ = translation_scale;
  engage_pending_ = true;
  alignment_confirmed_ = false;
}

void SafetyGovernor::release() {
  engage_pending_ = false;
  mapping_.release();
  if (state_ == TeleopState::Engaged || state_ == TeleopState::Aligning) state_ = TeleopState::Armed;
}

void SafetyGovernor::confirmAlignment() { alignment_confirmed_ = true; }

GovernorOutput SafetyGovernor::emergencyStop(double /*t_s*/) {
  estop_latched_ = true;
  return halt("emergency stop", true);
}

GovernorOutput SafetyGovernor::halt(const std::string& reason, bool send_stop) {
  GovernorOutput out;
  out.halted_this_cycle = state_ != TeleopState::Halted || halt_reason_ != reason;
  state_ = TeleopState::Halted;
  halt_reason_ = reason;
  engage_pending_ = false;
  mapping_.release();
  v_cmd_.setZero();
  out.state = state_;
  out.halt_reason = reason;
  out.send_stop = send_stop;
  return out;
}

GovernorOutput SafetyGovernor::externalFault(const std::string& reason) {
  if (state_ == TeleopState::Engaged || state_ == TeleopState::Aligning || engage_pending_) return halt(reason, true);
  GovernorOutput out;
  out.state = state_;
  out.halt_reason = halt_reason_;
  return out;
}

std::optional<std::string> SafetyGovernor::robotFault(double t_s, const RobotFeedback& robot) const {
  if (!robot.connected) return std::string("robot connection lost");
  if (robot.error_code != 0)
    return robotErrorText(robot);
  if (robot.joints.size() != chain_.dof() || !robot.joints.allFinite())
    return std::string("robot reports invalid joints");
  const bool streaming = state_ == TeleopState::Engaged || state_ == TeleopState::Aligning;
  const double timeout = limits_.robot_ack_timeout_ms * 1e-3;
  if (streaming && t_s - t_engaged_ > timeout && t_s - robot.last_ack_t_s > timeout)
    return format("robot has not acknowledged commands for %.0f ms", (t_s - robot.last_ack_t_s) * 1e3);
  return std::nullopt;
}

GovernorOutput SafetyGovernor::stream(double t_s, const JointVector& q, const JointVector& v, std::string notice) {
  GovernorOutput out;
  const double dt = t_s - t_cmd_;
  const Pose X_BT_prev = chain_.forward(*q_cmd_) * X_FT_;
  const Pose X_BT = chain_.forward(q) * X_FT_;
  const JointVector max_v = limits_.joint_speed_fraction * chain_.maxSpeeds();
  if (dt > 0.0) {
    out.usage.linear_speed = (X_BT.translation() - X_BT_prev.translation()).norm() / dt / limits_.max_linear_speed_mm_s;
    out.usage.angular_speed =
        rotationAngle(X_BT_prev.linear().transpose() * X_BT.linear()) / dt / (limits_.max_angular_speed_deg_s * kDeg);
    out.usage.joint_acceleration =
        ((v - v_cmd_).cwiseAbs().maxCoeff()) / dt / (limits_.max_joint_acceleration_deg_s2 * kDeg);
  }
  out.usage.joint_speed = v.cwiseAbs().cwiseQuotient(max_v).maxCoeff();
  out.usage.max_joint_speed_deg_s = v.cwiseAbs().maxCoeff() / kDeg;
  camera_speed_mm_s_ = out.usage.linear_speed * limits_.max_linear_speed_mm_s;
  out.usage.condition_number = chain_.conditionNumber(q);
  q_cmd_ = q;
  v_cmd_ = v;
  t_cmd_ = t_s;
  out.joints = q;
  out.state = state_;
  out.notice = std::move(notice);
  return out;
}

GovernorOutput SafetyGovernor::hold(double t_s, const std::string& notice) {
  // A controlled stop: the velocity falls at the acceleration cap, keeping its direction. Where
  // coasting on would cross a limit (limitCrossed), the target stays where it is: the arm stops
  // at once at the last safe command.
  const double dt = std::max(0.0, t_s - t_cmd_);
  const double a_max = limits_.max_joint_acceleration_deg_s2 * kDeg;
  const double peak = v_cmd_.cwiseAbs().maxCoeff();
  JointVector v = JointVector::Zero(chain_.dof());
  if (peak > 0.0) v = v_cmd_ * std::max(0.0, 1.0 - a_max * dt / peak);
  const JointVector q = *q_cmd_ + v * dt;
  if (v.isZero() || limitCrossed(q).has_value()) return stream(t_s, *q_cmd_, JointVector::Zero(chain_.dof()), notice);
  return stream(t_s, q, v, notice);
}

std::optional<std::string> SafetyGovernor::limitCrossed(const JointVector& q) const {
  const double margin = limits_.joint_limit_margin_deg * kDeg;
  for (int j = 0; j < chain_.dof(); ++j) {
    const DhJoint& joint = chain_.joints()[j];
    const bool low = q[j] < joint.min_rad + margin && q[j] < (*q_cmd_)[j];
    const bool high = q[j] > joint.max_rad - margin && q[j] > (*q_cmd_)[j];
    if (low || high)
      return jointName(j) + format(" would come within %.1f deg of its limit (%.1f deg)", limits_.joint_limit_margin_deg,
                                   (low ? joint.min_rad : joint.max_rad) / kDeg);
  }
  std::string clamped;
  const Pose X_BF = chain_.forward(q);
  if ((clampToWorkspace(X_BF, clamped).translation() - X_BF.translation()).norm() > 1e-9)
    return std::string("the camera or flange would leave the workspace box or come too near the floor");
  const double k = chain_.conditionNumber(q);
  if (k >= limits_.singularity_stop_condition && k > chain_.conditionNumber(*q_cmd_))
    return format("near a singular posture (condition %.0f, stop at %.0f): move away", k,
                  limits_.singularity_stop_condition);
  return std::nullopt;
}

Pose SafetyGovernor::clampToWorkspace(const Pose& X_BF, std::string& notice) const {
  Eigen::Vector3d lo = limits_.workspace_min_mm;
  lo.z() = std::max(lo.z(), limits_.floor_z_mm + limits_.floor_clearance_mm);
  const Eigen::Vector3d& hi = limits_.workspace_max_mm;
  Pose X = X_BF;
  // The camera origin first, then the flange: each shift keeps the camera's attitude.
  for (const Pose& offset : {X_FT_, Pose(Pose::Identity())}) {
    const Eigen::Vector3d p = (X * offset).translation();
    const Eigen::Vector3d clamped = p.cwiseMax(lo).cwiseMin(hi);
    if ((clamped - p).norm() > 1e-9) {
      X.translation() += clamped - p;
      notice = "target clamped to the workspace box and floor";
    }
  }
  return X;
}

GovernorOutput SafetyGovernor::step(double t_s, const Pose& X_BF_target, double speed_fraction) {
  const double dt = t_s - t_cmd_;
  if (dt <= 0.0) return hold(t_s, "");
  std::string notice;
  const Pose X_BF_safe = clampToWorkspace(X_BF_target, notice);
  const IkResult ik = solveInverseKinematics(chain_, X_BF_safe, *q_cmd_);
  if (!ik.ok()) return hold(t_s, "target held: inverse kinematics failed: " + ik.message);
  const JointVector& q_ik = ik.joints;
  const JointVector& q_prev = *q_cmd_;

  if (const auto crossed = limitCrossed(q_ik)) return hold(t_s, "target held: " + *crossed);

  // Singularity: stop before it, slow down on the way, always allow moving away.
  const double k_target = chain_.conditionNumber(q_ik);
  const double k_now = chain_.conditionNumber(q_prev);
  double scale = 1.0;
  if (k_target > k_now) {
    if (k_target > limits_.singularity_slowdown_condition) {
      scale = (limits_.singularity_stop_condition - k_target) /
              (limits_.singularity_stop_condition - limits_.singularity_slowdown_condition);
      if (notice.empty()) notice = format("slowed near a singular posture (condition %.0f)", k_target);
    }
  }

  // Speed caps, scaling the whole step so its direction is kept; the Cartesian caps are
  // checked on the resulting postures and the step shrunk until they hold.
  const JointVector max_v = limits_.joint_speed_fraction * chain_.maxSpeeds() * speed_fraction;
  const double max_linear = limits_.max_linear_speed_mm_s * speed_fraction;
  const double max_angular = limits_.max_angular_speed_deg_s * kDeg * speed_fraction;
  const JointVector v_wanted = (q_ik - q_prev) / dt;
  const double a_max = limits_.max_joint_acceleration_deg_s2 * kDeg;
  for (int j = 0; j < chain_.dof(); ++j)
    if (std::abs(v_wanted[j]) * scale > max_v[j]) scale = max_v[j] / std::abs(v_wanted[j]);
  const Pose X_BT_prev = chain_.forward(q_prev) * X_FT_;
  JointVector v = v_wanted * scale;
  for (int attempt = 0; attempt < 8; ++attempt) {
    // Acceleration cap on the change of velocity, direction of the change kept.
    const JointVector dv = v - v_cmd_;
    const double dv_peak = dv.cwiseAbs().maxCoeff();
    if (dv_peak > a_max * dt) v = v_cmd_ + dv * (a_max * dt / dv_peak);
    const Pose X_BT = chain_.forward(q_prev + v * dt) * X_FT_;
    const double linear = (X_BT.translation() - X_BT_prev.translation()).norm() / dt;
    const double angular = rotationAngle(X_BT_prev.linear().transpose() * X_BT.linear()) / dt;
    const double over = std::max(linear / max_linear, angular / max_angular);
    if (over <= 1.0) break;
    v *= 0.999 / over;
  }
  const JointVector q_new = q_prev + v * dt;
  // The acceleration cap can carry the arm past a target that stopped at a limit: a step that
  // would cross a limit is not taken.
  if (const auto crossed = limitCrossed(q_new)) return hold(t_s, "stopped: " + *crossed);
  return stream(t_s, q_new, v, notice);
}

std::optional<std::string> SafetyGovernor::driftFault(double t_s, const Pose& X_WM, const JointVector& joints) {
  const Pose X_WM_predicted = mapping_.X_WB() * chain_.forward(joints) * *X_FM_;
  const Eigen::Vector3d dp = X_WM.translation() - X_WM_predicted.translation();
  const Eigen::Vector3d dr = logSO3(X_WM_predicted.linear().transpose() * X_WM.linear());
  const double dt = t_s - drift_t_s_;
  const double alpha = drift_ ? std::clamp(dt / (limits_.drift_filter_ms * 1e-3), 0.0, 1.0) : 1.0;
  if (!drift_) drift_.emplace(dp, dr);
  drift_->first += alpha * (dp - drift_->first);
  drift_->second += alpha * (dr - drift_->second);
  drift_t_s_ = t_s;
  const double slack_mm = camera_speed_mm_s_ * limits_.drift_timing_ms * 1e-3;
  const double position = drift_->first.norm(), rotation = drift_->second.norm();
  if (position <= limits_.drift_position_mm + slack_mm && rotation <= limits_.drift_rotation_deg * kDeg)
    return std::nullopt;
  drift_.reset();
  return format("calibration drift: the robot body is %.1f mm, %.2f deg from where the calibration puts it "
                "(tracker or robot moved?)",
                position, rotation / kDeg);
}

GovernorOutput SafetyGovernor::cycle(double t_s, const std::optional<GripperInput>& gripper,
                                     const RobotFeedback& robot, const std::optional<Pose>& X_WM,
                                     const std::optional<JointVector>& joints_at_frame) {
  if (estop_latched_) return halt("emergency stop", false);
  const bool active = state_ == TeleopState::Engaged || state_ == TeleopState::Aligning || engage_pending_;
  if (state_ == TeleopState::Armed || active) {
    if (const auto fault = robotFault(t_s, robot)) return halt(*fault, true);
  }
  if (!active) {
    // Armed: the input filter is primed, so an engagement anchors on a filtered pose.
    if (state_ == TeleopState::Armed && gripper && (!accepted_ || gripper->t_s > accepted_->t_s)) {
      accepted_ = gripper;
      X_WC_filtered_ = filter_.update(std::isnan(gripper->sample_t_s) ? gripper->t_s : gripper->sample_t_s, gripper->X_WC);
    }
    GovernorOutput out;
    out.state = state_;
    out.halt_reason = halt_reason_;
    return out;
  }

  // Stale or missing tracker data, and glitch frames (judged against the last accepted frame,
  // so the frame after a glitch is accepted again).
  const bool moving = state_ == TeleopState::Engaged || state_ == TeleopState::Aligning;
  const double max_age = limits_.max_data_age_ms * 1e-3;
  if (gripper && (!accepted_ || gripper->t_s > accepted_->t_s)) {
    if (moving && accepted_) {
      const Deviation jump = deviationBetween(accepted_->X_WC, gripper->X_WC);
      if (jump.position_mm > limits_.max_frame_jump_mm || jump.rotation_rad > limits_.max_frame_jump_deg * kDeg) {
        if (t_s - accepted_->t_s > max_age)
          return halt(format("tracker data stale: no plausible gripper frame for %.0f ms", (t_s - accepted_->t_s) * 1e3),
                      false);
        return hold(t_s, format("rejected a tracker glitch (%.0f mm, %.0f deg in one frame)", jump.position_mm,
                                jump.rotation_rad / kDeg));
      }
    }
    accepted_ = gripper;
    X_WC_filtered_ = filter_.update(std::isnan(gripper->sample_t_s) ? gripper->t_s : gripper->sample_t_s, gripper->X_WC);
  }
  if (!accepted_ || t_s - accepted_->t_s > max_age) {
    const std::string reason =
        accepted_ ? format("tracker data stale: gripper frame or reference W not seen for %.0f ms", (t_s - accepted_->t_s) * 1e3)
                  : std::string("tracker data missing: gripper frame or reference W never seen");
    if (!moving) {
      GovernorOutput out;
      out.state = state_;
      out.halt_reason = halt_reason_;
      out.notice = "cannot engage: " + reason;
      return out;
    }
    return halt(reason, false);
  }
  const Pose& X_WC = X_WC_filtered_;

  const bool aligned_joints = joints_at_frame && joints_at_frame->size() == chain_.dof() && joints_at_frame->allFinite();
  if (X_FM_ && X_WM)
    if (const auto drift = driftFault(t_s, *X_WM, aligned_joints ? *joints_at_frame : robot.joints))
      return halt(*drift, true);

  if (engage_pending_) {
    q_cmd_ = robot.joints;
    v_cmd_.setZero();
    t_cmd_ = t_s;
    t_engaged_ = t_s;
    const Pose X_BF_now = chain_.forward(*q_cmd_);
    const double gap = mapping_.attitudeGap(X_WC, X_BF_now);
    if (mode_ == TeleopMode::Aligned && gap > limits_.alignment_tolerance_deg * kDeg) {
      if (!alignment_confirmed_) {
        GovernorOutput out;
        out.state = state_;
        out.notice = format("camera and gripper attitudes differ by %.1f deg: confirm the slow alignment move", gap / kDeg);
        return out;
      }
      state_ = TeleopState::Aligning;
    } else {
      mapping_.engage(mode_, scale_, X_WC, X_BF_now);
      state_ = TeleopState::Engaged;
    }
    engage_pending_ = false;
    halt_reason_.clear();
  }

  if (state_ == TeleopState::Aligning) {
    const Pose X_BF_now = chain_.forward(*q_cmd_);
    if (mapping_.attitudeGap(X_WC, X_BF_now) <= limits_.alignment_done_deg * kDeg) {
      mapping_.engage(TeleopMode::Aligned, scale_, X_WC, X_BF_now);
      state_ = TeleopState::Engaged;
    } else {
      // Keep the camera where it is and turn it to the gripper's attitude, slowly.
      const Pose X_WT_now = mapping_.cameraInWorld(X_BF_now);
      const Pose X_WT_aligned = makePose(X_WC.linear(), X_WT_now.translation());
      return step(t_s, flangeCommand(mapping_.X_WB(), X_WT_aligned, X_FT_, Pose::Identity()),
                  limits_.alignment_speed_fraction);
    }
  }
  return step(t_s, mapping_.command(X_WC), 1.0);
}

}  // namespace pamc::core
