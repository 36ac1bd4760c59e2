#pragma once
// The calibration capture, one sequence for the studio's panels and `pamc-cli capture`: at the
// robot's current posture (PAMC in place, "Capture here"), or driving the robot through planned
// postures (the multi-pose wizard, `--poses N`), it waits until the joints AND the marker body are
// still, captures N tracker frames of the body in W and pairs them with the robot's flange pose.
//
// Phases: Moving (a planned move under way) -> Settling (joints and body still for settle_s) ->
// Capturing (N frames) -> the next pose's Moving, or Done; Failed with the reason at any point.
// Without settling (settle_s nullopt, PAMC's one click) the capture starts at once and a robot
// that moves is a failure, not a reason to wait.
//
// One source of the robot pose (frames-and-formats.md, robot_tool_in_flange): a sample's flange
// pose is the controller's reported pose (times robot_tool_in_flange^-1), and at every captured
// frame that report is compared with the model's forward kinematics of the reported joints times
// robot_tool_in_flange; beyond robot_pose_tolerance the capture fails naming both poses. A state
// without a reported pose is a failure, never an identity and never replaced by the model.
//
// Tracker frames: each body's own observation time (BodyObservation::t_s, else the frame's) is
// judged against the frame's time: an observation older than max_body_age_s is not used, so a
// tracker that sends every body in its own message (IgtlTracker carries the others' newest
// observations into each frame) works, and an observation carried over is used once, never
// counted again as a new frame. A body not usable for body_timeout_s fails the capture.
//
// Driving: moves go to the Robot given to startDrive(), never faster than the configuration's
// safety.joint_speed_fraction, each re-checked just before it is commanded from the joints the
// robot really reports (with the collision model, when given). Nothing is commanded from a state
// that is missing, reports a controller error or joints that do not fit the model. A failure or
// cancel() while driving stops the robot (immediate, or the kind cancel() is given).
//
// Usage: the studio calls step() from a QTimer, the CLI from a loop:
//   CaptureSequencer seq(config, options);
//   seq.startHere(now, state);                  // or seq.startDrive(robot, poses, 0, model, now, state)
//   while (!seq.finished()) { seq.addFrame(f) for every new frame; seq.step(now, robot->latestState()); }
//   seq.samples();  seq.failure();
// Threading: not thread-safe; one thread at a time. It never blocks and never waits on a device.

#include "pamc/core/Units.h"
#include "pamc/core/Samples.h"
#include "pamc/core/handeye/PosePlanner.h"
#include "pamc/core/StudioConfig.h"
#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/core/safety/CollisionModel.h"
#include "pamc/devices/Robot.h"
#include "pamc/devices/Tracker.h"

#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace pamc::devices {

struct CaptureOptions {
  std::string body;                   // the marker body on the flange (e.g. the CRBM)
  int frames = 30;                    // tracker frames per posture
  // true: one sample per posture, the robust SE(3) mean of its frames (multi-pose); false: every
  // frame its own sample, each paired with the flange pose (PAMC).
  bool average_per_pose = false;
  // Joints and body still this long before a capture; nullopt: capture at once, and motion is a
  // failure (the robot "stays where it is").
  std::optional<double> settle_s = 0.5;
  double speed_fraction = 0.2;        // planned moves, of the maximum joint speed
  double body_timeout_s = 3.0;        // no usable frame of the body and W for this long: failed
  double max_body_age_s = 0.1;        // an observation this much older than its frame is not used
  double settle_timeout_s = 10.0;     // beyond settle_s
  double move_timeout_s = 120.0;      // a planned move that does not arrive
  double start_timeout_s = 3.0;       // a commanded move that never starts
  double stopped_short_s = 0.6;       // not moving, not at the target, for this long
  double state_timeout_s = 2.0;       // no new robot state for this long: failed
  double still_joint_rad = 0.05 * core::kRadPerDeg;  // joint motion that counts as moving
  double at_target_rad = 0.3 * core::kRadPerDeg;     // a planned pose counts as reached
  double still_body_mm = 1.0;         // body motion in the tracker frame K, frame to frame
  double still_body_rad = 0.3 * core::kRadPerDeg;
  double outlier_mads = 4.0;          // frames of one averaged sample against their medoid
};

class CaptureSequencer {
 public:
  enum class Phase { Idle, Moving, Settling, Capturing, Done, Failed };

  // Throws core::InputError for an unknown robot model, an empty body name or frames < 1.
  CaptureSequencer(core::StudioConfig config, CaptureOptions options);

  // Captures at the robot's current posture (state: the newest robot state): nothing is commanded.
  void startHere(double now_s, const RobotState& state);
  // Drives through poses[first..] (joint vectors of the configured model) with robot; collision
  // (may be null) re-checks every move from the reported joints just before it is commanded.
  void startDrive(std::shared_ptr<Robot> robot, std::vector<core::JointVector> poses, int first,
                  std::shared_ptr<const core::CollisionModel> collision, double now_s, const RobotState& state);

