#pragma once
// Plays a take (core::Take) on the robot through the same safety governor as teleoperation, on
// a thread of its own, one governor cycle per robot period (50 Hz by default):
//
//   TakePlayer player(robot, studio_config, take);
//   player.start();                                   // starts the robot's state stream
//   if (auto why = player.play({.speed = 1.5, .loops = 2}); !why.empty()) ...  // refused: nothing moved
//   while (!player.finished()) { player.heartbeat(); ... player.status() ... }
//   player.stop();
//
// play() stands for the operator's confirmation of the move to the start. Then:
//   1. to start: a smooth path (core::smoothTake) from where the arm is to the take's first
//      point, at the reduced speed (the governor's reduced-speed mode, the path timed so that the
//      camera stays within safety.reduced_speed_mm_s and the joints within half their caps);
//   2. settling: the first point held until the robot reports it within kStillToleranceDeg for
//      kStillTimeS (kSettleTimeoutS at most, else it halts);
//   3. playing: the take's posture at take time (now - start) * speed each cycle, through
//      SafetyGovernor::cycleJoints (e-stop latch, robot faults, dead-man, joint limits, speed and
//      acceleration caps, collisions), reduced-speed mode off (the take was checked against the
//      full caps); after each loop but the last, back to 1 when the take ends elsewhere than it
//      starts; after the last, the last point is held until the commanded velocity is zero, and
//      the play is done with the arm stopped there.
// play() refuses before any motion when the speed is outside [0.1, 4], loops < 1, or the take
// at that speed breaks a cap (core::takeLimitBreak), saying the fastest factor that fits; and
// when the governor would hold the move to the start, or back to it between loops, on the way (a
// joint limit or its margin, a singular posture at safety.singularity_stop_condition, a keep-out
// box, the floor or the arm itself within min_clearance_mm), naming the move, the time into it
// and the posture.
// The dead-man: while playing, heartbeat() at 20 Hz or more; a lapse halts the play.
//
// Threading: every public method may be called from any thread. The player's thread asks for
// real-time scheduling (SCHED_FIFO, low priority) for a steady stream; status() says whether it
// was granted. emergencyStop() latches at once
// (no target is streamed after it begins) and sends the immediate stop from the caller's thread.
// Events of kind take (and halt, estop) go to the event log as they happen.

