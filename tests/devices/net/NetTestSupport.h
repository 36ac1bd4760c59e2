#pragma once
// Waiting helpers for the socket tests: poll a condition with a generous limit, so a slow shared
// machine makes a test slower, not flaky.

#include <chrono>
#include <functional>
#include <thread>

namespace pamc::devices::testing {

inline bool waitFor(const std::function<bool()>& condition, double timeout_s = 5.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return condition();
}

inline double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace pamc::devices::testing
