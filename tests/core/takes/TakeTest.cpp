// Takes in the core: the pamc-take/1 format and its errors, the C2 spline through keyframes,
// its time scaling against the joint caps, the speed-factor fit, and the governor's joint-space
// playback path.
#include "pamc/core/Errors.h"
#include "pamc/core/Formats.h"
#include "pamc/core/StudioConfig.h"
#include "pamc/core/Units.h"
#include "pamc/core/takes/Take.h"
#include "pamc/core/teleop/SafetyGovernor.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

using namespace pamc::core;
namespace fs = std::filesystem;

namespace {

JointVector deg(std::initializer_list<double> values) {
  JointVector q(static_cast<Eigen::Index>(values.size()));
  int i = 0;
  for (double v : values) q[i++] = v * kRadPerDeg;
  return q;
}

std::vector<TakePoint> keyframes() {
  return {{0.0, deg({0, -20, 100, 0, 70, 0})},
          {1.0, deg({25, -10, 90, 10, 80, 15})},
          {2.5, deg({40, -30, 110, -10, 60, 30})},
          {3.0, deg({30, -25, 105, 0, 65, 20})}};
}

Take linearTake() {
  Take take;
  take.name = "line";
  take.points = {{0.0, deg({0, -20, 100, 0, 70, 0})}, {0.5, deg({5, -20, 100, 0, 70, 0})}, {1.0, deg({5, -18, 100, 0, 70, 0})}};
  return take;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

class TakeFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pamc-take-test-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& text) {
    const fs::path path = dir_ / "take.json";
    std::ofstream(path) << text;
    return path;
  }
  fs::path dir_;
};

const char* kPoints = R"("points": [{"t": 0, "joints_deg": [0, -20, 100, 0, 70, 0]}, {"t": 0.5, "joints_deg": [5, -20, 100, 0, 70, 0]}])";

}  // namespace

TEST_F(TakeFiles, RoundTripsAndIsWrittenAtomicallyInDegrees) {
  Take take = linearTake();
  take.created = "2026-12-18T10:00:00.000Z";
  const fs::path path = dir_ / "round.json";
  writeTake(path, take);
  const nlohmann::json doc = readJsonFile(path);
  EXPECT_EQ(doc["format"], "pamc-take/1");
  EXPECT_EQ(doc["interpolation"], "linear");
  EXPECT_NEAR(doc["points"][1]["joints_deg"][0].get<double>(), 5.0, 1e-12);
  const Take back = readTake(path);
  ASSERT_EQ(back.points.size(), 3u);
  EXPECT_EQ(back.name, "line");
  EXPECT_EQ(back.created, take.created);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(back.points[i].t_s, take.points[i].t_s);
    EXPECT_LT((back.points[i].joints_rad - take.points[i].joints_rad).cwiseAbs().maxCoeff(), 1e-12);
  }
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
}

