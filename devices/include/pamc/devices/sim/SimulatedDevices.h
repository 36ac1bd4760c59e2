#pragma once
// The simulated studio behind the Tracker and Robot interfaces, in real time on its own thread:
// what sim:// opens, so the app and pamc-cli run with no hardware. The tracker and the robot
// that one runner hands out observe the same scene.
//
//   auto runner = std::make_shared<SimulatedStudioRunner>(SimulatedStudioConfig{});
//   std::shared_ptr<Tracker> tracker = runner->tracker();
//   std::shared_ptr<Robot> robot = runner->robot();
//   tracker->start([](const TrackerFrame& f) { ... });   // called on the runner's thread
//
// Threading: every public method may be called from any thread. The runner's thread exists
// while the tracker or the robot is started; it steps the studio every millisecond of wall time
// (times time_scale), hands each tracker frame to the tracker's handler and a robot state to the
// robot's handler at robot_state_rate_hz. Handlers run on that thread, must be quick, and must
// not call start() or stop() of these devices. withStudio() gives locked access to the scene.
// With realtime_thread, the thread asks for real-time scheduling (raiseThisThreadToRealtime), as a
// robot controller's own loop is not delayed by the host's other work (the steps hold the lock a
// robot command needs): for measurements of the software's timing (bench/TakeBench.cpp). Off by
// default: a simulation in the studio app or a test has no business outranking the host.
//
// Time: while the thread runs, studio time is the SteadyClock's times time_scale from an origin
// set when the thread starts (studioTimeAt() gives the mapping; the studio is paused while the
// thread is not running). A robot command is applied at the studio time of its arrival: the
// studio is first stepped to now, so a command is not quantised to the runner's last step.

#include "pamc/devices/Robot.h"
#include "pamc/devices/Tracker.h"
#include "pamc/devices/sim/SimulatedStudio.h"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>

namespace pamc::devices {

class SimulatedStudioRunner : public std::enable_shared_from_this<SimulatedStudioRunner> {
 public:
  explicit SimulatedStudioRunner(SimulatedStudioConfig config = {}, double time_scale = 1.0,
                                 double robot_state_rate_hz = 100.0, bool realtime_thread = false);
  ~SimulatedStudioRunner();
  SimulatedStudioRunner(const SimulatedStudioRunner&) = delete;
  SimulatedStudioRunner& operator=(const SimulatedStudioRunner&) = delete;

  std::shared_ptr<Tracker> tracker();
  std::shared_ptr<Robot> robot();

  template <typename F>
  auto withStudio(F&& f) {
    std::lock_guard lock(studio_mutex_);
    return f(studio_);
  }

  // The studio time at SteadyClock time steady_s while the thread runs (the mapping the runner
  // steps by); while it does not, the studio's paused time.
  double studioTimeAt(double steady_s) const;

 private:
  friend class SimulatedTracker;
  friend class SimulatedRobot;
  void startTracker(FrameHandler handler);
  void stopTracker();
  void startRobot(StateHandler handler);
  void stopRobot();
  void ensureThread();
  void stopThreadIfIdle();
  void run();
  // Caller holds studio_mutex_: steps the studio to the studio time of now (while running).
  void stepToNowLocked();
  // f(studio) at the studio time of now, under the lock: how robot commands reach the studio.
  template <typename F>
  auto withStudioNow(F&& f) {
    std::lock_guard lock(studio_mutex_);
    stepToNowLocked();
    return f(studio_);
  }
  DeviceStatus trackerStatus() const;
  DeviceStatus robotStatus() const;

  mutable std::mutex studio_mutex_;
  SimulatedStudio studio_;
  const double time_scale_;
  const double robot_period_s_;
  const bool realtime_thread_;
  // Under studio_mutex_: the clock mapping while the thread runs (studio time = studio_origin_s_
  // + (steady - steady_origin_s_) * time_scale_).
  bool clock_running_ = false;
  double steady_origin_s_ = 0.0, studio_origin_s_ = 0.0;

  std::mutex lifecycle_mutex_;            // start/stop of the thread
  std::thread thread_;
  std::atomic<bool> running_{false};

  mutable std::mutex handler_mutex_;      // held while a handler runs
  FrameHandler frame_handler_;
  StateHandler state_handler_;
  std::deque<double> frame_times_, state_times_;  // wall times of the last second, for rates
  std::optional<RobotState> latest_state_;
  double last_frame_age_ms_ = 0.0;
};

}  // namespace pamc::devices
