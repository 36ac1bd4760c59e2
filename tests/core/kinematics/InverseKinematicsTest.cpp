#include "pamc/core/kinematics/InverseKinematics.h"

#include <gtest/gtest.h>

#include "JointSamples.h"

#include <numbers>
#include <random>
#include "pamc/core/Units.h"

using pamc::core::kRadPerDeg;

using namespace pamc::core;

namespace {

using pamc::testing::randomJoints;


struct RoundTrip {
  int solved = 0;
  double worst_position_mm = 0.0;
  double worst_rotation_rad = 0.0;
};

// Random reachable poses (FK of random joints within the limits), solved from a seed near the
// joints that produced them, as teleoperation and planning do (the current joints). Errors are
// recomputed here from the returned joints rather than trusted from the solver.
RoundTrip roundTrips(const SerialChain& arm, int count, double seed_spread_rad, std::uint64_t rng_seed) {
  std::mt19937_64 rng(rng_seed);
  std::uniform_real_distribution<double> spread(-seed_spread_rad, seed_spread_rad);
  RoundTrip out;
  for (int n = 0; n < count; ++n) {
    const JointVector q_true = randomJoints(arm, rng);
    JointVector seed = q_true;
    for (int i = 0; i < arm.dof(); ++i) seed[i] += spread(rng);
    seed = arm.clampToLimits(seed);
    const Pose target = arm.forward(q_true);
    const IkResult r = solveInverseKinematics(arm, target, seed);
    if (!r.ok()) continue;
    EXPECT_FALSE(arm.limitViolation(r.joints)) << *arm.limitViolation(r.joints);
    const Pose reached = arm.forward(r.joints);
    const double dp = (reached.translation() - target.translation()).norm();
    const double dr = rotationAngle(reached.linear().transpose() * target.linear());
    out.worst_position_mm = std::max(out.worst_position_mm, dp);
    out.worst_rotation_rad = std::max(out.worst_rotation_rad, dr);
    ++out.solved;
  }
  return out;
}

}  // namespace

TEST(InverseKinematics, Rm65RoundTripsOverTenThousandRandomPoses) {
  const int count = 10000;
  const RoundTrip r = roundTrips(rm65b(), count, 0.3, 2026);
  std::cout << "[ metrics  ] rm65b seeded +-0.3 rad: solved " << r.solved << "/" << count
            << ", worst position error " << r.worst_position_mm << " mm, worst rotation error "
            << r.worst_rotation_rad << " rad\n";
  EXPECT_GT(r.solved, 0.99 * count);
  EXPECT_LT(r.worst_position_mm, 1e-6);
  EXPECT_LT(r.worst_rotation_rad, 1e-6);
}

// With no useful seed (a random posture anywhere in the limits) the restarts must still find a
// solution for nearly every reachable pose.
TEST(InverseKinematics, Rm65SolvesFromArbitrarySeeds) {
  const int count = 1000;
  const RoundTrip r = roundTrips(rm65b(), count, 2.0 * std::numbers::pi, 7);
  std::cout << "[ metrics  ] rm65b arbitrary seeds: solved " << r.solved << "/" << count << "\n";
  EXPECT_GT(r.solved, 0.97 * count);
  EXPECT_LT(r.worst_position_mm, 1e-6);
  EXPECT_LT(r.worst_rotation_rad, 1e-6);
}

TEST(InverseKinematics, Rm75RedundantArmRoundTrips) {
  const int count = 1000;
  const RoundTrip r = roundTrips(rm75b(), count, 0.3, 3);
  std::cout << "[ metrics  ] rm75b seeded +-0.3 rad: solved " << r.solved << "/" << count << "\n";
  EXPECT_GT(r.solved, 0.99 * count);
  EXPECT_LT(r.worst_position_mm, 1e-6);
}

// A seed a hair away from the producing joints returns those joints, not another of the up to
// eight RM65 solutions for the same pose.
TEST(InverseKinematics, PicksTheSolutionNearestTheSeed) {
  const SerialChain arm = rm65b();
  std::mt19937_64 rng(5);
  for (int n = 0; n < 200; ++n) {
    JointVector q_true = randomJoints(arm, rng);
    q_true[4] = std::copysign(std::max(std::abs(q_true[4]), 0.3), q_true[4]);  // clear of the wrist singularity
    q_true[2] = std::copysign(std::max(std::abs(q_true[2]), 0.3), q_true[2]);  // and of the elbow one
    JointVector seed = q_true;
    seed.array() += 0.01;
    seed = arm.clampToLimits(seed);
    const IkResult r = solveInverseKinematics(arm, arm.forward(q_true), seed);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LT((r.joints - q_true).cwiseAbs().maxCoeff(), 1e-6) << "posture " << n;
  }
}

// J6 covers +-360 deg: of the two equivalent angles the solver returns the one next to the seed.
TEST(InverseKinematics, WrapsTheFullTurnJointTowardsTheSeed) {
  const SerialChain arm = rm65b();
  JointVector q(6);
  q << 10 * kRadPerDeg, 20 * kRadPerDeg, 60 * kRadPerDeg, 30 * kRadPerDeg, 45 * kRadPerDeg, -300 * kRadPerDeg;
  JointVector seed = q;
  seed[5] = 55 * kRadPerDeg;  // same flange pose as -305 deg, which is also within the limits
  const IkResult r = solveInverseKinematics(arm, arm.forward(q), seed);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.joints[5], 60 * kRadPerDeg, 1e-6);
}

TEST(InverseKinematics, UnreachableTargetFailsClearly) {
  const SerialChain arm = rm65b();
  const Pose far = makePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(700.0, 0.0, 240.5));
  const IkResult r = solveInverseKinematics(arm, far, JointVector::Zero(6));
  EXPECT_EQ(r.status, IkStatus::Unreachable);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.message.find("reach"), std::string::npos) << r.message;
  EXPECT_GT(r.position_error_mm, 50.0);
}

// Within the reach sphere but only at an orientation the wrist cannot take: the flange 609 mm
// from the shoulder (almost straight arm) with its z axis pointing back at the shoulder.
TEST(InverseKinematics, ImpossibleOrientationNearFullReachFails) {
  const SerialChain arm = rm65b();
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, 1, 0);
  R.col(1) = Eigen::Vector3d(1, 0, 0);
  R.col(2) = Eigen::Vector3d(0, 0, -1);
  const Pose target = makePose(R, Eigen::Vector3d(0.0, 0.0, 240.5 + 609.0));
  const IkResult r = solveInverseKinematics(arm, target, JointVector::Zero(6));
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.status, IkStatus::InvalidInput);
  EXPECT_FALSE(r.message.empty());
  EXPECT_FALSE(arm.limitViolation(r.joints)) << "the best posture found stays within the limits";
}

TEST(InverseKinematics, InvalidInputIsReportedNotThrown) {
  const SerialChain arm = rm65b();
  const Pose target = arm.forward(JointVector::Constant(6, 0.3));
  EXPECT_EQ(solveInverseKinematics(arm, target, JointVector::Zero(5)).status, IkStatus::InvalidInput);
  JointVector nan_seed = JointVector::Zero(6);
  nan_seed[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solveInverseKinematics(arm, target, nan_seed).status, IkStatus::InvalidInput);
  Pose bad = target;
  bad.matrix()(0, 0) = 3.0;
  EXPECT_EQ(solveInverseKinematics(arm, bad, JointVector::Zero(6)).status, IkStatus::InvalidInput);
}
