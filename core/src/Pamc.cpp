#include "pamc/core/Pamc.h"

#include "pamc/core/Errors.h"
#include "pamc/core/RobustStats.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace pamc::core {

Pose baseFromCrbm(const Pose& X_WTc, const Pose& X_BF, const Pose& X_FTc) {
  return X_WTc * (X_BF * X_FTc).inverse();  // equation (4)
}

namespace {

// One standard deviation of the base pose from one sample, by first-order propagation of the
// tracker noise through equation (4): a rotation error of the CRBM moves the base by the lever
// arm from the CRBM to the base, which dominates the position error at studio distances.
SampleResidual singleSampleSpread(const TrackerNoise& noise, const Pose& X_TcB) {
  const double lever_mm = X_TcB.translation().norm();
  return {std::sqrt(3.0 * noise.position_mm * noise.position_mm +
                    2.0 * noise.rotation_rad * noise.rotation_rad * lever_mm * lever_mm),
          std::sqrt(3.0) * noise.rotation_rad};
}

}  // namespace

CalibrationResult calibratePamc(const SampleSet& set, const PamcOptions& options) {
  if (!set.X_FTc)
    throw InputError("PAMC needs the CRBM's machined mount: the samples have no body_in_flange");
  if (set.samples.empty()) throw InputError("PAMC needs at least one sample: the set is empty");
  const Pose& X_FTc = *set.X_FTc;

  std::vector<Pose> X_WB_each;
  X_WB_each.reserve(set.samples.size());
  for (const Sample& s : set.samples) X_WB_each.push_back(baseFromCrbm(s.X_WM, s.X_BF, X_FTc));

  const std::vector<bool> inlier = robustInliers(X_WB_each, options.outlier_mads);
  std::vector<Pose> inliers;
  CalibrationResult result;
  result.method = "pamc";
  for (std::size_t i = 0; i < X_WB_each.size(); ++i) {
    if (inlier[i]) inliers.push_back(X_WB_each[i]);
    else result.outliers.push_back(static_cast<int>(i));
  }
  result.X_WB = poseMean(inliers);
  result.X_FM = X_FTc;
  result.samples_used = static_cast<int>(inliers.size());
  result.sample_residuals = residualsOf(set, result.X_WB, X_FTc);
  std::tie(result.residual_position_rms_mm, result.residual_rotation_rms_rad) =
      rmsOver(result.sample_residuals, inlier);

  const double n = static_cast<double>(inliers.size());
  if (inliers.size() >= 3) {
    const SampleResidual spread = rmsSpread(inliers, result.X_WB);
    result.uncertainty_position_mm = spread.position_mm / std::sqrt(n);
    result.uncertainty_rotation_rad = spread.rotation_rad / std::sqrt(n);
  } else {
    const Pose X_TcB = (set.samples.front().X_BF * X_FTc).inverse();
    const SampleResidual one = singleSampleSpread(options.noise, X_TcB);
    result.uncertainty_position_mm = one.position_mm / std::sqrt(n);
    result.uncertainty_rotation_rad = one.rotation_rad / std::sqrt(n);
    std::ostringstream why;
    why << "uncertainty from the nominal tracker noise (" << options.noise.position_mm << " mm, "
        << options.noise.rotation_rad * 180.0 / 3.14159265358979323846
        << " deg per pose): fewer than 3 samples give no spread to measure";
    result.warnings.push_back(why.str());
  }
  if (!result.outliers.empty()) {
    std::ostringstream why;
    why << "rejected " << result.outliers.size() << " of " << set.samples.size()
        << " samples as tracking glitches (far from the others' consensus)";
    result.warnings.push_back(why.str());
  }
  return result;
}

}  // namespace pamc::core
