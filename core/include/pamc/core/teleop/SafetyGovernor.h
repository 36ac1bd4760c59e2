#pragma once
// The safety governor between the teleoperation mapping and the robot, applied every cycle.
//
// Each cycle runs four named stages, in the order of the safety argument:
//   1. input gate: the e-stop latch, robot faults, the dead-man heartbeat (engagement lapses
//      after deadman_timeout_ms without a refresh), stale or glitching tracker data;
//   2. drift watch: a tracked robot body against where the calibration puts it;
//   3. engagement state machine: disabled, armed, aligning, engaged, halted with a reason;
//   4. motion limiter: the target clamped to the workspace, solved by continuous IK (never in
//      another arm configuration), slowed near singular postures and obstacles, scaled as a whole
//      (direction kept) to the Cartesian, joint-speed and joint-acceleration caps, and finally
//      verified against every cap and the collision model. A step that fails verification is not
//      streamed: the governor holds (decelerating at the acceleration cap) or stops where it is.
// Nothing moves unless the operator has armed and keeps refreshing the dead-man.
//
// Pure and deterministic: no clock and no threads of its own; the loop passes time in.

#include "pamc/core/kinematics/InverseKinematics.h"
#include "pamc/core/safety/CollisionModel.h"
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
  // When the reference W was last seen (governor's clock), when W arrives on its own: the
  // gripper pose is only as fresh as the older of the two. NaN: with the gripper, at t_s.
  double reference_t_s = std::numeric_limits<double>::quiet_NaN();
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
  bool send_stop = false;             // command the robot's immediate stop now (halts, e-stop)
  // Command the robot's controlled stop now: the operator let go (or the dead-man lapsed) while
  // the arm moved, or the stream stopped short of the acceleration cap.
  bool send_slow_stop = false;
  TeleopState state = TeleopState::Disabled;
  std::string halt_reason;            // set while halted
  bool halted_this_cycle = false;
  std::string notice;                 // a non-halting reason the target was held or limited
  std::string released;               // why the governor released engagement by itself this cycle
  LimitUsage usage;
  Clearance clearance;                // of the last command (collision model)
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
  // The dead-man heartbeat: the operator still holds engage at t_s. The first cycle after
  // engage() counts as a refresh; engagement lapses deadman_timeout_ms after the last one.
  void refreshDeadman(double t_s);
  // Reduced-speed mode: the camera at most reduced_speed_mm_s (on when constructed).
  void setReducedSpeed(bool on) { reduced_speed_ = on; }
  bool reducedSpeed() const { return reduced_speed_; }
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
  // One cycle of joint-space playback (takes): after arm() and engage() (its mode and scale are
  // not used), a joint target every cycle instead of the gripper. The same stages apply without
  // the tracker's: stage 1 (e-stop latch, robot faults, dead-man), stage 3 (engagement anchored
  // on the robot's joints) and stage 4 on the target posture (joint limits and margins, the
  // workspace, singular postures, the joint-speed, joint-acceleration and camera caps scaling the
  // step, then verify(); a step that fails is held).
  GovernorOutput cycleJoints(double t_s, const JointVector& target, const RobotFeedback& robot);

  TeleopState state() const { return state_; }
  const std::string& haltReason() const { return halt_reason_; }
  const SafetyLimits& limits() const { return limits_; }
  const SerialChain& chain() const { return chain_; }
  const CollisionModel& collisionModel() const { return collision_; }
  // The mapping (its engagement offset X_TC), for tests that compare against the true hand.
  const TeleopMapping& mapping() const { return mapping_; }
  // The last joint target streamed (the seed of the next IK).
  const std::optional<JointVector>& lastCommand() const { return q_cmd_; }

 private:
  // The caps one step must meet: the limits scaled by the stage's speed fraction and mode.
  struct Caps {
    JointVector joint_speed_rad_s;
    double linear_mm_s = 0.0;
    double angular_rad_s = 0.0;
    double joint_acceleration_rad_s2 = 0.0;
  };
  // A proposed step with what verification needs of it, computed once.
  struct Step {
    JointVector q, v;
    Pose X_BF, X_BT;
    Clearance clearance;
    double condition = 0.0;  // of the Jacobian at q
  };

  // Stage 1: the reason teleoperation must halt (robot fault, stale data), or nullopt.
  std::optional<std::string> robotFault(double t_s, const RobotFeedback& robot) const;
  bool deadmanLapsed(double t_s) const;
  // Stage 1 without the tracker: the e-stop latch, robot faults and the dead-man; nullopt to go on.
  std::optional<GovernorOutput> inputGate(double t_s, const RobotFeedback& robot);
  // Stage 2.
  std::optional<std::string> driftFault(double t_s, const Pose& X_WM, const JointVector& joints);
  // Stage 3: takes the anchor when the dead-man was just pressed; nullopt to go on to stage 4.
  std::optional<GovernorOutput> engagement(double t_s, const RobotFeedback& robot, const Pose& X_WC);
  // Stage 4.
  GovernorOutput limitMotion(double t_s, const Pose& X_BF_target, double speed_fraction);
  // Stage 4 from a joint target that passed limitCrossed() (condition: of its Jacobian): scaled
  // to the caps, then verified.
  GovernorOutput limitStep(double t_s, const JointVector& q_target, double condition, std::string notice,
                           double speed_fraction);
  Caps caps(double speed_fraction) const;
  Step propose(const JointVector& q, const JointVector& v) const;
  Step propose(const JointVector& q, const JointVector& v, double condition) const;  // condition of q known
  // The first cap or limit the step breaks, or nullopt: joint limits and their margins, the
  // workspace box and floor, singular postures, joint speed and acceleration, the camera's
  // linear and angular speed, and the collision model's clearance.
  std::optional<std::string> verify(const Step& step, double dt, const Caps& caps) const;
  // Joint-limit margins, workspace and floor, singular postures (condition: of q's Jacobian).
  std::optional<std::string> limitCrossed(const JointVector& q, const Pose& X_BF, double condition) const;
  Pose clampToWorkspace(const Pose& X_BF, std::string& notice) const;
  GovernorOutput hold(double t_s, const std::string& notice);
  GovernorOutput stopHere(double t_s, const std::string& notice);
  GovernorOutput stream(double t_s, const Step& step, std::string notice);
  GovernorOutput halt(const std::string& reason, bool send_stop);
  GovernorOutput idle(std::string notice = {}) const;
  void startCommandsFrom(double t_s, const JointVector& q);
  bool streaming() const { return state_ == TeleopState::Engaged || state_ == TeleopState::Aligning; }

  SerialChain chain_;
  SafetyLimits limits_;
  TeleopMapping mapping_;
  Pose X_FT_;
  ContinuousIk ik_;
  CollisionModel collision_;
  std::optional<Pose> X_FM_;
  TeleopState state_ = TeleopState::Disabled;
  std::string halt_reason_;
  bool estop_latched_ = false;
  TeleopMode mode_ = TeleopMode::Relative;
  double scale_ = 1.0;
  bool engage_pending_ = false;       // dead-man pressed, anchor not yet taken
  bool alignment_confirmed_ = false;
  bool slow_stop_pending_ = false;    // released while streaming: the next output stops the arm
  bool reduced_speed_ = true;
  double deadman_t_s_ = std::numeric_limits<double>::quiet_NaN();  // NaN: the next cycle refreshes
  // The last command: posture, joint velocity (rad/s), time, and what the next step is judged
  // against (camera pose, condition number, clearance), computed once per command.
  std::optional<JointVector> q_cmd_;
  JointVector v_cmd_;
  double t_cmd_ = 0.0;
  Pose X_BF_cmd_ = Pose::Identity();
  Pose X_BT_cmd_ = Pose::Identity();
  double condition_cmd_ = 0.0;
  Clearance clearance_cmd_;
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