TEST_F(TakeFiles, ErrorsNameTheFileThePointAndTheKey) {
  const auto head = std::string(R"({"format": "pamc-take/1", "robot_model": "rm65b", "interpolation": "linear", )");
  const fs::path bad_t = write(head + R"("points": [{"t": 0, "joints_deg": [0, -20, 100, 0, 70, 0]}, {"t": 0.5, "joints_deg": [5, -20, 100, 0, 70, 0]}, {"t": 0.5, "joints_deg": [5, -20, 100, 0, 70, 0]}]})");
  std::string e = errorOf([&] { readTake(bad_t); });
  EXPECT_NE(e.find(bad_t.string() + ": points[2].t"), std::string::npos) << e;
  EXPECT_NE(e.find("increase strictly"), std::string::npos) << e;

  const fs::path count = write(head + R"("points": [{"t": 0, "joints_deg": [0, -20, 100, 0, 70, 0]}, {"t": 0.5, "joints_deg": [5, -20, 100, 0, 70]}]})");
  e = errorOf([&] { readTake(count); });
  EXPECT_NE(e.find("points[1].joints_deg"), std::string::npos) << e;
  EXPECT_NE(e.find("expected 6 joint angles"), std::string::npos) << e;

  const fs::path finite = write(head + R"("points": [{"t": 0, "joints_deg": [0, -20, 100, 0, 70, 0]}, {"t": 0.5, "joints_deg": [5, -20, "x", 0, 70, 0]}]})");
  e = errorOf([&] { readTake(finite); });
  EXPECT_NE(e.find("points[1].joints_deg[2]"), std::string::npos) << e;
  EXPECT_NE(e.find("finite number"), std::string::npos) << e;

  const fs::path time = write(head + R"("points": [{"t": 0, "joints_deg": [0, -20, 100, 0, 70, 0]}, {"t": null, "joints_deg": [5, -20, 100, 0, 70, 0]}]})");
  e = errorOf([&] { readTake(time); });
  EXPECT_NE(e.find("points[1].t"), std::string::npos) << e;

  const fs::path unknown = write(head + R"("speed": 2, )" + kPoints + "}");
  EXPECT_NE(errorOf([&] { readTake(unknown); }).find(": speed: unknown key"), std::string::npos);
  const fs::path point_key = write(head + R"("points": [{"t": 0, "joints_deg": [0, -20, 100, 0, 70, 0], "v": 1}, {"t": 0.5, "joints_deg": [5, -20, 100, 0, 70, 0]}]})");
  EXPECT_NE(errorOf([&] { readTake(point_key); }).find("points[0].v: unknown key"), std::string::npos);
  const fs::path first = write(head + R"("points": [{"t": 0.1, "joints_deg": [0, -20, 100, 0, 70, 0]}, {"t": 0.5, "joints_deg": [5, -20, 100, 0, 70, 0]}]})");
  EXPECT_NE(errorOf([&] { readTake(first); }).find("points[0].t: the first point must be at t = 0"), std::string::npos);
  const fs::path model = write(R"({"format": "pamc-take/1", "robot_model": "ur5", )" + std::string(kPoints) + "}");
  EXPECT_NE(errorOf([&] { readTake(model); }).find("robot_model: unknown robot model \"ur5\""), std::string::npos);
  const fs::path limits = write(head + R"("points": [{"t": 0, "joints_deg": [0, -20, 100, 0, 70, 0]}, {"t": 0.5, "joints_deg": [5, -20, 100, 0, 70, 400]}]})");
  EXPECT_NE(errorOf([&] { readTake(limits); }).find("points[1].joints_deg: J6"), std::string::npos);
  const fs::path one = write(head + R"("points": [{"t": 0, "joints_deg": [0, -20, 100, 0, 70, 0]}]})");
  EXPECT_NE(errorOf([&] { readTake(one); }).find("points: a take needs at least 2 points"), std::string::npos);
  const fs::path interpolation = write(R"({"format": "pamc-take/1", "robot_model": "rm65b", "interpolation": "cubic", )" + std::string(kPoints) + "}");
  EXPECT_NE(errorOf([&] { readTake(interpolation); }).find("interpolation: expected \"linear\" or \"smooth\""), std::string::npos);

  // The writer validates too: nothing invalid reaches the disk.
  Take invalid = linearTake();
  invalid.points[2].t_s = 0.25;
  const fs::path never = dir_ / "never.json";
  EXPECT_NE(errorOf([&] { writeTake(never, invalid); }).find("points[2].t"), std::string::npos);
  EXPECT_FALSE(fs::exists(never));
}

TEST(TakePath, LinearTakesInterpolateStraightAndReportSegmentSpeeds) {
  const TakePath path(linearTake());
  EXPECT_DOUBLE_EQ(path.duration(), 1.0);
  EXPECT_NEAR(path.at(0.25)[0], 2.5 * kRadPerDeg, 1e-12);
  EXPECT_NEAR(path.at(0.75)[1], -19.0 * kRadPerDeg, 1e-12);
  EXPECT_NEAR(path.at(5.0)[1], -18.0 * kRadPerDeg, 1e-12);  // clamped to the end
  const JointVector peak = path.peakSpeed();
  EXPECT_NEAR(peak[0], 10.0 * kRadPerDeg, 1e-9);
  EXPECT_NEAR(peak[1], 4.0 * kRadPerDeg, 1e-9);
  EXPECT_NEAR(peak[2], 0.0, 1e-12);
}

