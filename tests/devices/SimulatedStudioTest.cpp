#include "pamc/devices/sim/SimulatedStudio.h"

#include "pamc/core/Errors.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include "pamc/core/Units.h"

using pamc::core::kRadPerDeg;

using namespace pamc;
using namespace pamc::devices;

namespace {


SimulatedStudioConfig quietConfig() {
  SimulatedStudioConfig c;
  c.tracker.occlusions_per_s = 0.0;
  c.tracker.glitches_per_s = 0.0;
  return c;
}

std::vector<TrackerFrame> run(SimulatedStudio& studio, double seconds, double dt = 0.01) {
  std::vector<TrackerFrame> frames;
  for (double t = 0.0; t < seconds - 1e-9; t += dt) {
    studio.step(dt);
    for (auto& f : studio.takeFrames()) frames.push_back(std::move(f));
  }
  return frames;
}

}  // namespace

TEST(SimulatedStudio, SameSeedSameEverything) {
  SimulatedStudioConfig config;
  config.tracker.occlusions_per_s = 5.0;
  config.tracker.glitches_per_s = 5.0;
  config.gripper_motion = GripperMotion::Jerky;
  SimulatedStudio a(config), b(config);
  std::vector<double> target = {0.3, -0.2, 1.2, 0.1, 0.9, 0.4};
  ASSERT_TRUE(a.moveJoints(target, 0.5));
  ASSERT_TRUE(b.moveJoints(target, 0.5));
  const auto fa = run(a, 2.0), fb = run(b, 2.0);
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t i = 0; i < fa.size(); ++i) {
    ASSERT_EQ(fa[i].t_s, fb[i].t_s);
    ASSERT_EQ(fa[i].bodies.size(), fb[i].bodies.size());
    for (const auto& [name, obs] : fa[i].bodies) {
      const auto& other = fb[i].bodies.at(name);
      ASSERT_EQ(obs.has_value(), other.has_value()) << name << " frame " << i;
      if (obs) {
        ASSERT_EQ(obs->X_KBody.matrix(), other->X_KBody.matrix());
      }
    }
  }
  EXPECT_EQ(a.robotState().joints_rad, b.robotState().joints_rad);
  EXPECT_EQ(a.truth().X_WB.matrix(), b.truth().X_WB.matrix());

  config.seed = 2;
  SimulatedStudio c(config);
  EXPECT_NE(c.truth().X_WB.matrix(), a.truth().X_WB.matrix()) << "the hidden base pose depends on the seed";
}

TEST(SimulatedStudio, TrackerRateAndLatency) {
  SimulatedStudioConfig config = quietConfig();
  config.tracker.latency_s = 0.02;
  SimulatedStudio studio(config);
  studio.step(0.015);
  EXPECT_TRUE(studio.takeFrames().empty()) << "no frame before its latency has passed";
  studio.step(0.01);
  const auto first = studio.takeFrames();
  ASSERT_FALSE(first.empty());
  EXPECT_DOUBLE_EQ(first.front().t_s, 0.0);
  const auto frames = run(studio, 10.0);
  EXPECT_NEAR(static_cast<double>(first.size() + frames.size()) / 10.025, 300.0, 2.0);
  for (std::size_t i = 1; i < frames.size(); ++i) ASSERT_NEAR(frames[i].t_s - frames[i - 1].t_s, 1.0 / 300.0, 1e-9);
  for (const char* body : {kReferenceBody, kCrbmBody, kGripperBody}) EXPECT_TRUE(frames.back().bodies.contains(body));
  EXPECT_FALSE(frames.back().bodies.contains(kGrbmBody)) << "the GRBM is not mounted by default";
}

