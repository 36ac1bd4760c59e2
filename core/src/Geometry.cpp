#include "pamc/core/Geometry.h"

#include <Eigen/SVD>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace pamc::core {

Pose makePose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t_mm) {
  Pose X = Pose::Identity();
  X.linear() = R;
  X.translation() = t_mm;
  return X;
}

std::optional<std::string> rotationDefect(const Eigen::Matrix3d& R) {
  if (!R.allFinite()) return "rotation block has non-finite entries";
  const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double det = R.determinant();
  std::ostringstream why;
  if (det < 0.0) {
    why << "rotation block is a reflection (det = " << det << ")";
    return why.str();
  }
  if (orthogonality > kRotationTolerance) {
    why << "rotation block is not orthonormal (largest entry of |R^T R - I| = " << orthogonality
        << ", allowed " << kRotationTolerance << ")";
    return why.str();
  }
  return std::nullopt;
}

Eigen::Matrix3d nearestRotation(const Eigen::Matrix3d& M) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

Eigen::Quaterniond quaternionOf(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

double rotationAngle(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q = quaternionOf(R);
  return 2.0 * std::atan2(q.vec().norm(), q.w());
}

Eigen::Matrix3d expSO3(const Eigen::Vector3d& omega) {
  const double angle = omega.norm();
  if (angle < 1e-12) {
    Eigen::Matrix3d W;
    W << 0, -omega.z(), omega.y(), omega.z(), 0, -omega.x(), -omega.y(), omega.x(), 0;
    return nearestRotation(Eigen::Matrix3d::Identity() + W);
  }
  return Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
}

Eigen::Vector3d logSO3(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q = quaternionOf(R);
  const double s = q.vec().norm();
  if (s < 1e-15) return 2.0 * q.vec();  // first order; exact to rounding at this size
  return (2.0 * std::atan2(s, q.w()) / s) * q.vec();
}

Eigen::Matrix3d rotationMean(std::span<const Eigen::Matrix3d> rotations,
                             std::span<const double> weights) {
  if (rotations.empty()) throw std::invalid_argument("rotationMean: no rotations");
  if (!weights.empty() && weights.size() != rotations.size())
    throw std::invalid_argument("rotationMean: one weight per rotation required");
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < rotations.size(); ++i)
    sum += (weights.empty() ? 1.0 : weights[i]) * rotations[i];
  return nearestRotation(sum);
}

Pose poseMean(std::span<const Pose> poses, std::span<const double> weights) {
  if (poses.empty()) throw std::invalid_argument("poseMean: no poses");
  std::vector<Eigen::Matrix3d> rotations;
  rotations.reserve(poses.size());
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  double w_sum = 0.0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    rotations.push_back(poses[i].linear());
    t_sum += w * poses[i].translation();
    w_sum += w;
  }
  return makePose(rotationMean(rotations, weights), t_sum / w_sum);
}

}  // namespace pamc::core
