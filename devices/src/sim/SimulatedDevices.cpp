#include "pamc/devices/sim/SimulatedDevices.h"

#include "pamc/devices/Clock.h"
#include "pamc/devices/RealtimeThread.h"

#include <chrono>

namespace pamc::devices {

namespace {

void pushRate(std::deque<double>& times, double now) {
  times.push_back(now);
  while (!times.empty() && times.front() < now - 1.0) times.pop_front();
}

double rateOf(const std::deque<double>& times, double now) {
  std::size_t n = 0;
  for (double t : times) n += t >= now - 1.0;
  return static_cast<double>(n);
}

}  // namespace

class SimulatedTracker final : public Tracker {
 public:
  explicit SimulatedTracker(std::shared_ptr<SimulatedStudioRunner> runner) : runner_(std::move(runner)) {}
  ~SimulatedTracker() override { stop(); }
  std::string describe() const override { return "simulated studio tracker (sim://)"; }
  void start(FrameHandler handler) override { runner_->startTracker(std::move(handler)); }
  void stop() override { runner_->stopTracker(); }
  DeviceStatus status() const override { return runner_->trackerStatus(); }

 private:
  std::shared_ptr<SimulatedStudioRunner> runner_;
};

class SimulatedRobot final : public Robot {
 public:
  explicit SimulatedRobot(std::shared_ptr<SimulatedStudioRunner> runner) : runner_(std::move(runner)) {}
  ~SimulatedRobot() override { stop(); }
  std::string describe() const override {
    return "simulated " + runner_->withStudio([](SimulatedStudio& s) { return s.robotModel().name(); }) + " (sim://)";
  }
  void start(StateHandler handler) override { runner_->startRobot(std::move(handler)); }
  void stop() override { runner_->stopRobot(); }
  DeviceStatus status() const override {
    DeviceStatus s = runner_->robotStatus();
    std::lock_guard lock(last_error_mutex_);
    s.last_error = last_error_;
    return s;
  }
  std::optional<RobotState> latestState() const override {
    std::lock_guard lock(runner_->handler_mutex_);
    return runner_->latest_state_;
  }
  bool moveJoints(const std::vector<double>& joints_rad, double speed_fraction) override {
    return command([&](SimulatedStudio& s, std::string* why) { return s.moveJoints(joints_rad, speed_fraction, why); });
  }
  // The latch is checked and the target handed to the studio under stream_mutex_, which an
  // immediate stop takes to latch: no stream call can reach the studio after that stop.
  bool streamJoints(const std::vector<double>& joints_rad) override {
    std::lock_guard stream(stream_mutex_);
    if (stream_latched_) {
      std::lock_guard lock(last_error_mutex_);
      last_error_ = "joint stream refused: an immediate stop is latched until streaming is enabled again (arm again)";
      return false;
    }
    return command([&](SimulatedStudio& s, std::string* why) { return s.streamJoints(joints_rad, why); });
  }
  bool stopMotion(StopKind kind) override {
    std::lock_guard stream(stream_mutex_);
    if (kind == StopKind::Immediate) stream_latched_ = true;
    return command([](SimulatedStudio& s, std::string*) { s.stopMotion(); return true; });
  }
  void enableStreaming() override {
    std::lock_guard stream(stream_mutex_);
    stream_latched_ = false;
  }
  bool clearError() override {
    return command([](SimulatedStudio& s, std::string*) { s.clearError(); return true; });
  }

