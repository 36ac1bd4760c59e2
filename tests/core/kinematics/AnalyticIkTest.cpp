// The RM65-B closed form (Rm65AnalyticIk) and teleoperation's ContinuousIk: forward-kinematics
// round trips, the 8 configurations, the labels against their geometric definition, continuity
// on paths (no configuration change, J4/J6 through the wrist singularity), the RM75-B's
// numerical path, and the layout check.
#include "pamc/core/kinematics/AnalyticIk.h"
#include "pamc/core/kinematics/InverseKinematics.h"

#include <gtest/gtest.h>

#include "JointSamples.h"

#include <cmath>
#include <numbers>
#include <random>
#include <set>
#include <tuple>
#include "pamc/core/Units.h"

using namespace pamc::core;

namespace {

using pamc::testing::degrees;
using pamc::testing::randomJoints;

constexpr double kPi = std::numbers::pi;

double positionError(const Pose& a, const Pose& b) { return (a.translation() - b.translation()).norm(); }
double rotationError(const Pose& a, const Pose& b) { return rotationAngle(a.linear().transpose() * b.linear()); }

// The same DH table with every joint free over a full turn, so all 8 solutions are inside.
SerialChain withFullTurnLimits(const SerialChain& chain) {
  std::vector<DhJoint> joints = chain.joints();
  for (DhJoint& j : joints) {
    j.min_rad = -kPi;
    j.max_rad = kPi;
  }
  return SerialChain(chain.name() + "-free", joints);
}

// A chain of the RM65-B's layout with other lengths, offsets, twist signs and an elbow offset
// a_3: what forChain() must accept by its table, not its name.
SerialChain otherArmOfTheLayout() {
  auto joint = [](double a, double alpha_deg, double d, double offset_deg, double limit_deg) {
    return DhJoint{a, alpha_deg * kRadPerDeg, d, offset_deg * kRadPerDeg, -limit_deg * kRadPerDeg,
                   limit_deg * kRadPerDeg, 3.0};
  };
  return SerialChain("custom-arm", {
                                        joint(0.0, 0.0, 300.0, 10.0, 170.0),
                                        joint(0.0, -90.0, 0.0, -30.0, 140.0),
                                        joint(320.0, 0.0, 0.0, 45.0, 150.0),
                                        joint(35.0, -90.0, 280.0, 0.0, 180.0),
                                        joint(0.0, 90.0, 0.0, 20.0, 120.0),
                                        joint(0.0, -90.0, 90.0, 0.0, 400.0),
                                    });
}

// The labels recomputed from link frames, as configurationOf's comment defines them.
ArmConfiguration geometricConfiguration(const SerialChain& chain, const JointVector& q) {
  const std::vector<Pose> frames = chain.linkFrames(q);
  const Pose X_1B = frames[0].inverse();
  const Eigen::Vector3d W = X_1B * frames[3].translation();  // wrist centre: link 4's origin
  const Eigen::Vector3d E = X_1B * frames[2].translation();  // elbow: link 3's origin
  // Front: where the upper arm points at J2 = 0, or at +90 deg when upright at 0.
  JointVector q_ref = q;
  q_ref[1] = 0.0;
  Eigen::Vector3d upper = chain.linkFrames(q_ref)[0].inverse() * chain.linkFrames(q_ref)[2].translation();
  if (std::abs(upper.x()) < 0.5 * upper.norm()) {
    q_ref[1] = kPi / 2.0;
    upper = chain.linkFrames(q_ref)[0].inverse() * chain.linkFrames(q_ref)[2].translation();
  }
  ArmConfiguration c;
  c.shoulder = W.x() * upper.x() >= 0.0 ? 1 : -1;
  c.elbow = (W.x() * E.z() - W.z() * E.x()) * W.x() >= 0.0 ? 1 : -1;
  c.wrist = std::sin(q[4] + chain.joints()[4].offset_rad) >= 0.0 ? 1 : -1;
  return c;
}

bool nearSingular(const Rm65AnalyticIk& ik, const JointVector& q) {
  const Rm65AnalyticIk::Margins m = ik.marginsOf(q);
  return m.shoulder_mm < 1.0 || m.elbow_sine < 1e-3 || m.wrist_sine < 1e-3;
}

double angleDistance(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * kPi)); }

