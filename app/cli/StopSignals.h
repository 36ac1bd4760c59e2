#pragma once
// SIGINT and SIGTERM for the pamc-cli commands that drive the robot (teleop, capture): while a
// StopSignals lives, either signal only records itself (the handler stores the number), and the
// command's loop sees raised() and stops the robot itself before exiting 130. The previous
// handlers come back when it is destroyed. One at a time per process.

#include "pamc/devices/EventLog.h"
#include "pamc/devices/Robot.h"

#include <csignal>
#include <string>

namespace pamc::cli {

class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  bool raised() const;
  // "SIGINT" or "SIGTERM" (the signal raised), empty when none.
  std::string name() const;

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

// Sends the stop; a link that is down for a moment (a reconnect) gets it once it is back, for up
// to 1 s. Returns empty when it was sent, else why it could not be.
std::string sendStopWithRetry(devices::Robot& robot, devices::StopKind kind);

// What a command that streams motion does once signals.raised(): the robot's slow stop (as
// sendStopWithRetry), a stop that could not be sent said on stderr ("pamc-cli: COMMAND: ..."),
// and the halt "interrupted (SIGINT)" in the event log when there is one. The caller then
// prints its halt line and exits 130.
void slowStopAfterSignal(devices::Robot& robot, const StopSignals& signals, devices::EventLog* events,
                         const std::string& command);

}  // namespace pamc::cli