// Without noise, the tracker sees exactly the truth: X_WTc = X_WB * X_BF(q) * X_FTc.
TEST(SimulatedStudio, NoiseFreeTrackerMatchesTheChain) {
  SimulatedStudioConfig config = quietConfig();
  config.tracker.noise_mm = 0.0;
  config.tracker.noise_rad = 0.0;
  config.grbm_mounted = true;
  SimulatedStudio studio(config);
  ASSERT_TRUE(studio.moveJoints({0.4, -0.3, 1.1, 0.5, 0.7, -0.2}, 1.0));
  const auto frames = run(studio, 1.0);
  const TrackerFrame& f = frames.back();
  const core::Pose X_BF = studio.robotModel().forward(studio.trueJoints());
  const auto X_WTc = bodyInReference(f, kCrbmBody, kReferenceBody);
  const auto X_WM = bodyInReference(f, kGrbmBody, kReferenceBody);
  ASSERT_TRUE(X_WTc && X_WM);
  const auto& truth = studio.truth();
  EXPECT_LT(((*X_WTc).matrix() - (truth.X_WB * X_BF * truth.X_FTc).matrix()).norm(), 1e-9);
  EXPECT_LT(((*X_WM).matrix() - (truth.X_WB * X_BF * truth.X_FM).matrix()).norm(), 1e-9);
  // The manufacturing error is exactly the configured size.
  const core::Pose error = truth.X_FTc_design.inverse() * truth.X_FTc;
  EXPECT_NEAR(error.translation().norm(), config.crbm_error_mm, 1e-12);
  EXPECT_NEAR(core::rotationAngle(error.linear()), config.crbm_error_rad, 1e-12);
}

TEST(SimulatedStudio, NoiseHasTheConfiguredSpread) {
  SimulatedStudio studio(quietConfig());
  const core::Pose X_true = studio.trueBodiesInCamera().at(kCrbmBody);
  const auto frames = run(studio, 20.0, 0.05);
  Eigen::Vector3d sum_t = Eigen::Vector3d::Zero(), sum_t2 = Eigen::Vector3d::Zero(), sum_r2 = Eigen::Vector3d::Zero();
  double n = 0;
  for (const auto& f : frames) {
    const core::Pose d = X_true.inverse() * f.bodies.at(kCrbmBody)->X_KBody;
    sum_t += d.translation();
    sum_t2 += d.translation().cwiseAbs2();
    sum_r2 += core::logSO3(d.linear()).cwiseAbs2();
    ++n;
  }
  ASSERT_GT(n, 5000);
  const Eigen::Vector3d sigma_t = (sum_t2 / n).cwiseSqrt(), sigma_r = (sum_r2 / n).cwiseSqrt() / kRadPerDeg;
  std::cout << "[ metrics  ] per-axis sigma " << sigma_t.transpose() << " mm, " << sigma_r.transpose() << " deg over "
            << n << " frames\n";
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(sigma_t[k], 0.1, 0.005);
    EXPECT_NEAR(sigma_r[k], 0.05, 0.0025);
    EXPECT_NEAR(sum_t[k] / n, 0.0, 0.005) << "unbiased";
  }
}

TEST(SimulatedStudio, OcclusionsComeInRuns) {
  SimulatedStudioConfig config = quietConfig();
  config.tracker.occlusions_per_s = 2.0;
  config.tracker.occlusion_mean_s = 0.1;
  SimulatedStudio studio(config);
  const auto frames = run(studio, 60.0, 0.1);
  int hidden = 0, runs = 0;
  bool previous = false;
  for (const auto& f : frames) {
    const bool h = !f.bodies.at(kCrbmBody).has_value();
    hidden += h;
    runs += h && !previous;
    previous = h;
  }
  const double fraction = static_cast<double>(hidden) / static_cast<double>(frames.size());
  const double mean_run = runs ? static_cast<double>(hidden) / runs : 0.0;
  std::cout << "[ metrics  ] hidden " << fraction * 100 << "% of frames in " << runs << " runs of " << mean_run
            << " frames on average\n";
  // Expected occupancy 2 * 0.1 / (1 + 2 * 0.1) = 17 %, runs of about 30 frames.
  EXPECT_GT(fraction, 0.08);
  EXPECT_LT(fraction, 0.30);
  EXPECT_GT(mean_run, 10.0);
  EXPECT_GT(runs, 50);
}