// Round trips over random postures within the limits: the solution in q's configuration is q
// itself (multi-turn joints modulo a turn), every returned solution meets the target and is
// inside the limits, and its label is its configurationOf.
void roundTrips(const SerialChain& arm, int count, std::uint64_t rng_seed) {
  const auto ik = Rm65AnalyticIk::forChain(arm);
  ASSERT_TRUE(ik) << *Rm65AnalyticIk::layoutMismatch(arm);
  std::mt19937_64 rng(rng_seed);
  int checked = 0;
  double worst_position = 0.0, worst_rotation = 0.0, worst_joint = 0.0;
  for (int n = 0; n < count; ++n) {
    const JointVector q = randomJoints(arm, rng);
    if (nearSingular(*ik, q)) continue;
    ++checked;
    const Pose target = arm.forward(q);
    const auto solutions = ik->solveAll(target);
    ASSERT_FALSE(solutions.empty()) << "no solution for a forward-kinematics pose";
    ASSERT_LE(solutions.size(), 8u);
    const ArmConfiguration own = ik->configurationOf(q);
    int own_found = 0;
    for (const AnalyticIkSolution& s : solutions) {
      EXPECT_FALSE(arm.limitViolation(s.joints)) << *arm.limitViolation(s.joints);
      const Pose reached = arm.forward(s.joints);
      worst_position = std::max(worst_position, positionError(reached, target));
      worst_rotation = std::max(worst_rotation, rotationError(reached, target));
      EXPECT_EQ(ik->configurationOf(s.joints), s.configuration);
      if (s.configuration == own) {
        ++own_found;
        for (int i = 0; i < 6; ++i) worst_joint = std::max(worst_joint, angleDistance(s.joints[i], q[i]));
      }
    }
    EXPECT_EQ(own_found, 1) << "configuration " << own.describe();
  }
  EXPECT_GT(checked, count * 9 / 10);
  EXPECT_LT(worst_position, 1e-8);
  EXPECT_LT(worst_rotation, 1e-10);
  EXPECT_LT(worst_joint, 1e-7);
}

}  // namespace

TEST(AnalyticIk, Rm65RoundTripsOverFiveThousandRandomPostures) { roundTrips(rm65b(), 5000, 7); }

TEST(AnalyticIk, AnotherArmOfTheSameLayoutRoundTrips) { roundTrips(otherArmOfTheLayout(), 3000, 8); }

TEST(AnalyticIk, AllEightConfigurationsWhereTheyExist) {
  const SerialChain arm = rm65b();
  const SerialChain free_arm = withFullTurnLimits(arm);
  const auto ik = Rm65AnalyticIk::forChain(arm);
  const auto free_ik = Rm65AnalyticIk::forChain(free_arm);
  ASSERT_TRUE(ik && free_ik);
  std::mt19937_64 rng(11);
  int with_all_eight_inside_real_limits = 0;
  for (int n = 0; n < 2000; ++n) {
    const JointVector q = randomJoints(arm, rng);
    if (nearSingular(*ik, q)) continue;
    const Pose target = arm.forward(q);
    const auto all = free_ik->solveAll(target);
    // Without limits a pose off the singular sets has exactly 8 solutions, one per label.
    std::set<std::tuple<int, int, int>> labels;
    for (const AnalyticIkSolution& s : all) {
      labels.insert({s.configuration.shoulder, s.configuration.elbow, s.configuration.wrist});
      EXPECT_LT(positionError(free_arm.forward(s.joints), target), 1e-8);
      EXPECT_LT(rotationError(free_arm.forward(s.joints), target), 1e-10);
      EXPECT_EQ(free_ik->configurationOf(s.joints), s.configuration);
    }
    ASSERT_EQ(all.size(), 8u);
    EXPECT_EQ(labels.size(), 8u);
    // With the real limits: exactly those of the 8 that are inside them.
    const auto real = ik->solveAll(target);
    std::size_t inside = 0;
    for (const AnalyticIkSolution& s : all) {
      if (arm.limitViolation(s.joints)) continue;
      ++inside;
      bool found = false;
      for (const AnalyticIkSolution& r : real)
        found = found || (r.configuration == s.configuration && (r.joints - s.joints).cwiseAbs().maxCoeff() < 1e-9);
      EXPECT_TRUE(found) << s.configuration.describe();
    }
    EXPECT_EQ(real.size(), inside);
    with_all_eight_inside_real_limits += real.size() == 8;
  }
  EXPECT_GT(with_all_eight_inside_real_limits, 0);
}

