#pragma once
// Manual calibration as a result: the operator aligns the frames by eye and measures the base
// with a general tool (the paper's section 3.1), then types the base pose into the app. Storing
// it as a pamc-result/1 with "method": "manual" lets it enter the same comparisons as PAMC.
//
// The rotation is entered the way the app shows rotations everywhere (CalibrationPanel): an
// angle in degrees about an axis (x, y, z), the axis normalised here. The uncertainty is the
// tolerance the operator states, not a measured value; a warning in the result says so.
//
// Usage: ManualEntry e; e.position_mm = {...}; e.angle_deg = 35; e.axis = {0, 0, 1};
//        e.tolerance_mm = 2; e.tolerance_deg = 1; CalibrationResult r = manualResult(e);

#include "pamc/core/CalibrationResult.h"

#include <optional>

namespace pamc::core::report {

struct ManualEntry {
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();  // base origin in the reference W
  double angle_deg = 0.0;                                 // rotation of B in W: angle ...
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();        // ... about this axis (any length > 0)
  double tolerance_mm = 0.0;   // the operator's stated 1-sigma of the position (norm)
  double tolerance_deg = 0.0;  // and of the rotation angle
  std::optional<double> duration_s;  // how long the operator took
};

// Throws InputError naming the field for a non-finite value, a zero axis with a non-zero angle,
// or a negative tolerance.
CalibrationResult manualResult(const ManualEntry& entry);

// The inverse, for editing a stored manual result: the entry that reproduces result.X_WB.
ManualEntry manualEntryOf(const CalibrationResult& result);

}  // namespace pamc::core::report
