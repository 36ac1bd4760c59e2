#pragma once
// Least-squares rigid registration of point sets, and a body's pose from raw marker positions.
//
// registerPoints() is the closed-form absolute orientation (Arun, Huang and Blostein 1987, with
// Umeyama's reflection guard): the pose X_AB minimising sum |p_A,i - X_AB p_B,i|^2 for known
// pairs. estimateBodyPose() adds the marker correspondence a tracker needs for unlabelled
// markers: it assigns measured markers to the body's fiducials by their pairwise distances
// (backtracking, so extra stray markers are tolerated), registers every consistent assignment and
// keeps the one with the lowest registration error (RMS of the residuals, the figure a tracker
// reports per body).

#include "pamc/core/Geometry.h"
#include "pamc/core/bodies/MarkerGeometry.h"

#include <optional>
#include <span>
#include <vector>

namespace pamc::core {

struct PointRegistration {
  Pose X_AB;                           // takes the B points onto the A points
  double rms_error_mm = 0.0;
  std::vector<double> residuals_mm;    // |p_A,i - X_AB p_B,i| per pair
};

// Throws InputError for fewer than three pairs or different sizes; nullopt when the B points are
// collinear (the rotation about their line is undetermined).
std::optional<PointRegistration> registerPoints(std::span<const Eigen::Vector3d> points_B,
                                                std::span<const Eigen::Vector3d> points_A);

struct BodyPoseEstimate {
  Pose X_KBody;                        // the body in the measuring frame (the tracker camera)
  double registration_error_mm = 0.0;  // RMS residual
  std::vector<int> marker_of_fiducial; // index into the measured markers, per fiducial
};

// nullopt when no assignment of the measured markers matches every fiducial within
// distance_tolerance_mm (the body is not visible, or markers are missing).
std::optional<BodyPoseEstimate> estimateBodyPose(const MarkerGeometry& geometry,
                                                 std::span<const Eigen::Vector3d> markers_K,
                                                 double distance_tolerance_mm = 1.0);

}  // namespace pamc::core
