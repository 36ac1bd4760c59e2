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
                                 double robot_state_rate_hz = 100.0);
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
  DeviceStatus trackerStatus() const;
  DeviceStatus robotStatus() const;

  mutable std::mutex studio_mutex_;
  SimulatedStudio studio_;
  const double time_scale_;
  const double robot_period_s_;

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
