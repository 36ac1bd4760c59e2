#pragma once
// The safety governor between the teleoperation mapping and the robot, applied every cycle.
//
// It owns the operator state machine (disabled, armed, aligning, engaged, halted with a reason)
// and turns each cycle's inputs (the newest gripper pose, the robot's feedback) into at most one
// joint target that respects every SafetyLimits entry: stale data and robot faults halt, glitch
// frames are rejected, the target is clamped to the workspace and floor, solved by IK seeded
// from the previous command, refused near joint limits and singularities, and the step is scaled
// as a whole (direction kept) to the Cartesian, joint-speed and joint-acceleration caps.
// Nothing moves unless the operator has armed and is holding engage (dead-man).
//
// Pure and deterministic: no clock and no threads of its own; the loop passes time in.

#include "pamc/core/kinematics/InverseKinematics.h"
#include "pamc/core/teleop/PoseFilters.h"
#include "pamc/core/teleop/SafetyLimits.h"
#include "pamc/core/teleop/TeleopMapping.h"

#include <limits>
#include <optional>
#include <string>
#include <string_view>

namespace pamc::core {

enum class TeleopState { Disabled, Armed, Aligning, Engaged, Halted };
std::string_view teleopStateName(TeleopState state);

struct GripperInput {
  Pose X_WC;          // the gripper frame in the reference W, from one tracker frame
  double t_s = 0.0;   // that frame's time (arrival, on the governor's clock: judged for staleness)
  // Its acquisition time on the tracker's clock, for the input filter (only differences are
  // used); NaN: t_s.
  double sample_t_s = std::numeric_limits<double>::quiet_NaN();
};

struct RobotFeedback {
  bool connected = false;
  int error_code = 0;            // controller error, 0 for none
  std::string error;             // its text
  JointVector joints;            // measured joints
  double last_ack_t_s = 0.0;     // when the robot last acknowledged a command
};

// How close the last command came to each cap, as fractions (1 = at the cap).
struct LimitUsage {
  double linear_speed = 0.0;
  double angular_speed = 0.0;
  double joint_speed = 0.0;      // the most loaded joint
  double joint_acceleration = 0.0;
  double condition_number = 0.0; // of the commanded posture (not a fraction)
  double max_joint_speed_deg_s = 0.0;
};

struct GovernorOutput {
  std::optional<JointVector> joints;  // the target to stream this cycle, when any
  bool send_stop = false;             // command the robot's immediate stop now
  TeleopState state = TeleopState::Disabled;
  std::string halt_reason;            // set while halted
  bool halted_this_cycle = false;
  std::string notice;                 // a non-halting reason the target was held or limited
  LimitUsage usage;
};

class SafetyGovernor {
 public:
  SafetyGovernor(SerialChain chain, const SafetyLimits& limits, const Pose& X_WB, const Pose& X_FT);

  // The robot body tracked for the drift watchdog, with its mount on the flange.
  void setDriftWatch(const Pose& X_FM) { X_FM_ = X_FM; }
  // The gripper input filter (GripperFilter) over window_s seconds of accepted frames, following
  // at follow_hz; window 0 (the default) passes every frame as it is. Glitch and staleness
  // checks always see the raw frames.
  void setInputFilter(const GripperFilter& filter) { filter_ = filter; }

  // Operator actions. arm() needs robot joints to start from; engage() is the dead-man
  // pressed, release() the dead-man let go.
  void arm(const JointVector& current_joints);
  void disarm();
  void engage(TeleopMode mode, double translation_scale);
  void release();
  void confirmAlignment();  // aligned mode: accept the proposed slow alignment move
  // Emergency stop: from any state, the next cycle (and this call's return) sends the stop.
  GovernorOutput emergencyStop(double t_s);
  // A fault seen outside the governor (the loop saw the reference W move): while teleoperation
  // is active it halts with the reason and sends the stop; otherwise nothing changes.
  GovernorOutput externalFault(const std::string& reason);

  // One cycle at time t_s. gripper: the newest gripper pose (nullopt when never seen); X_WM: a
  // tracked robot body, when the drift watch is on and it is seen; joints_at_frame: the robot's
  // joints at the instant that body was acquired (JointHistory), else robot.joints are used.
  GovernorOutput cycle(double t_s, const std::optional<GripperInput>& gripper, const RobotFeedback& robot,
                       const std::optional<Pose>& X_WM = std::nullopt,
                       const std::optional<JointVector>& joints_at_frame = std::nullopt);

  TeleopState state() const { return state_; }
  const std::string& haltReason() const { return halt_reason_; }
  const SafetyLimits& limits() const { return limits_; }
  const SerialChain& chain() const { return chain_; }
  // The mapping (its engagement offset X_TC), for tests that compare against the true hand.
  const TeleopMapping& mapping() const { return mapping_; }
  // The last joint target streamed (the seed of the next IK).
  const std::optional<JointVector>& lastCommand() const { return q_cmd_; }

 private:
  GovernorOutput halt(const std::string& reason, bool send_stop);
  GovernorOutput hold(double t_s, const std::string& notice);
  // Which limit moving from the last command to q would cross: deeper into a joint-limit margin,
  // out of the workspace box or too near the floor, or on toward a singular posture.
  std::optional<std::string> limitCrossed(const JointVector& q) const;
  GovernorOutput stream(double t_s, const JointVector& q, const JointVector& v, std::string notice);
  std::optional<std::string> robotFault(double t_s, const RobotFeedback& robot) const;
  Pose clampToWorkspace(const Pose& X_BF, std::string& notice) const;
  GovernorOutput step(double t_s, const Pose& X_BF_target, double speed_fraction);
  std::optional<std::string> driftFault(double t_s, const Pose& X_WM, const JointVector& joints);

  SerialChain chain_;
  SafetyLimits limits_;
  TeleopMapping mapping_;
  Pose X_FT_;
  std::optional<Pose> X_FM_;
  TeleopState state_ = TeleopState::Disabled;
  std::string halt_reason_;
  bool estop_latched_ = false;
  TeleopMode mode_ = TeleopMode::Relative;
  double scale_ = 1.0;
  bool engage_pending_ = false;       // dead-man pressed, anchor not yet taken
  bool alignment_confirmed_ = false;
  std::optional<JointVector> q_cmd_;
  JointVector v_cmd_;                 // joint velocity of the last command (rad/s)
  double t_cmd_ = 0.0;                // time of the last command
  double t_engaged_ = 0.0;            // when the current engagement started streaming
  std::optional<GripperInput> accepted_;  // last accepted gripper frame (raw)
  GripperFilter filter_{0.0};
  Pose X_WC_filtered_ = Pose::Identity();  // the filter's output for accepted_
  // Drift watchdog: the averaged disagreement (position mm, rotation vector rad) and its time.
  std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> drift_;
  double drift_t_s_ = 0.0;
  double camera_speed_mm_s_ = 0.0;    // of the last command
};

}  // namespace pamc::core
