#include "pamc/devices/capture/CaptureSequencer.h"

#include "pamc/core/Deviation.h"
#include "pamc/core/Errors.h"
#include "pamc/core/RobustStats.h"
#include "pamc/core/Units.h"
#include "pamc/core/teleop/ControllerPose.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace pamc::devices {

using core::kDegPerRad;

namespace {

double largestJointChange(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  double largest = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) largest = std::max(largest, std::abs(a[i] - b[i]));
  return largest;
}

double largestJointChange(const std::vector<double>& a, const core::JointVector& b) {
  if (static_cast<Eigen::Index>(a.size()) != b.size()) return std::numeric_limits<double>::infinity();
  double largest = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    largest = std::max(largest, std::abs(a[i] - b(static_cast<Eigen::Index>(i))));
  return largest;
}

core::JointVector toJoints(const std::vector<double>& q) {
  return Eigen::Map<const core::JointVector>(q.data(), static_cast<Eigen::Index>(q.size()));
}

std::string format(const char* pattern, double a = 0.0, double b = 0.0) {
  char text[200];
  std::snprintf(text, sizeof text, pattern, a, b);
  return text;
}

std::string inQuotes(const std::string& name) { return "\"" + name + "\""; }

core::SerialChain chainOrThrow(const std::string& model) {
  auto chain = core::robotModelByName(model);
  if (!chain) throw core::InputError("capture: unknown robot model \"" + model + "\" in the studio configuration");
  return *chain;
}

}  // namespace

const char* capturePhaseName(CaptureSequencer::Phase phase) {
  switch (phase) {
    case CaptureSequencer::Phase::Idle: return "idle";
    case CaptureSequencer::Phase::Moving: return "moving";
    case CaptureSequencer::Phase::Settling: return "settling";
    case CaptureSequencer::Phase::Capturing: return "capturing";
    case CaptureSequencer::Phase::Done: return "done";
    case CaptureSequencer::Phase::Failed: return "failed";
  }
  return "?";
}

CaptureSequencer::CaptureSequencer(core::StudioConfig config, CaptureOptions options)
    : config_(std::move(config)), options_(std::move(options)), chain_(chainOrThrow(config_.robot_model)) {
  if (options_.body.empty()) throw core::InputError("capture: no marker body named");
  if (options_.frames < 1) throw core::InputError("capture: frames must be at least 1");
  if (options_.settle_s && !(*options_.settle_s >= 0.0)) throw core::InputError("capture: settle time must be >= 0");
}

void CaptureSequencer::startHere(double now_s, const RobotState& state) {
  robot_.reset();
  collision_.reset();
  poses_.clear();
  next_pose_ = 0;
  samples_.clear();
  failure_.clear();
  frames_.clear();
  last_state_t_ = state.t_s;
  last_state_change_s_ = now_s;
  if (options_.settle_s) return startSettling(now_s, &state);
  phase_ = Phase::Capturing;  // so that fail() below reports from a running sequence
  if (state.error_code != 0) {
    char text[80];
    std::snprintf(text, sizeof text, "The robot reports error 0x%x: clear it first.", static_cast<unsigned>(state.error_code));
    return fail(text);
  }
  if (state.moving) return fail("The robot is moving: a capture in place needs it standing still.");
  still_joints_ = state.joints_rad;
  startCapturing(now_s, state);
}

void CaptureSequencer::startDrive(std::shared_ptr<Robot> robot, std::vector<core::JointVector> poses, int first,
                                  std::shared_ptr<const core::CollisionModel> collision, double now_s,
                                  const RobotState& state) {
  if (!robot) throw std::invalid_argument("CaptureSequencer::startDrive: no robot");
  for (const core::JointVector& q : poses)
    if (q.size() != chain_.dof() || !q.allFinite())
      throw core::InputError("capture: a planned pose does not fit the robot model " + chain_.name());
  robot_ = std::move(robot);
  collision_ = std::move(collision);
  poses_ = std::move(poses);
  next_pose_ = std::clamp(first, 0, static_cast<int>(poses_.size()));
  samples_.clear();
  failure_.clear();
  frames_.clear();
  last_state_t_ = state.t_s;
  last_state_change_s_ = now_s;
  phase_ = Phase::Moving;
  startMove(now_s, state);
}

void CaptureSequencer::addFrame(const TrackerFrame& frame) {
  if (running()) frames_.push_back(frame);
}