 private:
  template <typename F>
  bool command(F&& f) {
    std::string why;
    const bool ok = runner_->withStudioNow([&](SimulatedStudio& s) { return f(s, &why); });
    std::lock_guard lock(last_error_mutex_);
    last_error_ = ok ? std::string() : why;
    return ok;
  }
  std::shared_ptr<SimulatedStudioRunner> runner_;
  std::mutex stream_mutex_;  // the stream latch, and every stream or stop while it is decided
  bool stream_latched_ = false;
  mutable std::mutex last_error_mutex_;
  std::string last_error_;
};

SimulatedStudioRunner::SimulatedStudioRunner(SimulatedStudioConfig config, double time_scale, double robot_state_rate_hz,
                                             bool realtime_thread)
    : studio_(std::move(config)),
      time_scale_(time_scale > 0.0 ? time_scale : 1.0),
      robot_period_s_(1.0 / (robot_state_rate_hz > 0.0 ? robot_state_rate_hz : 100.0)),
      realtime_thread_(realtime_thread) {}

SimulatedStudioRunner::~SimulatedStudioRunner() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

std::shared_ptr<Tracker> SimulatedStudioRunner::tracker() {
  return std::make_shared<SimulatedTracker>(shared_from_this());
}

std::shared_ptr<Robot> SimulatedStudioRunner::robot() {
  return std::make_shared<SimulatedRobot>(shared_from_this());
}

void SimulatedStudioRunner::startTracker(FrameHandler handler) {
  {
    std::lock_guard lock(handler_mutex_);
    frame_handler_ = std::move(handler);
  }
  ensureThread();
}

void SimulatedStudioRunner::stopTracker() {
  {
    std::lock_guard lock(handler_mutex_);
    frame_handler_ = nullptr;
  }
  stopThreadIfIdle();
}

void SimulatedStudioRunner::startRobot(StateHandler handler) {
  {
    std::lock_guard lock(handler_mutex_);
    state_handler_ = std::move(handler);
  }
  ensureThread();
}

void SimulatedStudioRunner::stopRobot() {
  {
    std::lock_guard lock(handler_mutex_);
    state_handler_ = nullptr;
  }
  stopThreadIfIdle();
}

void SimulatedStudioRunner::ensureThread() {
  std::lock_guard lock(lifecycle_mutex_);
  if (running_) return;
  if (thread_.joinable()) thread_.join();
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

void SimulatedStudioRunner::stopThreadIfIdle() {
  std::lock_guard lock(lifecycle_mutex_);
  {
    std::lock_guard handlers(handler_mutex_);
    if (frame_handler_ || state_handler_) return;
  }
  running_ = false;
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
}

double SimulatedStudioRunner::studioTimeAt(double steady_s) const {
  std::lock_guard lock(studio_mutex_);
  return clock_running_ ? studio_origin_s_ + (steady_s - steady_origin_s_) * time_scale_ : studio_.time();
}

void SimulatedStudioRunner::stepToNowLocked() {
  if (!clock_running_) return;
  const double target = studio_origin_s_ + (SteadyClock().now() - steady_origin_s_) * time_scale_;
  if (target > studio_.time()) studio_.step(target - studio_.time());
}

void SimulatedStudioRunner::run() {
  // Asked for: the simulated controller keeps its time like a real one, which the host's load
  // does not delay (while a step holds the studio, a stream call waits for it).
  if (realtime_thread_) raiseThisThreadToRealtime();
  const SteadyClock clock;
  {
    std::lock_guard lock(studio_mutex_);
    steady_origin_s_ = clock.now();
    studio_origin_s_ = studio_.time();
    clock_running_ = true;
  }
  double next_state = clock.now();
  while (running_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::vector<TrackerFrame> frames;
    std::optional<RobotState> state;
    double sim_time = 0.0, now = 0.0;
    {
      std::lock_guard lock(studio_mutex_);
      stepToNowLocked();
      now = clock.now();
      frames = studio_.takeFrames();
      if (now >= next_state) {
        state = studio_.robotState();
        next_state += robot_period_s_ / time_scale_;
        if (next_state < now) next_state = now + robot_period_s_ / time_scale_;
      }
      sim_time = studio_.time();
    }
    std::lock_guard lock(handler_mutex_);
    for (const TrackerFrame& f : frames) {
      if (!frame_handler_) break;
      pushRate(frame_times_, now);
      last_frame_age_ms_ = (sim_time - f.t_s) * 1000.0;
      frame_handler_(f);
    }
    if (state) {
      latest_state_ = state;
      pushRate(state_times_, now);
      if (state_handler_) state_handler_(*state);
    }
  }
  std::lock_guard lock(studio_mutex_);
  stepToNowLocked();
  clock_running_ = false;
}

DeviceStatus SimulatedStudioRunner::trackerStatus() const {
  const double now = SteadyClock().now();
  std::lock_guard lock(handler_mutex_);
  DeviceStatus s;
  s.link = frame_handler_ ? Link::Connected : Link::Disconnected;
  s.rate_hz = frame_handler_ ? rateOf(frame_times_, now) : 0.0;
  s.latency_ms = last_frame_age_ms_;
  return s;
}

DeviceStatus SimulatedStudioRunner::robotStatus() const {
  const double now = SteadyClock().now();
  std::lock_guard lock(handler_mutex_);
  DeviceStatus s;
  s.link = state_handler_ ? Link::Connected : Link::Disconnected;
  s.rate_hz = state_handler_ ? rateOf(state_times_, now) : 0.0;
  return s;
}

}  // namespace pamc::devices
