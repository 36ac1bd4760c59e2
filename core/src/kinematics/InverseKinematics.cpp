#include "pamc/core/kinematics/InverseKinematics.h"

#include <Eigen/Cholesky>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>

namespace pamc::core {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct Residual {
  Eigen::Matrix<double, 6, 1> e;  // [position mm; rotation rad * length scale]
  double position_mm = 0.0;
  double rotation_rad = 0.0;
  double cost() const { return e.squaredNorm(); }
};

Residual residualOf(const SerialChain& chain, const Pose& X_BF_target, const JointVector& q) {
  const Pose X_BF = chain.forward(q);
  Residual r;
  const Eigen::Vector3d dp = X_BF_target.translation() - X_BF.translation();
  const Eigen::Vector3d dr = logSO3(X_BF_target.linear() * X_BF.linear().transpose());
  r.e << dp, dr * chain.lengthScaleMm();
  r.position_mm = dp.norm();
  r.rotation_rad = dr.norm();
  return r;
}

struct Attempt {
  JointVector q;
  Residual residual;
  bool converged = false;
  int iterations = 0;
};

bool converged(const Residual& r, const IkOptions& o) {
  return r.position_mm <= o.position_tolerance_mm && r.rotation_rad <= o.rotation_tolerance_rad;
}

// Levenberg-Marquardt on the pose residual, each step projected onto the joint limits.
Attempt descend(const SerialChain& chain, const Pose& X_BF_target, JointVector q, const IkOptions& o) {
  const double L2 = chain.lengthScaleMm() * chain.lengthScaleMm();
  const double lambda_min = 1e-14 * L2, lambda_max = 1e8 * L2;
  double lambda = o.initial_damping * L2;
  Attempt a;
  a.q = chain.clampToLimits(q);
  a.residual = residualOf(chain, X_BF_target, a.q);
  const int n = chain.dof();
  while (a.iterations < o.max_iterations) {
    if (converged(a.residual, o)) {
      a.converged = true;
      break;
    }
    ++a.iterations;
    Jacobian J = chain.jacobian(a.q);
    J.bottomRows<3>() *= chain.lengthScaleMm();
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd Jte = J.transpose() * a.residual.e;
    bool improved = false;
    while (lambda <= lambda_max) {
      const Eigen::MatrixXd A = JtJ + lambda * Eigen::MatrixXd::Identity(n, n);
      const JointVector dq = A.ldlt().solve(Jte);
      const JointVector q_new = chain.clampToLimits(a.q + dq);
      const Residual r_new = residualOf(chain, X_BF_target, q_new);
      if (r_new.cost() < a.residual.cost()) {
        a.q = q_new;
        a.residual = r_new;
        lambda = std::max(lambda_min, lambda * 0.2);
        improved = true;
        break;
      }
      lambda *= 8.0;
    }
    if (!improved) break;  // stalled: a local minimum, a limit or a singularity
  }
  if (converged(a.residual, o)) a.converged = true;
  return a;
}

// Joints whose range covers more than a turn: the equivalent angle nearest the seed.
JointVector wrapTowards(const SerialChain& chain, JointVector q, const JointVector& seed) {
  for (int i = 0; i < chain.dof(); ++i) {
    const DhJoint& j = chain.joints()[static_cast<std::size_t>(i)];
    double best = q[i];
    for (int k = -2; k <= 2; ++k) {
      const double candidate = q[i] + k * kTwoPi;
      if (candidate < j.min_rad || candidate > j.max_rad) continue;
      if (std::abs(candidate - seed[i]) < std::abs(best - seed[i])) best = candidate;
    }
    q[i] = best;
  }
  return q;
}

bool finitePose(const Pose& X) { return X.matrix().allFinite(); }

std::string describeFailure(const SerialChain& chain, const Pose& X_BF_target, const Attempt& best,
                            IkStatus& status) {
  std::ostringstream out;
  const double distance = (X_BF_target.translation() - chain.shoulderInBase()).norm();
  if (distance > chain.reachMm() + 1e-6) {
    status = IkStatus::Unreachable;
    out << "target is " << distance << " mm from the shoulder, beyond the " << chain.name() << " reach of "
        << chain.reachMm() << " mm";
    return out.str();
  }
  for (int i = 0; i < chain.dof(); ++i) {
    const DhJoint& j = chain.joints()[static_cast<std::size_t>(i)];
    if (std::abs(best.q[i] - j.min_rad) < 1e-9 || std::abs(best.q[i] - j.max_rad) < 1e-9) {
      status = IkStatus::JointLimits;
      out << "stalled against the limit of J" << i + 1 << " (" << best.q[i] * 180.0 / std::numbers::pi
          << " deg), " << best.residual.position_mm << " mm and "
          << best.residual.rotation_rad * 180.0 / std::numbers::pi << " deg from the target";
      return out.str();
    }
  }
  if (chain.conditionNumber(best.q) > 1e6) {
    status = IkStatus::Singular;
    out << "stalled at a singular posture, " << best.residual.position_mm << " mm and "
        << best.residual.rotation_rad * 180.0 / std::numbers::pi << " deg from the target";
    return out.str();
  }
  status = IkStatus::Unreachable;
  out << "no posture within the joint limits meets the target; the closest found is "
      << best.residual.position_mm << " mm and " << best.residual.rotation_rad * 180.0 / std::numbers::pi
      << " deg away";
  return out.str();
}

}  // namespace

