#include "pamc/core/Pamc.h"

#include "pamc/core/Calibration.h"
#include "pamc/core/Deviation.h"
#include "pamc/core/Errors.h"

#include "SyntheticScene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace pamc::core;
using namespace pamc::testing;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kTrackerMm = 0.1;
constexpr double kTrackerRad = 0.05 * kDeg;

double positionError(const Pose& estimate, const Pose& truth) {
  return (estimate.translation() - truth.translation()).norm();
}
double rotationError(const Pose& estimate, const Pose& truth) {
  return rotationAngle(truth.linear().transpose() * estimate.linear());
}

// N tracker frames of a static robot at one posture.
SampleSet staticCapture(const Scene& scene, const Pose& X_BF, int frames, std::mt19937_64& rng) {
  SampleSet set;
  set.X_FTc = scene.X_FM;
  for (int i = 0; i < frames; ++i) set.samples.push_back(observe(scene, X_BF, rng, kTrackerMm, kTrackerRad));
  return set;
}

}  // namespace

TEST(Pamc, EquationFourInvertsEquationThree) {
  std::mt19937_64 rng(7);
  const Scene scene = randomScene(rng);
  const Pose X_BF = randomFlangePose(rng, 0.5);
  const Pose X_WTc = scene.X_WB * X_BF * scene.X_FM;  // equation (3)
  const Pose X_WB = baseFromCrbm(X_WTc, X_BF, scene.X_FM);
  EXPECT_LT(positionError(X_WB, scene.X_WB), 1e-9);
  EXPECT_LT(rotationError(X_WB, scene.X_WB) / kDeg, 1e-9);
}

TEST(Pamc, ExactDataRecoversTheBaseToRounding) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Scene scene = randomScene(rng);
    SampleSet set;
    set.X_FTc = scene.X_FM;
    for (int i = 0; i < 1 + trial % 5; ++i) set.samples.push_back(observe(scene, randomFlangePose(rng, 1.0), rng));
    const CalibrationResult r = calibratePamc(set);
    EXPECT_LT(positionError(r.X_WB, scene.X_WB), 1e-9) << "trial " << trial;
    EXPECT_LT(rotationError(r.X_WB, scene.X_WB) / kDeg, 1e-9) << "trial " << trial;
    EXPECT_TRUE(r.outliers.empty());
    EXPECT_EQ(r.samples_used, static_cast<int>(set.samples.size()));
    EXPECT_LT(r.residual_position_rms_mm, 1e-9);
  }
}

TEST(Pamc, AveragingShrinksTheErrorLikeOneOverRootN) {
  // RMS base error over 400 seeded trials, 1 frame against 30 frames. The ratio should be
  // sqrt(30) = 5.48; with 400 trials its sampling spread is a few percent, so 15% is the
  // stated tolerance.
  std::mt19937_64 rng(21);
  double sq_one = 0.0, sq_thirty = 0.0, sq_one_rot = 0.0, sq_thirty_rot = 0.0;
  constexpr int kTrials = 400;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Scene scene = randomScene(rng);
    const Pose X_BF = randomFlangePose(rng, 0.7);
    const SampleSet thirty = staticCapture(scene, X_BF, 30, rng);
    SampleSet one = thirty;
    one.samples.resize(1);
    const CalibrationResult r1 = calibratePamc(one);
    const CalibrationResult r30 = calibratePamc(thirty);
    sq_one += std::pow(positionError(r1.X_WB, scene.X_WB), 2);
    sq_thirty += std::pow(positionError(r30.X_WB, scene.X_WB), 2);
    sq_one_rot += std::pow(rotationError(r1.X_WB, scene.X_WB), 2);
    sq_thirty_rot += std::pow(rotationError(r30.X_WB, scene.X_WB), 2);
  }
  const double position_ratio = std::sqrt(sq_one / sq_thirty);
  const double rotation_ratio = std::sqrt(sq_one_rot / sq_thirty_rot);
  EXPECT_NEAR(position_ratio / std::sqrt(30.0), 1.0, 0.15) << "ratio " << position_ratio;
  EXPECT_NEAR(rotation_ratio / std::sqrt(30.0), 1.0, 0.15) << "ratio " << rotation_ratio;
}