#include "pamc/core/StudioConfig.h"
#include "pamc/core/takes/Take.h"
#include "pamc/core/teleop/SafetyGovernor.h"
#include "pamc/devices/Clock.h"
#include "pamc/devices/EventLog.h"
#include "pamc/devices/Robot.h"
#include "pamc/devices/teleop/EstopLatch.h"
#include "pamc/devices/teleop/TeleopLoop.h"

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace pamc::devices {

enum class TakePhase { Idle, ToStart, Settling, Playing, Done, Halted, Stopped };
std::string_view takePhaseName(TakePhase phase);

struct TakePlayOptions {
  double speed = 1.0;  // 0.1 to 4: take time runs this much faster than real time
  int loops = 1;
};

struct TakePlayStatus {
  TakePhase phase = TakePhase::Idle;
  core::TeleopState state = core::TeleopState::Disabled;  // the governor's
  int loop = 0;                  // 1-based while playing
  double take_t_s = 0.0;         // take time of the last target while playing
  double progress = 0.0;         // 0 to 1 over all loops
  std::string halt_reason;       // set when halted
  std::string notice;            // the governor's, when a target was held or limited
  std::uint64_t streamed = 0;    // targets sent to the robot
  bool realtime_thread = false;  // the player's thread got real-time scheduling (raiseThisThreadToRealtime)
};

// One target sent to the robot, for tests and benchmarks (called on the player's thread; must be
// quick): when, the phase, the loop and take time while playing, the target, the robot's
// measured joints that cycle.
struct StreamedTarget {
  double t_s = 0.0;
  TakePhase phase = TakePhase::Idle;
  int loop = 0;
  double take_t_s = 0.0;
  core::JointVector joints;
  core::JointVector measured;
};

class TakePlayer {
 public:
  static constexpr double kStillToleranceDeg = 0.1;
  static constexpr double kStillTimeS = 0.3;
  static constexpr double kSettleTimeoutS = 5.0;
  // The move to the start: joints at this fraction of their caps.
  static constexpr double kToStartJointFraction = 0.5;
  // The end of a loop: the commanded posture this near the last point, this slow.
  static constexpr double kEndToleranceDeg = 0.001;
  static constexpr double kEndSpeedDegS = 0.05;
  // Not there by then (the governor held a step on the way): the play halts, saying why.
  static constexpr double kEndTimeoutS = 3.0;

  // Throws core::InputError when the take is invalid or not for the configured robot model, or
  // when X_WB (the calibration) is missing while a keep-out box is in the world frame.
  TakePlayer(std::shared_ptr<Robot> robot, const core::StudioConfig& config, core::Take take,
             const std::optional<core::Pose>& X_WB = std::nullopt, double robot_stream_rate_hz = 50.0, std::shared_ptr<const Clock> clock = std::make_shared<SteadyClock>());
  ~TakePlayer();
  TakePlayer(const TakePlayer&) = delete;
  TakePlayer& operator=(const TakePlayer&) = delete;

  const core::Take& take() const { return take_; }
  // The figures against this studio's caps and camera mount (core::takeFigures).
  const core::TakeFigures& figures() const { return figures_; }
  // Why the take cannot be played at this speed, naming the cap and the fastest factor that
  // fits; empty when it can.
  std::string refusal(double speed) const;

  void start();
  void stop();  // ends the thread and the robot's state stream (a play still running is stopped first)

  // The operator confirmed: go to the start, then play. Returns the refusal (and nothing moves)
  // or empty.
  std::string play(const TakePlayOptions& options);
  // The operator's stop: the play ends where it is with a controlled stop (phase Stopped).
  void stopPlay(const std::string& why = "stopped by the operator");
  void emergencyStop();
  void heartbeat();
  void setEventLog(std::shared_ptr<EventLog> log);
  void setStreamObserver(std::function<void(const StreamedTarget&)> observer);

  TakePlayStatus status() const;
  bool finished() const;  // done, halted or stopped
  std::vector<HaltEvent> takeHalts();

 private:
  using Action = std::function<void()>;
  void run();
  void cycle();
  void post(Action action);
  void record(EventKind kind, const std::string& detail);
  void beginToStart(double now, const core::JointVector& from);
  void finish(TakePhase phase, const std::string& detail);

  std::shared_ptr<Robot> robot_;
  core::StudioConfig config_;
  core::Take take_;
  core::SerialChain chain_;
  core::TakePath path_;
  core::TakeFigures figures_;
  std::shared_ptr<const Clock> clock_;
  const double period_s_;
  core::SafetyGovernor governor_;  // the player thread's

  std::atomic<double> heartbeat_s_{-1e300};
  EstopLatch estop_latch_;

  mutable std::mutex mutex_;  // guards what follows
  std::condition_variable wake_;
  std::vector<Action> actions_;
  TakePlayStatus status_;
  std::vector<HaltEvent> halts_;
  std::shared_ptr<EventLog> events_;
  std::function<void(const StreamedTarget&)> observer_;
  bool running_ = false;
  std::thread thread_;

  // Player-thread state.
  TakePhase phase_ = TakePhase::Idle;
  TakePlayOptions options_;
  std::optional<core::TakePath> to_start_;
  double phase_t0_ = 0.0;       // when the current phase began
  double still_since_ = -1.0;   // settling: since when the robot is within tolerance
  int loop_ = 0;
  bool ending_ = false;         // past the take's end: coming to rest at its last point
  double ending_since_ = 0.0;
  double take_t_ = 0.0;
  std::uint64_t streamed_ = 0;
  double last_ack_s_ = 0.0;
  // The governor's last command, its time and its velocity (for the stop at the end).
  core::JointVector last_joints_, last_velocity_;
  double last_command_t_ = 0.0;
};

}  // namespace pamc::devices
