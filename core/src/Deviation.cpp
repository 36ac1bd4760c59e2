#include "pamc/core/Deviation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace pamc::core {

double positionDeviation(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
  return (p1 - p2).norm();
}

double attitudeDeviation(const Eigen::Quaterniond& q1, const Eigen::Quaterniond& q2) {
  const double dot = std::abs(q1.normalized().dot(q2.normalized()));
  return 2.0 * std::acos(std::clamp(dot, 0.0, 1.0));
}

Deviation deviationBetween(const Pose& X_A1, const Pose& X_A2) {
  return {positionDeviation(X_A1.translation(), X_A2.translation()),
          attitudeDeviation(quaternionOf(X_A1.linear()), quaternionOf(X_A2.linear()))};
}

Spread spreadOf(std::span<const double> values) {
  if (values.empty()) throw std::invalid_argument("spreadOf: no values");
  const double n = static_cast<double>(values.size());
  Spread s;
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / n;
  if (values.size() > 1) {
    double ss = 0.0;
    for (double v : values) ss += (v - s.mean) * (v - s.mean);
    s.std = std::sqrt(ss / (n - 1.0));
  }
  s.cv = s.mean != 0.0 ? s.std / s.mean : std::numeric_limits<double>::quiet_NaN();
  return s;
}

}  // namespace pamc::core