void CaptureSequencer::cancel(const std::string& why, StopKind stop) {
  if (!running()) return;
  if (robot_) robot_->stopMotion(stop);
  phase_ = Phase::Failed;
  failure_ = why;
  frames_.clear();
  captured_.clear();
}

void CaptureSequencer::fail(const std::string& why) {
  // A drive that cannot go on leaves the robot standing, not finishing a move nobody watches.
  if (robot_ && running()) robot_->stopMotion(StopKind::Immediate);
  phase_ = Phase::Failed;
  failure_ = why;
  frames_.clear();
  captured_.clear();
}

std::optional<core::Pose> CaptureSequencer::checkedFlangePose(const RobotState& state, std::string* why) const {
  if (static_cast<int>(state.joints_rad.size()) != chain_.dof()) {
    if (why)
      *why = "The robot reports " + std::to_string(state.joints_rad.size()) + " joints but the configured model " +
             chain_.name() + " has " + std::to_string(chain_.dof()) + ": check robot_model in the studio configuration.";
    return std::nullopt;
  }
  if (const auto disagreement = core::controllerPoseDisagreement(chain_, toJoints(state.joints_rad), state.X_BF,
                                                                 config_.X_F_tool, config_.robot_pose_tolerance)) {
    if (why) *why = "The robot's pose cannot be trusted for a calibration sample: " + *disagreement;
    return std::nullopt;
  }
  return *state.X_BF * config_.X_F_tool.inverse();
}

bool CaptureSequencer::jointsMoved(const RobotState& state) const {
  return largestJointChange(state.joints_rad, still_joints_) > options_.still_joint_rad;
}

std::optional<std::pair<core::Pose, double>> CaptureSequencer::usableObservation(const TrackerFrame& frame, bool count) {
  const auto body = frame.bodies.find(options_.body);
  const auto reference = frame.bodies.find(config_.reference_body);
  if (body == frame.bodies.end() || reference == frame.bodies.end() || !body->second || !reference->second)
    return std::nullopt;
  // Each observation judged by its own time: one carried over from an earlier message of a
  // tracker that sends every body apart may stand for now only while it is young.
  const double t_body = body->second->t_s.value_or(frame.t_s);
  const double t_reference = reference->second->t_s.value_or(frame.t_s);
  if (frame.t_s - t_body > options_.max_body_age_s || frame.t_s - t_reference > options_.max_body_age_s)
    return std::nullopt;
  if (count) {
    if (last_body_t_ && t_body <= *last_body_t_) return std::nullopt;  // already used: not a new frame
    last_body_t_ = t_body;
  }
  return std::pair{reference->second->X_KBody.inverse() * body->second->X_KBody, t_body};
}

void CaptureSequencer::step(double now_s, const std::optional<RobotState>& state) {
  if (!running()) {
    frames_.clear();
    return;
  }
  if (!state) return fail("The robot stopped reporting its state.");
  if (state->t_s != last_state_t_) {
    last_state_t_ = state->t_s;
    last_state_change_s_ = now_s;
  } else if (now_s - last_state_change_s_ > options_.state_timeout_s) {
    return fail(format("No new robot state for %.1f s: check the robot's link.", options_.state_timeout_s));
  }
  if (state->error_code != 0) {
    char text[80];
    std::snprintf(text, sizeof text, "The robot reports error 0x%x.", static_cast<unsigned>(state->error_code));
    return fail(text);
  }
  if (static_cast<int>(state->joints_rad.size()) != chain_.dof())
    return fail("The robot reports " + std::to_string(state->joints_rad.size()) + " joints but the configured model " +
                chain_.name() + " has " + std::to_string(chain_.dof()) + ".");
  switch (phase_) {
    case Phase::Moving: return stepMoving(now_s, *state);
    case Phase::Settling: return stepSettling(now_s, *state);
    case Phase::Capturing: return stepCapturing(now_s, *state);
    case Phase::Idle:
    case Phase::Done:
    case Phase::Failed: return;
  }
}

