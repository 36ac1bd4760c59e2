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
// and applied by the loop thread at its next cycle, except emergencyStop(), which latches at
// once (no target is streamed after it) and sends the robot's immediate stop from the caller's
// thread, and heartbeat(), an atomic store. The tracker handler only queues a copy of the frame.
// The loop's thread asks for real-time scheduling (SCHED_FIFO, low priority) for a steady stream;
// TeleopStatus::realtime_thread says whether it was granted.
//
// Newest frame wins: each cycle takes every frame queued since the last one, keeps the newest
// sighting of each body (bodies may arrive in separate messages with their own timestamps, and
// each is judged by its own age), and runs one governor cycle on that: after a stall old frames
// are never replayed as motion (they count as skipped_frames).
//
// Inputs are conditioned before the governor: the reference W, which is static, is averaged
// (core::ReferenceFilter, re-latched when it really moves) instead of passing its per-frame noise
// into every gripper pose, and the gripper pose goes through core::GripperFilter
// (kGripperFilterWindowS, kGripperFilterFollowHz). The drift watchdog compares each tracked robot body with the robot's
// joints at that frame's acquisition time (core::JointHistory of the robot's states), waiting for
// the next robot state when needed. Both devices' timestamps are mapped onto the loop's clock by
// the smallest arrival delay seen (let grow by 1 ms/s to follow clock drift): a state or frame
// that arrives late under load is still placed at its measurement time; what stays unknown is
// each device's constant delay below that minimum (about the tracker's latency, 4 ms in the
// simulated studio), which the watchdog's drift_timing_ms allowance covers.

#include "pamc/core/StudioConfig.h"
#include "pamc/core/teleop/JointHistory.h"
#include "pamc/core/teleop/PoseFilters.h"
#include "pamc/core/teleop/SafetyGovernor.h"
#include "pamc/core/safety/CollisionModel.h"
#include "pamc/devices/Clock.h"
#include "pamc/devices/EventLog.h"
#include "pamc/devices/Robot.h"
#include "pamc/devices/Tracker.h"
#include "pamc/devices/teleop/EstopLatch.h"

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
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
  std::uint64_t skipped_frames = 0;               // passed over because a newer frame had arrived
  std::uint64_t streamed = 0;                     // targets sent to the robot
  double last_latency_ms = 0.0;                   // frame arrival to target computed
  std::uint64_t reference_relatches = 0;          // the reference W seen to move (re-latched)
  std::uint64_t drift_checks = 0;                 // tracked robot bodies judged by the watchdog
  bool reduced_speed = true;                      // camera speed capped at safety.reduced_speed_mm_s
  std::optional<core::Clearance> clearance;       // of the last target streamed (collision model)
  // Why teleoperation cannot engage now (a body missing or stale, the controller's pose against
  // the model's), empty when it can.
  std::string engage_blocker;
  bool realtime_thread = false;  // the loop's thread got real-time scheduling (raiseThisThreadToRealtime)
};

// One tracker frame's way through the loop (ms): arrival to the loop thread taking it, and from
// there to its target computed (and, when streamed is set, sent to the robot). frame_age_ms is
// the frame's age when its target was done, from its acquisition mapped onto the loop's clock
// (so it includes late deliveries, but not the tracker's constant latency).
struct LatencySample {
  double wait_ms = 0.0;
  double compute_ms = 0.0;
  double frame_age_ms = 0.0;
  bool streamed = false;
  double total() const { return wait_ms + compute_ms; }
};

struct HaltEvent {
  double t_s = 0.0;
  std::string reason;
};

