#include "pamc/devices/teleop/TeleopLoop.h"

#include "pamc/core/kinematics/SerialChain.h"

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

}  // namespace

TeleopLoop::TeleopLoop(std::shared_ptr<Tracker> tracker, std::shared_ptr<Robot> robot,
                       const core::StudioConfig& config, const core::Pose& X_WB, double robot_stream_rate_hz,
                       std::shared_ptr<const Clock> clock)
    : tracker_(std::move(tracker)),
      robot_(std::move(robot)),
      config_(config),
      clock_(std::move(clock)),
      stream_period_s_(1.0 / robot_stream_rate_hz),
      idle_period_s_(config.safety.max_data_age_ms * 1e-3 / 10.0),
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
  robot_->start([this](const RobotState& state) {
    const double arrival = clock_->now();
    if (state.joints_rad.empty()) return;
    const core::JointVector q =
        Eigen::Map<const core::JointVector>(state.joints_rad.data(), static_cast<Eigen::Index>(state.joints_rad.size()));
    if (!q.allFinite()) return;
    std::lock_guard lock(states_mutex_);
    robot_states_.add(robot_clock_.map(state.t_s, arrival), q);
  });
  tracker_->start([this](const TrackerFrame& frame) {
    const double arrival = clock_->now();
    {
      std::lock_guard lock(mutex_);
      if (frames_.size() >= kQueueCapacity) {
        ++status_.dropped_frames;
        frames_.pop_front();
      }
      frames_.emplace_back(frame, arrival);
    }
    wake_.notify_one();
  });
  thread_ = std::thread([this] { run(); });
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

void TeleopLoop::post(std::function<void(core::SafetyGovernor&)> action) {
  {
    std::lock_guard lock(mutex_);
    actions_.push_back(std::move(action));
  }
  wake_.notify_one();
}

void TeleopLoop::arm() {
  post([this](core::SafetyGovernor& g) {
    if (const auto state = robot_->latestState())
      g.arm(Eigen::Map<const core::JointVector>(state->joints_rad.data(), static_cast<Eigen::Index>(state->joints_rad.size())));
  });
}
void TeleopLoop::disarm() { post([](core::SafetyGovernor& g) { g.disarm(); }); }
void TeleopLoop::engage(core::TeleopMode mode, double scale) {
  post([mode, scale](core::SafetyGovernor& g) { g.engage(mode, scale); });
}
void TeleopLoop::release() { post([](core::SafetyGovernor& g) { g.release(); }); }
void TeleopLoop::confirmAlignment() { post([](core::SafetyGovernor& g) { g.confirmAlignment(); }); }

void TeleopLoop::emergencyStop() {
  robot_->stopMotion(StopKind::Immediate);  // at once, from the caller's thread
  post([this](core::SafetyGovernor& g) {
    const core::GovernorOutput out = g.emergencyStop(clock_->now());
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
    std::optional<std::pair<TrackerFrame, double>> frame;
    if (!frames_.empty()) {
      frame = std::move(frames_.front());
      frames_.pop_front();
    }
    lock.unlock();
    cycle(frame);
    lock.lock();
  }
}

void TeleopLoop::cycle(const std::optional<std::pair<TrackerFrame, double>>& frame) {
  const double start = clock_->now();
  {
    std::lock_guard lock(mutex_);
    actions_now_.swap(actions_);
  }
  for (auto& action : actions_now_) action(governor_);
  actions_now_.clear();

  const double arrival_s = frame ? frame->second : 0.0;
  const double acquired_s = frame ? tracker_clock_.map(frame->first.t_s, arrival_s) : 0.0;
  bool relatched = false;
  std::optional<std::string> reference_moved;
  if (frame) {
    // The gripper and the reference from the same frame only; a frame without both leaves the
    // last sighting to age. The reference's pose is the filtered one.
    const TrackerFrame& f = frame->first;
    const auto seen = [&f](const std::string& name) -> const BodyObservation* {
      const auto it = f.bodies.find(name);
      return it != f.bodies.end() && it->second ? &*it->second : nullptr;
    };
    if (const BodyObservation* W = seen(config_.reference_body)) {
      const core::ReferenceFilter::Result reference = reference_filter_.update(f.t_s, W->X_KBody);
      relatched = reference.moved;
      // W moved against the tracker: either the tracker was bumped or W itself was moved, and
      // then X_WB no longer holds. Nothing may move on until the operator has looked.
      if (relatched)
        reference_moved = "reference W moved " + fixed(reference.moved_mm, 1) + " mm / " + fixed(reference.moved_deg, 2) +
                          " deg against the tracker: re-engage, recalibrate if W itself was moved";
      const core::Pose X_WK = reference.X_KW.inverse();
      if (const BodyObservation* C = seen(config_.gripper_body))
        gripper_ = core::GripperInput{X_WK * C->X_KBody, arrival_s, f.t_s};
      if (config_.drift_body) {
        if (const BodyObservation* M = seen(*config_.drift_body)) {
          pending_bodies_.emplace_back(acquired_s, X_WK * M->X_KBody);
        }
      }
    }
  }

  core::RobotFeedback feedback;
  const DeviceStatus robot_status = robot_->status();
  const std::optional<RobotState> state = robot_->latestState();
  const double now = clock_->now();
  feedback.connected = robot_status.link == Link::Connected && state.has_value();
  if (state) {
    feedback.error_code = state->error_code;
    feedback.error = robot_status.last_error;
    feedback.joints = Eigen::Map<const core::JointVector>(state->joints_rad.data(),
                                                          static_cast<Eigen::Index>(state->joints_rad.size()));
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
  while (!pending_bodies_.empty() && now - pending_bodies_.front().first > config_.safety.max_data_age_ms * 1e-3)
    pending_bodies_.pop_front();

  std::optional<HaltEvent> external_halt;
  if (reference_moved) {
    const core::GovernorOutput fault = governor_.externalFault(*reference_moved);
    if (fault.send_stop) robot_->stopMotion(StopKind::Immediate);
    if (fault.halted_this_cycle) external_halt = HaltEvent{now, fault.halt_reason};
  }
  const core::GovernorOutput out = governor_.cycle(now, gripper_, feedback, X_WM, joints_at_frame);
  if (out.send_stop) robot_->stopMotion(StopKind::Immediate);
  bool streamed = false;
  // Streamed on a fixed cadence (the first cycle at or after each deadline), so the robot gets
  // its full rate although cycles come at the tracker's period, not a divisor of the robot's.
  if (out.joints && now >= next_stream_s_) {
    const std::vector<double> target(out.joints->data(), out.joints->data() + out.joints->size());
    if (robot_->streamJoints(target)) last_ack_s_ = now;
    next_stream_s_ += stream_period_s_;
    if (next_stream_s_ <= now) next_stream_s_ = now + stream_period_s_;  // late by a period: restart
    streamed = true;
  }

  const double done = clock_->now();
  std::lock_guard lock(mutex_);
  if (external_halt) halts_.push_back(*external_halt);
  if (out.halted_this_cycle) halts_.push_back({now, out.halt_reason});
  if (frame) {
    ++status_.frames;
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
  status_.notice = relatched ? std::string("the reference W moved: its average was re-latched") : out.notice;
  if (out.joints) {
    status_.usage = out.usage;
    status_.last_command = out.joints;
  }
  if (gripper_) status_.X_WC = gripper_->X_WC;
}

}  // namespace pamc::devices
