// Takes in the core: the pamc-take/1 format and its errors, the C2 spline through keyframes,
// its time scaling against the joint caps, the speed-factor fit, the camera-space keyframe path
// and its refusals, and the governor's joint-space playback path.
#include "pamc/core/Errors.h"
#include "pamc/core/Formats.h"
#include "pamc/core/StudioConfig.h"
#include "pamc/core/Units.h"
#include "pamc/core/kinematics/InverseKinematics.h"
#include "pamc/core/takes/Take.h"
#include "pamc/core/teleop/SafetyGovernor.h"

#include <gtest/gtest.h>

#include "JointSamples.h"
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <tuple>

using namespace pamc::core;
namespace fs = std::filesystem;

namespace {

using pamc::testing::degrees;

std::vector<TakePoint> keyframes() {
  return {{0.0, degrees({0, -20, 100, 0, 70, 0})},
          {1.0, degrees({25, -10, 90, 10, 80, 15})},
          {2.5, degrees({40, -30, 110, -10, 60, 30})},
          {3.0, degrees({30, -25, 105, 0, 65, 20})}};
}

Take linearTake() {
  Take take;
  take.name = "line";
  take.points = {{0.0, degrees({0, -20, 100, 0, 70, 0})}, {0.5, degrees({5, -20, 100, 0, 70, 0})}, {1.0, degrees({5, -18, 100, 0, 70, 0})}};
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
  take.points = {{0.0, degrees({0, -20, 100, 0, 70, 0})}, {2.0, degrees({30, -20, 100, 0, 70, 0})}};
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
  take.points = {{0.0, degrees({0, -20, 100, 0, 70, 0})}, {2.0, degrees({20, -20, 100, 0, 70, 0})}};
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

// ---- the camera-space keyframe path ----------------------------------------------------------

namespace {

Pose cameraAt(const SerialChain& chain, const JointVector& q, const Pose& X_FT) { return chain.forward(q) * X_FT; }

// The take's camera positions every 5 ms of take time.
std::vector<Eigen::Vector3d> cameraTrace(const Take& take, const SerialChain& chain, const Pose& X_FT) {
  const TakePath path(take);
  std::vector<Eigen::Vector3d> trace;
  for (double t = 0.0; t <= path.duration() + 1e-12; t += 0.005) trace.push_back(cameraAt(chain, path.at(t), X_FT).translation());
  trace.push_back(cameraAt(chain, path.at(path.duration()), X_FT).translation());
  return trace;
}

double farthestFromLine(const std::vector<Eigen::Vector3d>& trace, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d u = (b - a).normalized();
  double worst = 0.0;
  for (const Eigen::Vector3d& p : trace) worst = std::max(worst, ((p - a) - (p - a).dot(u) * u).norm());
  return worst;
}

}  // namespace

TEST(CameraPathTake, PassesThroughEveryKeyframePoseAtRestAtBothEndsWithinTheCaps) {
  const SerialChain chain = rm65b();
  const TakeCaps caps = takeCaps(chain, SafetyLimits());
  const Pose X_FT = StudioConfig().X_FT;
  const std::vector<TakePoint> keys = keyframes();
  const Take take = keyframedTake(keys, KeyframePath::Camera, chain, caps, X_FT, 0.9);
  EXPECT_EQ(take.interpolation, TakeInterpolation::Smooth);
  EXPECT_EQ(take.robot_model, "rm65b");
  EXPECT_NO_THROW(validateTake(take, "camera take"));
  EXPECT_GT(take.points.size(), 3 * keys.size());  // sampled densely, not just the keyframes
  const TakePath path(take);
  const double stretch = take.duration() / keys.back().t_s;
  EXPECT_GE(stretch, 1.0);
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const Pose want = cameraAt(chain, keys[k].joints_rad, X_FT);
    const Pose got = cameraAt(chain, path.at(keys[k].t_s * stretch), X_FT);
    EXPECT_LT((got.translation() - want.translation()).norm(), 1e-6) << "keyframe " << k + 1;
    EXPECT_LT(rotationAngle(want.linear().transpose() * got.linear()) * kDegPerRad, 1e-6) << "keyframe " << k + 1;
    // Each keyframe's own posture is a point of the take.
    const auto same = std::find_if(take.points.begin(), take.points.end(), [&](const TakePoint& p) {
      return (p.joints_rad - keys[k].joints_rad).cwiseAbs().maxCoeff() == 0.0;
    });
    EXPECT_NE(same, take.points.end()) << "keyframe " << k + 1;
  }
  // At rest at both ends: joints (and so the camera) without velocity or acceleration.
  for (const double t : {0.0, path.duration()}) {
    EXPECT_LT(path.velocity(t).cwiseAbs().maxCoeff(), 1e-9) << t;
    EXPECT_LT(path.acceleration(t).cwiseAbs().maxCoeff(), 1e-9) << t;
  }
  const double dt = 1e-3;
  EXPECT_LT((cameraAt(chain, path.at(dt), X_FT).translation() - cameraAt(chain, path.at(0.0), X_FT).translation()).norm() / dt, 0.05);
  // Within 0.9 of the joint caps, and it fits at 1x streamed at 50 Hz.
  const TakeFigures f = takeFigures(take, chain, caps, X_FT);
  for (int j = 0; j < 6; ++j) {
    EXPECT_LE(f.peak_speed_rad_s[j], 0.9 * caps.joint_speed_rad_s[j] * (1 + 1e-9)) << j;
    EXPECT_LE(f.peak_acceleration_rad_s2[j], 0.9 * caps.joint_acceleration_rad_s2 * (1 + 1e-9)) << j;
  }
  EXPECT_GE(f.fastest_speed, 1.0);
  EXPECT_TRUE(takeLimitBreak(path, chain, caps, X_FT, 1.0).empty());
  // Not the joint path: the camera goes another way between the keyframes.
  const TakePath joint_path(keyframedTake(keys, KeyframePath::Joint, chain, caps, X_FT, 0.9));
  double apart = 0.0;
  for (double u = 0.0; u <= 1.0; u += 0.01)
    apart = std::max(apart, (cameraAt(chain, path.at(u * path.duration()), X_FT).translation() -
                             cameraAt(chain, joint_path.at(u * joint_path.duration()), X_FT).translation()).norm());
  EXPECT_GT(apart, 1.0);
}

TEST(CameraPathTake, ColinearKeyframesKeepTheCameraOnTheirLineWhereTheJointPathLeavesIt) {
  const SerialChain chain = rm65b();
  const TakeCaps caps = takeCaps(chain, SafetyLimits());
  const Pose X_FT = StudioConfig().X_FT;
  const ContinuousIk ik(chain);
  // A dolly: the camera 120 mm and then 300 mm along one line, panning 15 deg on the way.
  const JointVector q0 = degrees({0, -20, 100, 0, 70, 0});
  const Pose X0 = cameraAt(chain, q0, X_FT);
  const Eigen::Vector3d d = Eigen::Vector3d(0.3, 1.0, -0.2).normalized();
  std::vector<TakePoint> keys{{0.0, q0}};
  JointVector q = q0;
  for (const auto& [t, mm, pan_deg] : {std::tuple{1.5, 120.0, 5.0}, std::tuple{4.0, 300.0, 15.0}}) {
    Pose X = X0;
    X.translation() += mm * d;
    X.linear() = X0.linear() * expSO3(Eigen::Vector3d(0.0, pan_deg * kRadPerDeg, 0.0));
    const IkResult solved = ik.solve(X * X_FT.inverse(), q);
    ASSERT_TRUE(solved.ok()) << solved.message;
    q = solved.joints;
    keys.push_back({t, q});
  }
  const Eigen::Vector3d a = X0.translation(), b = a + 300.0 * d;
  const Take camera = keyframedTake(keys, KeyframePath::Camera, chain, caps, X_FT, 0.9);
  const double camera_off = farthestFromLine(cameraTrace(camera, chain, X_FT), a, b);
  EXPECT_LT(camera_off, 0.1);
  const Take joint = keyframedTake(keys, KeyframePath::Joint, chain, caps, X_FT, 0.9);
  const double joint_off = farthestFromLine(cameraTrace(joint, chain, X_FT), a, b);
  EXPECT_GT(joint_off, 1.0);
  std::printf("colinear keyframes: camera path %.2e mm from the line at worst, joint path %.1f mm (%zu points, %.2f s)\n",
              camera_off, joint_off, camera.points.size(), camera.duration());
}

TEST(CameraPathTake, TurnsTheWayTheKeyframesTurnPastHalfATurn) {
  // The camera rolled by J6 100 deg, then 100 deg more (200 deg from the first keyframe): its
  // rotation vectors are unwrapped, so the path keeps turning the same way (the principal
  // logarithm of 200 deg is 160 deg the other way, which would end at J6 = -160, not 200).
  const SerialChain chain = rm65b();
  const TakeCaps caps = takeCaps(chain, SafetyLimits());
  const Pose X_FT = StudioConfig().X_FT;
  const std::vector<TakePoint> keys{{0.0, degrees({0, -20, 100, 0, 70, 0})},
                                    {2.0, degrees({0, -20, 100, 0, 70, 100})},
                                    {4.0, degrees({0, -20, 100, 0, 70, 200})}};
  const Take take = keyframedTake(keys, KeyframePath::Camera, chain, caps, X_FT, 0.9);
  EXPECT_EQ((take.points.back().joints_rad - keys.back().joints_rad).cwiseAbs().maxCoeff(), 0.0);
  for (std::size_t i = 1; i < take.points.size(); ++i)
    EXPECT_GE(take.points[i].joints_rad[5], take.points[i - 1].joints_rad[5] - 1e-9) << i;
}

TEST(CameraPathTake, RefusesAKeyframeInAnotherArmConfiguration) {
  const SerialChain chain = rm65b();
  const TakeCaps caps = takeCaps(chain, SafetyLimits());
  const Pose X_FT = StudioConfig().X_FT;
  // Keyframe 3 is keyframe 2's camera pose with the wrist flipped (J4 and J6 half a turn, J5
  // negated): the same pose, another configuration.
  const std::vector<TakePoint> keys{{0.0, degrees({0, -20, 100, -10, 70, 15})},
                                    {1.0, degrees({10, -15, 95, -5, 75, 20})},
                                    {2.0, degrees({10, -15, 95, 175, -75, 200})}};
  ASSERT_LT((cameraAt(chain, keys[1].joints_rad, X_FT).translation() - cameraAt(chain, keys[2].joints_rad, X_FT).translation()).norm(), 1e-9);
  const std::string why = errorOf([&] { keyframedTake(keys, KeyframePath::Camera, chain, caps, X_FT, 0.9); });
  EXPECT_NE(why.find("keyframe 3 is in another arm configuration (shoulder front, elbow up, wrist flipped) than keyframe 1 "
                     "(shoulder front, elbow up, wrist not flipped)"), std::string::npos) << why;
  std::printf("%s\n", why.c_str());
  // The joint path does not care (it turns the wrist over on the way).
  EXPECT_NO_THROW(keyframedTake(keys, KeyframePath::Joint, chain, caps, X_FT, 0.9));
  // A joint a full turn away is refused too.
  std::vector<TakePoint> turned = keys;
  turned.pop_back();
  turned.push_back({2.0, degrees({5, -18, 98, -8, 72, 18 - 360})});
  const std::string turn = errorOf([&] { keyframedTake(turned, KeyframePath::Camera, chain, caps, X_FT, 0.9); });
  EXPECT_NE(turn.find("keyframe 3's posture"), std::string::npos) << turn;
  EXPECT_NE(turn.find("J6 360.0 deg apart"), std::string::npos) << turn;
}

TEST(CameraPathTake, RefusesAPathNearASingularPostureNamingTheTime) {
  const SerialChain chain = rm65b();
  const SafetyLimits limits;
  const TakeCaps caps = takeCaps(chain, limits);
  EXPECT_EQ(caps.singular_condition, limits.singularity_slowdown_condition);
  const Pose X_FT = StudioConfig().X_FT;
  // The wrist turned through J5 = 0 between the keyframes.
  const std::vector<TakePoint> keys{{0.0, degrees({0, -20, 100, 0, 35, 0})}, {2.0, degrees({0, -20, 100, 0, -35, 0})}};
  const std::string why = errorOf([&] { keyframedTake(keys, KeyframePath::Camera, chain, caps, X_FT, 0.9); });
  EXPECT_NE(why.find("passes near a singular posture (between keyframe 1 and keyframe 2) at "), std::string::npos) << why;
  EXPECT_NE(why.find("s of the keyframes' timing"), std::string::npos) << why;
  EXPECT_NE(why.find("deg from the wrist singularity"), std::string::npos) << why;
  std::printf("%s\n", why.c_str());
  // A keyframe taught near it is named.
  const std::vector<TakePoint> near{{0.0, degrees({0, -20, 100, 0, 35, 0})}, {2.0, degrees({0, -20, 100, 0, 1, 0})}};
  const std::string at_key = errorOf([&] { keyframedTake(near, KeyframePath::Camera, chain, caps, X_FT, 0.9); });
  EXPECT_NE(at_key.find("singular posture"), std::string::npos) << at_key;
  EXPECT_TRUE(at_key.find("(between keyframe 1 and keyframe 2)") != std::string::npos ||
              at_key.find("(keyframe 2)") != std::string::npos) << at_key;
  // Invalid keyframes are refused as a take's points are.
  EXPECT_NE(errorOf([&] { keyframedTake({keys[0]}, KeyframePath::Camera, chain, caps, X_FT, 0.9); }).find("at least 2 points"),
            std::string::npos);
}

TEST(SafetyGovernorJoints, StreamsJointTargetsWithinTheCapsAndHonoursTheDeadmanAndEStop) {
  const SerialChain chain = rm65b();
  SafetyLimits limits;
  SafetyGovernor g(chain, limits, Pose::Identity(), StudioConfig().X_FT);
  const JointVector q0 = degrees({0, -20, 100, 0, 70, 0});
  RobotFeedback robot{true, 0, "", q0, 0.0};
  g.arm(q0);
  g.engage(TeleopMode::Relative, 1.0);
  double t = 0.0;
  GovernorOutput out = g.cycleJoints(t, q0, robot);
  EXPECT_EQ(out.state, TeleopState::Engaged);
  // A target far away: the step is scaled to the caps, never jumps there.
  const JointVector far = degrees({30, -20, 100, 0, 70, 0});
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
