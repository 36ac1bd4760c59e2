#pragma once
// The operator's handheld frame C to the flange command: the paper's equations (1)-(2),
//   X_WC = X_WB * X_BF * X_FT * X_TC   =>   X_BF_cmd = X_WB^-1 * X_WC * (X_FT * X_TC)^-1,
// with the offset X_TC of the gripper frame relative to the camera fixed at engagement.
//
// Two modes:
// - Aligned (the paper's): the camera takes the gripper frame's attitude, so X_TC has no
//   rotation; its translation is the offset captured at engagement. T being optical (+z looks),
//   the camera then looks along the gripper frame's +z.
// - Relative (clutch): X_TC is captured whole at engagement, so nothing jumps; the gripper's
//   translation since engagement is scaled (0.2 for fine work) and applied to the anchor: an
//   absolute target, never accumulated deltas. Re-engaging re-anchors.

#include "pamc/core/Geometry.h"

namespace pamc::core {

// Equation (2).
Pose flangeCommand(const Pose& X_WB, const Pose& X_WC, const Pose& X_FT, const Pose& X_TC);

enum class TeleopMode { Aligned, Relative };

class TeleopMapping {
 public:
  TeleopMapping(const Pose& X_WB, const Pose& X_FT) : X_WB_(X_WB), X_FT_(X_FT) {}

  // Anchors the mapping on the current gripper pose and flange pose.
  void engage(TeleopMode mode, double translation_scale, const Pose& X_WC, const Pose& X_BF);
  bool engaged() const { return engaged_; }
  void release() { engaged_ = false; }

  // The flange command for the gripper pose X_WC. Requires engage().
  Pose command(const Pose& X_WC) const;

  // Camera pose X_WT for a flange pose, and the attitude gap between camera and gripper frame
  // that aligned mode would close.
  Pose cameraInWorld(const Pose& X_BF) const { return X_WB_ * X_BF * X_FT_; }
  double attitudeGap(const Pose& X_WC, const Pose& X_BF) const;

  TeleopMode mode() const { return mode_; }
  const Pose& X_WB() const { return X_WB_; }
  const Pose& X_TC() const { return X_TC_; }

 private:
  Pose X_WB_, X_FT_;
  TeleopMode mode_ = TeleopMode::Relative;
  double scale_ = 1.0;
  Pose X_TC_ = Pose::Identity();
  Pose X_WC_anchor_ = Pose::Identity();
  bool engaged_ = false;
};

}  // namespace pamc::core