void CaptureSequencer::startMove(double now_s, const RobotState& state) {
  if (next_pose_ >= static_cast<int>(poses_.size())) {
    phase_ = Phase::Done;
    return;
  }
  const std::string pose = std::to_string(next_pose_ + 1);
  if (state.error_code != 0) return fail("The robot reports an error; pose " + pose + " was not commanded.");
  if (static_cast<int>(state.joints_rad.size()) != chain_.dof())
    return fail("The robot's joints do not fit the model " + chain_.name() + "; pose " + pose + " was not commanded.");
  // The move from where the robot really stands (it may have settled a little off the plan).
  if (collision_) {
    try {
      if (const auto problem = drivePathProblem(*collision_, toJoints(state.joints_rad), poses_, next_pose_, 1))
        return fail("The drive stopped before pose " + pose + ": " + *problem + ".");
    } catch (const std::exception& e) {
      return fail("The drive stopped before pose " + pose + ": " + e.what());
    }
  }
  const core::JointVector& target = poses_[static_cast<std::size_t>(next_pose_)];
  // Never faster than the studio configuration allows.
  const double speed = std::min(options_.speed_fraction, config_.safety.joint_speed_fraction);
  if (!robot_->moveJoints(std::vector<double>(target.data(), target.data() + target.size()), speed)) {
    const std::string why = robot_->status().last_error;
    return fail("The robot refused pose " + pose + ": " + (why.empty() ? std::string("no reason given") : why));
  }
  phase_ = Phase::Moving;
  saw_moving_ = false;
  stopped_short_since_s_ = -1.0;
  phase_start_s_ = now_s;
  frames_.clear();
}

void CaptureSequencer::stepMoving(double now_s, const RobotState& state) {
  frames_.clear();  // nothing is captured on the way
  const core::JointVector& target = poses_[static_cast<std::size_t>(next_pose_)];
  const double off = largestJointChange(state.joints_rad, target);
  const std::string pose = std::to_string(next_pose_ + 1);
  if (state.moving) {
    saw_moving_ = true;
    stopped_short_since_s_ = -1.0;
  } else if (off < options_.at_target_rad) {
    return startSettling(now_s, &state);
  } else if (!saw_moving_) {
    if (now_s - phase_start_s_ > options_.start_timeout_s) {
      const std::string why = robot_->status().last_error;
      return fail("The robot did not start moving to pose " + pose + (why.empty() ? std::string() : ": " + why) + ".");
    }
  } else {
    if (stopped_short_since_s_ < 0.0) stopped_short_since_s_ = now_s;
    if (now_s - stopped_short_since_s_ > options_.stopped_short_s)
      return fail("The robot stopped short of pose " + pose + format(" (%.2f deg from it): stopped by another control?", off * kDegPerRad));
  }
  if (now_s - phase_start_s_ > options_.move_timeout_s)
    fail("Pose " + pose + format(" was not reached within %.0f s; the robot was stopped.", options_.move_timeout_s));
}

void CaptureSequencer::startSettling(double now_s, const RobotState* state) {
  phase_ = Phase::Settling;
  phase_start_s_ = now_s;
  still_joints_ = state ? state->joints_rad : std::vector<double>{};
  joints_still_since_s_ = now_s;
  body_reference_.reset();
  body_still_since_s_ = now_s;
  settle_problem_.clear();
  last_usable_s_ = now_s;
  frames_.clear();  // frames from before the robot stood here say nothing about this posture
}

void CaptureSequencer::stepSettling(double now_s, const RobotState& state) {
  if (state.moving || jointsMoved(state)) {
    still_joints_ = state.joints_rad;
    joints_still_since_s_ = now_s;
    settle_problem_ = "the robot's joints are still moving";
  }
  for (const TrackerFrame& frame : frames_) {
    const auto body = frame.bodies.find(options_.body);
    if (!usableObservation(frame, false)) {
      body_reference_.reset();
      settle_problem_ = "the body " + inQuotes(options_.body) + " or the reference W " + inQuotes(config_.reference_body) +
                        " is not visible";
      continue;
    }
    last_usable_s_ = now_s;
    // Stillness in the tracker's own frame: W's rotation noise, amplified by the lever to the
    // body, would hide a small motion in X_WM.
    const core::Pose& X_KM = body->second->X_KBody;
    if (!body_reference_) {
      body_reference_ = X_KM;
      body_still_since_s_ = now_s;
      continue;
    }
    const core::Deviation d = core::deviationBetween(*body_reference_, X_KM);
    if (d.position_mm > options_.still_body_mm || d.rotation_rad > options_.still_body_rad) {
      body_reference_ = X_KM;
      body_still_since_s_ = now_s;
      settle_problem_ = "the body " + inQuotes(options_.body) + " is still moving";
    }
  }
  frames_.clear();
  const double settle = options_.settle_s.value_or(0.0);
  if (body_reference_ && now_s - joints_still_since_s_ >= settle && now_s - body_still_since_s_ >= settle)
    return startCapturing(now_s, state);
  if (now_s - last_usable_s_ > options_.body_timeout_s)
    return fail("Not seen for " + format("%.1f s", options_.body_timeout_s) + ": the body " + inQuotes(options_.body) +
                " or the reference W " + inQuotes(config_.reference_body) + " (or their observations are older than " +
                format("%.0f ms", options_.max_body_age_s * 1000.0) + ").");
  if (now_s - phase_start_s_ > settle + options_.settle_timeout_s)
    fail("Not settled within " + format("%.1f s", settle + options_.settle_timeout_s) + ": " +
         (settle_problem_.empty() ? std::string("no tracker frames arrive") : settle_problem_) + ".");
}

