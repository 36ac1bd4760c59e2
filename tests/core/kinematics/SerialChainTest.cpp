#include "pamc/core/kinematics/SerialChain.h"

#include "pamc/core/Errors.h"

#include <Eigen/SVD>

#include <gtest/gtest.h>

#include "JointSamples.h"

#include <cmath>
#include <numbers>
#include <random>
#include "pamc/core/Units.h"

using pamc::core::kRadPerDeg;

using namespace pamc::core;

namespace {

using pamc::testing::degrees;
using pamc::testing::randomJoints;

void expectPose(const Pose& X, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  EXPECT_LT((X.linear() - R).cwiseAbs().maxCoeff(), 1e-12) << X.matrix();
  EXPECT_LT((X.translation() - t).norm(), 1e-9) << X.matrix();
}

}  // namespace

// All-zero posture, by hand from the DH table: every link stands on the previous one, the arm
// points straight up (240.5 + 256 + 210 + 144 = 850.5 mm), and the chained rotations
// Rx(90)Rz(90) Rz(90) Rx(90) Rx(-90) Rx(90) leave the flange with x and y reversed.
TEST(SerialChain, Rm65AllZeroPostureStandsStraightUp) {
  const SerialChain arm = rm65b();
  Eigen::Matrix3d R;
  R << -1, 0, 0, 0, -1, 0, 0, 0, 1;
  expectPose(arm.forward(JointVector::Zero(6)), R, {0.0, 0.0, 850.5});
}

// J3 = 90 deg: the forearm (210 mm) and the wrist-flange offset (144 mm) turn horizontal along
// -x at the elbow height 240.5 + 256 = 496.5 mm; the flange's z points along -x, x points down.
TEST(SerialChain, Rm65ElbowBentNinetyDegrees) {
  const SerialChain arm = rm65b();
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, 0, -1);
  R.col(1) = Eigen::Vector3d(0, -1, 0);
  R.col(2) = Eigen::Vector3d(-1, 0, 0);
  expectPose(arm.forward(degrees({0, 0, 90, 0, 0, 0})), R, {-354.0, 0.0, 496.5});
}

