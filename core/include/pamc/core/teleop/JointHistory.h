#pragma once
// The robot's recent joint states on one clock, so that a tracker frame can be compared with the
// robot where it was when the frame was acquired rather than with whatever state came last (the
// drift watchdog: under load the newest state lags a moving arm and looks like drift).
//
//   JointHistory h;  h.add(t_state, q);  ...  if (auto q = h.at(t_frame)) compare(*q);
//
// at(t) interpolates linearly between the two states around t; for t newer than every state it
// answers only while the newest is at most max_extrapolation_s older than t (none: wait for the
// next state), and for t older than every state it answers nothing.

#include "pamc/core/kinematics/SerialChain.h"

#include <deque>
#include <optional>

namespace pamc::core {

class JointHistory {
 public:
  explicit JointHistory(double span_s = 1.0, double max_extrapolation_s = 0.002)
      : span_s_(span_s), max_extrapolation_s_(max_extrapolation_s) {}

  // States must come in time order: one older than the newest is left out, and one more than
  // 0.1 s older (a clock that restarted) starts the history again.
  void add(double t_s, const JointVector& joints);
  std::optional<JointVector> at(double t_s) const;
  // As at() inside the history; for t newer than every state it goes on along the last two
  // states' joint velocity, for at most one interval between them and at most max_ahead_s, and
  // holds there (the camera output, which must give a pose at every output instant).
  std::optional<JointVector> extrapolatedAt(double t_s, double max_ahead_s) const;
  std::optional<double> newestTime() const;
  void clear() { states_.clear(); }
  std::size_t size() const { return states_.size(); }

 private:
  double span_s_, max_extrapolation_s_;
  std::deque<std::pair<double, JointVector>> states_;
};

}  // namespace pamc::core
