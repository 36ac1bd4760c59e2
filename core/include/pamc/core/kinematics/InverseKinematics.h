#pragma once
// Inverse kinematics for a SerialChain: the joint angles that put the flange at a target pose.
//
// A damped least-squares (Levenberg-Marquardt) iteration starts from the seed, normally the
// robot's current joints, and projects every step onto the joint limits, so the answer it finds
// is the one the arm reaches by the shortest joint motion. When that fails it restarts from a few
// seeded pseudo-random postures and keeps the converged solution nearest to the seed; joints whose
// range exceeds a full turn are wrapped to the equivalent angle nearest the seed. A target that
// cannot be met is a normal outcome, reported in IkResult::status with a sentence, never thrown.

#include "pamc/core/kinematics/SerialChain.h"

#include <cstdint>
#include <string>
#include <string_view>

namespace pamc::core {

enum class IkStatus {
  Success,
  Unreachable,   // beyond the arm's reach, or no posture within the limits meets the target
  Singular,      // the iteration stalled at a singular posture
  JointLimits,   // the iteration stalled against a joint limit
  InvalidInput,  // seed of the wrong size, non-finite target or seed
};
std::string_view ikStatusName(IkStatus status);

struct IkOptions {
  int max_iterations = 100;          // per attempt
  int restarts = 8;                  // extra attempts from pseudo-random postures when the seed fails
  double position_tolerance_mm = 1e-9;
  double rotation_tolerance_rad = 1e-11;
  double initial_damping = 1e-3;     // lambda, relative to the squared length scale
  std::uint64_t restart_seed = 1;    // restarts are deterministic
};

struct IkResult {
  IkStatus status = IkStatus::InvalidInput;
  JointVector joints;                // the solution (Success) or the best posture found
  double position_error_mm = 0.0;    // remaining error of joints
  double rotation_error_rad = 0.0;
  int iterations = 0;                // over all attempts
  std::string message;               // empty on success
  bool ok() const { return status == IkStatus::Success; }
};

IkResult solveInverseKinematics(const SerialChain& chain, const Pose& X_BF_target,
                                const JointVector& seed, const IkOptions& options = {});

}  // namespace pamc::core