void CaptureSequencer::startCapturing(double now_s, const RobotState& state) {
  phase_ = Phase::Capturing;
  phase_start_s_ = now_s;
  captured_.clear();
  capture_start_state_t_ = state.t_s;
  fresh_X_BF_.reset();
  last_usable_s_ = now_s;
  last_body_t_.reset();
}

void CaptureSequencer::stepCapturing(double now_s, const RobotState& state) {
  if (state.moving || jointsMoved(state)) {
    if (options_.settle_s) {
      // The robot moved under the capture: nothing of it is kept, settling starts again.
      startSettling(now_s, &state);
      settle_problem_ = "the robot moved during the capture";
      return;
    }
    return fail("The robot moved during the capture; nothing was kept. Wait until it is still and retry.");
  }
  // The pose paired with these frames, checked against the model at every captured frame.
  std::string why;
  const std::optional<core::Pose> X_BF = checkedFlangePose(state, &why);
  if (!X_BF) return fail(why);
  if (state.t_s != capture_start_state_t_) {
    fresh_X_BF_ = X_BF;  // measured during the capture, never one from before the robot settled
    fresh_state_t_ = state.t_s;
  }
  const std::size_t wanted = static_cast<std::size_t>(options_.frames);
  for (const TrackerFrame& frame : frames_) {
    if (captured_.size() >= wanted) break;
    const auto observation = usableObservation(frame, true);
    if (!observation) continue;  // a frame that misses either body is skipped, never half used
    captured_.push_back({*X_BF, observation->first, observation->second});
    last_usable_s_ = now_s;
  }
  frames_.clear();
  if (captured_.size() >= wanted && (!options_.average_per_pose || fresh_X_BF_)) return finishPosture(now_s, state);
  if (now_s - last_usable_s_ > options_.body_timeout_s)
    fail("No usable frame for " + format("%.1f s", options_.body_timeout_s) + ": the body " + inQuotes(options_.body) +
         " or the reference W " + inQuotes(config_.reference_body) + " is out of sight (or its observations are older than " +
         format("%.0f ms", options_.max_body_age_s * 1000.0) + ").");
}

void CaptureSequencer::finishPosture(double now_s, const RobotState& state) {
  last_captured_ = static_cast<int>(captured_.size());
  if (options_.average_per_pose) {
    std::vector<core::Pose> poses;
    for (const core::Sample& s : captured_) poses.push_back(s.X_WM);
    std::vector<core::Pose> kept;
    if (poses.size() >= 3) {
      const std::vector<bool> inliers = core::robustInliers(poses, options_.outlier_mads);
      for (std::size_t i = 0; i < poses.size(); ++i)
        if (inliers[i]) kept.push_back(poses[i]);
    }
    if (kept.empty()) kept = poses;
    last_kept_ = static_cast<int>(kept.size());
    samples_.push_back({*fresh_X_BF_, core::poseMean(kept), fresh_state_t_});
  } else {
    last_kept_ = last_captured_;
    samples_.insert(samples_.end(), captured_.begin(), captured_.end());
  }
  captured_.clear();
  if (!robot_) {
    phase_ = Phase::Done;
    return;
  }
  ++next_pose_;
  if (next_pose_ < static_cast<int>(poses_.size())) return startMove(now_s, state);
  phase_ = Phase::Done;
}

