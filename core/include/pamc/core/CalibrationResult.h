#pragma once
// What every calibration method returns, as the file format pamc-result/1 carries it.

#include "pamc/core/Geometry.h"

#include <optional>
#include <string>
#include <vector>

namespace pamc::core {

struct SampleSet;

// How well the calibration explains one sample: the measured body pose X_WM_i against the one
// the result predicts, X_WB * X_BF_i * X_FM, in the tracker reference.
struct SampleResidual {
  double position_mm = 0.0;
  double rotation_rad = 0.0;
};

// Leave-some-out check of a multi-pose result ("holdout"): the samples are split into folds, each
// fold is predicted by the calibration of the others, and the pooled residuals are reported.
struct HoldoutCheck {
  int folds = 0;
  double position_rms_mm = 0.0;
  double rotation_rms_rad = 0.0;
};

// How far an estimated mount X_FM is from the machined body_in_flange ("mount_check"): a large
// gap exposes a CRBM that was made or mounted inaccurately.
struct MountCheck {
  double position_mm = 0.0;
  double rotation_rad = 0.0;
};

struct CalibrationResult {
  std::string method;
  Pose X_WB = Pose::Identity();          // "base_in_world"
  Pose X_FM = Pose::Identity();          // "body_in_flange": the mount used or estimated
  int samples_used = 0;                  // inliers that entered the result
  std::vector<int> outliers;             // indices into the sample file, ascending
  std::vector<SampleResidual> sample_residuals;  // one per sample in the file, outliers included
  double residual_position_rms_mm = 0.0;  // over the inliers
  double residual_rotation_rms_rad = 0.0;
  double uncertainty_position_mm = 0.0;   // one standard deviation of the base position (norm)
  double uncertainty_rotation_rad = 0.0;  // one standard deviation of the base rotation angle
  std::vector<std::string> warnings;
  std::optional<HoldoutCheck> holdout;    // multi-pose methods
  std::optional<MountCheck> mount_check;  // multi-pose methods, when the samples carry the mount
  std::string created;                    // ISO 8601 UTC, e.g. 2026-12-13T18:00:00Z
  std::optional<double> compute_ms;       // solver time
  std::optional<double> duration_s;       // operator time from start to result
  std::optional<int> postures;            // distinct robot postures among the inliers
};

// Residuals of every sample under (X_WB, X_FM).
std::vector<SampleResidual> residualsOf(const SampleSet& set, const Pose& X_WB,
                                        const Pose& X_FM);

// The current time as ISO 8601 UTC with a trailing Z.
std::string utcTimestampNow();

}  // namespace pamc::core