std::string_view ikStatusName(IkStatus status) {
  switch (status) {
    case IkStatus::Success: return "success";
    case IkStatus::Unreachable: return "unreachable";
    case IkStatus::Singular: return "singular";
    case IkStatus::JointLimits: return "joint limits";
    case IkStatus::InvalidInput: return "invalid input";
  }
  return "unknown";
}

IkResult solveInverseKinematics(const SerialChain& chain, const Pose& X_BF_target, const JointVector& seed,
                                const IkOptions& options) {
  IkResult result;
  if (seed.size() != chain.dof()) {
    result.message = "seed has " + std::to_string(seed.size()) + " joints, " + chain.name() + " has " +
                     std::to_string(chain.dof());
    return result;
  }
  result.joints = seed;
  if (!seed.allFinite() || !finitePose(X_BF_target)) {
    result.message = "non-finite target or seed";
    return result;
  }
  if (rotationDefect(X_BF_target.linear())) {
    result.message = "target rotation is not a rotation: " + *rotationDefect(X_BF_target.linear());
    return result;
  }
  const double distance = (X_BF_target.translation() - chain.shoulderInBase()).norm();
  if (distance > chain.reachMm() + 1e-6) {
    IkStatus status = IkStatus::Unreachable;
    Attempt none{chain.clampToLimits(seed), residualOf(chain, X_BF_target, chain.clampToLimits(seed)), false, 0};
    result.status = status;
    result.message = describeFailure(chain, X_BF_target, none, status);
    result.position_error_mm = none.residual.position_mm;
    result.rotation_error_rad = none.residual.rotation_rad;
    return result;
  }

  Attempt best = descend(chain, X_BF_target, seed, options);
  int iterations = best.iterations;
  if (!best.converged) {
    std::mt19937_64 rng(options.restart_seed);
    std::optional<Attempt> nearest;
    double nearest_distance = std::numeric_limits<double>::infinity();
    for (int r = 0; r < options.restarts; ++r) {
      JointVector start(chain.dof());
      for (int i = 0; i < chain.dof(); ++i) {
        const DhJoint& j = chain.joints()[static_cast<std::size_t>(i)];
        start[i] = std::uniform_real_distribution<double>(j.min_rad, j.max_rad)(rng);
      }
      Attempt a = descend(chain, X_BF_target, start, options);
      iterations += a.iterations;
      if (a.converged) {
        a.q = wrapTowards(chain, a.q, seed);
        const double d = (a.q - seed).norm();
        if (d < nearest_distance) {
          nearest_distance = d;
          nearest = a;
        }
      } else if (a.residual.cost() < best.residual.cost()) {
        best = a;
      }
    }
    if (nearest) best = *nearest;
  }
  result.iterations = iterations;
  result.joints = best.converged ? wrapTowards(chain, best.q, seed) : best.q;
  result.position_error_mm = best.residual.position_mm;
  result.rotation_error_rad = best.residual.rotation_rad;
  if (best.converged) {
    result.status = IkStatus::Success;
    return result;
  }
  result.message = describeFailure(chain, X_BF_target, best, result.status);
  return result;
}

}  // namespace pamc::core