std::string CaptureSequencer::activity() const {
  const std::string at = robot_ ? " at pose " + std::to_string(next_pose_ + 1) + " of " + std::to_string(poses_.size()) : "";
  switch (phase_) {
    case Phase::Idle: return "idle";
    case Phase::Moving: return "moving to pose " + std::to_string(next_pose_ + 1) + " of " + std::to_string(poses_.size());
    case Phase::Settling: return "waiting until the robot and the body are still" + at;
    case Phase::Capturing:
      return "capturing " + std::to_string(options_.frames) + " frames" + at + " (" + std::to_string(captured_.size()) + " so far)";
    case Phase::Done: return "done: " + std::to_string(samples_.size()) + " sample(s)";
    case Phase::Failed: return "failed: " + failure_;
  }
  return {};
}

std::optional<std::string> drivePathProblem(const core::CollisionModel& collision, const core::JointVector& from,
                                            const std::vector<core::JointVector>& poses, int first, int moves) {
  core::JointVector q = from;
  const int end = moves < 0 ? static_cast<int>(poses.size()) : std::min(first + moves, static_cast<int>(poses.size()));
  for (int i = first; i < end; ++i) {
    const core::JointVector& next = poses[static_cast<std::size_t>(i)];
    if (const auto block = collision.checkJointPath(q, next)) {
      const std::string move = i == first ? "the move from the current posture to pose " + std::to_string(i + 1)
                                          : "the move from pose " + std::to_string(i) + " to pose " + std::to_string(i + 1);
      return move + ": " + block->reason;
    }
    q = next;
  }
  return std::nullopt;
}

core::handeye::PlannerRequest capturePlanRequest(const core::SerialChain& chain, const core::StudioConfig& config,
                                                 const TrackerFrame& frame, const RobotState& state,
                                                 const std::string& body, int poses,
                                                 const std::optional<core::Pose>& X_WB_known, std::uint64_t seed) {
  if (static_cast<int>(state.joints_rad.size()) != chain.dof())
    throw core::InputError("The robot reports " + std::to_string(state.joints_rad.size()) + " joints but the configured model \"" +
                           config.robot_model + "\" has " + std::to_string(chain.dof()) +
                           ": check robot_model in the studio configuration.");
  const auto reference = frame.bodies.find(config.reference_body);
  if (reference == frame.bodies.end() || !reference->second)
    throw core::InputError("The reference W " + inQuotes(config.reference_body) +
                           " is not visible: the planner needs to know where the tracker is.");
  core::handeye::PlannerRequest request;
  request.poses = poses;
  request.tracker.X_WK = reference->second->X_KBody.inverse();
  request.X_FM_guess = body == config.crbm_body ? config.X_FTc : core::Pose::Identity();
  if (X_WB_known) {
    request.X_WB_guess = *X_WB_known;
  } else if (const auto X_WM = bodyInReference(frame, body, config.reference_body)) {
    // Where the base must be for the body to be seen where it is (the mount guessed, the flange
    // from the model's kinematics of the reported joints).
    const core::Pose X_BF = chain.forward(toJoints(state.joints_rad));
    request.X_WB_guess = *X_WM * request.X_FM_guess.inverse() * X_BF.inverse();
  } else {
    throw core::InputError("The marker body " + inQuotes(body) +
                           " is not visible and no calibration is active: the planner needs a rough base pose. Bring "
                           "the body into view.");
  }
  Eigen::Vector3d lo = config.safety.workspace_min_mm, hi = config.safety.workspace_max_mm;
  lo.z() = std::max(lo.z(), config.safety.floor_z_mm + config.safety.floor_clearance_mm);
  request.workspace_in_base = Eigen::AlignedBox3d(lo, hi);
  request.joint_margin_rad = config.safety.joint_limit_margin_deg / kDegPerRad;
  request.seed = seed;
  request.start_joints = toJoints(state.joints_rad);
  return request;
}

core::handeye::PosePlan planCapturePoses(const core::SerialChain& chain, const core::StudioConfig& config,
                                         const core::handeye::PlannerRequest& request, const core::JointVector& q_now) {
  // Every posture, and every straight move between them from where the robot stands, clear of
  // the collision model (its boxes in W placed with the same base guess).
  const core::CollisionModel model(chain, config.safety, request.X_WB_guess, config.X_FT);
  core::handeye::PlannerRequest clear = request;
  clear.collision = &model;
  clear.start_joints = q_now;
  return core::handeye::planPoses(chain, clear);
}

}  // namespace pamc::devices