// J1 turns the whole arm about the base z axis.
TEST(SerialChain, Rm65BaseJointRotatesAboutBaseZ) {
  const SerialChain arm = rm65b();
  const Pose bent = arm.forward(degrees({0, 0, 90, 0, 0, 0}));
  const Pose turned = arm.forward(degrees({90, 0, 90, 0, 0, 0}));
  const Pose Rz90 = makePose(Eigen::AngleAxisd(90 * kRadPerDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                             Eigen::Vector3d::Zero());
  expectPose(turned, (Rz90 * bent).linear(), {0.0, -354.0, 496.5});
}

// J2 = 90 deg (theta2 = 180 deg): frame 2's x, along the upper arm, is Rx(90) Rz(180) x = -x, so
// the straight 610 mm arm lies horizontal along -x at the shoulder height 240.5 mm.
TEST(SerialChain, Rm65ShoulderNinetyDegreesLaysTheArmFlat) {
  const SerialChain arm = rm65b();
  const Pose X = arm.forward(degrees({0, 90, 0, 0, 0, 0}));
  EXPECT_LT((X.translation() - Eigen::Vector3d(-610.0, 0.0, 240.5)).norm(), 1e-9) << X.matrix();
  EXPECT_LT((X.linear().col(2) - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-12) << X.matrix();
}

TEST(SerialChain, Rm75AllZeroPostureIsIdentityRotation) {
  const SerialChain arm = rm75b();
  ASSERT_EQ(arm.dof(), 7);
  expectPose(arm.forward(JointVector::Zero(7)), Eigen::Matrix3d::Identity(), {0.0, 0.0, 850.5});
  EXPECT_DOUBLE_EQ(arm.reachMm(), 610.0);
}

TEST(SerialChain, Rm65LimitsAndSpeedsAsInDevicesMd) {
  const SerialChain arm = rm65b();
  const double limits[] = {178, 130, 135, 178, 128, 360};
  const double speeds[] = {180, 180, 225, 225, 225, 225};
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(arm.joints()[i].max_rad, limits[i] * kRadPerDeg, 1e-12);
    EXPECT_NEAR(arm.joints()[i].min_rad, -limits[i] * kRadPerDeg, 1e-12);
    EXPECT_NEAR(arm.joints()[i].max_speed_rad_s, speeds[i] * kRadPerDeg, 1e-12);
  }
  EXPECT_DOUBLE_EQ(arm.reachMm(), 610.0);
  EXPECT_FALSE(arm.limitViolation(degrees({0, 0, 135, 0, 0, 0})));
  const auto violation = arm.limitViolation(degrees({0, 0, 136, 0, 0, 0}));
  ASSERT_TRUE(violation);
  EXPECT_NE(violation->find("J3"), std::string::npos) << *violation;
  EXPECT_THROW(arm.forward(JointVector::Zero(5)), InputError);
}

TEST(SerialChain, RejectsBadTables) {
  EXPECT_THROW(SerialChain("empty", {}), InputError);
  EXPECT_THROW(SerialChain("inverted", {DhJoint{0, 0, 0, 0, 1.0, -1.0, 1.0}}), InputError);
  EXPECT_THROW(SerialChain("slow", {DhJoint{0, 0, 0, 0, -1.0, 1.0, 0.0}}), InputError);
}

TEST(SerialChain, JacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(11);
  for (const SerialChain& arm : {rm65b(), rm75b()}) {
    for (int trial = 0; trial < 200; ++trial) {
      const JointVector q = randomJoints(arm, rng);
      const Jacobian J = arm.jacobian(q);
      const double h = 1e-6;
      for (int i = 0; i < arm.dof(); ++i) {
        JointVector qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        const Pose Xp = arm.forward(qp), Xm = arm.forward(qm);
        const Eigen::Vector3d v = (Xp.translation() - Xm.translation()) / (2 * h);
        const Eigen::Vector3d w = logSO3(Xp.linear() * Xm.linear().transpose()) / (2 * h);
        EXPECT_LT((J.block<3, 1>(0, i) - v).norm(), 1e-5) << arm.name() << " joint " << i;
        EXPECT_LT((J.block<3, 1>(3, i) - w).norm(), 1e-8) << arm.name() << " joint " << i;
      }
    }
  }
}

TEST(SerialChain, ManipulabilityVanishesAtTheSingularities) {
  const SerialChain arm = rm65b();
  const JointVector good = degrees({10, 20, 60, 30, 45, 0});
  EXPECT_GT(arm.manipulability(good), 1e-3);
  EXPECT_LT(arm.conditionNumber(good), 100.0);
  EXPECT_GE(arm.conditionNumber(good), 1.0);
  // Elbow (q3 = 0, the all-zero posture) and wrist (q5 = 0) singularities of devices.md.
  for (const JointVector& singular : {JointVector(JointVector::Zero(6)), degrees({10, 20, 60, 30, 0, 0})}) {
    EXPECT_LT(arm.manipulability(singular), 1e-6 * arm.manipulability(good));
    EXPECT_GT(arm.conditionNumber(singular), 1e8);
  }
}

TEST(SerialChain, ConditionNumberAgreesWithTheSingularValuesNearAndFarFromSingularities) {
  // conditionNumber() takes a fast eigenvalue path away from singularities and the SVD near
  // them; both must give sigma_max / sigma_min of the position-scaled Jacobian.
  for (const SerialChain& arm : {rm65b(), rm75b()}) {
    std::mt19937_64 rng(3);
    for (int n = 0; n < 500; ++n) {
      Eigen::VectorXd q(arm.dof());
      for (int i = 0; i < arm.dof(); ++i) {
        const DhJoint& j = arm.joints()[static_cast<std::size_t>(i)];
        q[i] = std::uniform_real_distribution<double>(j.min_rad, j.max_rad)(rng);
      }
      if (n % 5 == 0) q[arm.dof() == 6 ? 4 : 5] = std::pow(10.0, -1.0 - n % 7);  // toward the wrist singularity
      Jacobian J = arm.jacobian(q);
      J.bottomRows<3>() *= arm.lengthScaleMm();
      const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues();
      const double expected = s[0] / s[5];
      EXPECT_NEAR(arm.conditionNumber(q) / expected, 1.0, 1e-6) << arm.name() << " condition " << expected;
    }
  }
}