TEST(TakePath, SmoothTakesAreC2ThroughEveryKeyframeAndStartAndEndAtRest) {
  Take take;
  take.interpolation = TakeInterpolation::Smooth;
  take.points = keyframes();
  const TakePath path(take);
  for (const TakePoint& p : take.points) EXPECT_LT((path.at(p.t_s) - p.joints_rad).cwiseAbs().maxCoeff(), 1e-9) << p.t_s;
  EXPECT_LT(path.velocity(0.0).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(path.acceleration(0.0).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(path.velocity(3.0).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(path.acceleration(3.0).cwiseAbs().maxCoeff(), 1e-9);
  // Position, velocity and acceleration continuous at every knot (the two free ones included):
  // the difference across a knot shrinks with the step, as it does for a C2 function.
  ASSERT_EQ(path.knots().size(), take.points.size() + 2);
  const double eps = 1e-6;
  for (std::size_t k = 1; k + 1 < path.knots().size(); ++k) {
    const double t = path.knots()[k];
    EXPECT_LT((path.at(t + eps) - path.at(t - eps)).cwiseAbs().maxCoeff(), 1e-5) << t;
    EXPECT_LT((path.velocity(t + eps) - path.velocity(t - eps)).cwiseAbs().maxCoeff(), 1e-4) << t;
    EXPECT_LT((path.acceleration(t + eps) - path.acceleration(t - eps)).cwiseAbs().maxCoeff(), 1e-3) << t;
  }
  // A jump in the third derivative, though: it is a cubic spline, not a polynomial.
  const double t1 = path.knots()[1];
  const JointVector jerk_before = (path.acceleration(t1 - eps) - path.acceleration(t1 - 2 * eps)) / eps;
  const JointVector jerk_after = (path.acceleration(t1 + 2 * eps) - path.acceleration(t1 + eps)) / eps;
  EXPECT_GT((jerk_after - jerk_before).cwiseAbs().maxCoeff(), 1e-3);
  // Exact peaks: no dense sample exceeds them, and one comes close.
  const JointVector v_peak = path.peakSpeed(), a_peak = path.peakAcceleration();
  JointVector v_seen = JointVector::Zero(6), a_seen = JointVector::Zero(6);
  for (double t = 0.0; t <= 3.0; t += 1e-4) {
    v_seen = v_seen.cwiseMax(path.velocity(t).cwiseAbs());
    a_seen = a_seen.cwiseMax(path.acceleration(t).cwiseAbs());
  }
  for (int j = 0; j < 6; ++j) {
    EXPECT_LE(v_seen[j], v_peak[j] + 1e-9);
    EXPECT_GT(v_seen[j], v_peak[j] * 0.999 - 1e-9);
    EXPECT_LE(a_seen[j], a_peak[j] + 1e-9);
    EXPECT_GT(a_seen[j], a_peak[j] * 0.999 - 1e-9);
  }
}

TEST(TakePath, TwoKeyframesMakeAnEasedMove) {
  Take take;
  take.interpolation = TakeInterpolation::Smooth;
  take.points = {{0.0, deg({0, -20, 100, 0, 70, 0})}, {2.0, deg({30, -20, 100, 0, 70, 0})}};
  const TakePath path(take);
  EXPECT_NEAR(path.at(1.0)[0], 15.0 * kRadPerDeg, 1e-9);  // symmetric
  EXPECT_LT(path.acceleration(2.0).cwiseAbs().maxCoeff(), 1e-9);
  for (double t = 0.01; t < 2.0; t += 0.01) EXPECT_GT(path.velocity(t)[0], 0.0) << t;  // no overshoot
}

TEST(SmoothTake, IsStretchedUntilTheJointCapsHoldAndTheFastestFactorIsExact) {
  const SerialChain chain = rm65b();
  const SafetyLimits limits;
  const TakeCaps caps = takeCaps(chain, limits);
  // Too fast as asked: 3 s of keyframes that need more.
  std::vector<TakePoint> fast = keyframes();
  for (TakePoint& p : fast) p.t_s *= 0.2;
  const Pose X_FT = StudioConfig().X_FT;
  const Take take = smoothTake(fast, chain, caps, X_FT, 0.9);
  EXPECT_EQ(take.interpolation, TakeInterpolation::Smooth);
  EXPECT_GT(take.duration(), 0.6);
  const TakePath path(take);
  const JointVector v = path.peakSpeed(), a = path.peakAcceleration();
  double load = 0.0;
  for (int j = 0; j < 6; ++j) {
    EXPECT_LE(v[j], 0.9 * caps.joint_speed_rad_s[j] * (1 + 1e-9)) << j;
    EXPECT_LE(a[j], 0.9 * caps.joint_acceleration_rad_s2 * (1 + 1e-9)) << j;
    load = std::max({load, v[j] / caps.joint_speed_rad_s[j], a[j] / caps.joint_acceleration_rad_s2});
  }
  EXPECT_LE(load, 0.9 + 1e-6);
  // Stretched no more than needed: at 0.9 of the caps, something binds within 2 %.
  TakeCaps tighter = caps;
  tighter.joint_speed_rad_s *= 0.9 * 0.98;
  tighter.joint_acceleration_rad_s2 *= 0.9 * 0.98;
  tighter.linear_mm_s *= 0.9 * 0.98;
  tighter.angular_rad_s *= 0.9 * 0.98;
  EXPECT_FALSE(takeLimitBreak(path, chain, tighter, X_FT, 1.0).empty());
  // Slow keyframes are never shortened.
  std::vector<TakePoint> slow = keyframes();
  for (TakePoint& p : slow) p.t_s *= 4.0;
  EXPECT_DOUBLE_EQ(smoothTake(slow, chain, caps, X_FT, 0.9).duration(), 12.0);

  // The fastest factor: the take streamed at 50 Hz keeps every cap there, and breaks one just above.
  const TakeFigures f = takeFigures(take, chain, caps, X_FT);
  EXPECT_GE(f.fastest_speed, 1.0);
  EXPECT_LT(f.fastest_speed, kMaxTakeSpeed);
  EXPECT_TRUE(takeLimitBreak(path, chain, caps, X_FT, f.fastest_speed).empty());
  const std::string above = takeLimitBreak(path, chain, caps, X_FT, f.fastest_speed + 0.01);
  EXPECT_FALSE(above.empty());
  EXPECT_EQ(above, f.fastest_limit);
  EXPECT_TRUE(takeLimitBreak(path, chain, caps, X_FT, kMinTakeSpeed).empty());
}

TEST(TakeLimits, ALinearTakeThatStopsDeadIsLimitedByItsDeceleration) {
  // 10 deg/s on J1 from rest and back to rest at once: at 50 Hz that is 500 deg/s^2 at 1x, over
  // the 400 deg/s^2 cap (with a recorded take's 20 % slack, 480); 0.96x fits.
  Take take;
  take.points = {{0.0, deg({0, -20, 100, 0, 70, 0})}, {2.0, deg({20, -20, 100, 0, 70, 0})}};
  const SerialChain chain = rm65b();
  SafetyLimits limits;
  limits.max_joint_acceleration_deg_s2 = 400.0;
  const TakeCaps caps = takeCaps(chain, limits);
  const TakeFigures f = takeFigures(take, chain, caps, Pose::Identity());
  EXPECT_NEAR(f.peak_speed_rad_s[0], 10.0 * kRadPerDeg, 1e-9);
  // From rest to 10 deg/s over the mean of the 20 ms before and the 2 s interval: 10 / 1.01 deg/s^2.
  EXPECT_NEAR(f.peak_acceleration_rad_s2[0], 10.0 / 1.01 * kRadPerDeg, 1e-9);
  EXPECT_NEAR(f.fastest_speed, 0.96, 0.011);  // 10 deg/s * 0.96 / 0.02 s = 480 deg/s^2
  EXPECT_NE(f.fastest_limit.find("joint acceleration"), std::string::npos) << f.fastest_limit;
}

TEST(SafetyGovernorJoints, StreamsJointTargetsWithinTheCapsAndHonoursTheDeadmanAndEStop) {
  const SerialChain chain = rm65b();
  SafetyLimits limits;
  SafetyGovernor g(chain, limits, Pose::Identity(), StudioConfig().X_FT);
  const JointVector q0 = deg({0, -20, 100, 0, 70, 0});
  RobotFeedback robot{true, 0, "", q0, 0.0};
  g.arm(q0);
  g.engage(TeleopMode::Relative, 1.0);
  double t = 0.0;
  GovernorOutput out = g.cycleJoints(t, q0, robot);
  EXPECT_EQ(out.state, TeleopState::Engaged);
  // A target far away: the step is scaled to the caps, never jumps there.
  const JointVector far = deg({30, -20, 100, 0, 70, 0});
  const double cap = limits.joint_speed_fraction * chain.maxSpeeds()[0];
  JointVector last = q0;
  for (int i = 0; i < 20; ++i) {
    t += 0.02;
    g.refreshDeadman(t);
    robot.last_ack_t_s = t;
    out = g.cycleJoints(t, far, robot);
    ASSERT_TRUE(out.joints) << out.notice;
    EXPECT_LE(std::abs((*out.joints)[0] - last[0]) / 0.02, cap * (1 + 1e-9));
    last = *out.joints;
  }
  EXPECT_GT(last[0], q0[0]);
  EXPECT_LT(last[0], far[0]);
  // The dead-man lapses: released, no target.
  t += limits.deadman_timeout_ms * 1e-3 + 0.05;
  robot.last_ack_t_s = t;
  out = g.cycleJoints(t, far, robot);
  EXPECT_FALSE(out.joints);
  EXPECT_NE(out.released.find("dead-man"), std::string::npos);
  // E-stop: halted, no target from then on.
  g.arm(last);
  g.engage(TeleopMode::Relative, 1.0);
  out = g.cycleJoints(t += 0.02, last, robot);
  g.emergencyStop(t);
  out = g.cycleJoints(t += 0.02, far, robot);
  EXPECT_FALSE(out.joints);
  EXPECT_EQ(out.state, TeleopState::Halted);
}
