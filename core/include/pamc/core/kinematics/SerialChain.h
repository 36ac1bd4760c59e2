#pragma once
// A serial robot arm described by a modified Denavit-Hartenberg table (Craig's convention), with
// the joint limits and maximum joint speeds that planning, simulation and teleoperation respect.
//
// Link i is placed on link i-1 by X_{i-1,i} = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i)
// TransZ(d_i), where theta_i = q_i + offset_i (q_i the joint angle the controller reports). The
// flange F is the frame of the last link. Use forward() for X_BF(q), jacobian() for the
// geometric Jacobian, and solveInverseKinematics() (InverseKinematics.h) for the way back.
// All revolute; mm and rad.

#include "pamc/core/Geometry.h"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace pamc::core {

struct DhJoint {
  double a_mm = 0.0;          // a_{i-1}: distance along x_{i-1}
  double alpha_rad = 0.0;     // alpha_{i-1}: twist about x_{i-1}
  double d_mm = 0.0;          // d_i: offset along z_i
  double offset_rad = 0.0;    // model angle = joint angle + offset
  double min_rad = 0.0;       // joint limits on the joint angle q_i
  double max_rad = 0.0;
  double max_speed_rad_s = 0.0;
};

using JointVector = Eigen::VectorXd;
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;

class SerialChain {
 public:
  // Throws InputError when the table is empty or a limit/speed is not finite or inverted.
  SerialChain(std::string name, std::vector<DhJoint> joints);

  const std::string& name() const { return name_; }
  int dof() const { return static_cast<int>(joints_.size()); }
  const std::vector<DhJoint>& joints() const { return joints_; }

  // X_BF(q). q must have dof() entries.
  Pose forward(const JointVector& q) const;
  // The frame of every link in the base, X_B1 ... X_Bn (X_Bn = X_BF).
  std::vector<Pose> linkFrames(const JointVector& q) const;

  // Geometric Jacobian at the flange origin, in the base frame: rows 0-2 linear velocity (mm/s
  // per rad/s), rows 3-5 angular velocity, so [v; w] = J(q) qdot.
  Jacobian jacobian(const JointVector& q) const;

  // Yoshikawa's manipulability sqrt(det(J J^T)) of the position-scaled Jacobian (angular rows
  // multiplied by lengthScaleMm() so both halves are in mm), and the condition number
  // sigma_max / sigma_min of the same matrix (infinity at a singularity).
  double manipulability(const JointVector& q) const;
  double conditionNumber(const JointVector& q) const;
  // The length that makes rotation commensurate with translation: the arm's reach.
  double lengthScaleMm() const { return reach_mm_; }

  // The largest distance from the first joint's origin that the flange can reach.
  double reachMm() const { return reach_mm_; }
  // Origin of link 1 in the base (the centre of the reachable sphere).
  Eigen::Vector3d shoulderInBase() const;

  // Why q violates the limits ("J3 = 140.0 deg outside [-135, 135]"), or nullopt when it does not.
  std::optional<std::string> limitViolation(const JointVector& q, double tolerance_rad = 0.0) const;
  JointVector clampToLimits(const JointVector& q) const;
  JointVector maxSpeeds() const;

 private:
  Eigen::Matrix<double, 6, Eigen::Dynamic> scaledJacobian(const JointVector& q) const;

  std::string name_;
  std::vector<DhJoint> joints_;
  double reach_mm_ = 0.0;
};

// The Realman arms of devices.md.
SerialChain rm65b();
SerialChain rm75b();
// By name ("rm65b", "rm75b"), or nullopt.
std::optional<SerialChain> robotModelByName(const std::string& name);

// A posture for messages, in degrees to one decimal: "(0.0, -20.0, 100.0, 0.0, 70.0, 0.0) deg".
std::string postureText(const JointVector& q);

}  // namespace pamc::core
