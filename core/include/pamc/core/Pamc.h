#pragma once
// PAMC, the paper's one-shot base calibration with a machined marker body (CRBM) on the flange.
//
// Equation (3): X_WTc = X_WB * X_BF * X_FTc, so equation (4): X_WB = X_WTc * (X_BF * X_FTc)^-1.
// One sample suffices; several (a static robot over many tracker frames, or several postures)
// are combined by a robust mean on SE(3): each sample's X_WB, a robust centre (medoid), samples
// far from it by a MAD rule rejected as tracking glitches, then the SE(3) mean of the rest.

#include "pamc/core/CalibrationResult.h"
#include "pamc/core/Samples.h"

namespace pamc::core {

// Equation (4) for one sample.
Pose baseFromCrbm(const Pose& X_WTc, const Pose& X_BF, const Pose& X_FTc);

// The tracker's noise per body pose, one standard deviation per axis. Used to state the
// uncertainty of results from fewer than three samples, where the spread says nothing.
struct TrackerNoise {
  double position_mm = 0.1;
  double rotation_rad = 0.05 * 3.14159265358979323846 / 180.0;
};

struct PamcOptions {
  // A sample is an outlier when its distance from the robust centre exceeds
  // median + outlier_mads * 1.4826 * MAD, in position or in rotation.
  double outlier_mads = 5.0;
  TrackerNoise noise;
};

// Throws InputError when the set has no body_in_flange or no samples.
CalibrationResult calibratePamc(const SampleSet& set, const PamcOptions& options = {});

}  // namespace pamc::core
