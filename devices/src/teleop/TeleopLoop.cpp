#include "pamc/devices/teleop/TeleopLoop.h"

#include "pamc/core/Units.h"
#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/core/teleop/ControllerPose.h"
#include "pamc/devices/RealtimeThread.h"

#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>

namespace pamc::devices {
namespace {

core::SerialChain chainFor(const core::StudioConfig& config) {
  auto chain = core::robotModelByName(config.robot_model);
  if (!chain) throw std::invalid_argument("unknown robot model " + config.robot_model);
  return *chain;
}

std::string fixed(double value, int decimals) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

core::JointVector jointsOf(const RobotState& state) {
  return Eigen::Map<const core::JointVector>(state.joints_rad.data(), static_cast<Eigen::Index>(state.joints_rad.size()));
}

}  // namespace

TeleopLoop::TeleopLoop(std::shared_ptr<Tracker> tracker, std::shared_ptr<Robot> robot,
                       const core::StudioConfig& config, const core::Pose& X_WB, double robot_stream_rate_hz,
                       std::shared_ptr<const Clock> clock)
    : tracker_(std::move(tracker)),
      robot_(std::move(robot)),
      config_(config),
      clock_(std::move(clock)),
      stream_period_s_(1.0 / robot_stream_rate_hz),
      idle_period_s_(config.safety.max_data_age_ms * core::kSecondsPerMs / 10.0),
      governor_(chainFor(config), config.safety, X_WB, config.X_FT) {
  if (config_.drift_body) governor_.setDriftWatch(config_.X_F_drift.value_or(config_.X_FTc));
  governor_.setInputFilter(core::GripperFilter(kGripperFilterWindowS, kGripperFilterFollowHz));
}

TeleopLoop::~TeleopLoop() { stop(); }

double TeleopLoop::ClockOffset::map(double device_t_s, double arrival_s) {
  const double delay = arrival_s - device_t_s;
  if (offset_s) *offset_s += 1e-3 * std::max(0.0, arrival_s - updated_s);
  if (!offset_s || delay < *offset_s) offset_s = delay;
  updated_s = arrival_s;
  return device_t_s + *offset_s;
}

void TeleopLoop::start() {
  {
    std::lock_guard lock(mutex_);
    if (running_) return;
    running_ = true;
  }
  post([](core::SafetyGovernor& g) { g.setReducedSpeed(true); });  // reduced speed after every connect
  robot_->start([this](const RobotState& state) {
    const double arrival = clock_->now();
    if (state.joints_rad.empty()) return;
    const core::JointVector q = jointsOf(state);
    if (!q.allFinite()) return;
    std::lock_guard lock(states_mutex_);
    robot_states_.add(robot_clock_.map(state.t_s, arrival), q);
  });
  tracker_->start([this](const TrackerFrame& frame) {
    const double arrival = clock_->now();
    {
      std::lock_guard lock(mutex_);
      if (frames_.size() >= kQueueCapacity) {
        ++status_.skipped_frames;
        frames_.erase(frames_.begin());
      }
      frames_.emplace_back(frame, arrival);
    }
    wake_.notify_one();
  });
  thread_ = std::thread([this] {
    const bool realtime = raiseThisThreadToRealtime();  // a steady stream (movej_canfd wants 20 ms)
    {
      std::lock_guard lock(mutex_);
      status_.realtime_thread = realtime;
    }
    run();
  });
}

void TeleopLoop::stop() {
  {
    std::lock_guard lock(mutex_);
    if (!running_) return;
    running_ = false;
  }
  wake_.notify_one();
  tracker_->stop();
  if (thread_.joinable()) thread_.join();
  robot_->stop();
}

void TeleopLoop::post(Action action) {
  {
    std::lock_guard lock(mutex_);
    actions_.push_back(std::move(action));
  }
  wake_.notify_one();
}

void TeleopLoop::record(EventKind kind, const std::string& detail) {
  std::shared_ptr<EventLog> log;
  {
    std::lock_guard lock(mutex_);
    log = events_;
  }
  if (log) log->record(kind, detail);
}

void TeleopLoop::setEventLog(std::shared_ptr<EventLog> log) {
  std::lock_guard lock(mutex_);
  events_ = std::move(log);
}

void TeleopLoop::setTargetObserver(std::function<void(double t_s, const core::JointVector& joints)> observer) {
  std::lock_guard lock(mutex_);
  target_observer_ = std::move(observer);
}

void TeleopLoop::arm() {
  // The e-stops counted when the operator asked: an e-stop pressed after this call is never
  // undone by it, whenever the loop thread gets to it.
  post([this, estops = estop_latch_.count()](core::SafetyGovernor& g) {
    const std::optional<RobotState> state = robot_->latestState();
    arm_refusal_.reset();
    if (!state) {
      arm_refusal_ = "the robot has not reported its state";
    } else {
      arm_refusal_ = core::controllerPoseDisagreement(g.chain(), jointsOf(*state), state->X_BF, config_.X_F_tool,
                                                      config_.robot_pose_tolerance);
    }
    if (arm_refusal_) {
      record(EventKind::Arm, "refused: " + *arm_refusal_);
      return;
    }
    g.arm(jointsOf(*state));
    if (estop_latch_.rearm(estops)) robot_->enableStreaming();
    record(EventKind::Arm, "armed");
  });
}

void TeleopLoop::disarm() {
  post([this](core::SafetyGovernor& g) {
    g.disarm();
    record(EventKind::Disarm, "disarmed");
  });
}

void TeleopLoop::engage(core::TeleopMode mode, double scale) {
  heartbeat();
  post([this, mode, scale](core::SafetyGovernor& g) {
    g.engage(mode, scale);
    record(EventKind::Engage, std::string(mode == core::TeleopMode::Aligned ? "aligned" : "relative") + " mode, scale " +
                                  fixed(scale, 2) + (g.reducedSpeed() ? ", reduced speed" : ""));
  });
}

void TeleopLoop::release() {
  post([this](core::SafetyGovernor& g) {
    const bool was_active = g.state() == core::TeleopState::Engaged || g.state() == core::TeleopState::Aligning;
    g.release();
    if (was_active) record(EventKind::Release, "dead-man let go");
  });
}

void TeleopLoop::confirmAlignment() { post([](core::SafetyGovernor& g) { g.confirmAlignment(); }); }

void TeleopLoop::heartbeat() { heartbeat_s_.store(clock_->now()); }

void TeleopLoop::setReducedSpeed(bool on) {
  post([this, on](core::SafetyGovernor& g) {
    if (g.reducedSpeed() == on) return;
    g.setReducedSpeed(on);
    record(EventKind::Mode, on ? "reduced speed on (" + fixed(config_.safety.reduced_speed_mm_s, 0) + " mm/s)"
                               : std::string("reduced speed off"));
  });
}

void TeleopLoop::emergencyStop() {
  estop_latch_.latch();                      // latched first: no target is streamed from here on
  robot_->stopMotion(StopKind::Immediate);   // then the stop, from the caller's thread
  record(EventKind::EStop, "emergency stop");
  post([this](core::SafetyGovernor& g) {
    const core::GovernorOutput out = g.emergencyStop(clock_->now());
    record(EventKind::Halt, out.halt_reason);
    std::lock_guard lock(mutex_);
    halts_.push_back({clock_->now(), out.halt_reason});
    status_.state = out.state;
    status_.halt_reason = out.halt_reason;
  });
}

TeleopStatus TeleopLoop::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

std::vector<HaltEvent> TeleopLoop::takeHalts() {
  std::lock_guard lock(mutex_);
  return std::exchange(halts_, {});
}

std::vector<LatencySample> TeleopLoop::takeLatencies() {
  std::lock_guard lock(mutex_);
  std::vector<LatencySample> taken(latencies_.begin(), latencies_.end());
  latencies_.clear();
  return taken;
}

void TeleopLoop::run() {
  std::unique_lock lock(mutex_);
  while (running_) {
    wake_.wait_for(lock, std::chrono::duration<double>(idle_period_s_),
                   [this] { return !running_ || !frames_.empty() || !actions_.empty(); });
    if (!running_) break;
    frames_now_.clear();
    frames_now_.swap(frames_);
    lock.unlock();
    cycle(frames_now_);
    lock.lock();
  }
}

void TeleopLoop::ingest(const QueuedFrame& queued, std::optional<std::string>& reference_moved, bool& relatched) {
  const TrackerFrame& f = queued.first;
  const double arrival_s = queued.second;
  bool gripper_seen = false;
  for (const auto& [name, observation] : f.bodies) {
    if (!observation) continue;
    const double device_t = observation->t_s.value_or(f.t_s);
    const auto it = sightings_.find(name);
    if (it != sightings_.end() && device_t <= it->second.device_t_s) continue;  // not a newer acquisition
    const Sighting sighting{observation->X_KBody, device_t, tracker_clock_.map(device_t, arrival_s)};
    sightings_.insert_or_assign(name, sighting);
    if (name == config_.reference_body) {
      const core::ReferenceFilter::Result reference = reference_filter_.update(device_t, sighting.X_KBody);
      // W moved against the tracker: either the tracker was bumped or W itself was moved, and
      // then X_WB no longer holds. Nothing may move on until the operator has looked.
      if (reference.moved) {
        relatched = true;
        reference_moved = "reference W moved " + fixed(reference.moved_mm, 1) + " mm / " + fixed(reference.moved_deg, 2) +
                          " deg against the tracker: re-engage, recalibrate if W itself was moved";
      }
    }
    if (name == config_.gripper_body) gripper_seen = true;
  }
  // Bodies relative to W, through W's averaged pose; each keeps its own acquisition time.
  const auto reference = sightings_.find(config_.reference_body);
  if (reference == sightings_.end() || !reference_filter_.estimate()) return;
  const core::Pose X_WK = reference_filter_.estimate()->inverse();
  if (gripper_seen) {
    const Sighting& C = sightings_.at(config_.gripper_body);
    gripper_ = core::GripperInput{X_WK * C.X_KBody, C.t_s, C.device_t_s, reference->second.t_s};
  } else if (gripper_) {
    gripper_->reference_t_s = reference->second.t_s;
  }
  if (config_.drift_body)
    if (const auto M = f.bodies.find(*config_.drift_body); M != f.bodies.end() && M->second)
      pending_bodies_.emplace_back(sightings_.at(*config_.drift_body).t_s, X_WK * M->second->X_KBody);
}

std::string TeleopLoop::engageBlocker(double now, const std::optional<RobotState>& state,
                                      const core::GovernorOutput& out) const {
  if (!state) return "the robot has not reported its state";
  if (arm_refusal_) return "cannot arm: " + *arm_refusal_;
  const double max_age_s = config_.safety.max_data_age_ms * core::kSecondsPerMs;
  for (const auto& [role, name] : {std::pair{"reference", config_.reference_body}, std::pair{"gripper", config_.gripper_body}}) {
    const auto it = sightings_.find(name);
    if (it == sightings_.end()) return std::string(role) + " body \"" + name + "\" never seen by the tracker";
    if (now - it->second.t_s > max_age_s)
      return std::string(role) + " body \"" + name + "\" not seen for " + fixed((now - it->second.t_s) * 1e3, 0) + " ms";
  }
  if (out.notice.starts_with("cannot engage")) return out.notice;
  return {};
}

void TeleopLoop::cycle(std::vector<QueuedFrame>& frames) {
  const double start = clock_->now();
  {
    std::lock_guard lock(mutex_);
    actions_now_.swap(actions_);
  }
  for (auto& action : actions_now_) action(governor_);
  actions_now_.clear();

  bool relatched = false;
  std::optional<std::string> reference_moved;
  for (const QueuedFrame& frame : frames) ingest(frame, reference_moved, relatched);
  const QueuedFrame* newest = frames.empty() ? nullptr : &frames.back();

  core::RobotFeedback feedback;
  const DeviceStatus robot_status = robot_->status();
  const std::optional<RobotState> state = robot_->latestState();
  const double now = clock_->now();
  feedback.connected = robot_status.link == Link::Connected && state.has_value();
  if (state) {
    feedback.error_code = state->error_code;
    feedback.error = robot_status.last_error;
    feedback.joints = jointsOf(*state);
  }
  const bool streaming_before = governor_.state() == core::TeleopState::Engaged ||
                                governor_.state() == core::TeleopState::Aligning;
  if (!streaming_before) last_ack_s_ = now;
  feedback.last_ack_t_s = last_ack_s_;

  // The newest tracked robot body for which the robot's joints at its acquisition are known
  // (a robot state after it has arrived); older ones are superseded, and bodies waiting for a
  // state longer than the data-age limit are given up.
  std::optional<core::Pose> X_WM;
  std::optional<core::JointVector> joints_at_frame;
  {
    std::lock_guard lock(states_mutex_);
    for (auto it = pending_bodies_.rbegin(); it != pending_bodies_.rend(); ++it) {
      if (auto q = robot_states_.at(it->first)) {
        X_WM = it->second;
        joints_at_frame = std::move(q);
        pending_bodies_.erase(pending_bodies_.begin(), it.base());
        break;
      }
    }
  }
  while (!pending_bodies_.empty() && now - pending_bodies_.front().first > config_.safety.max_data_age_ms * core::kSecondsPerMs)
    pending_bodies_.pop_front();

  std::vector<HaltEvent> new_halts;
  if (reference_moved) {
    const core::GovernorOutput fault = governor_.externalFault(*reference_moved);
    if (fault.send_stop) robot_->stopMotion(StopKind::Immediate);
    if (fault.halted_this_cycle) new_halts.push_back({now, fault.halt_reason});
  }
  governor_.refreshDeadman(heartbeat_s_.load());
  const core::GovernorOutput out = governor_.cycle(now, gripper_, feedback, X_WM, joints_at_frame);
  if (out.send_stop) robot_->stopMotion(StopKind::Immediate);
  else if (out.send_slow_stop) robot_->stopMotion(StopKind::Slow);
  if (out.halted_this_cycle) new_halts.push_back({now, out.halt_reason});
  if (!out.released.empty()) record(EventKind::Release, out.released);
  for (const HaltEvent& halt : new_halts) record(EventKind::Halt, halt.reason);

  bool streamed = false;
  // Streamed on a fixed cadence (the first cycle at or after each deadline), so the robot gets
  // its full rate although cycles come at the tracker's period, not a divisor of the robot's.
  // The e-stop latch is checked immediately before the send.
  if (out.joints && now >= next_stream_s_ && estop_latch_.open()) {
    const std::vector<double> target(out.joints->data(), out.joints->data() + out.joints->size());
    const bool accepted = robot_->streamJoints(target);
    if (accepted) last_ack_s_ = now;
    next_stream_s_ += stream_period_s_;
    if (next_stream_s_ <= now) next_stream_s_ = now + stream_period_s_;  // late by a period: restart
    streamed = true;
    std::function<void(double, const core::JointVector&)> observer;
    if (accepted) {
      std::lock_guard lock(mutex_);
      observer = target_observer_;
    }
    if (observer) observer(now, *out.joints);
  }

  const bool streaming = out.state == core::TeleopState::Engaged || out.state == core::TeleopState::Aligning;
  const std::string blocker = streaming ? std::string() : engageBlocker(now, state, out);
  const double done = clock_->now();
  std::lock_guard lock(mutex_);
  halts_.insert(halts_.end(), new_halts.begin(), new_halts.end());
  if (newest) {
    const double arrival_s = newest->second;
    const double acquired_s = tracker_clock_.map(newest->first.t_s, arrival_s);
    status_.frames += frames.size();
    status_.skipped_frames += frames.size() - 1;
    const LatencySample sample{(start - arrival_s) * 1e3, (done - start) * 1e3, (done - acquired_s) * 1e3, streamed};
    status_.last_latency_ms = sample.total();
    if (latencies_.size() >= kLatenciesKept) latencies_.pop_front();
    latencies_.push_back(sample);
  }
  cycle_times_.push_back(now);
  while (!cycle_times_.empty() && now - cycle_times_.front() > 1.0) cycle_times_.pop_front();
  status_.cycle_rate_hz = static_cast<double>(cycle_times_.size());
  ++status_.cycles;
  if (streamed) ++status_.streamed;
  if (relatched) ++status_.reference_relatches;
  if (X_WM) ++status_.drift_checks;
  status_.state = out.state;
  status_.halt_reason = out.halt_reason;
  status_.reduced_speed = governor_.reducedSpeed();
  status_.engage_blocker = blocker;
  status_.clearance = out.clearance;
  status_.notice = !out.released.empty() ? out.released
                   : relatched            ? std::string("the reference W moved: its average was re-latched")
                                          : out.notice;
  if (out.joints) {
    status_.usage = out.usage;
    status_.last_command = out.joints;
  }
  if (gripper_) status_.X_WC = gripper_->X_WC;
}

}  // namespace pamc::devices
