// One safety-governor cycle including its IK solve, on a smooth operator trajectory at 300 Hz:
// each cycle timed with a steady clock, median_us and p99_us the percentiles of those samples.
// Argument 1 adds the gripper input filter with the teleoperation loop's settings (0.2 s fit,
// 8 Hz follower), as TeleopLoop runs it; 0 is the governor alone. streamed is the fraction of
// cycles that streamed a target (near 1, or the figure does not time the IK path).
//
// Side by side in the same run, every cycle also times KDL's LMA solver (when CMake found KDL)
// on that cycle's flange target, mapping().command(gripper pose) (before the governor's
// workspace clamp, which this path stays inside, and unfiltered), seeded from KDL's previous
// solution: kdl_lma_p50_us, kdl_lma_p99_us, and ratio_p99 = governor p99 / KDL p99 (the goal is
// <= 0.3). On a machine loaded by other processes a steady-clock p99 measures preemption (a
// few ms) for any call long enough to be preempted in over 1% of its runs, which flatters the
// ratio; compare median_us with kdl_lma_p50_us there, and take ratio_p99 from a quiet machine.
// The same percentiles of each call's thread CPU time (cpu_p99_us, kdl_lma_cpu_p99_us,
// ratio_cpu_p99) leave preemption out and stay meaningful on a loaded machine.
#include "pamc/core/teleop/SafetyGovernor.h"

#include "Percentile.h"
#include "ThreadCpuClock.h"
#ifdef PAMC_HAVE_KDL
#include "KdlLma.h"
#endif

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <vector>
#include "pamc/core/Units.h"

using namespace pamc::core;
using pamc::bench::percentile;
using pamc::bench::threadCpuMicroseconds;

namespace {

using Clock = std::chrono::steady_clock;

double microseconds(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

void BM_GovernorCycle(benchmark::State& state) {
  const Pose X_WB = makePose(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix(), {1500, -900, 1200});
  // The camera 80 mm out on the flange axis, optical T (the flange turned half a turn about x).
  const Eigen::Matrix3d half_turn_x = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  const Pose X_FT = makePose(half_turn_x, {0, 0, 80});
  SafetyGovernor governor(rm65b(), SafetyLimits{}, X_WB, X_FT);
  if (state.range(0) == 1) governor.setInputFilter(GripperFilter(0.2, 8.0));
  JointVector q(6);
  q << 0.0, 20 * kRadPerDeg, 70 * kRadPerDeg, 0.0, 60 * kRadPerDeg, 0.0;
  RobotFeedback robot;
  robot.connected = true;
  robot.joints = q;
  const Pose X_WC0 = X_WB * rm65b().forward(q) * X_FT * makePose(half_turn_x, {0, 0, -300});  // 300 mm out along F's z
  governor.arm(q);
  governor.engage(TeleopMode::Relative, 1.0);
#ifdef PAMC_HAVE_KDL
  pamc::bench::KdlLma kdl(rm65b());
  JointVector q_kdl = q, kdl_answer(6);
  std::vector<double> kdl_us, kdl_cpu_us;
  kdl_us.reserve(1 << 20);
  kdl_cpu_us.reserve(1 << 20);
  std::size_t kdl_solved = 0;
#endif
  double t = 0.0;
  std::vector<double> times_us, cpu_us;
  times_us.reserve(1 << 20);
  cpu_us.reserve(1 << 20);
  std::size_t streamed = 0;
  for (auto _ : state) {
    t += 1.0 / 300.0;
    Pose X_WC = X_WC0;
    X_WC.translation() += Eigen::Vector3d(60 * std::sin(0.6 * t), 30 * std::sin(1.2 * t), 20 * std::cos(0.6 * t));
    robot.last_ack_t_s = t;
    governor.refreshDeadman(t);  // the operator holds engage (the GUI's heartbeat)
    const double cpu_start = threadCpuMicroseconds();
    const auto start = Clock::now();
    const GovernorOutput out = governor.cycle(t, GripperInput{X_WC, t}, robot);
    times_us.push_back(microseconds(Clock::now() - start));
    cpu_us.push_back(threadCpuMicroseconds() - cpu_start);
    if (out.joints) {
      robot.joints = *out.joints;
      ++streamed;
    }
    benchmark::DoNotOptimize(out);
#ifdef PAMC_HAVE_KDL
    if (governor.mapping().engaged()) {
      const Pose X_BF_target = governor.mapping().command(X_WC);
      const double kdl_cpu_start = threadCpuMicroseconds();
      const auto kdl_start = Clock::now();
      const bool ok = kdl.solve(X_BF_target, q_kdl, kdl_answer);
      kdl_us.push_back(microseconds(Clock::now() - kdl_start));
      kdl_cpu_us.push_back(threadCpuMicroseconds() - kdl_cpu_start);
      if (ok) {
        q_kdl = kdl_answer;
        ++kdl_solved;
      }
    }
#endif
  }
  state.counters["streamed"] = static_cast<double>(streamed) / static_cast<double>(times_us.size());
  state.counters["median_us"] = percentile(times_us, 0.5);
  const double p99 = percentile(times_us, 0.99);
  state.counters["p99_us"] = p99;
  const double cpu_p99 = percentile(cpu_us, 0.99);
  state.counters["cpu_p99_us"] = cpu_p99;
#ifdef PAMC_HAVE_KDL
  const double kdl_p99 = percentile(kdl_us, 0.99);
  state.counters["kdl_lma_p99_us"] = kdl_p99;
  state.counters["kdl_lma_success"] = kdl_us.empty() ? 0.0 : static_cast<double>(kdl_solved) / static_cast<double>(kdl_us.size());
  if (kdl_p99 > 0.0) state.counters["ratio_p99"] = p99 / kdl_p99;
  state.counters["kdl_lma_p50_us"] = percentile(kdl_us, 0.5);
  const double kdl_cpu_p99 = percentile(kdl_cpu_us, 0.99);
  state.counters["kdl_lma_cpu_p99_us"] = kdl_cpu_p99;
  if (kdl_cpu_p99 > 0.0) state.counters["ratio_cpu_p99"] = cpu_p99 / kdl_cpu_p99;
#else
  state.SetLabel("built without KDL: no kdl_lma_p99_us / ratio_p99");
#endif
}
BENCHMARK(BM_GovernorCycle)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
