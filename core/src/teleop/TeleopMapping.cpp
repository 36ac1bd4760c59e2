#include "pamc/core/teleop/TeleopMapping.h"

namespace pamc::core {

Pose flangeCommand(const Pose& X_WB, const Pose& X_WC, const Pose& X_FT, const Pose& X_TC) {
  return X_WB.inverse() * X_WC * (X_FT * X_TC).inverse();  // equation (2)
}

void TeleopMapping::engage(TeleopMode mode, double translation_scale, const Pose& X_WC,
                           const Pose& X_BF) {
  mode_ = mode;
  scale_ = translation_scale;
  X_WC_anchor_ = X_WC;
  const Pose X_WT = cameraInWorld(X_BF);
  X_TC_ = X_WT.inverse() * X_WC;  // equation (1) solved for the offset
  if (mode == TeleopMode::Aligned) {
    // The camera takes the gripper's attitude: X_TC keeps only the position offset, expressed
    // in the (shared) attitude of the gripper frame.
    X_TC_ = makePose(Eigen::Matrix3d::Identity(), X_WC.linear().transpose() * (X_WC.translation() - X_WT.translation()));
  }
  engaged_ = true;
}

Pose TeleopMapping::command(const Pose& X_WC) const {
  Pose X_WC_scaled = X_WC;
  if (mode_ == TeleopMode::Relative)
    X_WC_scaled.translation() =
        X_WC_anchor_.translation() + scale_ * (X_WC.translation() - X_WC_anchor_.translation());
  return flangeCommand(X_WB_, X_WC_scaled, X_FT_, X_TC_);
}

double TeleopMapping::attitudeGap(const Pose& X_WC, const Pose& X_BF) const {
  return rotationAngle(cameraInWorld(X_BF).linear().transpose() * X_WC.linear());
}

}  // namespace pamc::core
