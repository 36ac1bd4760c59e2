#include "pamc/devices/net/FreedOutput.h"

#include "PosixSocket.h"
#include "pamc/core/Errors.h"
#include "pamc/core/teleop/JointHistory.h"
#include "pamc/devices/RealtimeThread.h"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <limits>
#include <mutex>
#include <thread>

namespace pamc::devices {

namespace {

using SteadyTime = std::chrono::steady_clock::time_point;

double secondsOf(SteadyTime t) { return std::chrono::duration<double>(t.time_since_epoch()).count(); }

std::string linkName(Link link) {
  switch (link) {
    case Link::Disconnected: return "disconnected";
    case Link::Connecting: return "connecting";
    case Link::Connected: return "connected";
    case Link::Failed: return "failed";
  }
  return "unknown";
}

}  // namespace

struct FreedOutput::Impl {
  Impl(std::shared_ptr<Robot> r, core::SerialChain c, core::Pose x_ft, FreedOutputOptions o)
      : robot(std::move(r)), chain(std::move(c)), X_FT(x_ft), options(std::move(o)),
        history(std::max(2.0, 4.0 * options.stale_after_s + options.freed.delay_ms * 1e-3)) {}

  const std::shared_ptr<Robot> robot;
  const core::SerialChain chain;
  const core::Pose X_FT;
  const FreedOutputOptions options;

  mutable std::mutex mutex;  // everything below
  std::condition_variable wake;
  bool stopping = false;
  bool robot_connected = false;  // without a Robot
  std::optional<core::Pose> X_WB;
  core::JointHistory history;
  double clock_offset_s = std::numeric_limits<double>::infinity();  // steady - robot clock, smallest seen
  double newest_robot_t_s = -std::numeric_limits<double>::infinity();
  std::string joint_problem;  // a state that does not fit the model
  FreedOutputStatus status;
  std::deque<double> sent_times;
  std::function<void(const FreedSample&)> observer;
  std::thread thread;

  // Caller holds the mutex.
  void addLocked(const RobotState& state, double arrival_s) {
    if (static_cast<int>(state.joints_rad.size()) != chain.dof()) {
      joint_problem = "the robot reports " + std::to_string(state.joints_rad.size()) + " joints, the model " +
                      std::to_string(chain.dof());
      return;
    }
    joint_problem.clear();
    if (!std::isfinite(state.t_s)) return;
    // A robot clock that jumped back (a restarted controller or simulation) starts afresh.
    if (state.t_s < newest_robot_t_s - 0.1) {
      history.clear();
      clock_offset_s = std::numeric_limits<double>::infinity();
    }
    clock_offset_s = std::min(clock_offset_s, arrival_s - state.t_s);
    newest_robot_t_s = std::max(newest_robot_t_s, state.t_s);
    history.add(state.t_s, Eigen::Map<const Eigen::VectorXd>(state.joints_rad.data(),
                                                              static_cast<Eigen::Index>(state.joints_rad.size())));
  }

  // What the robot says, asked without holding the mutex: a robot may call addState() from its
  // thread while it holds its own lock, which status() takes too.
  struct RobotView {
    std::optional<DeviceStatus> status;
    std::optional<RobotState> latest;
    double polled_s = 0.0;
  };
  RobotView askRobot() const {
    RobotView view;
    if (robot) {
      view.status = robot->status();
      view.latest = robot->latestState();
    }
    view.polled_s = secondsOf(std::chrono::steady_clock::now());
    return view;
  }

