#include "pamc/devices/takes/TakeRecorder.h"

#include "pamc/devices/EventLog.h"

namespace pamc::devices {

void TakeRecorder::start() {
  std::lock_guard lock(mutex_);
  take_ = core::Take{};
  take_.robot_model = robot_model_;
  take_.interpolation = core::TakeInterpolation::Linear;
  take_.created = utcNowWithMilliseconds();
  recording_ = true;
}

void TakeRecorder::add(double t_s, const core::JointVector& joints) {
  std::lock_guard lock(mutex_);
  if (!recording_ || !joints.allFinite()) return;
  if (take_.points.empty()) t0_ = t_s;
  const double t = t_s - t0_;
  if (!take_.points.empty() && !(t > take_.points.back().t_s)) return;
  take_.points.push_back({t, joints});
}

bool TakeRecorder::recording() const {
  std::lock_guard lock(mutex_);
  return recording_;
}

std::size_t TakeRecorder::points() const {
  std::lock_guard lock(mutex_);
  return take_.points.size();
}

core::Take TakeRecorder::finish(const std::string& name) {
  std::lock_guard lock(mutex_);
  recording_ = false;
  take_.name = name;
  return take_;
}

}  // namespace pamc::devices