TEST(AnalyticIk, ConfigurationOfMatchesItsGeometricDefinition) {
  for (const SerialChain& arm : {rm65b(), otherArmOfTheLayout()}) {
    const auto ik = Rm65AnalyticIk::forChain(arm);
    ASSERT_TRUE(ik);
    std::mt19937_64 rng(12);
    std::set<std::tuple<int, int, int>> seen;
    for (int n = 0; n < 3000; ++n) {
      const JointVector q = randomJoints(arm, rng);
      if (nearSingular(*ik, q)) continue;
      const ArmConfiguration c = ik->configurationOf(q);
      EXPECT_EQ(c, geometricConfiguration(arm, q)) << arm.name();
      seen.insert({c.shoulder, c.elbow, c.wrist});
    }
    EXPECT_EQ(seen.size(), 8u) << arm.name();
  }
}

TEST(AnalyticIk, TheWorkingPostureReadsAsFrontUpNotFlipped) {
  const auto ik = Rm65AnalyticIk::forChain(rm65b());
  ASSERT_TRUE(ik);
  const ArmConfiguration c = ik->configurationOf(degrees({0, 20, 70, 0, 60, 0}));
  EXPECT_EQ(c.describe(), "shoulder front, elbow up, wrist not flipped");
  EXPECT_EQ(ik->configurationOf(degrees({0, 20, 70, 0, -60, 0})).describe(), "shoulder front, elbow up, wrist flipped");
}

TEST(AnalyticIk, MultiTurnJ6AppearsOnceAtTheAngleNearestZero) {
  const SerialChain arm = rm65b();
  const auto ik = Rm65AnalyticIk::forChain(arm);
  const JointVector q = degrees({10, 30, 60, 20, 50, 300});
  const auto solutions = ik->solveAll(arm.forward(q));
  int own = 0;
  for (const AnalyticIkSolution& s : solutions) {
    EXPECT_LE(std::abs(s.joints[5]), kPi + 1e-12);
    if (s.configuration == ik->configurationOf(q)) {
      ++own;
      EXPECT_NEAR(s.joints[5], q[5] - 2.0 * kPi, 1e-9);
    }
  }
  EXPECT_EQ(own, 1);
  // With a seed, the equivalent nearest the seed.
  for (const AnalyticIkSolution& s : ik->solveAll(arm.forward(q), q))
    if (s.configuration == ik->configurationOf(q)) {
      EXPECT_NEAR(s.joints[5], q[5], 1e-9);
    }
}

TEST(AnalyticIk, UnreachableTargetHasNoSolutionAndAReason) {
  const SerialChain arm = rm65b();
  const auto ik = Rm65AnalyticIk::forChain(arm);
  const Pose far = makePose(Eigen::Matrix3d::Identity(), {900, 0, 300});
  EXPECT_TRUE(ik->solveAll(far).empty());
  EXPECT_NE(ik->unreachableReason(far).find("beyond the 466 mm"), std::string::npos) << ik->unreachableReason(far);
  const IkResult r = ContinuousIk(arm).solve(far, degrees({0, 20, 70, 0, 60, 0}));
  EXPECT_EQ(r.status, IkStatus::Unreachable);
  EXPECT_NE(r.message.find("wrist centre"), std::string::npos) << r.message;
}