  // Caller holds the mutex.
  std::optional<core::Pose> poseLocked(double t_s, const RobotView& view, std::string& why) {
    if (view.latest) addLocked(*view.latest, view.polled_s);
    if (view.status) {
      const DeviceStatus& s = *view.status;
      if (s.link != Link::Connected) {
        why = "robot not connected (" + linkName(s.link) + (s.last_error.empty() ? "" : ": " + s.last_error) + ")";
        return std::nullopt;
      }
    } else if (!robot_connected) {
      why = "robot not connected";
      return std::nullopt;
    }
    if (!joint_problem.empty()) {
      why = joint_problem;
      return std::nullopt;
    }
    const auto newest = history.newestTime();
    if (!newest || !std::isfinite(clock_offset_s)) {
      why = "no robot state yet";
      return std::nullopt;
    }
    const double now_s = secondsOf(std::chrono::steady_clock::now());
    const double age_s = now_s - (*newest + clock_offset_s);
    if (age_s > options.stale_after_s) {
      why = "robot states stale (newest " + std::to_string(static_cast<int>(age_s * 1000.0)) + " ms old)";
      return std::nullopt;
    }
    if (!X_WB) {
      why = "no calibration active";
      return std::nullopt;
    }
    const double t_robot = t_s - clock_offset_s;
    auto q = history.extrapolatedAt(t_robot, options.max_extrapolation_s);
    if (!q) {
      // Older than every state kept (a delay longer than the history, or a new history).
      why = "no robot state as old as the delayed instant yet";
      return std::nullopt;
    }
    return core::cameraInStudio(options.freed.X_WS, *X_WB, chain.forward(*q), X_FT);
  }

  void run(SteadyTime t0) {
    const bool realtime = options.realtime_thread && raiseThisThreadToRealtime();
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / options.freed.rate_hz));
    std::string error;
    net::Socket socket = net::connectUdp(options.freed.host, static_cast<std::uint16_t>(options.freed.port), error);
    std::int64_t tick = 0;
    std::unique_lock lock(mutex);
    status.realtime_thread = realtime;
    if (!socket.valid()) status.last_error = error;
    while (!stopping) {
      const SteadyTime deadline = t0 + tick * period;
      if (wake.wait_until(lock, deadline, [&] { return stopping; })) break;
      const SteadyTime now = std::chrono::steady_clock::now();
      // A deadline missed by more than a period: skip to the next one ahead (no burst).
      if (now - deadline > period) {
        const std::int64_t behind = (now - t0) / period;
        status.skipped_ticks += static_cast<std::uint64_t>(behind - tick);
        tick = behind + 1;
        continue;
      }
      ++tick;
      const double now_s = secondsOf(now);
      lock.unlock();
      const RobotView view = askRobot();
      lock.lock();
      const double t_pose = now_s - options.freed.delay_ms * 1e-3;
      std::string why;
      const std::optional<core::Pose> X_ST = poseLocked(t_pose, view, why);
      if (!X_ST) {
        status.sending = false;
        status.idle_reason = why;
        continue;
      }
      FreedSample sample;
      sample.t_sent_s = now_s;
      sample.t_pose_s = t_pose;
      sample.X_ST = *X_ST;
      try {
        sample.packet = core::encodeFreedD1(static_cast<std::uint8_t>(options.freed.camera_id), *X_ST);
      } catch (const core::InputError& e) {
        status.sending = false;
        status.idle_reason = e.what();
        continue;
      }
      if (!socket.valid()) {
        socket = net::connectUdp(options.freed.host, static_cast<std::uint16_t>(options.freed.port), error);
        if (!socket.valid()) {
          status.sending = false;
          status.idle_reason = "cannot open the UDP socket";
          status.last_error = error;
          ++status.send_failures;
          continue;
        }
      }
      if (!net::sendDatagram(socket, sample.packet, error)) {
        ++status.send_failures;
        status.last_error = error;
        status.sending = false;
        status.idle_reason = "send failed";
        continue;
      }
      ++status.packets_sent;
      status.sending = true;
      status.idle_reason.clear();
      status.X_ST = *X_ST;
      sent_times.push_back(now_s);
      while (!sent_times.empty() && sent_times.front() < now_s - 1.0) sent_times.pop_front();
      if (observer) {
        const auto observe = observer;
        lock.unlock();
        observe(sample);
        lock.lock();
      }
    }
  }
};

