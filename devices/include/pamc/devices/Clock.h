#pragma once
// Monotonic time in seconds. Devices and the teleoperation loop take their time from a Clock so
// that tests can run simulated time deterministically.
// Threading: now() may be called from any thread.

#include <atomic>
#include <chrono>

namespace pamc::devices {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual double now() const = 0;
};

class SteadyClock final : public Clock {
 public:
  double now() const override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }
};

// Time that moves only when told to.
class ManualClock final : public Clock {
 public:
  double now() const override { return t_.load(); }
  void set(double t_s) { t_.store(t_s); }
  void advance(double dt_s) { t_.store(t_.load() + dt_s); }

 private:
  std::atomic<double> t_{0.0};
};

}  // namespace pamc::devices