TEST(AnalyticIk, ForChainChecksTheLayoutNotTheName) {
  EXPECT_TRUE(Rm65AnalyticIk::forChain(rm65b()));
  EXPECT_TRUE(Rm65AnalyticIk::forChain(otherArmOfTheLayout()));
  EXPECT_FALSE(Rm65AnalyticIk::forChain(rm75b()));
  EXPECT_NE(Rm65AnalyticIk::layoutMismatch(rm75b())->find("7 joints"), std::string::npos);

  // Named rm65b, but its wrist is not spherical (J5 offset 10 mm from J4).
  std::vector<DhJoint> joints = rm65b().joints();
  joints[4].a_mm = 10.0;
  const SerialChain offset_wrist("rm65b", joints);
  EXPECT_FALSE(Rm65AnalyticIk::forChain(offset_wrist));
  EXPECT_NE(Rm65AnalyticIk::layoutMismatch(offset_wrist)->find("joint 5: a_{i-1} = 10 mm"), std::string::npos)
      << *Rm65AnalyticIk::layoutMismatch(offset_wrist);
  // J3 not parallel to J2 (a UR-style shoulder would differ here too).
  joints = rm65b().joints();
  joints[2].alpha_rad = kPi / 2.0;
  EXPECT_FALSE(Rm65AnalyticIk::forChain(SerialChain("rm65b", joints)));
  // A shoulder offset along J2.
  joints = rm65b().joints();
  joints[1].d_mm = 50.0;
  EXPECT_FALSE(Rm65AnalyticIk::forChain(SerialChain("rm65b", joints)));

  EXPECT_TRUE(ContinuousIk(rm65b()).closedForm());
  EXPECT_TRUE(ContinuousIk(otherArmOfTheLayout()).closedForm());
  EXPECT_FALSE(ContinuousIk(rm75b()).closedForm());
  EXPECT_FALSE(ContinuousIk(offset_wrist).closedForm());
}

TEST(ContinuousIk, StatusName) { EXPECT_EQ(ikStatusName(IkStatus::ConfigurationChange), "configuration change"); }

TEST(ContinuousIk, Rm65RoundTripsFromNearbySeedsStayInTheSeedsConfiguration) {
  const SerialChain arm = rm65b();
  const ContinuousIk solver(arm);
  const auto ik = Rm65AnalyticIk::forChain(arm);
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> spread(-0.02, 0.02);
  int solved = 0, tried = 0;
  for (int n = 0; n < 3000; ++n) {
    const JointVector q = randomJoints(arm, rng);
    if (nearSingular(*ik, q)) continue;
    JointVector seed = q;
    for (int i = 0; i < 6; ++i) seed[i] += spread(rng);
    seed = arm.clampToLimits(seed);
    if (ik->configurationOf(seed) != ik->configurationOf(q)) continue;
    ++tried;
    const Pose target = arm.forward(q);
    const IkResult r = solver.solve(target, seed);
    ASSERT_TRUE(r.ok()) << r.message;
    ++solved;
    EXPECT_LT((r.joints - q).cwiseAbs().maxCoeff(), 1e-7);
    EXPECT_LT(positionError(arm.forward(r.joints), target), 1e-6);
    EXPECT_LT(rotationError(arm.forward(r.joints), target), 1e-9);
    EXPECT_LT(r.position_error_mm, 1e-6);
  }
  EXPECT_EQ(solved, tried);
  EXPECT_GT(tried, 2000);
}

