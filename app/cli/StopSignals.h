#pragma once
// SIGINT and SIGTERM for the pamc-cli commands that run until told to stop (teleop,
// track-camera): while a StopSignals lives, either signal only raises a flag that the command's
// loop polls (the handler stores one int, nothing else); the previous handlers come back after.
// The handler is installed without SA_RESTART, so a sleeping wait returns early.
//
// Usage: const StopSignals signals; while (!signals.raised()) { ... }
// Threading: one instance at a time, created and destroyed on the main thread.

#include <csignal>

namespace pamc::cli {

class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  bool raised() const { return signal() != 0; }
  int signal() const;  // SIGINT, SIGTERM, or 0 while neither came

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

}  // namespace pamc::cli
