// Time per inverse-kinematics solve of the RM65-B (damped least squares from a nearby seed, as in
// teleoperation, and from an arbitrary seed, which needs restarts), and forward kinematics. The
// IK benchmarks also time each solve of a fixed set of targets in a separate loop and report
// the median and 99th percentile as counters (p50_us, p99_us).
#include "pamc/core/kinematics/InverseKinematics.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <random>

using namespace pamc::core;

namespace {

struct Problem {
  Pose target;
  JointVector seed;
};

std::vector<Problem> problems(const SerialChain& arm, double seed_spread_rad, int count) {
  std::mt19937_64 rng(99);
  std::vector<Problem> out;
  for (int n = 0; n < count; ++n) {
    JointVector q(arm.dof()), seed(arm.dof());
    for (int i = 0; i < arm.dof(); ++i) {
      const DhJoint& j = arm.joints()[static_cast<std::size_t>(i)];
      q[i] = std::uniform_real_distribution<double>(j.min_rad, j.max_rad)(rng);
      seed[i] = q[i] + std::uniform_real_distribution<double>(-seed_spread_rad, seed_spread_rad)(rng);
    }
    out.push_back({arm.forward(q), arm.clampToLimits(seed)});
  }
  return out;
}

void percentiles(benchmark::State& state, const SerialChain& arm, const std::vector<Problem>& set) {
  std::vector<double> us;
  us.reserve(set.size());
  for (const Problem& p : set) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(solveInverseKinematics(arm, p.target, p.seed));
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(us.begin(), us.end());
  state.counters["p50_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[static_cast<std::size_t>(0.99 * static_cast<double>(us.size() - 1))];
}

void runIk(benchmark::State& state, double seed_spread_rad) {
  const SerialChain arm = rm65b();
  const std::vector<Problem> set = problems(arm, seed_spread_rad, 2000);
  std::size_t i = 0, solved = 0, total = 0;
  for (auto _ : state) {
    const IkResult r = solveInverseKinematics(arm, set[i].target, set[i].seed);
    solved += r.ok();
    ++total;
    i = (i + 1) % set.size();
  }
  state.counters["success"] = static_cast<double>(solved) / static_cast<double>(total);
  percentiles(state, arm, set);
}

void BM_IkRm65NearbySeed(benchmark::State& state) { runIk(state, 0.3); }
BENCHMARK(BM_IkRm65NearbySeed)->Unit(benchmark::kMicrosecond);

void BM_IkRm65TeleopStep(benchmark::State& state) { runIk(state, 0.01); }
BENCHMARK(BM_IkRm65TeleopStep)->Unit(benchmark::kMicrosecond);

void BM_IkRm65ArbitrarySeed(benchmark::State& state) { runIk(state, 6.3); }
BENCHMARK(BM_IkRm65ArbitrarySeed)->Unit(benchmark::kMicrosecond);

void BM_FkRm65(benchmark::State& state) {
  const SerialChain arm = rm65b();
  const JointVector q = JointVector::Constant(6, 0.4);
  for (auto _ : state) benchmark::DoNotOptimize(arm.forward(q));
}
BENCHMARK(BM_FkRm65);

}  // namespace
