#pragma once
// A simulated Realman controller speaking the JSON/TCP protocol of devices.md, so the driver is
// tested against a socket: it answers get_current_arm_state with joints and the flange pose of
// its kinematic model, follows movej at v% of the joint speed limits (all joints arriving
// together) and reports arrival, follows movej_canfd targets, stops on set_arm_stop and
// set_arm_slow_stop, and keeps errors until clear_system_err. A movej target outside the joint
// limits is refused with 0x1002, a movej_canfd step of 10 degrees or more (or faster than the
// joint's limit) is ignored and reported as 0x1007. Commands are answered only when they end with
// "\r\n", as on the real controller.
//
// Test hooks: pretty-printed replies, replies cut into small writes, silence (connected but not
// answering), injected errors, dropping the clients, and the log of every command received in
// order (so a test can say "no joint target after the stop").
//
// Usage: FakeRealmanController c(FakeRealmanOptions{}); c.start(); then realman://127.0.0.1:PORT
// with PORT = c.port().
// Threading: one thread of its own; every method may be called from any thread.

#include "pamc/core/kinematics/SerialChain.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pamc::devices {

// One command as the controller received it.
struct ReceivedCommand {
  double t_s = 0.0;                 // arrival, seconds on std::chrono::steady_clock
  std::string name;                 // the "command" value, e.g. "movej_canfd", "set_arm_stop"
  std::vector<double> joints_rad;   // movej and movej_canfd: the target as received; else empty
};

struct FakeRealmanOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 0;              // 0: an ephemeral port, see port()
  std::string model = "rm65b";         // a core::robotModelByName name
  std::vector<double> initial_joints_rad;  // empty: a posture away from the singularities
  double step_s = 0.005;               // simulation period
  std::size_t command_log_limit = 100000;  // the oldest entries beyond this are dropped
  // A tool frame set on this controller (X_F_tool): the pose it reports is its model's flange pose
  // times this, as a controller with a tool configured does (identity: the flange itself).
  core::Pose reported_tool = core::Pose::Identity();
};

class FakeRealmanController {
 public:
  // Throws std::invalid_argument for an unknown model or initial joints of the wrong size.
  explicit FakeRealmanController(FakeRealmanOptions options);
  ~FakeRealmanController();
  FakeRealmanController(const FakeRealmanController&) = delete;
  FakeRealmanController& operator=(const FakeRealmanController&) = delete;

  void start();  // throws std::runtime_error when it cannot listen
  void stop();
  std::uint16_t port() const;

  std::vector<double> joints() const;
  int armError() const;
  bool moving() const;
  std::size_t commandsReceived() const;
  std::size_t stateRequests() const;
  std::size_t clientCount() const;
  // Mean interval between the last get_current_arm_state requests (s), 0 before two arrived.
  double meanStateRequestInterval() const;
  // Every command received (state polls included), oldest first, at most command_log_limit.
  std::vector<ReceivedCommand> commandLog() const;

  void setPretty(bool pretty);
  void setChunkSize(std::size_t bytes);  // 0: whole writes
  void setSilent(bool silent);           // keep the connection, answer nothing
  void injectError(int code);            // as if the controller detected it (stops motion)
  void sendRaw(const std::string& bytes);  // to every client, as is (garbage, broken replies)
  void dropClients();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pamc::devices