TEST(ContinuousIk, HoldsWithConfigurationChangeWhenThePathCrossesTheJ1Axis) {
  // The flange moves in a straight line (constant attitude) that carries the wrist centre over
  // the J1 axis. Following it continuously means the shoulder label changes (the arm leans back
  // over the top); staying in the label means J1 turning half a turn. ContinuousIk must do
  // neither: it succeeds up to the crossing in the starting configuration, then holds.
  const SerialChain arm = rm65b();
  const ContinuousIk solver(arm);
  const auto ik = Rm65AnalyticIk::forChain(arm);
  JointVector q = degrees({0, 30, 60, 0, 90, 0});
  const Pose start = arm.forward(q);
  const ArmConfiguration configuration = ik->configurationOf(q);
  const Eigen::Vector3d wrist = start.translation() - 144.0 * start.linear().col(2);
  const Eigen::Vector3d across(-2.0 * wrist.x(), -2.0 * wrist.y(), 0.0);  // to the mirror point
  int successes = 0, changes = 0;
  std::string message;
  for (int k = 1; k <= 300; ++k) {  // the axis is crossed between steps 198 and 199
    Pose target = start;
    target.translation() += across * (k / 397.0);
    const IkResult r = solver.solve(target, q);
    if (r.ok()) {
      ASSERT_EQ(changes, 0) << "solved again after a hold, step " << k;
      EXPECT_EQ(ik->configurationOf(r.joints), configuration) << "step " << k;
      EXPECT_LT((r.joints - q).cwiseAbs().maxCoeff(), 90.0 * kRadPerDeg);
      q = r.joints;
      ++successes;
    } else {
      ASSERT_EQ(r.status, IkStatus::ConfigurationChange) << r.message;
      EXPECT_EQ(r.joints, q);  // the hold: the seed back
      ++changes;
      message = r.message;
    }
  }
  EXPECT_EQ(successes, 198);
  EXPECT_EQ(changes, 102);
  EXPECT_NE(message.find(configuration.describe()), std::string::npos) << message;
  EXPECT_NE(message.find("shoulder back"), std::string::npos) << message;
}

