// The collision model's clearance at one posture, as the safety governor asks it several times
// per 300 Hz teleoperation cycle: the RM65-B with the default camera volume, the floor and two
// keep-out boxes (a tracker stand given in W, a table edge given in B), along a smooth joint
// trajectory that sweeps the camera past them (down to 16 mm from the stand, never into
// anything). Time per call, with the median and p99 over the run as counters.
#include "pamc/core/Units.h"
#include "pamc/core/safety/CollisionModel.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

using namespace pamc::core;

namespace {

void BM_CollisionClearance(benchmark::State& state) {
  SafetyLimits limits;
  // The stand is x in [-760, -620], y in [-150, 150] in B: the base stands at (1500, -900) in W,
  // turned by 90 degrees.
  limits.keep_out.push_back({"tracker stand", KeepOutBox::Frame::World, {1350, -1660, -50}, {1650, -1520, 1500}});
  limits.keep_out.push_back({"table edge", KeepOutBox::Frame::Base, {-600, 250, -50}, {-250, 700, 100}});
  const Pose X_WB = makePose(Eigen::AngleAxisd(90.0 * kRadPerDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix(), {1500, -900, 0});
  const Pose X_FT = makePose(Eigen::AngleAxisd(90.0 * kRadPerDeg, Eigen::Vector3d::UnitX()).toRotationMatrix(), {0, -60, 40});  // optical T
  const CollisionModel model(rm65b(), limits, X_WB, X_FT);
  JointVector q0(6);
  q0 << 0.0, 20 * kRadPerDeg, 70 * kRadPerDeg, 0.0, 60 * kRadPerDeg, 0.0;
  JointVector q = q0;
  double t = 0.0;
  std::vector<double> times_us;
  times_us.reserve(1 << 20);
  for (auto _ : state) {
    t += 1.0 / 300.0;
    q[0] = q0[0] + 0.5 * std::sin(0.4 * t);
    q[1] = q0[1] + 0.2 * std::sin(0.7 * t);
    q[2] = q0[2] + 0.25 * std::sin(0.5 * t);
    q[4] = q0[4] + 0.3 * std::sin(0.9 * t);
    q[5] = q0[5] + 0.8 * std::sin(0.3 * t);
    const auto start = std::chrono::steady_clock::now();
    const Clearance c = model.clearance(q);
    times_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count());
    benchmark::DoNotOptimize(c);
  }
  std::sort(times_us.begin(), times_us.end());
  state.counters["median_us"] = times_us[times_us.size() / 2];
  state.counters["p99_us"] = times_us[times_us.size() * 99 / 100];
}
BENCHMARK(BM_CollisionClearance)->Unit(benchmark::kMicrosecond);

}  // namespace
