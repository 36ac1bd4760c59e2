#include "StopSignals.h"

#include <atomic>
#include <chrono>
#include <iostream>
#include <thread>

namespace pamc::cli {

namespace {

// The signal that asked the command to end (0: none). The handler only stores it.
std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "stored from a signal handler");
extern "C" void onStopSignal(int signal) { g_stop_signal.store(signal); }

}  // namespace

StopSignals::StopSignals() {
  g_stop_signal.store(0);
  struct sigaction action {};
  action.sa_handler = onStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: a sleeping wait returns early
  sigaction(SIGINT, &action, &previous_int_);
  sigaction(SIGTERM, &action, &previous_term_);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &previous_int_, nullptr);
  sigaction(SIGTERM, &previous_term_, nullptr);
}

bool StopSignals::raised() const { return g_stop_signal.load() != 0; }

std::string StopSignals::name() const {
  const int signal = g_stop_signal.load();
  return signal == SIGTERM ? "SIGTERM" : signal == SIGINT ? "SIGINT" : "";
}

std::string sendStopWithRetry(devices::Robot& robot, devices::StopKind kind) {
  bool sent = robot.stopMotion(kind);
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  while (!sent && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    sent = robot.stopMotion(kind);
  }
  if (sent) return {};
  return std::string(kind == devices::StopKind::Slow ? "the slow stop" : "the stop") +
         " could not be sent: " + robot.status().last_error;
}

void slowStopAfterSignal(devices::Robot& robot, const StopSignals& signals, devices::EventLog* events,
                         const std::string& command) {
  const std::string unsent = sendStopWithRetry(robot, devices::StopKind::Slow);
  if (!unsent.empty()) std::cerr << "pamc-cli: " << command << ": " << unsent << '\n';
  if (events)
    events->record(devices::EventKind::Halt,
                   "interrupted (" + signals.name() + ")" + (unsent.empty() ? "" : "; " + unsent));
}

}  // namespace pamc::cli
