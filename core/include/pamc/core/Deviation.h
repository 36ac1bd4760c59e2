#pragma once
// How far apart two calibrations are, and the statistics of repeated calibrations: the paper's
// equations (6) and (7), then mean, standard deviation and coefficient of variation.

#include "pamc/core/Geometry.h"

#include <span>

namespace pamc::core {

struct Deviation {
  double position_mm = 0.0;   // eq. (6): dp = |p1 - p2|
  double rotation_rad = 0.0;  // eq. (7): dtheta = 2 acos(|q1 . q2|)
};

// Equation (6).
double positionDeviation(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2);
// Equation (7), with |.| taking care of q and -q and the argument clamped to [0, 1]. Its
// resolution near zero is about 1e-8 rad (acos of a rounded dot product).
double attitudeDeviation(const Eigen::Quaterniond& q1, const Eigen::Quaterniond& q2);
// Both, between two poses (typically two X_WB).
Deviation deviationBetween(const Pose& X_A1, const Pose& X_A2);

struct Spread {
  double mean = 0.0;
  double std = 0.0;  // sample standard deviation (n - 1); 0 for fewer than two values
  double cv = 0.0;   // std / mean; NaN when the mean is 0
};

// Requires at least one value.
Spread spreadOf(std::span<const double> values);

}  // namespace pamc::core
