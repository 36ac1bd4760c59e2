#pragma once
// The teleoperation loop: tracker frames in, safety-governed joint targets out, on a thread of
// its own. Each tracker frame wakes the loop (and it wakes by itself every tracker period, so
// missing data is noticed); it runs one SafetyGovernor cycle, streams the newest target to the
// robot at the robot's rate, sends the immediate stop when the governor says so, and publishes
// its state and every halt for the app and the CLI.
//
//   TeleopLoop loop(tracker, robot, studio_config, X_WB);
//   loop.start();                  // starts both devices and the loop thread
//   loop.arm(); loop.engage(core::TeleopMode::Relative, 1.0);   // dead-man pressed
//   ... loop.status(), loop.takeHalts() ...
//   loop.release(); loop.stop();
//
// Threading: every public method may be called from any thread. Operator actions are queued
// and applied by the loop thread at its next cycle, except emergencyStop(), which also sends the
// robot's immediate stop from the caller's thread at once. The tracker handler only queues a
// copy of the frame; the loop runs one cycle per frame, in order, so a burst of late frames is
// caught up rather than skipped (a frame that finds the queue full counts as dropped).

#include "pamc/core/StudioConfig.h"
#include "pamc/core/teleop/SafetyGovernor.h"
#include "pamc/devices/Clock.h"
#include "pamc/devices/Robot.h"
#include "pamc/devices/Tracker.h"

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace pamc::devices {

struct TeleopStatus {
  core::TeleopState state = core::TeleopState::Disabled;
  std::string halt_reason;
  std::string notice;
  core::LimitUsage usage;
  std::optional<core::JointVector> last_command;  // the last joint target streamed
  std::optional<core::Pose> X_WC;                 // the newest gripper pose in W
  double cycle_rate_hz = 0.0;                     // governor cycles per second, last second
  std::uint64_t cycles = 0;
  std::uint64_t frames = 0;                       // tracker frames taken by the loop
  std::uint64_t dropped_frames = 0;               // lost because the queue was full
  std::uint64_t streamed = 0;                     // targets sent to the robot
  double last_latency_ms = 0.0;                   // frame arrival to target computed
};

struct HaltEvent {
  double t_s = 0.0;
  std::string reason;
};

class TeleopLoop {
 public:
  TeleopLoop(std::shared_ptr<Tracker> tracker, std::shared_ptr<Robot> robot, const core::StudioConfig& config,
             const core::Pose& X_WB, double robot_stream_rate_hz = 50.0,
             std::shared_ptr<const Clock> clock = std::make_shared<SteadyClock>());
  ~TeleopLoop();
  TeleopLoop(const TeleopLoop&) = delete;
  TeleopLoop& operator=(const TeleopLoop&) = delete;

  void start();
  void stop();

  void arm();
  void disarm();
  void engage(core::TeleopMode mode, double translation_scale);
  void release();
  void confirmAlignment();
  void emergencyStop();

  TeleopStatus status() const;
  std::vector<HaltEvent> takeHalts();
  // Every frame-arrival-to-target latency (ms) measured since the last call, for benchmarks.
  std::vector<double> takeLatencies();

 private:
  void run();
  void cycle(const std::optional<std::pair<TrackerFrame, double>>& frame);
  void post(std::function<void(core::SafetyGovernor&)> action);

  std::shared_ptr<Tracker> tracker_;
  std::shared_ptr<Robot> robot_;
  core::StudioConfig config_;
  std::shared_ptr<const Clock> clock_;
  const double stream_period_s_;
  const double idle_period_s_;  // the loop's own tick when no frame arrives
  core::SafetyGovernor governor_;  // touched by the loop thread only

  mutable std::mutex mutex_;       // guards everything below
  std::condition_variable wake_;
  static constexpr std::size_t kQueueCapacity = 64;
  std::deque<std::pair<TrackerFrame, double>> frames_;  // frame, arrival time
  std::deque<std::function<void(core::SafetyGovernor&)>> actions_;
  TeleopStatus status_;
  std::vector<HaltEvent> halts_;
  std::vector<double> latencies_;
  std::deque<double> cycle_times_;
  bool running_ = false;
  std::thread thread_;

  // Loop-thread state.
  std::optional<core::GripperInput> gripper_;
  double last_stream_s_ = -1e9;
  double last_ack_s_ = 0.0;
};

}  // namespace pamc::devices