TEST(ContinuousIk, HoldsWithConfigurationChangeWhenTheWristWouldFlip) {
  // Seed J5 = +40 deg; the target is the same flange pose as J5 = -40 deg. Within the seed's
  // label that pose needs J4 and J6 turned half a turn; the continuous answer is the other label.
  const SerialChain arm = rm65b();
  const ContinuousIk solver(arm);
  const JointVector seed = degrees({10, 20, 70, 30, 40, 20});
  const Pose target = arm.forward(degrees({10, 20, 70, 30, -40, 20}));
  const IkResult r = solver.solve(target, seed);
  EXPECT_EQ(r.status, IkStatus::ConfigurationChange);
  EXPECT_NE(r.message.find("wrist flipped"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("wrist not flipped"), std::string::npos) << r.message;
  EXPECT_EQ(r.joints, seed);
}

TEST(ContinuousIk, NeverAnswersInAnotherConfiguration) {
  // Random seeds and random targets anywhere: every success is in the seed's configuration
  // (the wrist label may differ only inside the band around J5 = 0), and a target whose
  // solutions all lie in other configurations is held with ConfigurationChange naming both.
  const SerialChain arm = rm65b();
  const ContinuousIk solver(arm);
  const auto ik = Rm65AnalyticIk::forChain(arm);
  const double band = std::sin(solver.options().wrist_band_rad);
  std::mt19937_64 rng(31);
  int successes = 0, changes = 0;
  for (int n = 0; n < 3000; ++n) {
    const JointVector seed = randomJoints(arm, rng);
    const JointVector q = randomJoints(arm, rng);
    if (nearSingular(*ik, seed)) continue;
    const ArmConfiguration own = ik->configurationOf(seed);
    const bool seed_in_band = ik->marginsOf(seed).wrist_sine < band;
    auto matches = [&](const JointVector& p) {
      const ArmConfiguration c = ik->configurationOf(p);
      return c.shoulder == own.shoulder && c.elbow == own.elbow &&
             (c.wrist == own.wrist || seed_in_band || ik->marginsOf(p).wrist_sine < band);
    };
    const Pose target = arm.forward(q);
    const IkResult r = solver.solve(target, seed);
    if (r.ok()) {
      ++successes;
      EXPECT_TRUE(matches(r.joints)) << own.describe() << " -> " << ik->configurationOf(r.joints).describe();
      continue;
    }
    EXPECT_EQ(r.joints, seed);
    bool any_matching = false;
    for (const AnalyticIkSolution& s : ik->solveAll(target)) any_matching = any_matching || matches(s.joints);
    if (!any_matching) {
      ++changes;
      ASSERT_EQ(r.status, IkStatus::ConfigurationChange) << r.message;
      EXPECT_NE(r.message.find("than the arm's (" + own.describe() + ")"), std::string::npos) << r.message;
    }
  }
  EXPECT_GT(successes, 100) << successes;
  EXPECT_GT(changes, 300) << changes;
}

TEST(ContinuousIk, J6NeverUnwindsAFullTurnAtItsLimit) {
  const SerialChain arm = rm65b();
  const ContinuousIk solver(arm);
  const JointVector seed = degrees({10, 20, 70, 30, 40, 358});
  // 2 deg further than the seed: J6 at 360 + 0.5 is beyond the limit; within the limits the
  // same flange pose needs J6 = 0.5 deg, a full turn back.
  const IkResult r = solver.solve(arm.forward(degrees({10, 20, 70, 30, 40, 0.5})), seed);
  EXPECT_NE(r.status, IkStatus::Success);
  EXPECT_NE(r.message.find("J6 would be at 360.5"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("unwind a full turn"), std::string::npos) << r.message;
  // A step within the limit is fine and stays near the seed.
  const IkResult ok = solver.solve(arm.forward(degrees({10, 20, 70, 30, 40, 359.5})), seed);
  ASSERT_TRUE(ok.ok()) << ok.message;
  EXPECT_NEAR(ok.joints[5], 359.5 * kRadPerDeg, 1e-9);
}

TEST(ContinuousIk, J4AndJ6StayContinuousThroughTheWristSingularity) {
  // J5 sweeps from +3 deg through 0 to -3 deg with J4 and J6 fixed: the flange rotates
  // smoothly. ContinuousIk must follow with J4/J6 unchanged (the wrist label changes inside the
  // band, which is not a configuration change), including the exactly singular J5 = 0.
  const SerialChain arm = rm65b();
  const ContinuousIk solver(arm);
  const auto ik = Rm65AnalyticIk::forChain(arm);
  JointVector q = degrees({15, 25, 65, 40, 3, -30});
  for (int k = 0; k <= 60; ++k) {
    JointVector q_true = q;
    q_true[4] = (3.0 - 0.1 * k) * kRadPerDeg;
    const Pose target = arm.forward(q_true);
    const IkResult r = solver.solve(target, q);
    ASSERT_TRUE(r.ok()) << "J5 = " << q_true[4] * kDegPerRad << ": " << r.message;
    EXPECT_LT(positionError(arm.forward(r.joints), target), 1e-6);
    EXPECT_LT(rotationError(arm.forward(r.joints), target), 1e-9);
    EXPECT_LT((r.joints - q_true).cwiseAbs().maxCoeff(), 1e-6) << "J5 = " << q_true[4] * kDegPerRad;
    q = r.joints;
  }
  EXPECT_EQ(ik->configurationOf(q).wrist, -1);
}

TEST(ContinuousIk, NearSingularPosturesKeepJ4AndJ6AtTheSeed) {
  const SerialChain arm = rm65b();
  const ContinuousIk solver(arm);
  for (double j5 : {1e-3, 1e-6, 1e-9, 1e-12, 0.0, -1e-12, -1e-7}) {
    JointVector q = degrees({-20, 35, 50, 70, 0, 120});
    q[4] = j5;
    const Pose target = arm.forward(q);
    const IkResult r = solver.solve(target, q);
    ASSERT_TRUE(r.ok()) << "J5 = " << j5 << ": " << r.message;
    EXPECT_LT(positionError(arm.forward(r.joints), target), 1e-6) << j5;
    EXPECT_LT(rotationError(arm.forward(r.joints), target), 1e-9) << j5;
    // Only J4 + J6 is fixed by the pose as J5 -> 0; neither may jump away from the seed.
    EXPECT_LT(std::abs(r.joints[3] - q[3]), 1e-3) << j5;
    EXPECT_LT(std::abs(r.joints[5] - q[5]), 1e-3) << j5;
    // A slightly rotated target about the flange axis: J6 takes it, J4 stays.
    Pose turned = target;
    turned.linear() = target.linear() * Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const IkResult t = solver.solve(turned, q);
    ASSERT_TRUE(t.ok()) << t.message;
    EXPECT_LT((t.joints - q).cwiseAbs().maxCoeff(), 0.05) << j5;
  }
  // The upright all-zero posture is on the shoulder and elbow boundaries: moving off it is
  // allowed in whichever labels the target needs.
  const JointVector zero = JointVector::Zero(6);
  for (const Eigen::Vector3d& step : {Eigen::Vector3d(5, 0, -5), Eigen::Vector3d(-5, 0, -5)}) {
    Pose target = arm.forward(zero);
    target.translation() += step;
    const IkResult r = solver.solve(target, zero);
    EXPECT_TRUE(r.ok()) << r.message;
  }
}

TEST(ContinuousIk, Rm75FollowsASmoothPathContinuously) {
  const SerialChain arm = rm75b();
  const ContinuousIk solver(arm);
  ASSERT_FALSE(solver.closedForm());
  const JointVector q0 = degrees({10, 30, -20, 70, 15, 40, 0});
  JointVector q = q0;
  double worst_step = 0.0;
  for (int k = 1; k <= 600; ++k) {
    const double s = k / 600.0 * 2.0 * kPi;
    JointVector q_path = q0;
    for (int i = 0; i < 7; ++i) q_path[i] += 12.0 * kRadPerDeg * std::sin(s * (1.0 + 0.3 * i));
    const Pose target = arm.forward(q_path);
    const IkResult r = solver.solve(target, q);
    ASSERT_TRUE(r.ok()) << "step " << k << ": " << r.message;
    EXPECT_LT(positionError(arm.forward(r.joints), target), 1e-6);
    worst_step = std::max(worst_step, (r.joints - q).cwiseAbs().maxCoeff());
    q = r.joints;
  }
  // Path steps move each joint by at most ~0.4 deg; a redundant arm may drift along its
  // self-motion but never jumps.
  EXPECT_LT(worst_step, 3.0 * kRadPerDeg);
}

TEST(ContinuousIk, Rm75RefusesAJumpBeyondTheBound) {
  const SerialChain arm = rm75b();
  ContinuousIkOptions options;
  options.max_joint_step_rad = 5.0 * kRadPerDeg;
  const ContinuousIk solver(arm, options);
  const JointVector seed = degrees({10, 30, -20, 70, 15, 40, 0});
  const IkResult near = solver.solve(arm.forward(degrees({11, 31, -19, 71, 16, 41, 1})), seed);
  EXPECT_TRUE(near.ok()) << near.message;
  const IkResult far = solver.solve(arm.forward(degrees({40, 60, -20, 30, 15, 40, 0})), seed);
  EXPECT_EQ(far.status, IkStatus::ConfigurationChange);
  EXPECT_NE(far.message.find("more than the 5 deg"), std::string::npos) << far.message;
  EXPECT_EQ(far.joints, seed);
}

TEST(ContinuousIk, BadInputIsInvalidInput) {
  const ContinuousIk solver(rm65b());
  EXPECT_EQ(solver.solve(Pose::Identity(), JointVector::Zero(5)).status, IkStatus::InvalidInput);
  JointVector nan = JointVector::Zero(6);
  nan[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver.solve(Pose::Identity(), nan).status, IkStatus::InvalidInput);
  Pose skew = Pose::Identity();
  skew.linear()(0, 1) = 0.5;
  EXPECT_EQ(solver.solve(skew, JointVector::Zero(6)).status, IkStatus::InvalidInput);
}

TEST(ContinuousIk, CopiesSolveAlike) {
  const ContinuousIk a(rm65b());
  ContinuousIk b = a;
  ContinuousIk c(rm75b());
  c = a;
  const JointVector seed = degrees({0, 20, 70, 0, 60, 0});
  const Pose target = rm65b().forward(degrees({1, 21, 69, 1, 59, 1}));
  EXPECT_EQ(a.solve(target, seed).joints, b.solve(target, seed).joints);
  EXPECT_EQ(a.solve(target, seed).joints, c.solve(target, seed).joints);
  EXPECT_TRUE(c.closedForm());
}