  // A tracker frame, in arrival order (used by the next step()).
  void addFrame(const TrackerFrame& frame);
  // Advances the sequence at local time now_s (seconds, monotonic) with the newest robot state.
  void step(double now_s, const std::optional<RobotState>& state);
  // Ends the sequence with the reason; a drive stops the robot first. Nothing of the posture in
  // progress is kept; the samples of postures already captured stay.
  void cancel(const std::string& why, StopKind stop = StopKind::Immediate);

  Phase phase() const { return phase_; }
  bool finished() const { return phase_ == Phase::Done || phase_ == Phase::Failed || phase_ == Phase::Idle; }
  bool running() const { return !finished(); }
  bool driving() const { return robot_ != nullptr && running(); }
  const std::string& failure() const { return failure_; }
  // What it is doing now, in words (for a status line).
  std::string activity() const;

  const std::vector<core::Sample>& samples() const { return samples_; }
  int nextPose() const { return next_pose_; }  // the planned pose being driven to or captured
  int poseCount() const { return static_cast<int>(poses_.size()); }
  // Of the last posture captured: frames captured and kept (the robust mean's inliers).
  int lastCapturedFrames() const { return last_captured_; }
  // Frames captured so far at the posture in progress.
  int framesInProgress() const { return static_cast<int>(captured_.size()); }
  int lastKeptFrames() const { return last_kept_; }
  const core::SerialChain& chain() const { return chain_; }

  // The flange pose of a reported state: the controller's pose times robot_tool_in_flange^-1,
  // after checking it against the model (nullopt and *why when it disagrees or is missing).
  std::optional<core::Pose> checkedFlangePose(const RobotState& state, std::string* why) const;

 private:
  void fail(const std::string& why);
  void startMove(double now_s, const RobotState& state);
  void startSettling(double now_s, const RobotState* state);
  void startCapturing(double now_s, const RobotState& state);
  void stepMoving(double now_s, const RobotState& state);
  void stepSettling(double now_s, const RobotState& state);
  void stepCapturing(double now_s, const RobotState& state);
  void finishPosture(double now_s, const RobotState& state);
  // The body in W from a frame when both observations are fresh and the body's is new.
  std::optional<std::pair<core::Pose, double>> usableObservation(const TrackerFrame& frame, bool count);
  bool jointsMoved(const RobotState& state) const;

  core::StudioConfig config_;
  CaptureOptions options_;
  core::SerialChain chain_;
  Phase phase_ = Phase::Idle;
  std::string failure_;
  std::shared_ptr<Robot> robot_;
  std::shared_ptr<const core::CollisionModel> collision_;
  std::vector<core::JointVector> poses_;
  int next_pose_ = 0;
  std::deque<TrackerFrame> frames_;
  std::vector<core::Sample> samples_;

  double phase_start_s_ = 0.0;
  bool saw_moving_ = false;
  double stopped_short_since_s_ = -1.0;
  std::vector<double> still_joints_;
  double joints_still_since_s_ = 0.0;
  std::optional<core::Pose> body_reference_;  // X_KM the stillness is measured against
  double body_still_since_s_ = 0.0;
  std::string settle_problem_;
  std::vector<core::Sample> captured_;        // frames of the posture being captured
  double capture_start_state_t_ = 0.0;
  std::optional<core::Pose> fresh_X_BF_;      // averaged mode: a flange pose measured during the capture
  double fresh_state_t_ = 0.0;
  double last_usable_s_ = 0.0;
  std::optional<double> last_body_t_;         // the body's newest observation time already used
  double last_state_t_ = -1e300;
  double last_state_change_s_ = 0.0;
  int last_captured_ = 0;
  int last_kept_ = 0;
};

const char* capturePhaseName(CaptureSequencer::Phase phase);

// Why the drive from `from` through poses[first, first + moves) (moves < 0: to the end) is
// unsafe: the first straight joint move that loses clearance, in words; nullopt when all are clear.
std::optional<std::string> drivePathProblem(const core::CollisionModel& collision, const core::JointVector& from,
                                            const std::vector<core::JointVector>& poses, int first, int moves = -1);

// The planner's request for a capture drive from what the devices show now: the tracker's place
// from the reference W in `frame`, the base guess from X_WB_known (an active calibration) or else
// from where the body is seen (its mount guessed: the CRBM's design, else identity; the flange
// from the model's kinematics of the reported joints), the workspace and joint margin of the
// configuration's safety limits. Throws core::InputError saying what is missing.
core::handeye::PlannerRequest capturePlanRequest(const core::SerialChain& chain, const core::StudioConfig& config,
                                                 const TrackerFrame& frame, const RobotState& state,
                                                 const std::string& body, int poses,
                                                 const std::optional<core::Pose>& X_WB_known, std::uint64_t seed);
// Plans the postures clear of the configuration's collision model (placed with the request's base
// guess), every straight move from q_now on checked; seconds of work (run it on a worker).
// Throws as core::handeye::planPoses.
core::handeye::PosePlan planCapturePoses(const core::SerialChain& chain, const core::StudioConfig& config,
                                         const core::handeye::PlannerRequest& request, const core::JointVector& q_now);

}  // namespace pamc::devices
