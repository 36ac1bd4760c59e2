#pragma once
// The camera pose out to a render engine as FreeD D1 over UDP (core/output/FreeD.h for the
// packet): at a steady rate (outputs.freed.rate_hz, 50 Hz by default, 25-100) whatever the
// robot's state rate, on a thread of its own scheduled on absolute deadlines (tick k at
// start + k / rate; a tick missed by more than a period is skipped, never sent late in a burst),
// with a real-time scheduling class when the system allows it (FreedOutputOptions).
//
// At every tick t (the steady clock), the pose is the camera's at t - delay_ms (delay_ms lines
// the tracking up with the video, which arrives later): the joints the robot reported are
// interpolated to that instant, or, when it is newer than the newest state, carried on along the
// last two states for at most one state interval (max_extrapolation_s at most) and held there;
// then X_ST = X_WS^-1 * X_WB * X_BF(q) * X_FT. Robot states are mapped to the steady clock by
// the smallest delay seen between a state's t_s and its arrival, so a robot on another clock
// works too. Give delay_ms at least one state interval to interpolate only.
//
// Nothing is sent, and status().idle_reason says why, while: the output is off, the robot is not
// connected, it has reported no state yet, its newest state is older than stale_after_s, its
// joints do not fit the model, or no calibration (X_WB) is active. A failing send is counted and
// its reason kept in status().last_error; the output carries on (UDP has no connection).
//
// Usage:
//   FreedOutput out(robot, chain, config.X_FT, {config.freed});
//   out.setCalibration(result.X_WB);
//   robot->start([&](const RobotState& s) { out.addState(s); });   // or let it poll latestState()
//   out.start();  ...  out.stop();
// Threading: every method may be called from any thread; the packet observer runs on the
// output's thread and must be quick.

#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/core/output/FreeD.h"
#include "pamc/devices/Robot.h"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace pamc::devices {

struct FreedOutputOptions {
  core::FreedOutputConfig freed;      // destination, camera id, rate, studio frame, delay
  double stale_after_s = 0.5;         // robot states older than this: nothing is sent
  double max_extrapolation_s = 0.05;  // beyond the newest state, at most this far ahead
  // Ask for a real-time scheduling class (SCHED_FIFO, a low priority) for the output's thread, as
  // audio and video outputs do: on a loaded machine an ordinary thread wakes late. Without the
  // permission (CAP_SYS_NICE or an rtprio limit) it runs as an ordinary thread, and says so.
  bool realtime_thread = true;
};

struct FreedOutputStatus {
  bool on = false;                   // start() succeeded and stop() has not been called
  bool sending = false;              // the latest tick sent a packet
  std::string idle_reason;           // why the latest tick sent nothing (empty while sending)
  std::string destination;           // "host:port"
  int camera_id = 0;
  double rate_hz = 0.0;              // configured
  double measured_rate_hz = 0.0;     // packets sent over the last second
  std::uint64_t packets_sent = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t skipped_ticks = 0;   // deadlines missed by more than a period
  bool realtime_thread = false;      // the thread got the real-time scheduling it asked for
  std::string last_error;            // the latest failure to send or to open the socket
  std::optional<core::Pose> X_ST;    // the camera pose in the latest packet sent
};

// The pose of the camera at one tick, for the observer: what went out and for which instant.
struct FreedSample {
  double t_sent_s = 0.0;     // steady clock, seconds
  double t_pose_s = 0.0;     // the instant the pose describes (t_sent_s - delay), steady clock
  core::Pose X_ST;
  core::FreedPacket packet{};
};

class FreedOutput {
 public:
  // robot: its status and (polled every tick) latestState(); may be null for a caller that
  // feeds states through addState() and sets the link through setRobotConnected().
  FreedOutput(std::shared_ptr<Robot> robot, core::SerialChain chain, core::Pose X_FT, FreedOutputOptions options);
  ~FreedOutput();
  FreedOutput(const FreedOutput&) = delete;
  FreedOutput& operator=(const FreedOutput&) = delete;

  void setCalibration(std::optional<core::Pose> X_WB);
  // Without a Robot: whether the robot is connected (with one, its status() says).
  void setRobotConnected(bool connected);
  // A state as the robot reported it; cheap, from any thread (the robot's handler).
  void addState(const RobotState& state);
  // Opens the socket and starts the thread; false with status().last_error when the destination
  // cannot be used (unresolvable host). Starting a running output does nothing and returns true.
  bool start();
  void stop();
  FreedOutputStatus status() const;
  void setObserver(std::function<void(const FreedSample&)> observer);

  // The camera pose X_ST at steady-clock instant t_s (delay already applied by the caller), or
  // nullopt with the reason in *why: the computation each tick uses.
  std::optional<core::Pose> cameraPoseAt(double t_s, std::string* why);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pamc::devices