TEST(SimulatedStudio, GlitchesAreRareAndLarge) {
  SimulatedStudioConfig config = quietConfig();
  config.tracker.glitches_per_s = 1.0;
  SimulatedStudio studio(config);
  const core::Pose X_true = studio.trueBodiesInCamera().at(kCrbmBody);
  const auto frames = run(studio, 60.0, 0.1);
  int glitches = 0;
  for (const auto& f : frames) {
    const auto& obs = *f.bodies.at(kCrbmBody);
    const double off = (X_true.inverse() * obs.X_KBody).translation().norm();
    if (off > 2.0) {
      ++glitches;
      EXPECT_GT(obs.registration_error_mm, 0.25) << "a glitch shows in the registration error";
    }
  }
  EXPECT_GT(glitches, 30);  // about 60 expected
  EXPECT_LT(glitches, 100);
}

TEST(SimulatedStudio, PlannedMovesRespectJointSpeedLimits) {
  SimulatedStudio studio(quietConfig());
  const auto& arm = studio.robotModel();
  const core::JointVector start = studio.trueJoints();
  const std::vector<double> target = {1.5, 0.5, -0.5, 2.0, -1.0, 3.0};
  const double fraction = 0.5;
  ASSERT_TRUE(studio.moveJoints(target, fraction));
  double expected_duration = 0.0;
  for (int i = 0; i < 6; ++i)
    expected_duration = std::max(expected_duration, std::abs(target[i] - start[i]) / (arm.joints()[i].max_speed_rad_s * fraction));
  core::JointVector previous = start;
  const double dt = 0.002;
  double t = 0.0;
  while (studio.moving() && t < 10.0) {
    studio.step(dt);
    t += dt;
    const core::JointVector q = studio.trueJoints();
    for (int i = 0; i < 6; ++i)
      ASSERT_LE(std::abs(q[i] - previous[i]) / dt, arm.joints()[i].max_speed_rad_s * fraction * (1 + 1e-9)) << "joint " << i;
    previous = q;
  }
  EXPECT_NEAR(t, expected_duration, 2 * dt);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(studio.trueJoints()[i], target[i], 1e-12);
  EXPECT_FALSE(studio.robotState().moving);
}

TEST(SimulatedStudio, StreamedTargetsAreSpeedLimitedAndJumpsRefused) {
  SimulatedStudio studio(quietConfig());
  const auto& arm = studio.robotModel();
  std::vector<double> q(studio.trueJoints().data(), studio.trueJoints().data() + 6);
  std::string why;
  std::vector<double> jump = q;
  jump[0] += 12 * kRadPerDeg;
  EXPECT_FALSE(studio.streamJoints(jump, &why));
  EXPECT_NE(why.find("10 deg"), std::string::npos) << why;
  std::vector<double> near = q;
  near[0] += 9 * kRadPerDeg;  // 9 deg at 180 deg/s takes 50 ms
  ASSERT_TRUE(studio.streamJoints(near, &why)) << why;
  studio.step(0.02);
  EXPECT_NEAR(studio.trueJoints()[0] - q[0], arm.joints()[0].max_speed_rad_s * 0.02, 1e-9);
  studio.step(0.05);
  EXPECT_NEAR(studio.trueJoints()[0], near[0], 1e-12);
}

