#pragma once
// Seeded synthetic calibration data with a known answer, for the core's tests and benchmarks.
// The scene: robot base about 2 m from the reference W, flange poses spread over an RM65-sized
// workspace, a marker body on the flange, and Gaussian tracker noise applied to the body pose in
// its own frame (X_WM * exp(noise)), as a camera reports it.

#include "pamc/core/Geometry.h"
#include "pamc/core/Samples.h"

#include <random>

namespace pamc::testing {

using core::Pose;

inline Eigen::Vector3d gaussian3(std::mt19937_64& rng, double sigma) {
  std::normal_distribution<double> n(0.0, sigma);
  return {n(rng), n(rng), n(rng)};
}

// A uniformly random rotation (normalised Gaussian quaternion).
inline Eigen::Matrix3d randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

// Right-perturbation of a pose by per-axis Gaussian noise in its own frame.
inline Pose perturbed(const Pose& X, std::mt19937_64& rng, double sigma_mm, double sigma_rad) {
  return X * core::makePose(core::expSO3(gaussian3(rng, sigma_rad)), gaussian3(rng, sigma_mm));
}

struct Scene {
  Pose X_WB;   // the answer
  Pose X_FM;   // the marker body's mount on the flange
};

inline Scene randomScene(std::mt19937_64& rng) {
  Scene scene;
  const Eigen::Vector3d t_WB = Eigen::Vector3d(1200.0, -800.0, 1400.0) + gaussian3(rng, 100.0);
  scene.X_WB = core::makePose(randomRotation(rng), t_WB);
  // The paper's CRBM mount, slightly rotated so no axis is special.
  scene.X_FM = core::makePose(core::expSO3(Eigen::Vector3d(0.02, -0.03, 0.4)),
                              Eigen::Vector3d(0.0, 100.0, -3.5));
  return scene;
}

// A flange pose in front of the robot, within RM65 reach, rotated by up to max_angle_rad from a
// downward-looking tool.
inline Pose randomFlangePose(std::mt19937_64& rng, double max_angle_rad) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d t(300.0 + 150.0 * u(rng), 200.0 * u(rng), 350.0 + 150.0 * u(rng));
  Eigen::Vector3d axis(u(rng), u(rng), u(rng));
  if (axis.norm() < 1e-6) axis = Eigen::Vector3d::UnitX();
  const double angle = max_angle_rad * std::abs(u(rng));
  const Eigen::Matrix3d R_down = Eigen::AngleAxisd(3.14159265358979323846, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return core::makePose(R_down * core::expSO3(axis.normalized() * angle), t);
}

// One sample of the scene at flange pose X_BF, the body pose seen with tracker noise.
inline core::Sample observe(const Scene& scene, const Pose& X_BF, std::mt19937_64& rng,
                            double sigma_mm = 0.0, double sigma_rad = 0.0) {
  const Pose X_WM = scene.X_WB * X_BF * scene.X_FM;
  return {X_BF, sigma_mm > 0.0 || sigma_rad > 0.0 ? perturbed(X_WM, rng, sigma_mm, sigma_rad) : X_WM,
          std::nullopt};
}

}  // namespace pamc::testing
