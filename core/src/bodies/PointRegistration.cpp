#include "pamc/core/bodies/PointRegistration.h"

#include "pamc/core/Errors.h"

#include <Eigen/SVD>

#include <cmath>
#include <limits>

namespace pamc::core {

std::optional<PointRegistration> registerPoints(std::span<const Eigen::Vector3d> points_B,
                                                std::span<const Eigen::Vector3d> points_A) {
  if (points_B.size() != points_A.size())
    throw InputError("point registration: " + std::to_string(points_B.size()) + " model points but " +
                     std::to_string(points_A.size()) + " measured points");
  if (points_B.size() < 3)
    throw InputError("point registration needs at least 3 point pairs, got " + std::to_string(points_B.size()));
  const double n = static_cast<double>(points_B.size());
  Eigen::Vector3d cB = Eigen::Vector3d::Zero(), cA = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < points_B.size(); ++i) cB += points_B[i], cA += points_A[i];
  cB /= n;
  cA /= n;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < points_B.size(); ++i) H += (points_B[i] - cB) * (points_A[i] - cA).transpose();
  // Collinear model points: the second singular value of their own scatter vanishes.
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points_B) S += (p - cB) * (p - cB).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> spread(S);
  if (spread.singularValues()[1] <= 1e-9 * std::max(1.0, spread.singularValues()[0])) return std::nullopt;

  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0) D(2, 2) = -1.0;
  const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
  PointRegistration out;
  out.X_AB = makePose(R, cA - R * cB);
  double sum = 0.0;
  for (std::size_t i = 0; i < points_B.size(); ++i) {
    const double r = (points_A[i] - out.X_AB * points_B[i]).norm();
    out.residuals_mm.push_back(r);
    sum += r * r;
  }
  out.rms_error_mm = std::sqrt(sum / n);
  return out;
}

namespace {

struct Search {
  const MarkerGeometry& geometry;
  std::span<const Eigen::Vector3d> markers;
  double tolerance;
  std::vector<int> assignment;
  std::vector<bool> used;
  std::optional<BodyPoseEstimate> best;

  void extend(std::size_t fiducial) {
    if (fiducial == geometry.fiducials_mm.size()) {
      std::vector<Eigen::Vector3d> measured;
      for (int m : assignment) measured.push_back(markers[static_cast<std::size_t>(m)]);
      const auto reg = registerPoints(geometry.fiducials_mm, measured);
      if (reg && (!best || reg->rms_error_mm < best->registration_error_mm))
        best = BodyPoseEstimate{reg->X_AB, reg->rms_error_mm, assignment};
      return;
    }
    for (std::size_t m = 0; m < markers.size(); ++m) {
      if (used[m]) continue;
      bool consistent = true;
      for (std::size_t f = 0; f < fiducial && consistent; ++f) {
        const double model = (geometry.fiducials_mm[fiducial] - geometry.fiducials_mm[f]).norm();
        const double seen = (markers[m] - markers[static_cast<std::size_t>(assignment[f])]).norm();
        consistent = std::abs(model - seen) <= tolerance;
      }
      if (!consistent) continue;
      used[m] = true;
      assignment.push_back(static_cast<int>(m));
      extend(fiducial + 1);
      assignment.pop_back();
      used[m] = false;
    }
  }
};

}  // namespace

std::optional<BodyPoseEstimate> estimateBodyPose(const MarkerGeometry& geometry,
                                                 std::span<const Eigen::Vector3d> markers_K,
                                                 double distance_tolerance_mm) {
  if (const std::string defect = geometryDefect(geometry); !defect.empty())
    throw InputError("body " + std::to_string(geometry.id) + ": " + defect);
  if (markers_K.size() < geometry.fiducials_mm.size()) return std::nullopt;
  for (const Eigen::Vector3d& p : markers_K)
    if (!p.allFinite()) throw InputError("body " + std::to_string(geometry.id) + ": non-finite marker position");
  Search search{geometry, markers_K, distance_tolerance_mm, {}, std::vector<bool>(markers_K.size(), false), {}};
  search.extend(0);
  return search.best;
}

}  // namespace pamc::core