TEST(SimulatedStudio, AStreamedTargetIsInterpolatedOverTheNominalPeriod) {
  SimulatedStudio studio(quietConfig());
  ASSERT_DOUBLE_EQ(studio.config().robot.stream_interpolation_s, 0.02) << "the documented default";
  const core::JointVector q0 = studio.trueJoints();
  core::JointVector target = q0;
  target[1] += 1.0 * kRadPerDeg;  // 1 deg in 20 ms: 50 deg/s, well within the top speed
  target[4] -= 0.5 * kRadPerDeg;
  ASSERT_TRUE(studio.streamJoints(std::vector<double>(target.data(), target.data() + 6)));
  studio.step(0.005);
  EXPECT_LT((studio.trueJoints() - (q0 + 0.25 * (target - q0))).cwiseAbs().maxCoeff(), 1e-12) << "linear, all joints together";
  EXPECT_TRUE(studio.moving());
  studio.step(0.010);
  EXPECT_LT((studio.trueJoints() - (q0 + 0.75 * (target - q0))).cwiseAbs().maxCoeff(), 1e-12);
  studio.step(0.006);
  EXPECT_EQ(studio.trueJoints(), target) << "there one period after it arrived";
  EXPECT_FALSE(studio.moving());
}

TEST(SimulatedStudio, WithoutInterpolationAStreamedTargetIsReachedAtTopSpeed) {
  SimulatedStudioConfig config = quietConfig();
  config.robot.stream_interpolation_s = 0.0;
  SimulatedStudio studio(config);
  const auto& arm = studio.robotModel();
  const core::JointVector q0 = studio.trueJoints();
  core::JointVector target = q0;
  target[0] += 1.0 * kRadPerDeg;
  ASSERT_TRUE(studio.streamJoints(std::vector<double>(target.data(), target.data() + 6)));
  const double at_top_speed = 1.0 * kRadPerDeg / arm.joints()[0].max_speed_rad_s;  // 5.6 ms
  studio.step(at_top_speed * 0.5);
  EXPECT_NEAR(studio.trueJoints()[0] - q0[0], 0.5 * kRadPerDeg, 1e-12);
  studio.step(at_top_speed * 0.5 + 1e-6);
  EXPECT_EQ(studio.trueJoints(), target);

  SimulatedStudioConfig bad = quietConfig();
  bad.robot.stream_interpolation_s = -0.01;
  EXPECT_THROW(SimulatedStudio{bad}, core::InputError);
}

// A joint ramp streamed at 50 Hz with the arrival times jittered: a target that comes early takes
// over from where the arm is (no error for constant velocity); one that comes late finds the arm
// waiting at the previous target, behind by the lateness times the speed, caught up within the
// next period. The arm lags the stream by one period.
TEST(SimulatedStudio, EarlyTargetsCostNothingLateOnesTheirLatenessTimesTheSpeed) {
  SimulatedStudio studio(quietConfig());
  const core::JointVector q0 = studio.trueJoints();
  const double v = 20.0 * kRadPerDeg;  // joint 0, rad/s
  const double T = 0.02;
  const auto ramp = [&](double t) {
    core::JointVector q = q0;
    q[0] += v * std::max(t, 0.0);
    return q;
  };
  // Arrival offsets from the nominal 20 ms grid (s): each of targets 2 to 5 comes 1 or 2 ms
  // earlier than a period after the one before, target 6 a period after 5, target 7 2 ms late.
  const std::vector<double> offsets = {0.0, 0.0, -0.001, -0.002, -0.004, -0.005, -0.005, -0.003, -0.003, -0.003};
  const double waiting_from = 7 * T - 0.005;  // target 6's arrival plus a period: the arm waits for 7
  double worst_early = 0.0, worst_late = 0.0;
  for (std::size_t k = 0; k < offsets.size(); ++k) {
    const double arrival = static_cast<double>(k) * T + offsets[k];
    studio.step(arrival - studio.time());
    const core::JointVector target = ramp(arrival);  // the host computes its target from its clock
    ASSERT_TRUE(studio.streamJoints(std::vector<double>(target.data(), target.data() + 6)));
    // Until the next arrival: the arm against the stream one period ago.
    const double next = k + 1 < offsets.size() ? static_cast<double>(k + 1) * T + offsets[k + 1] : arrival + T;
    while (studio.time() + 0.0005 < next) {
      studio.step(0.0005);
      if (studio.time() < 2 * T) continue;  // the start: from rest
      const double error = std::abs(studio.trueJoints()[0] - ramp(studio.time() - T)[0]);
      double& worst = studio.time() <= waiting_from + 1e-9 ? worst_early : worst_late;
      worst = std::max(worst, error);
    }
  }
  EXPECT_LT(worst_early, 1e-12) << "early arrivals on a ramp: exact, one period behind";
  EXPECT_NEAR(worst_late, v * 0.002, v * 0.0005 + 1e-12) << "2 ms late: behind by 2 ms of motion at most";
  studio.step(0.05);
  EXPECT_NEAR(studio.trueJoints()[0], ramp(9 * T + offsets[9])[0], 1e-12) << "at the last target in the end";
}

