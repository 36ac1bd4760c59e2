#pragma once
// Joint vectors for the kinematics and safety tests: written in degrees, or drawn uniformly
// within a chain's joint limits from a seeded generator.

#include "pamc/core/Units.h"
#include "pamc/core/kinematics/SerialChain.h"

#include <initializer_list>
#include <random>

namespace pamc::testing {

// {10, -20, ...} in degrees as a JointVector in radians.
inline core::JointVector degrees(std::initializer_list<double> values) {
  core::JointVector q(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double v : values) q[i++] = v * core::kRadPerDeg;
  return q;
}

// A posture drawn uniformly inside every joint's limits.
inline core::JointVector randomJoints(const core::SerialChain& chain, std::mt19937_64& rng) {
  core::JointVector q(chain.dof());
  for (int i = 0; i < chain.dof(); ++i) {
    const core::DhJoint& j = chain.joints()[static_cast<std::size_t>(i)];
    q[i] = std::uniform_real_distribution<double>(j.min_rad, j.max_rad)(rng);
  }
  return q;
}

}  // namespace pamc::testing
