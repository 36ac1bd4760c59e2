#include "pamc/core/teleop/JointHistory.h"

#include <algorithm>

namespace pamc::core {

void JointHistory::add(double t_s, const JointVector& joints) {
  if (!states_.empty() && (t_s < states_.back().first - 0.1 || states_.back().second.size() != joints.size()))
    states_.clear();
  if (!states_.empty() && t_s < states_.back().first) return;  // out of order by a little: left out
  if (!states_.empty() && t_s == states_.back().first) {
    states_.back().second = joints;
  } else {
    states_.emplace_back(t_s, joints);
  }
  while (states_.size() > 2 && states_.front().first < t_s - span_s_) states_.pop_front();
}

std::optional<JointVector> JointHistory::at(double t_s) const {
  if (states_.empty() || t_s < states_.front().first) return std::nullopt;
  if (t_s >= states_.back().first) {
    if (t_s - states_.back().first > max_extrapolation_s_) return std::nullopt;
    return states_.back().second;
  }
  const auto after = std::upper_bound(states_.begin(), states_.end(), t_s,
                                      [](double t, const auto& state) { return t < state.first; });
  const auto before = std::prev(after);
  const double span = after->first - before->first;
  const double s = span > 0.0 ? (t_s - before->first) / span : 1.0;
  return JointVector(before->second + s * (after->second - before->second));
}

std::optional<JointVector> JointHistory::extrapolatedAt(double t_s, double max_ahead_s) const {
  if (states_.empty() || t_s < states_.front().first) return std::nullopt;
  if (t_s < states_.back().first) return at(t_s);
  const auto& [t1, q1] = states_.back();
  if (states_.size() < 2) return q1;
  const auto& [t0, q0] = states_[states_.size() - 2];
  const double interval = t1 - t0;
  if (!(interval > 0.0)) return q1;
  const double ahead = std::min({t_s - t1, interval, std::max(0.0, max_ahead_s)});
  return JointVector(q1 + (ahead / interval) * (q1 - q0));
}

std::optional<double> JointHistory::newestTime() const {
  if (states_.empty()) return std::nullopt;
  return states_.back().first;
}

}  // namespace pamc::core
