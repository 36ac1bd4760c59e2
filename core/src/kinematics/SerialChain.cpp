#include "pamc/core/kinematics/SerialChain.h"

#include "pamc/core/Errors.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>
#include "pamc/core/Units.h"

namespace pamc::core {

namespace {


// X_{i-1,i} = RotX(alpha) TransX(a) RotZ(theta) TransZ(d).
Pose linkTransform(const DhJoint& j, double theta) {
  const double ca = std::cos(j.alpha_rad), sa = std::sin(j.alpha_rad);
  const double ct = std::cos(theta), st = std::sin(theta);
  Eigen::Matrix3d R;
  R << ct, -st, 0.0,
       st * ca, ct * ca, -sa,
       st * sa, ct * sa, ca;
  return makePose(R, Eigen::Vector3d(j.a_mm, -sa * j.d_mm, ca * j.d_mm));
}

void requireSize(const SerialChain& chain, const JointVector& q) {
  if (q.size() != chain.dof())
    throw InputError(chain.name() + ": expected " + std::to_string(chain.dof()) + " joint angles, got " +
                     std::to_string(q.size()));
}

}  // namespace

SerialChain::SerialChain(std::string name, std::vector<DhJoint> joints)
    : name_(std::move(name)), joints_(std::move(joints)) {
  if (joints_.empty()) throw InputError(name_ + ": a serial chain needs at least one joint");
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const DhJoint& j = joints_[i];
    const std::string where = name_ + ": joint " + std::to_string(i + 1);
    for (double v : {j.a_mm, j.alpha_rad, j.d_mm, j.offset_rad, j.min_rad, j.max_rad, j.max_speed_rad_s})
      if (!std::isfinite(v)) throw InputError(where + ": non-finite DH parameter, limit or speed");
    if (!(j.min_rad < j.max_rad)) throw InputError(where + ": lower limit is not below the upper limit");
    if (!(j.max_speed_rad_s > 0.0)) throw InputError(where + ": maximum speed must be positive");
  }
  for (std::size_t i = 1; i < joints_.size(); ++i)
    reach_mm_ += std::hypot(joints_[i].a_mm, joints_[i].d_mm);
}

std::vector<Pose> SerialChain::linkFrames(const JointVector& q) const {
  requireSize(*this, q);
  std::vector<Pose> frames;
  frames.reserve(joints_.size());
  Pose X_B = Pose::Identity();
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    X_B = X_B * linkTransform(joints_[i], q[static_cast<Eigen::Index>(i)] + joints_[i].offset_rad);
    frames.push_back(X_B);
  }
  return frames;
}

Pose SerialChain::forward(const JointVector& q) const { return linkFrames(q).back(); }

