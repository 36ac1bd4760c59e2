#pragma once
// Ctrl-C for commands that move the robot (teleop, take play): while a StopSignals lives,
// SIGINT and SIGTERM only set a flag (no SA_RESTART, so a sleeping wait returns early) and the
// command polls raised(); the previous handlers come back when it goes. Then the command stops
// the robot with sendSlowStop(), prints {"t": s, "halt": "interrupted"} and exits 130
// (frames-and-formats.md).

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
  // "SIGINT" or "SIGTERM" once raised.
  const char* name() const;

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

// The robot's slow stop; a link that is down for a moment (a reconnect) gets it once it is back,
// tried for 1 s. Empty when it was sent, else why it could not be.
std::string sendSlowStop(devices::Robot& robot);

}  // namespace pamc::cli
