// One safety-governor cycle including its IK solve, on a smooth operator trajectory at 300 Hz:
// the time per cycle, with median and p99 over the run reported as counters. Argument 1 adds the
// gripper input filter with the teleoperation loop's settings (0.2 s fit, 8 Hz follower), as
// TeleopLoop runs it; 0 is the governor alone.
#include "pamc/core/teleop/SafetyGovernor.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <numbers>
#include <vector>

using namespace pamc::core;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

void BM_GovernorCycle(benchmark::State& state) {
  const Pose X_WB = makePose(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix(), {1500, -900, 1200});
  const Pose X_FT = makePose(Eigen::Matrix3d::Identity(), {0, 0, 80});
  SafetyGovernor governor(rm65b(), SafetyLimits{}, X_WB, X_FT);
  if (state.range(0) == 1) governor.setInputFilter(GripperFilter(0.2, 8.0));
  JointVector q(6);
  q << 0.0, 20 * kDeg, 70 * kDeg, 0.0, 60 * kDeg, 0.0;
  RobotFeedback robot;
  robot.connected = true;
  robot.joints = q;
  const Pose X_WC0 = X_WB * rm65b().forward(q) * X_FT * makePose(Eigen::Matrix3d::Identity(), {0, 0, 300});
  governor.arm(q);
  governor.engage(TeleopMode::Relative, 1.0);
  double t = 0.0;
  std::vector<double> times_us;
  times_us.reserve(1 << 20);
  for (auto _ : state) {
    t += 1.0 / 300.0;
    Pose X_WC = X_WC0;
    X_WC.translation() += Eigen::Vector3d(60 * std::sin(0.6 * t), 30 * std::sin(1.2 * t), 20 * std::cos(0.6 * t));
    robot.last_ack_t_s = t;
    const auto start = std::chrono::steady_clock::now();
    const GovernorOutput out = governor.cycle(t, GripperInput{X_WC, t}, robot);
    times_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count());
    if (out.joints) robot.joints = *out.joints;
    benchmark::DoNotOptimize(out);
  }
  std::sort(times_us.begin(), times_us.end());
  state.counters["median_us"] = times_us[times_us.size() / 2];
  state.counters["p99_us"] = times_us[times_us.size() * 99 / 100];
}
BENCHMARK(BM_GovernorCycle)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