Jacobian SerialChain::jacobian(const JointVector& q) const {
  const std::vector<Pose> frames = linkFrames(q);
  const Eigen::Vector3d p_F = frames.back().translation();
  Jacobian J(6, dof());
  for (int i = 0; i < dof(); ++i) {
    const Eigen::Vector3d z = frames[static_cast<std::size_t>(i)].linear().col(2);
    const Eigen::Vector3d o = frames[static_cast<std::size_t>(i)].translation();
    J.block<3, 1>(0, i) = z.cross(p_F - o);
    J.block<3, 1>(3, i) = z;
  }
  return J;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> SerialChain::scaledJacobian(const JointVector& q) const {
  Jacobian J = jacobian(q);
  J.bottomRows<3>() *= lengthScaleMm();
  return J;
}

double SerialChain::manipulability(const JointVector& q) const {
  const Jacobian J = scaledJacobian(q);
  const Eigen::MatrixXd JJt = J * J.transpose();
  if (dof() < 6) return 0.0;
  return std::sqrt(std::max(0.0, JJt.determinant()));
}

double SerialChain::conditionNumber(const JointVector& q) const {
  if (dof() < 6) return std::numeric_limits<double>::infinity();
  const Eigen::Matrix<double, 6, Eigen::Dynamic> J = scaledJacobian(q);
  // Fast path (the safety governor asks several times per cycle): the eigenvalues of the 6x6
  // J J^T are the squared singular values, about four times cheaper than the SVD. Round-off
  // puts an absolute error of ~1e-16 * sigma_max^2 on them, so they are used only while
  // sigma_min^2 > 1e-10 sigma_max^2 (condition below 1e5, relative error below 1e-6); nearer a
  // singularity the SVD of J itself resolves the condition up to 1e15.
  const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eigen(JJt, Eigen::EigenvaluesOnly);
  const auto& squared = eigen.eigenvalues();  // ascending
  if (eigen.info() == Eigen::Success && squared[0] > 1e-10 * squared[5]) return std::sqrt(squared[5] / squared[0]);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
  const Eigen::VectorXd s = svd.singularValues();
  const double smin = s[5];
  if (smin <= s[0] * 1e-15) return std::numeric_limits<double>::infinity();
  return s[0] / smin;
}

Eigen::Vector3d SerialChain::shoulderInBase() const {
  return linkTransform(joints_.front(), 0.0).translation();
}

std::optional<std::string> SerialChain::limitViolation(const JointVector& q, double tolerance_rad) const {
  requireSize(*this, q);
  for (int i = 0; i < dof(); ++i) {
    const DhJoint& j = joints_[static_cast<std::size_t>(i)];
    if (!std::isfinite(q[i]) || q[i] < j.min_rad - tolerance_rad || q[i] > j.max_rad + tolerance_rad) {
      std::ostringstream out;
      out << "J" << i + 1 << " = " << q[i] / kRadPerDeg << " deg outside [" << j.min_rad / kRadPerDeg << ", "
          << j.max_rad / kRadPerDeg << "]";
      return out.str();
    }
  }
  return std::nullopt;
}

JointVector SerialChain::clampToLimits(const JointVector& q) const {
  requireSize(*this, q);
  JointVector out = q;
  for (int i = 0; i < dof(); ++i)
    out[i] = std::clamp(q[i], joints_[static_cast<std::size_t>(i)].min_rad, joints_[static_cast<std::size_t>(i)].max_rad);
  return out;
}

JointVector SerialChain::maxSpeeds() const {
  JointVector v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints_[static_cast<std::size_t>(i)].max_speed_rad_s;
  return v;
}

SerialChain rm65b() {
  auto joint = [](double a, double alpha_deg, double d, double offset_deg, double limit_deg, double speed_deg) {
    return DhJoint{a, alpha_deg * kRadPerDeg, d, offset_deg * kRadPerDeg, -limit_deg * kRadPerDeg, limit_deg * kRadPerDeg, speed_deg * kRadPerDeg};
  };
  return SerialChain("rm65b", {
      joint(0.0, 0.0, 240.5, 0.0, 178.0, 180.0),
      joint(0.0, 90.0, 0.0, 90.0, 130.0, 180.0),
      joint(256.0, 0.0, 0.0, 90.0, 135.0, 225.0),
      joint(0.0, 90.0, 210.0, 0.0, 178.0, 225.0),
      joint(0.0, -90.0, 0.0, 0.0, 128.0, 225.0),
      joint(0.0, 90.0, 144.0, 0.0, 360.0, 225.0),
  });
}

// devices.md gives the RM75-B's geometry and limits but not its speeds; we use the RM65-B's
// figures for the matching joints (180 deg/s for the two base joints, 225 deg/s beyond).
SerialChain rm75b() {
  const double alpha[] = {0.0, -90.0, 90.0, -90.0, 90.0, -90.0, 90.0};
  const double d[] = {240.5, 0.0, 256.0, 0.0, 210.0, 0.0, 144.0};
  const double limit[] = {178.0, 130.0, 178.0, 135.0, 178.0, 128.0, 360.0};
  std::vector<DhJoint> joints;
  for (int i = 0; i < 7; ++i)
    joints.push_back({0.0, alpha[i] * kRadPerDeg, d[i], 0.0, -limit[i] * kRadPerDeg, limit[i] * kRadPerDeg,
                      (i < 2 ? 180.0 : 225.0) * kRadPerDeg});
  return SerialChain("rm75b", std::move(joints));
}

std::optional<SerialChain> robotModelByName(const std::string& name) {
  if (name == "rm65b" || name == "rm65") return rm65b();
  if (name == "rm75b" || name == "rm75") return rm75b();
  return std::nullopt;
}

std::string postureText(const JointVector& q) {
  std::string text = "(";
  for (int j = 0; j < q.size(); ++j) {
    const double value = q[j] * kDegPerRad;
    char number[32];
    std::snprintf(number, sizeof number, "%.1f", std::abs(value) < 0.05 ? 0.0 : value);  // no "-0.0"
    text.append(number).append(j + 1 < q.size() ? ", " : ") deg");
  }
  return text;
}

}  // namespace pamc::core
