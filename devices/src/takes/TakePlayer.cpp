#include "pamc/devices/takes/TakePlayer.h"

#include "pamc/core/Errors.h"
#include "pamc/core/Units.h"
#include "pamc/core/safety/CollisionModel.h"
#include "pamc/core/teleop/ControllerPose.h"
#include "pamc/devices/RealtimeThread.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>

namespace pamc::devices {
namespace {

core::SerialChain chainFor(const core::StudioConfig& config) {
  auto chain = core::robotModelByName(config.robot_model);
  if (!chain) throw core::InputError("unknown robot model " + config.robot_model);
  return *chain;
}

const core::Take& checked(const core::Take& take, const core::StudioConfig& config) {
  core::validateTake(take, "take \"" + take.name + "\"");
  if (take.robot_model != config.robot_model)
    throw core::InputError("take \"" + take.name + "\": robot_model: recorded for " + take.robot_model +
                           ", the studio's robot is " + config.robot_model);
  return take;
}

core::Pose baseInWorld(const std::optional<core::Pose>& X_WB, const core::StudioConfig& config) {
  if (X_WB) return *X_WB;
  for (const core::KeepOutBox& box : config.safety.keep_out)
    if (box.frame == core::KeepOutBox::Frame::World)
      throw core::InputError("safety.keep_out: \"" + box.name +
                             "\" is in the world frame: playing a take needs the calibration (X_WB) to place it");
  return core::Pose::Identity();
}

std::string fixed(double value, int decimals) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

core::JointVector jointsOf(const RobotState& state) {
  return Eigen::Map<const core::JointVector>(state.joints_rad.data(), static_cast<Eigen::Index>(state.joints_rad.size()));
}

bool active(TakePhase phase) {
  return phase == TakePhase::ToStart || phase == TakePhase::Settling || phase == TakePhase::Playing;
}

// The move to the start from `from` (none when already there): a smooth path timed for half the
// joint caps and the camera within the reduced speed.
std::optional<core::TakePath> toStartPath(const core::SerialChain& chain, const core::StudioConfig& config,
                                          const core::JointVector& from, const core::JointVector& start) {
  if ((from - start).cwiseAbs().maxCoeff() < TakePlayer::kStillToleranceDeg * core::kRadPerDeg) return std::nullopt;
  core::TakeCaps caps = core::takeCaps(chain, config.safety, true);
  caps.joint_speed_rad_s *= TakePlayer::kToStartJointFraction;
  caps.joint_acceleration_rad_s2 *= TakePlayer::kToStartJointFraction;
  return core::TakePath(core::smoothTake({{0.0, from}, {1.0, start}}, chain, caps, config.X_FT, 1.0));
}

// Why the governor would hold the move `path` (named `what`) before its end, or empty: checked
// before any motion every step_s of its time, as the governor judges each target (its stage 4
// without the caps, which the path's timing keeps): a posture outside the joint limits or coming
// within joint_limit_margin_deg of one, a condition number reaching singularity_stop_condition
// while rising, a loss of the collision model's clearance (keep-out boxes, floor, the arm itself;
// CollisionModel::checkJointPath between the samples).
std::string moveBlock(const core::TakePath& path, const std::string& what, const core::SerialChain& chain,
                      const core::SafetyLimits& limits, const core::CollisionModel& collision, double step_s) {
  const auto at = [&](double t, const core::JointVector& q) {
    return ", " + fixed(t, 2) + " s into " + what + " (" + fixed(path.duration(), 2) + " s long), at " + core::postureText(q);
  };
  const double margin = limits.joint_limit_margin_deg * core::kRadPerDeg;
  core::JointVector q_prev = path.at(0.0);
  double condition_prev = chain.conditionNumber(q_prev), t_prev = 0.0;
  for (long i = 1;; ++i) {
    const double t = std::min(static_cast<double>(i) * step_s, path.duration());
    const core::JointVector q = path.at(t);
    if (const auto outside = chain.limitViolation(q)) return what + " leaves the joint limits: " + *outside + at(t, q);
    for (int j = 0; j < chain.dof(); ++j) {
      const core::DhJoint& joint = chain.joints()[static_cast<std::size_t>(j)];
      const bool low = q[j] < joint.min_rad + margin && q[j] < q_prev[j];
      const bool high = q[j] > joint.max_rad - margin && q[j] > q_prev[j];
      if (low || high)
        return what + " brings J" + std::to_string(j + 1) + " within " + fixed(limits.joint_limit_margin_deg, 1) +
               " deg of its limit (" + fixed((low ? joint.min_rad : joint.max_rad) * core::kDegPerRad, 1) + " deg)" + at(t, q);
    }
    const double condition = chain.conditionNumber(q);
    if (!(condition < limits.singularity_stop_condition) && !(condition <= condition_prev))
      return what + " passes near a singular posture: condition number " +
             (std::isfinite(condition) ? fixed(condition, 0) : std::string("infinite")) + ", where the governor stops at " +
             fixed(limits.singularity_stop_condition, 0) + at(t, q);
    if (const auto block = collision.checkJointPath(q_prev, q))
      return what + " is blocked: the " + block->clearance.between + " would come closer than the minimum clearance of " +
             fixed(limits.min_clearance_mm, 0) + " mm" +
             at(t_prev + block->fraction * (t - t_prev), block->joints);
    if (t >= path.duration()) return {};
    q_prev = q;
    condition_prev = condition;
    t_prev = t;
  }
}

// Why play() must refuse before any motion, for the moves the player makes on its own: to the
// start from `from`, and back to it between loops when the take ends elsewhere (each checked
// every half stream period). Not the take itself: a take that grazes the singular stop is held
// for a few cycles there and catches up within the caps (TakeCli's SIGINT take does), so this
// rule would refuse takes that play.
std::string movesRefusal(const core::SerialChain& chain, const core::StudioConfig& config, const core::Take& take,
                         const core::Pose& X_WB, const core::JointVector& from, int loops, double period_s) {
  // On the caller's thread: its own collision model (the governor's belongs to the player thread).
  const core::CollisionModel collision(chain, config.safety, X_WB, config.X_FT);
  const core::JointVector& start = take.points.front().joints_rad;
  if (const auto to_start = toStartPath(chain, config, from, start))
    if (std::string why = moveBlock(*to_start, "the move to the start", chain, config.safety, collision, 0.5 * period_s);
        !why.empty())
      return why;
  if (loops > 1)
    if (const auto back = toStartPath(chain, config, take.points.back().joints_rad, start))
      return moveBlock(*back, "the move back to the start between loops", chain, config.safety, collision, 0.5 * period_s);
  return {};
}

}  // namespace

std::string_view takePhaseName(TakePhase phase) {
  switch (phase) {
    case TakePhase::Idle: return "idle";
    case TakePhase::ToStart: return "to start";
    case TakePhase::Settling: return "settling";
    case TakePhase::Playing: return "playing";
    case TakePhase::Done: return "done";
    case TakePhase::Halted: return "halted";
    case TakePhase::Stopped: return "stopped";
  }
  return "unknown";
}

TakePlayer::TakePlayer(std::shared_ptr<Robot> robot, const core::StudioConfig& config, core::Take take,
                       const std::optional<core::Pose>& X_WB, double robot_stream_rate_hz,
                       std::shared_ptr<const Clock> clock)
    : robot_(std::move(robot)),
      config_(config),
      take_(checked(take, config)),
      chain_(chainFor(config)),
      path_(take_),
      figures_(core::takeFigures(take_, chain_, core::takeCaps(chain_, config.safety), config.X_FT,
                                 1.0 / robot_stream_rate_hz)),
      clock_(std::move(clock)),
      period_s_(1.0 / robot_stream_rate_hz),
      governor_(chain_, config.safety, baseInWorld(X_WB, config), config.X_FT) {}

TakePlayer::~TakePlayer() { stop(); }

std::string TakePlayer::refusal(double speed) const {
  if (!(speed >= core::kMinTakeSpeed && speed <= core::kMaxTakeSpeed))
    return "speed factor " + fixed(speed, 2) + " outside [" + fixed(core::kMinTakeSpeed, 1) + ", " +
           fixed(core::kMaxTakeSpeed, 1) + "]";
  const std::string broken =
      core::takeLimitBreak(path_, chain_, core::takeCaps(chain_, config_.safety), config_.X_FT, speed, period_s_);
  if (broken.empty()) return {};
  const std::string fastest = figures_.fastest_speed > 0.0
                                  ? "the fastest speed factor that fits is " + fixed(figures_.fastest_speed, 2) + "x"
                                  : "no speed factor from " + fixed(core::kMinTakeSpeed, 1) + "x fits";
  return "at " + fixed(speed, 2) + "x the take would exceed the " + broken + "; " + fastest;
}

void TakePlayer::start() {
  {
    std::lock_guard lock(mutex_);
    if (running_) return;
    running_ = true;
  }
  robot_->start([](const RobotState&) {});
  thread_ = std::thread([this] {
    const bool realtime = raiseThisThreadToRealtime();  // a steady stream (movej_canfd wants 20 ms)
    {
      std::lock_guard lock(mutex_);
      status_.realtime_thread = realtime;
    }
    run();
  });
}

void TakePlayer::stop() {
  {
    std::lock_guard lock(mutex_);
    if (!running_) return;
  }
  stopPlay("stopped: the player was closed");
  {
    std::lock_guard lock(mutex_);
    running_ = false;
  }
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
  robot_->stop();
}

void TakePlayer::post(Action action) {
  {
    std::lock_guard lock(mutex_);
    actions_.push_back(std::move(action));
  }
  wake_.notify_one();
}

void TakePlayer::record(EventKind kind, const std::string& detail) {
  std::shared_ptr<EventLog> log;
  {
    std::lock_guard lock(mutex_);
    log = events_;
  }
  if (log) log->record(kind, detail);
}

void TakePlayer::setEventLog(std::shared_ptr<EventLog> log) {
  std::lock_guard lock(mutex_);
  events_ = std::move(log);
}

void TakePlayer::setStreamObserver(std::function<void(const StreamedTarget&)> observer) {
  std::lock_guard lock(mutex_);
  observer_ = std::move(observer);
}

void TakePlayer::heartbeat() { heartbeat_s_.store(clock_->now()); }

std::string TakePlayer::play(const TakePlayOptions& options) {
  const std::string name = "take \"" + take_.name + "\"";
  std::string why = options.loops >= 1 ? refusal(options.speed) : "loops must be at least 1, got " + std::to_string(options.loops);
  if (why.empty() && !robot_->latestState()) why = "the robot has not reported its state";
  if (why.empty() && active(status().phase)) why = "a play is under way";
  // X_WB is set at construction and never changes: safe to read from here.
  if (why.empty())
    why = movesRefusal(chain_, config_, take_, governor_.mapping().X_WB(), jointsOf(*robot_->latestState()), options.loops,
                       period_s_);
  if (!why.empty()) {
    record(EventKind::Take, "refused " + name + ": " + why);
    return why;
  }
  heartbeat();
  post([this, options, name, estops = estop_latch_.count()] {
    if (active(phase_)) return;
    const std::optional<RobotState> state = robot_->latestState();
    const core::JointVector q = jointsOf(*state);
    if (const auto disagreement = core::controllerPoseDisagreement(chain_, q, state->X_BF, config_.X_F_tool,
                                                                   config_.robot_pose_tolerance)) {
      phase_ = TakePhase::Halted;
      finish(TakePhase::Halted, "cannot arm: " + *disagreement);
      return;
    }
    governor_.arm(q);
    if (estop_latch_.rearm(estops)) robot_->enableStreaming();
    governor_.setReducedSpeed(true);
    governor_.engage(core::TeleopMode::Relative, 1.0);
    options_ = options;
    loop_ = 1;
    ending_ = false;
    streamed_ = 0;
    record(EventKind::Take, "play " + name + " at " + fixed(options.speed, 2) + "x, " + std::to_string(options.loops) +
                                (options.loops == 1 ? " loop" : " loops") + ": going to the start at reduced speed");
    beginToStart(clock_->now(), q);
  });
  return {};
}

void TakePlayer::stopPlay(const std::string& why) {
  post([this, why] {
    if (!active(phase_)) return;
    robot_->stopMotion(StopKind::Slow);
    finish(TakePhase::Stopped, why);
  });
}

void TakePlayer::emergencyStop() {
  estop_latch_.latch();                     // latched first: no target is streamed from here on
  robot_->stopMotion(StopKind::Immediate);  // then the stop, from the caller's thread
  record(EventKind::EStop, "emergency stop (take)");
  post([this] {
    governor_.emergencyStop(clock_->now());
    if (active(phase_)) finish(TakePhase::Halted, "emergency stop");
  });
}

TakePlayStatus TakePlayer::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

bool TakePlayer::finished() const {
  const TakePhase phase = status().phase;
  return phase == TakePhase::Done || phase == TakePhase::Halted || phase == TakePhase::Stopped;
}

std::vector<HaltEvent> TakePlayer::takeHalts() {
  std::lock_guard lock(mutex_);
  return std::exchange(halts_, {});
}

void TakePlayer::beginToStart(double now, const core::JointVector& from) {
  phase_t0_ = now;
  still_since_ = -1.0;
  ending_ = false;
  governor_.setReducedSpeed(true);
  to_start_ = toStartPath(chain_, config_, from, take_.points.front().joints_rad);  // as play() checked it
  phase_ = to_start_ ? TakePhase::ToStart : TakePhase::Settling;
}

void TakePlayer::finish(TakePhase phase, const std::string& detail) {
  phase_ = phase;
  to_start_.reset();
  governor_.disarm();
  const std::string name = "take \"" + take_.name + "\"";
  if (phase == TakePhase::Halted) {
    record(EventKind::Halt, detail);
    record(EventKind::Take, name + " halted: " + detail);
  } else {
    record(EventKind::Take, name + (phase == TakePhase::Done ? ": " : " ") + detail);
  }
  std::lock_guard lock(mutex_);
  if (phase == TakePhase::Halted) halts_.push_back({clock_->now(), detail});
  status_.phase = phase;
  status_.state = governor_.state();
  status_.halt_reason = phase == TakePhase::Halted ? detail : std::string();
  if (phase == TakePhase::Done) status_.progress = 1.0;
}

void TakePlayer::run() {
  using Steady = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<Steady::duration>(std::chrono::duration<double>(period_s_));
  auto next = Steady::now();
  std::unique_lock lock(mutex_);
  while (running_) {
    wake_.wait_until(lock, next, [this] { return !running_ || !actions_.empty(); });
    if (!running_) break;
    std::vector<Action> actions;
    actions.swap(actions_);
    const bool tick = Steady::now() >= next;
    lock.unlock();
    for (Action& action : actions) action();
    if (tick) {
      cycle();
      next += period;
      if (next <= Steady::now()) next = Steady::now() + period;  // late by a period: restart
    }
    lock.lock();
  }
  // Actions posted as the player closed (stop() stops a play under way) still happen.
  std::vector<Action> last;
  last.swap(actions_);
  lock.unlock();
  for (Action& action : last) action();
}

void TakePlayer::cycle() {
  const std::optional<RobotState> state = robot_->latestState();
  const double now = clock_->now();
  const auto publish = [&](const core::GovernorOutput* out) {
    std::lock_guard lock(mutex_);
    status_.phase = phase_;
    status_.loop = phase_ == TakePhase::Playing ? loop_ : status_.loop;
    status_.take_t_s = take_t_;
    const double D = take_.duration();
    if (phase_ == TakePhase::Playing)
      status_.progress = std::clamp(((loop_ - 1) + std::min(take_t_, D) / D) / options_.loops, 0.0, 1.0);
    status_.streamed = streamed_;
    if (out) {
      status_.state = out->state;
      status_.notice = out->notice;
    }
  };
  if (!active(phase_)) {
    publish(nullptr);
    return;
  }

  core::RobotFeedback feedback;
  const DeviceStatus robot_status = robot_->status();
  feedback.connected = robot_status.link == Link::Connected && state.has_value();
  if (state) {
    feedback.error_code = state->error_code;
    feedback.error = robot_status.last_error;
    feedback.joints = jointsOf(*state);
  }
  if (!governor_.lastCommand() || streamed_ == 0) last_ack_s_ = now;
  feedback.last_ack_t_s = last_ack_s_;
  governor_.refreshDeadman(heartbeat_s_.load());

  // The target of this cycle.
  const core::JointVector& start = take_.points.front().joints_rad;
  core::JointVector target = start;
  if (phase_ == TakePhase::ToStart) {
    const double tau = now - phase_t0_;
    target = to_start_->at(tau);
    if (tau >= to_start_->duration()) {
      phase_ = TakePhase::Settling;
      phase_t0_ = now;
      still_since_ = -1.0;
    }
  } else if (phase_ == TakePhase::Settling) {
    const bool still = state && feedback.joints.size() == start.size() &&
                       (feedback.joints - start).cwiseAbs().maxCoeff() < kStillToleranceDeg * core::kRadPerDeg;
    if (!still) still_since_ = -1.0;
    else if (still_since_ < 0.0) still_since_ = now;
    if (still && now - still_since_ >= kStillTimeS) {
      phase_ = TakePhase::Playing;
      phase_t0_ = now;
      ending_ = false;
      governor_.setReducedSpeed(false);
      record(EventKind::Take, "take \"" + take_.name + "\": at the start, still; playing loop " + std::to_string(loop_) +
                                  "/" + std::to_string(options_.loops));
    } else if (now - phase_t0_ > kSettleTimeoutS) {
      robot_->stopMotion(StopKind::Slow);
      std::string notice;
      {
        std::lock_guard lock(mutex_);
        notice = status_.notice;
      }
      finish(TakePhase::Halted, "the robot did not settle at the take's start within " + fixed(kSettleTimeoutS, 0) + " s" +
                                    (notice.empty() ? std::string() : " (" + notice + ")"));
      publish(nullptr);
      return;
    }
  }
  if (phase_ == TakePhase::Playing) {
    take_t_ = (now - phase_t0_) * options_.speed;
    target = path_.at(take_t_);
    if (take_t_ >= path_.duration()) {
      // Past the end: a take that ends moving (a recording cut while the arm moved) is brought
      // to rest at its last point joint by joint, braking at half the acceleration cap without
      // overshoot (v = sqrt(2 a e) toward it), so the governor never has to cut the step.
      if (ending_ && governor_.lastCommand() && now > last_command_t_) {
        const double dt = now - last_command_t_;
        const double a = 0.5 * config_.safety.max_joint_acceleration_deg_s2 * core::kRadPerDeg;
        const core::JointVector& q = *governor_.lastCommand();
        for (int j = 0; j < q.size(); ++j) {
          const double e = target[j] - q[j];
          // Near it, half the gap each step (never past it in one).
          const double toward = std::copysign(std::min(std::sqrt(2.0 * a * std::abs(e)), 0.5 * std::abs(e) / dt), e);
          const double v = std::clamp(toward, last_velocity_[j] - a * dt, last_velocity_[j] + a * dt);
          target[j] = std::abs(e) < 1e-7 ? target[j] : q[j] + v * dt;
        }
      }
      if (!ending_) ending_since_ = now;
      ending_ = true;
      if (now - ending_since_ > kEndTimeoutS) {
        std::string notice;
        {
          std::lock_guard lock(mutex_);
          notice = status_.notice;
        }
        robot_->stopMotion(StopKind::Slow);
        finish(TakePhase::Halted, "did not come to rest at the take's last point within " + fixed(kEndTimeoutS, 0) + " s" +
                                      (notice.empty() ? std::string() : " (" + notice + ")"));
        publish(nullptr);
        return;
      }
    }
  }

  const core::GovernorOutput out = governor_.cycleJoints(now, target, feedback);
  if (out.send_stop) robot_->stopMotion(StopKind::Immediate);
  else if (out.send_slow_stop) robot_->stopMotion(StopKind::Slow);
  if (out.halted_this_cycle || out.state == core::TeleopState::Halted) {
    finish(TakePhase::Halted, out.halt_reason);
    publish(&out);
    return;
  }
  if (!out.released.empty()) {
    record(EventKind::Release, out.released);
    finish(TakePhase::Halted, out.released);
    publish(&out);
    return;
  }
  if (out.joints) {
    const double dt = now - last_command_t_;
    last_velocity_ = last_joints_.size() == out.joints->size() && dt > 0.0 ? core::JointVector((*out.joints - last_joints_) / dt)
                                                                          : core::JointVector::Zero(out.joints->size());
    last_joints_ = *out.joints;
    last_command_t_ = now;
  }
  // The e-stop latch is checked immediately before the send.
  if (out.joints && estop_latch_.open()) {
    const std::vector<double> joints(out.joints->data(), out.joints->data() + out.joints->size());
    if (robot_->streamJoints(joints)) last_ack_s_ = now;
    ++streamed_;
    std::function<void(const StreamedTarget&)> observer;
    {
      std::lock_guard lock(mutex_);
      observer = observer_;
    }
    if (observer)
      observer({now, phase_, loop_, phase_ == TakePhase::Playing ? take_t_ : 0.0, *out.joints,
                state ? feedback.joints : core::JointVector()});
  }

  // The end of a loop: the last point streamed, and held until the arm is there at rest (within
  // the controller's 0.001 deg: a take that ends moving is brought to rest by the governor's
  // acceleration cap, which approaches the point gradually).
  if (phase_ == TakePhase::Playing && ending_ && out.joints && out.usage.max_joint_speed_deg_s < kEndSpeedDegS &&
      (*out.joints - take_.points.back().joints_rad).cwiseAbs().maxCoeff() < kEndToleranceDeg * core::kRadPerDeg) {
    if (loop_ < options_.loops) {
      ++loop_;
      beginToStart(now, *out.joints);
      if (phase_ == TakePhase::Settling) {  // the take ends where it starts: straight on
        phase_ = TakePhase::Playing;
        phase_t0_ = now;
        governor_.setReducedSpeed(false);
      }
      record(EventKind::Take, "take \"" + take_.name + "\": loop " + std::to_string(loop_ - 1) + " played" +
                                  (phase_ == TakePhase::Playing ? ", playing loop " + std::to_string(loop_)
                                                                : ", going back to the start"));
    } else {
      take_t_ = path_.duration();
      finish(TakePhase::Done, "played to the end (" + std::to_string(options_.loops) +
                                  (options_.loops == 1 ? " loop" : " loops") + " at " + fixed(options_.speed, 2) + "x)");
    }
  }
  publish(&out);
}

}  // namespace pamc::devices