TEST(Pamc, OneGlitchInThirtyFramesDoesNotMoveTheResult) {
  std::mt19937_64 rng(31);
  for (int trial = 0; trial < 50; ++trial) {
    const Scene scene = randomScene(rng);
    const SampleSet clean = staticCapture(scene, randomFlangePose(rng, 0.7), 30, rng);
    SampleSet glitched = clean;
    const int bad = trial % 30;
    // A 20 mm / 10 degree glitch in one frame, in a random direction.
    const Eigen::Vector3d dir = gaussian3(rng, 1.0).normalized();
    Pose& X_WM = glitched.samples[bad].X_WM;
    X_WM = X_WM * makePose(expSO3(10 * kDeg * gaussian3(rng, 1.0).normalized()), 20.0 * dir);
    const CalibrationResult r_clean = calibratePamc(clean);
    const CalibrationResult r_glitch = calibratePamc(glitched);
    const Deviation d = deviationBetween(r_clean.X_WB, r_glitch.X_WB);
    EXPECT_LT(d.position_mm, 0.05) << "trial " << trial;
    ASSERT_FALSE(r_glitch.outliers.empty());
    EXPECT_EQ(r_glitch.outliers.front(), bad);
    EXPECT_EQ(r_glitch.samples_used, 30 - static_cast<int>(r_glitch.outliers.size()));
    EXPECT_FALSE(r_glitch.warnings.empty());
  }
}

TEST(Pamc, ReportedUncertaintyMatchesTheTrueError) {
  // Over seeded trials the true error divided by the reported one standard deviation should
  // have an RMS near 1 (within 25%), for the averaged result and for the single-sample one
  // that is stated from the noise model.
  std::mt19937_64 rng(41);
  double z2_thirty = 0.0, z2_one = 0.0;
  constexpr int kTrials = 300;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Scene scene = randomScene(rng);
    const SampleSet thirty = staticCapture(scene, randomFlangePose(rng, 0.7), 30, rng);
    SampleSet one = thirty;
    one.samples.resize(1);
    const CalibrationResult r30 = calibratePamc(thirty);
    const CalibrationResult r1 = calibratePamc(one);
    z2_thirty += std::pow(positionError(r30.X_WB, scene.X_WB) / r30.uncertainty_position_mm, 2);
    z2_one += std::pow(positionError(r1.X_WB, scene.X_WB) / r1.uncertainty_position_mm, 2);
  }
  EXPECT_NEAR(std::sqrt(z2_thirty / kTrials), 1.0, 0.25);
  EXPECT_NEAR(std::sqrt(z2_one / kTrials), 1.0, 0.25);
}

TEST(Pamc, SingleSampleSaysItsUncertaintyIsFromTheNoiseModel) {
  std::mt19937_64 rng(51);
  const Scene scene = randomScene(rng);
  SampleSet set = staticCapture(scene, randomFlangePose(rng, 0.3), 1, rng);
  const CalibrationResult r = calibratePamc(set);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings.front().find("nominal tracker noise"), std::string::npos);
  EXPECT_GT(r.uncertainty_position_mm, 0.0);
}

TEST(Pamc, RefusesWithoutTheMachinedMount) {
  std::mt19937_64 rng(61);
  const Scene scene = randomScene(rng);
  SampleSet set = staticCapture(scene, randomFlangePose(rng, 0.3), 3, rng);
  set.X_FTc.reset();
  try {
    calibratePamc(set);
    FAIL() << "PAMC without body_in_flange must refuse";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("body_in_flange"), std::string::npos);
  }
}

TEST(Pamc, RefusesAnEmptySet) {
  SampleSet set;
  set.X_FTc = Pose::Identity();
  EXPECT_THROW(calibratePamc(set), InputError);
}

// calibrate() records how a result was obtained: the frames of a standstill are one posture.
TEST(Pamc, TheResultCountsTheRobotPosturesItUsed) {
  std::mt19937_64 rng(12);
  const Scene scene = randomScene(rng);
  SampleSet set = staticCapture(scene, randomFlangePose(rng, 0.5), 10, rng);
  EXPECT_EQ(calibrate(set, Method::Pamc).postures, 1);
  for (int posture = 0; posture < 2; ++posture) {
    const SampleSet more = staticCapture(scene, randomFlangePose(rng, 0.5), 10, rng);
    set.samples.insert(set.samples.end(), more.samples.begin(), more.samples.end());
  }
  const CalibrationResult r = calibrate(set, Method::Pamc);
  EXPECT_EQ(r.postures, 3);
  ASSERT_TRUE(r.compute_ms.has_value());
  EXPECT_GE(*r.compute_ms, 0.0);
}
