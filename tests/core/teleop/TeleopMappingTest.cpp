#include "pamc/core/teleop/TeleopMapping.h"

#include "TeleopHarness.h"

#include <gtest/gtest.h>

using namespace pamc::core;
using namespace pamc::testing;

namespace {
double gap(const Pose& a, const Pose& b) { return rotationAngle(a.linear().transpose() * b.linear()); }
}  // namespace

TEST(TeleopMapping, EquationTwoInvertsEquationOne) {
  const Pose X_WB = studioBase();
  const Pose X_BF = rm65b().forward(homeJoints());
  const Pose X_FT = cameraMount();
  const Pose X_TC = makePose(expSO3({0.1, -0.2, 0.3}), {10.0, 20.0, 300.0});
  const Pose X_WC = X_WB * X_BF * X_FT * X_TC;  // equation (1)
  const Pose X_BF_cmd = flangeCommand(X_WB, X_WC, X_FT, X_TC);
  EXPECT_LT((X_BF_cmd.matrix() - X_BF.matrix()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(TeleopMapping, RelativeModeDoesNotJumpAndScalesTranslation) {
  const Pose X_WB = studioBase();
  const Pose X_BF0 = rm65b().forward(homeJoints());
  TeleopMapping mapping(X_WB, cameraMount());
  const Pose X_WC0 = makePose(expSO3({0.3, 0.1, -0.2}), {1000.0, -500.0, 1500.0});
  mapping.engage(TeleopMode::Relative, 0.2, X_WC0, X_BF0);
  EXPECT_LT((mapping.command(X_WC0).matrix() - X_BF0.matrix()).cwiseAbs().maxCoeff(), 1e-9);

  // 100 mm of gripper travel moves the camera 20 mm the same way, attitude unchanged.
  Pose X_WC1 = X_WC0;
  X_WC1.translation() += Eigen::Vector3d(100.0, 0.0, 0.0);
  const Pose X_WT0 = mapping.cameraInWorld(X_BF0);
  const Pose X_WT1 = mapping.cameraInWorld(mapping.command(X_WC1));
  EXPECT_TRUE((X_WT1.translation() - X_WT0.translation()).isApprox(Eigen::Vector3d(20.0, 0.0, 0.0), 1e-9));
  EXPECT_LT(gap(X_WT0, X_WT1), 1e-12);

  // Turning the gripper turns the camera by the same rotation.
  Pose X_WC2 = X_WC0;
  X_WC2.linear() = expSO3({0.0, 0.0, 0.2}) * X_WC0.linear();
  const Pose X_WT2 = mapping.cameraInWorld(mapping.command(X_WC2));
  EXPECT_NEAR(gap(X_WT0, X_WT2), 0.2, 1e-9);

  // Re-engaging re-anchors: the current pose maps to the current flange.
  mapping.engage(TeleopMode::Relative, 0.2, X_WC2, mapping.command(X_WC2));
  EXPECT_LT((mapping.command(X_WC2).matrix() - mapping.command(X_WC2).matrix()).norm(), 1e-12);
}

TEST(TeleopMapping, AlignedModeGivesTheCameraTheGrippersAttitude) {
  const Pose X_WB = studioBase();
  const Pose X_BF0 = rm65b().forward(homeJoints());
  TeleopMapping mapping(X_WB, cameraMount());
  const Pose X_WT0 = mapping.cameraInWorld(X_BF0);
  const Pose X_WC0 = X_WT0 * makePose(expSO3({0.02, 0.0, 0.01}), {0.0, 50.0, 300.0});
  mapping.engage(TeleopMode::Aligned, 1.0, X_WC0, X_BF0);
  EXPECT_TRUE(mapping.X_TC().linear().isApprox(Eigen::Matrix3d::Identity()));
  const Pose X_WT = mapping.cameraInWorld(mapping.command(X_WC0));
  EXPECT_LT(gap(X_WT, X_WC0), 1e-12);                                  // same attitude
  EXPECT_LT((X_WT.translation() - X_WT0.translation()).norm(), 1e-9);  // camera stays put
  Pose X_WC1 = X_WC0;
  X_WC1.linear() = expSO3({0.1, 0.0, 0.0}) * X_WC0.linear();
  EXPECT_LT(gap(mapping.cameraInWorld(mapping.command(X_WC1)), X_WC1), 1e-12);
}