TEST(SimulatedStudio, TheMotionObserverDescribesTheTrueTrajectoryExactly) {
  SimulatedStudio studio(quietConfig());
  std::vector<std::pair<double, core::JointVector>> knots;
  std::vector<MotionKnot> whys;
  studio.setMotionObserver([&](double t, const core::JointVector& q, MotionKnot why) {
    knots.emplace_back(t, q);
    whys.push_back(why);
  });
  std::vector<std::pair<double, core::JointVector>> samples;
  const auto sample = [&](double dt) {
    studio.step(dt);
    samples.emplace_back(studio.time(), studio.trueJoints());
  };
  const core::JointVector q0 = studio.trueJoints();
  std::vector<double> target(q0.data(), q0.data() + 6);
  target[2] += 0.3;
  ASSERT_TRUE(studio.moveJoints(target, 0.5));
  for (int i = 0; i < 400; ++i) sample(0.0037);
  for (int k = 1; k <= 30; ++k) {
    target[0] += 0.01 * std::sin(0.3 * k);
    target[3] -= 0.004;
    ASSERT_TRUE(studio.streamJoints(target));
    sample(0.0093 + 0.002 * std::cos(1.7 * k));
    sample(0.0101);
  }
  studio.stopMotion();
  sample(0.2);
  ASSERT_GE(knots.size(), 33u) << "a command, its arrival, 30 streamed targets, the stop";
  EXPECT_EQ(whys.front(), MotionKnot::Command);
  EXPECT_NE(std::find(whys.begin(), whys.end(), MotionKnot::Arrival), whys.end());
  EXPECT_EQ(whys.back(), MotionKnot::Stop);
  for (std::size_t i = 1; i < knots.size(); ++i) ASSERT_GE(knots[i].first, knots[i - 1].first);
  // Linear between knots, held after the last.
  for (const auto& [t, q] : samples) {
    const auto next = std::upper_bound(knots.begin(), knots.end(), t, [](double x, const auto& k) { return x < k.first; });
    core::JointVector expected;
    if (next == knots.end()) expected = knots.back().second;
    else {
      ASSERT_NE(next, knots.begin());
      const auto& [ta, qa] = *(next - 1);
      const auto& [tb, qb] = *next;
      expected = qa + (qb - qa) * ((t - ta) / (tb - ta));
    }
    EXPECT_LT((q - expected).cwiseAbs().maxCoeff(), 1e-12) << "at t = " << t;
  }
}