FreedOutput::FreedOutput(std::shared_ptr<Robot> robot, core::SerialChain chain, core::Pose X_FT,
                         FreedOutputOptions options)
    : impl_(std::make_unique<Impl>(std::move(robot), std::move(chain), X_FT, std::move(options))) {
  const core::FreedOutputConfig& f = impl_->options.freed;
  if (!(f.rate_hz >= 25.0 && f.rate_hz <= 100.0))
    throw core::InputError("FreeD output: rate " + std::to_string(f.rate_hz) + " Hz is outside [25, 100]");
  if (f.port < 1 || f.port > 65535) throw core::InputError("FreeD output: port " + std::to_string(f.port) + " is outside [1, 65535]");
  if (f.camera_id < 0 || f.camera_id > 255)
    throw core::InputError("FreeD output: camera id " + std::to_string(f.camera_id) + " is outside [0, 255]");
  if (!(f.delay_ms >= 0.0 && f.delay_ms <= 1000.0))
    throw core::InputError("FreeD output: delay " + std::to_string(f.delay_ms) + " ms is outside [0, 1000]");
  impl_->status.destination = f.host + ":" + std::to_string(f.port);
  impl_->status.camera_id = f.camera_id;
  impl_->status.rate_hz = f.rate_hz;
  impl_->status.idle_reason = "output off";
}

FreedOutput::~FreedOutput() { stop(); }

void FreedOutput::setCalibration(std::optional<core::Pose> X_WB) {
  std::lock_guard lock(impl_->mutex);
  impl_->X_WB = X_WB;
}

void FreedOutput::setRobotConnected(bool connected) {
  std::lock_guard lock(impl_->mutex);
  impl_->robot_connected = connected;
}

void FreedOutput::addState(const RobotState& state) {
  const double arrival = secondsOf(std::chrono::steady_clock::now());
  std::lock_guard lock(impl_->mutex);
  impl_->addLocked(state, arrival);
}

bool FreedOutput::start() {
  std::lock_guard lock(impl_->mutex);
  if (impl_->thread.joinable()) return true;
  std::string error;
  const core::FreedOutputConfig& f = impl_->options.freed;
  // Checks the destination now, so that a bad host is said at once; the thread opens its own.
  if (!net::connectUdp(f.host, static_cast<std::uint16_t>(f.port), error).valid()) {
    impl_->status.last_error = error;
    impl_->status.idle_reason = "cannot send to " + impl_->status.destination + ": " + error;
    return false;
  }
  impl_->stopping = false;
  impl_->status.on = true;
  impl_->status.idle_reason = "starting";
  impl_->status.last_error.clear();
  const SteadyTime t0 = std::chrono::steady_clock::now();
  impl_->thread = std::thread([this, t0] { impl_->run(t0); });
  return true;
}

void FreedOutput::stop() {
  std::thread thread;
  {
    std::lock_guard lock(impl_->mutex);
    impl_->stopping = true;
    thread = std::move(impl_->thread);
  }
  impl_->wake.notify_all();
  if (thread.joinable()) thread.join();
  std::lock_guard lock(impl_->mutex);
  impl_->status.on = false;
  impl_->status.sending = false;
  impl_->status.idle_reason = "output off";
}

FreedOutputStatus FreedOutput::status() const {
  std::lock_guard lock(impl_->mutex);
  FreedOutputStatus s = impl_->status;
  const double now_s = secondsOf(std::chrono::steady_clock::now());
  s.measured_rate_hz = 0.0;
  for (double t : impl_->sent_times) s.measured_rate_hz += t >= now_s - 1.0 ? 1.0 : 0.0;
  return s;
}

void FreedOutput::setObserver(std::function<void(const FreedSample&)> observer) {
  std::lock_guard lock(impl_->mutex);
  impl_->observer = std::move(observer);
}

std::optional<core::Pose> FreedOutput::cameraPoseAt(double t_s, std::string* why) {
  const Impl::RobotView view = impl_->askRobot();
  std::lock_guard lock(impl_->mutex);
  std::string reason;
  auto pose = impl_->poseLocked(t_s, view, reason);
  if (why) *why = reason;
  return pose;
}

}  // namespace pamc::devices
