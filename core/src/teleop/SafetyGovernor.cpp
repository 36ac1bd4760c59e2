#include "pamc/core/teleop/SafetyGovernor.h"

#include "pamc/core/Deviation.h"
#include "pamc/core/Units.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>

namespace pamc::core {
namespace {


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
    : chain_(std::move(chain)), limits_(limits), mapping_(X_WB, X_FT), X_FT_(X_FT), ik_(chain_),
      collision_(chain_, limits_, X_WB, X_FT), v_cmd_(JointVector::Zero(chain_.dof())) {}

// ---- operator actions -------------------------------------------------------------------------

void SafetyGovernor::arm(const JointVector& current_joints) {
  if (current_joints.size() != chain_.dof() || !current_joints.allFinite()) return;
  state_ = TeleopState::Armed;
  halt_reason_.clear();
  estop_latched_ = false;
  engage_pending_ = false;
  startCommandsFrom(t_cmd_, current_joints);
}

void SafetyGovernor::disarm() {
  release();
  state_ = TeleopState::Disabled;
}

void SafetyGovernor::engage(TeleopMode mode, double translation_scale) {
  if (estop_latched_ || state_ == TeleopState::Disabled) return;
  if (!(translation_scale > 0.0 && translation_scale <= 10.0)) return;
  mode_ = mode;
  scale_ = translation_scale;
  engage_pending_ = true;
  alignment_confirmed_ = false;
  deadman_t_s_ = std::numeric_limits<double>::quiet_NaN();
}

void SafetyGovernor::release() {
  engage_pending_ = false;
  mapping_.release();
  if (streaming()) {
    state_ = TeleopState::Armed;
    slow_stop_pending_ = !v_cmd_.isZero();
  }
}

void SafetyGovernor::confirmAlignment() { alignment_confirmed_ = true; }

void SafetyGovernor::refreshDeadman(double t_s) {
  if (std::isnan(deadman_t_s_) || t_s > deadman_t_s_) deadman_t_s_ = t_s;
}

GovernorOutput SafetyGovernor::emergencyStop(double /*t_s*/) {
  estop_latched_ = true;
  return halt("emergency stop", true);
}

GovernorOutput SafetyGovernor::externalFault(const std::string& reason) {
  if (streaming() || engage_pending_) return halt(reason, true);
  return idle();
}

// ---- outputs ----------------------------------------------------------------------------------

GovernorOutput SafetyGovernor::idle(std::string notice) const {
  GovernorOutput out;
  out.state = state_;
  out.halt_reason = halt_reason_;
  out.notice = std::move(notice);
  out.clearance = clearance_cmd_;
  return out;
}

GovernorOutput SafetyGovernor::halt(const std::string& reason, bool send_stop) {
  GovernorOutput out;
  // A halt while the arm moves always stops it: immediately when asked, else under control.
  out.send_slow_stop = !send_stop && streaming() && !v_cmd_.isZero();
  out.halted_this_cycle = state_ != TeleopState::Halted || halt_reason_ != reason;
  state_ = TeleopState::Halted;
  halt_reason_ = reason;
  engage_pending_ = false;
  slow_stop_pending_ = false;
  mapping_.release();
  v_cmd_.setZero();
  out.state = state_;
  out.halt_reason = reason;
  out.send_stop = send_stop;
  out.clearance = clearance_cmd_;
  return out;
}

void SafetyGovernor::startCommandsFrom(double t_s, const JointVector& q) {
  q_cmd_ = q;
  v_cmd_ = JointVector::Zero(chain_.dof());
  t_cmd_ = t_s;
  X_BF_cmd_ = chain_.forward(q);
  X_BT_cmd_ = X_BF_cmd_ * X_FT_;
  condition_cmd_ = chain_.conditionNumber(q);
  clearance_cmd_ = collision_.clearance(q);
}

// ---- stage 1: input gate ----------------------------------------------------------------------

std::optional<std::string> SafetyGovernor::robotFault(double t_s, const RobotFeedback& robot) const {
  if (!robot.connected) return std::string("robot connection lost");
  if (robot.error_code != 0)
    return robotErrorText(robot);
  if (robot.joints.size() != chain_.dof() || !robot.joints.allFinite())
    return std::string("robot reports invalid joints");
  const double timeout = limits_.robot_ack_timeout_ms * kSecondsPerMs;
  if (streaming() && t_s - t_engaged_ > timeout && t_s - robot.last_ack_t_s > timeout)
    return format("robot has not acknowledged commands for %.0f ms", (t_s - robot.last_ack_t_s) * 1e3);
  return std::nullopt;
}

bool SafetyGovernor::deadmanLapsed(double t_s) const {
  return !std::isnan(deadman_t_s_) && t_s - deadman_t_s_ > limits_.deadman_timeout_ms * kSecondsPerMs;
}

// ---- stage 2: drift watch ---------------------------------------------------------------------

std::optional<std::string> SafetyGovernor::driftFault(double t_s, const Pose& X_WM, const JointVector& joints) {
  const Pose X_WM_predicted = mapping_.X_WB() * chain_.forward(joints) * *X_FM_;
  const Eigen::Vector3d dp = X_WM.translation() - X_WM_predicted.translation();
  const Eigen::Vector3d dr = logSO3(X_WM_predicted.linear().transpose() * X_WM.linear());
  const double dt = t_s - drift_t_s_;
  const double alpha = drift_ ? std::clamp(dt / (limits_.drift_filter_ms * kSecondsPerMs), 0.0, 1.0) : 1.0;
  if (!drift_) drift_.emplace(dp, dr);
  drift_->first += alpha * (dp - drift_->first);
  drift_->second += alpha * (dr - drift_->second);
  drift_t_s_ = t_s;
  const double slack_mm = camera_speed_mm_s_ * limits_.drift_timing_ms * kSecondsPerMs;
  const double position = drift_->first.norm(), rotation = drift_->second.norm();
  if (position <= limits_.drift_position_mm + slack_mm && rotation <= limits_.drift_rotation_deg * kRadPerDeg)
    return std::nullopt;
  drift_.reset();
  return format("calibration drift: the robot body is %.1f mm, %.2f deg from where the calibration puts it "
                "(tracker or robot moved?)",
                position, rotation * kDegPerRad);
}

// ---- stage 3: engagement state machine --------------------------------------------------------

std::optional<GovernorOutput> SafetyGovernor::engagement(double t_s, const RobotFeedback& robot, const Pose& X_WC) {
  if (engage_pending_) {
    startCommandsFrom(t_s, robot.joints);
    t_engaged_ = t_s;
    const Pose& X_BF_now = X_BF_cmd_;
    const double gap = mapping_.attitudeGap(X_WC, X_BF_now);
    if (mode_ == TeleopMode::Aligned && gap > limits_.alignment_tolerance_deg * kRadPerDeg) {
      if (!alignment_confirmed_)
        return idle(format("camera and gripper attitudes differ by %.1f deg: confirm the slow alignment move",
                           gap * kDegPerRad));
      state_ = TeleopState::Aligning;
    } else {
      mapping_.engage(mode_, scale_, X_WC, X_BF_now);
      state_ = TeleopState::Engaged;
    }
    engage_pending_ = false;
    halt_reason_.clear();
  }
  if (state_ == TeleopState::Aligning) {
    const Pose& X_BF_now = X_BF_cmd_;
    if (mapping_.attitudeGap(X_WC, X_BF_now) > limits_.alignment_done_deg * kRadPerDeg) {
      // Keep the camera where it is and turn it to the gripper's attitude, slowly.
      const Pose X_WT_now = mapping_.cameraInWorld(X_BF_now);
      const Pose X_WT_aligned = makePose(X_WC.linear(), X_WT_now.translation());
      return limitMotion(t_s, flangeCommand(mapping_.X_WB(), X_WT_aligned, X_FT_, Pose::Identity()),
                         limits_.alignment_speed_fraction);
    }
    mapping_.engage(TeleopMode::Aligned, scale_, X_WC, X_BF_now);
    state_ = TeleopState::Engaged;
  }
  return std::nullopt;
}

// ---- stage 4: motion limiter ------------------------------------------------------------------

SafetyGovernor::Caps SafetyGovernor::caps(double speed_fraction) const {
  double linear = limits_.max_linear_speed_mm_s;
  if (reduced_speed_) linear = std::min(linear, limits_.reduced_speed_mm_s);
  return Caps{limits_.joint_speed_fraction * chain_.maxSpeeds() * speed_fraction, linear * speed_fraction,
              limits_.max_angular_speed_deg_s * kRadPerDeg * speed_fraction,
              limits_.max_joint_acceleration_deg_s2 * kRadPerDeg};
}

SafetyGovernor::Step SafetyGovernor::propose(const JointVector& q, const JointVector& v) const {
  return propose(q, v, chain_.conditionNumber(q));
}

SafetyGovernor::Step SafetyGovernor::propose(const JointVector& q, const JointVector& v, double condition) const {
  const Pose X_BF = chain_.forward(q);
  return Step{q, v, X_BF, X_BF * X_FT_, collision_.clearance(q), condition};
}

std::optional<std::string> SafetyGovernor::limitCrossed(const JointVector& q, const Pose& X_BF, double condition) const {
  const double margin = limits_.joint_limit_margin_deg * kRadPerDeg;
  for (int j = 0; j < chain_.dof(); ++j) {
    const DhJoint& joint = chain_.joints()[j];
    const bool low = q[j] < joint.min_rad + margin && q[j] < (*q_cmd_)[j];
    const bool high = q[j] > joint.max_rad - margin && q[j] > (*q_cmd_)[j];
    if (low || high)
      return jointName(j) + format(" would come within %.1f deg of its limit (%.1f deg)", limits_.joint_limit_margin_deg,
                                   (low ? joint.min_rad : joint.max_rad) * kDegPerRad);
  }
  std::string clamped;
  if ((clampToWorkspace(X_BF, clamped).translation() - X_BF.translation()).norm() > 1e-9)
    return std::string("the camera or flange would leave the workspace box or come too near the floor");
  if (condition >= limits_.singularity_stop_condition && condition > condition_cmd_)
    return format("near a singular posture (condition %.0f, stop at %.0f): move away", condition,
                  limits_.singularity_stop_condition);
  return std::nullopt;
}

std::optional<std::string> SafetyGovernor::verify(const Step& step, double dt, const Caps& caps) const {
  if (!step.q.allFinite() || !step.v.allFinite()) return std::string("non-finite joint target");
  if (const auto outside = chain_.limitViolation(step.q)) return *outside;
  if (const auto crossed = limitCrossed(step.q, step.X_BF, step.condition)) return crossed;
  constexpr double kSlack = 1e-9;  // rounding only
  for (int j = 0; j < chain_.dof(); ++j)
    if (std::abs(step.v[j]) > caps.joint_speed_rad_s[j] * (1 + kSlack))
      return jointName(j) + format(" at %.1f deg/s, over its cap of %.1f deg/s", std::abs(step.v[j]) * kDegPerRad,
                                   caps.joint_speed_rad_s[j] * kDegPerRad);
  const double acceleration = (step.v - v_cmd_).cwiseAbs().maxCoeff() / dt;
  if (acceleration > caps.joint_acceleration_rad_s2 * (1 + kSlack))
    return format("joint acceleration %.0f deg/s^2 over its cap of %.0f deg/s^2", acceleration * kDegPerRad,
                  caps.joint_acceleration_rad_s2 * kDegPerRad);
  const double linear = (step.X_BT.translation() - X_BT_cmd_.translation()).norm() / dt;
  if (linear > caps.linear_mm_s * (1 + kSlack))
    return format("camera at %.0f mm/s, over its cap of %.0f mm/s", linear, caps.linear_mm_s);
  const double angular = rotationAngle(X_BT_cmd_.linear().transpose() * step.X_BT.linear()) / dt;
  if (angular > caps.angular_rad_s * (1 + kSlack))
    return format("camera turning at %.1f deg/s, over its cap of %.1f deg/s", angular * kDegPerRad,
                  caps.angular_rad_s * kDegPerRad);
  // Always allow motion away: below the minimum clearance only a step that gains distance passes.
  if (step.clearance.distance_mm < limits_.min_clearance_mm &&
      step.clearance.distance_mm < clearance_cmd_.distance_mm)
    return format("%.0f mm clearance between ", step.clearance.distance_mm) + step.clearance.between +
           format(" (minimum %.0f mm)", limits_.min_clearance_mm);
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

GovernorOutput SafetyGovernor::stream(double t_s, const Step& step, std::string notice) {
  GovernorOutput out;
  const double dt = t_s - t_cmd_;
  const Caps full = caps(1.0);
  if (dt > 0.0) {
    out.usage.linear_speed = (step.X_BT.translation() - X_BT_cmd_.translation()).norm() / dt / full.linear_mm_s;
    out.usage.angular_speed = rotationAngle(X_BT_cmd_.linear().transpose() * step.X_BT.linear()) / dt / full.angular_rad_s;
    out.usage.joint_acceleration = (step.v - v_cmd_).cwiseAbs().maxCoeff() / dt / full.joint_acceleration_rad_s2;
  }
  out.usage.joint_speed = step.v.cwiseAbs().cwiseQuotient(full.joint_speed_rad_s).maxCoeff();
  out.usage.max_joint_speed_deg_s = step.v.cwiseAbs().maxCoeff() * kDegPerRad;
  camera_speed_mm_s_ = out.usage.linear_speed * full.linear_mm_s;
  condition_cmd_ = step.condition;
  out.usage.condition_number = condition_cmd_;
  q_cmd_ = step.q;
  v_cmd_ = step.v;
  t_cmd_ = t_s;
  X_BF_cmd_ = step.X_BF;
  X_BT_cmd_ = step.X_BT;
  clearance_cmd_ = step.clearance;
  out.joints = step.q;
  out.state = state_;
  out.notice = std::move(notice);
  out.clearance = clearance_cmd_;
  return out;
}

GovernorOutput SafetyGovernor::stopHere(double t_s, const std::string& notice) {
  // The last command again: always within every limit. After motion faster than the
  // acceleration cap can take out in one cycle, the robot is told to stop as well.
  const double dt = std::max(t_s - t_cmd_, 1e-9);
  const bool abrupt = v_cmd_.cwiseAbs().maxCoeff() > caps(1.0).joint_acceleration_rad_s2 * dt * (1 + 1e-9);
  const JointVector q = *q_cmd_;
  GovernorOutput out =
      stream(t_s, Step{q, JointVector::Zero(chain_.dof()), X_BF_cmd_, X_BT_cmd_, clearance_cmd_, condition_cmd_}, notice);
  out.send_slow_stop = abrupt;
  return out;
}

GovernorOutput SafetyGovernor::hold(double t_s, const std::string& notice) {
  // A controlled stop: the velocity falls at the acceleration cap, keeping its direction, as
  // long as coasting on passes verification; otherwise the arm stops at the last command.
  const double dt = t_s - t_cmd_;
  if (dt <= 0.0) return stopHere(t_s, notice);
  const double a_max = caps(1.0).joint_acceleration_rad_s2;
  const double peak = v_cmd_.cwiseAbs().maxCoeff();
  if (peak <= a_max * dt) return stopHere(t_s, notice);
  const JointVector v = v_cmd_ * (1.0 - a_max * dt / peak);
  const Step coast = propose(*q_cmd_ + v * dt, v);
  if (verify(coast, dt, caps(1.0))) return stopHere(t_s, notice);
  return stream(t_s, coast, notice);
}

GovernorOutput SafetyGovernor::limitMotion(double t_s, const Pose& X_BF_target, double speed_fraction) {
  const double dt = t_s - t_cmd_;
  if (dt <= 0.0) return hold(t_s, "");
  std::string notice;
  const Pose X_BF_safe = clampToWorkspace(X_BF_target, notice);
  const IkResult ik = ik_.solve(X_BF_safe, *q_cmd_);
  if (!ik.ok()) return hold(t_s, "target held: " + ik.message);
  const JointVector& q_ik = ik.joints;
  const double k_target = chain_.conditionNumber(q_ik);
  if (const auto crossed = limitCrossed(q_ik, X_BF_safe, k_target)) return hold(t_s, "target held: " + *crossed);
  return limitStep(t_s, q_ik, k_target, std::move(notice), speed_fraction);
}

GovernorOutput SafetyGovernor::limitStep(double t_s, const JointVector& q_ik, double k_target, std::string notice,
                                         double speed_fraction) {
  const double dt = t_s - t_cmd_;
  const JointVector& q_prev = *q_cmd_;

  // Singularity: stop before it, slow down on the way, always allow moving away.
  const Caps cap = caps(speed_fraction);
  double scale = 1.0;
  if (k_target > condition_cmd_ && k_target > limits_.singularity_slowdown_condition) {
    scale = (limits_.singularity_stop_condition - k_target) /
            (limits_.singularity_stop_condition - limits_.singularity_slowdown_condition);
    if (notice.empty()) notice = format("slowed near a singular posture (condition %.0f)", k_target);
  }

  // Speed caps, scaling the whole step so its direction is kept.
  const JointVector v_wanted = (q_ik - q_prev) / dt;
  for (int j = 0; j < chain_.dof(); ++j)
    if (std::abs(v_wanted[j]) * scale > cap.joint_speed_rad_s[j]) scale = cap.joint_speed_rad_s[j] / std::abs(v_wanted[j]);
  JointVector v = v_wanted * scale;
  // Unscaled, the step is the IK answer itself, whose condition is known.
  Step step = scale == 1.0 ? propose(q_ik, v, k_target) : propose(q_prev + v * dt, v);
  for (int attempt = 0; attempt < 8; ++attempt) {
    // The acceleration cap on the change of velocity, direction of the change kept.
    const JointVector dv = v - v_cmd_;
    const double dv_peak = dv.cwiseAbs().maxCoeff();
    if (dv_peak > cap.joint_acceleration_rad_s2 * dt) {
      v = v_cmd_ + dv * (cap.joint_acceleration_rad_s2 * dt / dv_peak);
      step = propose(q_prev + v * dt, v);
    }
    // The Cartesian caps, and the approach to an obstacle: the distance may close no faster
    // than the camera's cap times the share of the slow-down band still left.
    const double linear = (step.X_BT.translation() - X_BT_cmd_.translation()).norm() / dt;
    const double angular = rotationAngle(X_BT_cmd_.linear().transpose() * step.X_BT.linear()) / dt;
    double over = std::max(linear / cap.linear_mm_s, angular / cap.angular_rad_s);
    const double closing = (clearance_cmd_.distance_mm - step.clearance.distance_mm) / dt;
    if (closing > 0.0 && std::isfinite(closing)) {
      const double room = std::clamp((clearance_cmd_.distance_mm - limits_.min_clearance_mm) / limits_.clearance_slowdown_mm, 0.0, 1.0);
      const double allowed = cap.linear_mm_s * room;
      if (closing > allowed) {
        over = std::max(over, allowed > 0.0 ? closing / allowed : std::numeric_limits<double>::infinity());
        if (notice.empty()) notice = "slowed near an obstacle: " + step.clearance.between;
      }
    }
    if (over <= 1.0) break;
    if (!std::isfinite(over)) return hold(t_s, "held at the minimum clearance: " + step.clearance.between);
    v *= 0.999 / over;
    step = propose(q_prev + v * dt, v);
  }
  if (const auto broken = verify(step, dt, cap)) return hold(t_s, "held: " + *broken);
  return stream(t_s, step, notice);
}

// ---- the cycle --------------------------------------------------------------------------------

std::optional<GovernorOutput> SafetyGovernor::inputGate(double t_s, const RobotFeedback& robot) {
  if (estop_latched_) return halt("emergency stop", false);
  const bool active = streaming() || engage_pending_;
  if (state_ == TeleopState::Armed || active)
    if (const auto fault = robotFault(t_s, robot)) return halt(*fault, true);
  if (std::isnan(deadman_t_s_) && engage_pending_) deadman_t_s_ = t_s;
  if (active && deadmanLapsed(t_s)) {
    const bool was_moving = streaming() && !v_cmd_.isZero();
    const double silent_ms = (t_s - deadman_t_s_) * 1e3;
    release();
    slow_stop_pending_ = false;
    GovernorOutput out = idle();
    out.send_slow_stop = was_moving;
    out.released = format("dead-man released: no heartbeat for %.0f ms", silent_ms);
    return out;
  }
  return std::nullopt;
}

GovernorOutput SafetyGovernor::cycleJoints(double t_s, const JointVector& target, const RobotFeedback& robot) {
  if (auto gated = inputGate(t_s, robot)) return *gated;
  if (!streaming() && !engage_pending_) {
    GovernorOutput out = idle();
    out.send_slow_stop = std::exchange(slow_stop_pending_, false);
    return out;
  }
  if (engage_pending_) {
    startCommandsFrom(t_s, robot.joints);
    t_engaged_ = t_s;
    state_ = TeleopState::Engaged;
    engage_pending_ = false;
    halt_reason_.clear();
  }
  if (t_s - t_cmd_ <= 0.0) return hold(t_s, "");
  if (target.size() != chain_.dof() || !target.allFinite()) return hold(t_s, "target held: invalid joint target");
  const double k_target = chain_.conditionNumber(target);
  if (const auto crossed = limitCrossed(target, chain_.forward(target), k_target))
    return hold(t_s, "target held: " + *crossed);
  return limitStep(t_s, target, k_target, {}, 1.0);
}

GovernorOutput SafetyGovernor::cycle(double t_s, const std::optional<GripperInput>& gripper,
                                     const RobotFeedback& robot, const std::optional<Pose>& X_WM,
                                     const std::optional<JointVector>& joints_at_frame) {
  // Stage 1, input gate: e-stop, robot, dead-man, tracker.
  if (auto gated = inputGate(t_s, robot)) return *gated;
  const bool active = streaming() || engage_pending_;
  if (!active) {
    // Armed: the input filter is primed, so an engagement anchors on a filtered pose.
    if (state_ == TeleopState::Armed && gripper && (!accepted_ || gripper->t_s > accepted_->t_s)) {
      accepted_ = gripper;
      X_WC_filtered_ = filter_.update(std::isnan(gripper->sample_t_s) ? gripper->t_s : gripper->sample_t_s, gripper->X_WC);
    }
    GovernorOutput out = idle();
    out.send_slow_stop = std::exchange(slow_stop_pending_, false);
    return out;
  }

  // Stale or missing tracker data, and glitch frames (judged against the last accepted frame,
  // so the frame after a glitch is accepted again).
  const bool moving = streaming();
  const double max_age = limits_.max_data_age_ms * kSecondsPerMs;
  if (gripper && (!accepted_ || gripper->t_s > accepted_->t_s)) {
    if (moving && accepted_) {
      const Deviation jump = deviationBetween(accepted_->X_WC, gripper->X_WC);
      if (jump.position_mm > limits_.max_frame_jump_mm || jump.rotation_rad > limits_.max_frame_jump_deg * kRadPerDeg) {
        if (t_s - accepted_->t_s > max_age)
          return halt(format("tracker data stale: no plausible gripper frame for %.0f ms", (t_s - accepted_->t_s) * 1e3),
                      false);
        return hold(t_s, format("rejected a tracker glitch (%.0f mm, %.0f deg in one frame)", jump.position_mm,
                                jump.rotation_rad * kDegPerRad));
      }
    }
    accepted_ = gripper;
    X_WC_filtered_ = filter_.update(std::isnan(gripper->sample_t_s) ? gripper->t_s : gripper->sample_t_s, gripper->X_WC);
  }
  const double reference_age = gripper && !std::isnan(gripper->reference_t_s) ? t_s - gripper->reference_t_s : 0.0;
  if (!accepted_ || t_s - accepted_->t_s > max_age || reference_age > max_age) {
    const std::string reason =
        !accepted_ ? std::string("tracker data missing: gripper frame or reference W never seen")
        : reference_age > max_age
            ? format("tracker data stale: reference W not seen for %.0f ms", reference_age * 1e3)
            : format("tracker data stale: gripper frame not seen for %.0f ms", (t_s - accepted_->t_s) * 1e3);
    if (!moving) return idle("cannot engage: " + reason);
    return halt(reason, false);
  }
  const Pose& X_WC = X_WC_filtered_;

  // Stage 2, drift watch.
  const bool aligned_joints = joints_at_frame && joints_at_frame->size() == chain_.dof() && joints_at_frame->allFinite();
  if (X_FM_ && X_WM)
    if (const auto drift = driftFault(t_s, *X_WM, aligned_joints ? *joints_at_frame : robot.joints))
      return halt(*drift, true);

  // Stage 3, engagement; stage 4, the motion limiter.
  if (auto out = engagement(t_s, robot, X_WC)) return *out;
  return limitMotion(t_s, mapping_.command(X_WC), 1.0);
}

}  // namespace pamc::core