TEST(SimulatedStudio, RefusesBadCommandsLikeTheController) {
  SimulatedStudio studio(quietConfig());
  std::string why;
  EXPECT_FALSE(studio.moveJoints({0, 0, 0}, 0.5, &why));
  EXPECT_NE(why.find("expected 6"), std::string::npos) << why;
  EXPECT_FALSE(studio.moveJoints({0, 0, 0.5, 0, 0.5, std::nan("")}, 0.5, &why));
  EXPECT_FALSE(studio.moveJoints({0, 0, 0.5, 0, 0.5, 0}, 1.5, &why));
  EXPECT_FALSE(studio.moveJoints({0, 0, 3.0, 0, 0.5, 0}, 0.5, &why));
  EXPECT_NE(why.find("0x1002"), std::string::npos) << why;
  EXPECT_EQ(studio.robotState().error_code, 0x1002);
  EXPECT_FALSE(studio.moveJoints({0, 0, 0.5, 0, 0.5, 0}, 0.5, &why)) << "errors persist until cleared";
  studio.clearError();
  EXPECT_TRUE(studio.moveJoints({0, 0, 0.5, 0, 0.5, 0}, 0.5, &why)) << why;
  studio.step(0.1);
  studio.stopMotion();
  const core::JointVector held = studio.trueJoints();
  studio.step(1.0);
  EXPECT_EQ(studio.trueJoints(), held) << "stop holds the arm where it is";
}

TEST(SimulatedStudio, EncoderNoiseOnReportedJoints) {
  SimulatedStudioConfig config = quietConfig();
  config.robot.encoder_noise_rad = 0.01 * kRadPerDeg;
  SimulatedStudio studio(config);
  double sum2 = 0.0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const RobotState s = studio.robotState();
    sum2 += std::pow(s.joints_rad[2] - studio.trueJoints()[2], 2);
    ASSERT_TRUE(s.X_BF.has_value()) << "the simulated controller reports a flange pose";
    ASSERT_LT((s.X_BF->matrix() - studio.robotModel().forward(
                                     Eigen::Map<const core::JointVector>(s.joints_rad.data(), 6)).matrix()).norm(), 1e-9)
        << "the reported flange pose is the model's, from the reported joints";
  }
  EXPECT_NEAR(std::sqrt(sum2 / n) / kRadPerDeg, 0.01, 0.001);
}

TEST(SimulatedStudio, GripperMotionsAndExternalPose) {
  SimulatedStudio studio(quietConfig());
  const core::Pose home = studio.gripperPose();
  studio.setGripperMotion(GripperMotion::FastSweep);
  double fastest = 0.0;
  core::Pose previous = studio.gripperPose();
  for (int k = 0; k < 300; ++k) {
    studio.step(0.001);
    const core::Pose now = studio.gripperPose();
    fastest = std::max(fastest, (now.translation() - previous.translation()).norm() / 0.001);
    previous = now;
  }
  EXPECT_GT(fastest, 1000.0) << "the fast sweep reaches over 1 m/s";
  const core::Pose placed = home * core::makePose(Eigen::Matrix3d::Identity(), {10, 20, 30});
  studio.setGripperPose(placed);
  studio.step(1.0);
  EXPECT_EQ(studio.gripperPose().matrix(), placed.matrix());
  studio.step(0.01);
  const auto frames = studio.takeFrames();
  ASSERT_FALSE(frames.empty());
  const auto X_WC = bodyInReference(frames.back(), kGripperBody, kReferenceBody);
  ASSERT_TRUE(X_WC);
  // Both W and C carry 0.05 deg of rotation noise; W's acts over the ~1 m from W to C.
  EXPECT_LT((X_WC->translation() - placed.translation()).norm(), 3.0);
}

TEST(GripperScript, JerkyJumpsBetweenHolds) {
  const core::Pose home = core::makePose(Eigen::Matrix3d::Identity(), {0, 0, 0});
  const GripperScript script(home, GripperMotion::Jerky, 4);
  int jumps = 0;
  for (int k = 0; k < 40; ++k) {
    const double t = 0.25 * k + 0.1;
    EXPECT_EQ(script.X_WC(t).matrix(), script.X_WC(t + 0.1).matrix()) << "held within a segment";
    const double d = (script.X_WC(t + 0.25).translation() - script.X_WC(t).translation()).norm();
    jumps += d > 15.0;
  }
  EXPECT_GT(jumps, 25);
  EXPECT_EQ(script.X_WC(3.3).matrix(), GripperScript(home, GripperMotion::Jerky, 4).X_WC(3.3).matrix());
}
