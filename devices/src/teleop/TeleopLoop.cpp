#include "pamc/devices/teleop/TeleopLoop.h"

#include "pamc/core/kinematics/SerialChain.h"

#include <algorithm>
#include <utility>

namespace pamc::devices {
namespace {

core::SerialChain chainFor(const core::StudioConfig& config) {
  auto chain = core::robotModelByName(config.robot_model);
  if (!chain) throw std::invalid_argument("unknown robot model " + config.robot_model);
  return *chain;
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
}

TeleopLoop::~TeleopLoop() { stop(); }

void TeleopLoop::start() {
  {
    std::lock_guard lock(mutex_);
    if (running_) return;
    running_ = true;
  }
  robot_->start([](const RobotState&) {});
  tracker_->start([this](const TrackerFrame& frame) {
    std::lock_guard lock(mutex_);
    if (frames_.size() >= kQueueCapacity) {
      ++status_.dropped_frames;
      frames_.pop_front();
    }
    frames_.emplace_back(frame, clock_->now());
    wake_.notify_one();
  });
  thread_ = std::thread([this] { run(); });
}

void TeleopLoop::stop() {
  {
    std::lock_guard lock(mutex_);
    if (!running_) return;
    running_ = false;
    wake_.notify_one();
  }
  tracker_->stop();
  if (thread_.joinable()) thread_.join();
  robot_->stop();
}

void TeleopLoop::post(std::function<void(core::SafetyGovernor&)> action) {
  std::lock_guard lock(mutex_);
  actions_.push_back(std::move(action));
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

std::vector<double> TeleopLoop::takeLatencies() {
  std::lock_guard lock(mutex_);
  return std::exchange(latencies_, {});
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
  std::deque<std::function<void(core::SafetyGovernor&)>> actions;
  {
    std::lock_guard lock(mutex_);
    actions.swap(actions_);
  }
  for (auto& action : actions) action(governor_);

  std::optional<core::Pose> X_WM;
  const double arrival_s = frame ? frame->second : 0.0;
  if (frame) {
    // The gripper and the reference from the same frame only; a frame without both leaves the
    // last sighting to age.
    if (const auto X_WC = bodyInReference(frame->first, config_.gripper_body, config_.reference_body))
      gripper_ = core::GripperInput{*X_WC, arrival_s};
    if (config_.drift_body) X_WM = bodyInReference(frame->first, *config_.drift_body, config_.reference_body);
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

  const core::GovernorOutput out = governor_.cycle(now, gripper_, feedback, X_WM);
  if (out.send_stop) robot_->stopMotion(StopKind::Immediate);
  bool streamed = false;
  if (out.joints && now - last_stream_s_ >= stream_period_s_ * 0.999) {
    const std::vector<double> target(out.joints->data(), out.joints->data() + out.joints->size());
    if (robot_->streamJoints(target)) last_ack_s_ = now;
    last_stream_s_ = now;
    streamed = true;
  }

  const double done = clock_->now();
  std::lock_guard lock(mutex_);
  if (out.halted_this_cycle) halts_.push_back({now, out.halt_reason});
  if (frame) {
    ++status_.frames;
    status_.last_latency_ms = (done - arrival_s) * 1e3;
    if (latencies_.size() < 1'000'000) latencies_.push_back(status_.last_latency_ms);
  }
  cycle_times_.push_back(now);
  while (!cycle_times_.empty() && now - cycle_times_.front() > 1.0) cycle_times_.pop_front();
  status_.cycle_rate_hz = static_cast<double>(cycle_times_.size());
  ++status_.cycles;
  if (streamed) ++status_.streamed;
  status_.state = out.state;
  status_.halt_reason = out.halt_reason;
  status_.notice = out.notice;
  if (out.joints) {
    status_.usage = out.usage;
    status_.last_command = out.joints;
  }
  if (gripper_) status_.X_WC = gripper_->X_WC;
}

}  // namespace pamc::devices
