#pragma once
// Keeps the joint targets teleoperation streams as a take (linear interpolation): hooked into
// TeleopLoop::setTargetObserver, which calls add() on the loop thread for every target sent.
//
//   auto recorder = std::make_shared<TakeRecorder>("rm65b");
//   loop.setTargetObserver([recorder](double t, const core::JointVector& q) { recorder->add(t, q); });
//   recorder->start();  ...  core::Take take = recorder->finish("dolly left");
//
// Threading: every method may be called from any thread.

#include "pamc/core/takes/Take.h"

#include <mutex>
#include <string>

namespace pamc::devices {

class TakeRecorder {
 public:
  explicit TakeRecorder(std::string robot_model) : robot_model_(std::move(robot_model)) {}
  void start();  // forgets what was kept, and keeps from now on
  void add(double t_s, const core::JointVector& joints);  // ignored unless recording; t must increase
  bool recording() const;
  std::size_t points() const;
  // Stops keeping and returns the take: times from the first target, created now (UTC). Fewer
  // than two targets make an invalid take (validateTake says so when it is written).
  core::Take finish(const std::string& name);

 private:
  mutable std::mutex mutex_;
  std::string robot_model_;
  bool recording_ = false;
  core::Take take_;
  double t0_ = 0.0;
};

}  // namespace pamc::devices