class TeleopLoop {
 public:
  // The gripper input filter (core::GripperFilter): fit window and follower frequency.
  static constexpr double kGripperFilterWindowS = 0.2;
  // Chosen on the simulated studio's smooth figure of eight (TeleopTrackingTest): shorter windows
  // or faster followers let tracker jitter reach the joint-acceleration cap, slower ones lag.
  static constexpr double kGripperFilterFollowHz = 8.0;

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
  // Latches first (no target is streamed after this call begins), then sends the robot's
  // immediate stop from the caller's thread.
  void emergencyStop();
  // The dead-man heartbeat: while the operator holds engage, call at 20 Hz or more (engage()
  // counts as one). Without one for safety.deadman_timeout_ms the loop releases by itself.
  void heartbeat();
  // Reduced-speed mode: the camera at most safety.reduced_speed_mm_s. On at the first
  // engagement after start(); the operator may switch it off and on.
  void setReducedSpeed(bool on);
  // Where every arm, disarm, engage, release, halt and e-stop is recorded (none by default).
  void setEventLog(std::shared_ptr<EventLog> log);
  // Called on the loop thread with every joint target the robot accepted and the loop's time
  // of it (TakeRecorder keeps them as a take); none by default. Must be quick.
  void setTargetObserver(std::function<void(double t_s, const core::JointVector& joints)> observer);

  TeleopStatus status() const;
  std::vector<HaltEvent> takeHalts();
  // The frames' latencies measured since the last call, for benchmarks: the newest
  // kLatenciesKept when nobody asks (the app and the CLI never do), so memory stays bounded.
  std::vector<LatencySample> takeLatencies();

 private:
  using Action = std::function<void(core::SafetyGovernor&)>;
  // The newest sighting of one tracker body: its pose in K and its acquisition time on the
  // tracker's clock and mapped onto the loop's.
  struct Sighting {
    core::Pose X_KBody;
    double device_t_s = 0.0;
    double t_s = 0.0;
  };
  using QueuedFrame = std::pair<TrackerFrame, double>;  // frame, arrival time

  void run();
  void cycle(std::vector<QueuedFrame>& frames);
  void ingest(const QueuedFrame& frame, std::optional<std::string>& reference_moved, bool& relatched);
  std::string engageBlocker(double now, const std::optional<RobotState>& state, const core::GovernorOutput& out) const;
  void post(Action action);
  void record(EventKind kind, const std::string& detail);

  std::shared_ptr<Tracker> tracker_;
  std::shared_ptr<Robot> robot_;
  core::StudioConfig config_;
  std::shared_ptr<const Clock> clock_;
  const double stream_period_s_;
  const double idle_period_s_;  // the loop's own tick when no frame arrives
  core::SafetyGovernor governor_;  // touched by the loop thread only

  // Maps a device timestamp onto the loop's clock: the smallest arrival delay seen.
  struct ClockOffset {
    std::optional<double> offset_s;
    double updated_s = 0.0;
    double map(double device_t_s, double arrival_s);
  };
  mutable std::mutex states_mutex_;  // guards the two below (filled on the robot's thread)
  core::JointHistory robot_states_;  // measurement times on the loop's clock
  ClockOffset robot_clock_;

  // Set from any thread without the lock: the dead-man's last refresh on the loop's clock, and
  // the e-stop latch (a target is streamed only while it is open).
  std::atomic<double> heartbeat_s_{-1e300};
  EstopLatch estop_latch_;

  mutable std::mutex mutex_;       // guards everything below
  std::condition_variable wake_;
  static constexpr std::size_t kQueueCapacity = 64;
  std::vector<QueuedFrame> frames_;
  std::vector<Action> actions_;
  TeleopStatus status_;
  std::vector<HaltEvent> halts_;
  std::shared_ptr<EventLog> events_;
  std::function<void(double, const core::JointVector&)> target_observer_;
  static constexpr std::size_t kLatenciesKept = 1 << 16;
  std::deque<LatencySample> latencies_;
  std::deque<double> cycle_times_;
  bool running_ = false;
  std::thread thread_;

  // Loop-thread state.
  std::vector<Action> actions_now_;
  std::vector<QueuedFrame> frames_now_;
  std::optional<std::string> arm_refusal_;         // why the last arm() was refused
  core::ReferenceFilter reference_filter_;
  ClockOffset tracker_clock_;
  std::map<std::string, Sighting> sightings_;
  std::deque<std::pair<double, core::Pose>> pending_bodies_;  // acquisition (loop clock), X_WM
  std::optional<core::GripperInput> gripper_;
  double next_stream_s_ = -1e9;  // when the next target may be streamed
  double last_ack_s_ = 0.0;
};

}  // namespace pamc::devices
