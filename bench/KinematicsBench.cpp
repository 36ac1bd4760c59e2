// Time per inverse-kinematics solve of the Realman arms, and forward kinematics.
//
// - BM_IkRm65TeleopStep: teleoperation's solver (ContinuousIk, the RM65-B closed form) on a
//   smooth hand-held camera path at 300 Hz, each solve seeded from the previous solution.
//   BM_KdlLmaTeleopStep: KDL's LMA solver on EXACTLY the same targets, seeded the same way (its
//   own previous solution); BM_IkRm75TeleopStep: ContinuousIk's numerical path on the RM75-B.
//   Each iteration's solve is timed with a steady clock and p50_us / p99_us are the percentiles
//   of those samples; success is the fraction solved, max_position_error_mm and
//   max_rotation_error_deg the worst error over the first lap (forward kinematics of the answer).
// - BM_IkRm65NearbySeed / BM_IkRm65ArbitrarySeed: the general damped least-squares solver
//   (solveInverseKinematics, with restarts) from a seed near or far from the answer.
#include "pamc/core/kinematics/AnalyticIk.h"
#include "pamc/core/kinematics/InverseKinematics.h"

#include "Percentile.h"
#ifdef PAMC_HAVE_KDL
#include "KdlLma.h"
#endif

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>
#include "pamc/core/Units.h"

using namespace pamc::core;
using pamc::bench::percentile;

namespace {

using Clock = std::chrono::steady_clock;

double microseconds(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

JointVector degrees(std::initializer_list<double> values) {
  JointVector q(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double v : values) q[i++] = v * kRadPerDeg;
  return q;
}

// A hand-held camera (80 mm in front of the flange) swaying around a working posture, sampled
// at 300 Hz for one 4 s period, so that laps join smoothly: +-80 / 40 / 30 mm (peak speed
// ~130 mm/s) and +-14 / 9 / 17 deg about the camera's axes. The targets are flange poses.
struct TeleopPath {
  JointVector start;
  std::vector<Pose> targets;
};

TeleopPath teleopPath(const SerialChain& arm, const JointVector& start) {
  constexpr int kSamples = 1200;
  const Pose X_FT = makePose(Eigen::Matrix3d::Identity(), {0, 0, 80});
  const Pose X_BT0 = arm.forward(start) * X_FT;
  TeleopPath path{start, {}};
  path.targets.reserve(kSamples);
  for (int k = 0; k < kSamples; ++k) {
    const double phi = 2.0 * std::numbers::pi * k / kSamples;
    Pose X_BT = X_BT0;
    X_BT.translation() += Eigen::Vector3d(80 * std::sin(phi), 40 * std::sin(2 * phi), 30 * (std::cos(phi) - 1.0));
    X_BT.linear() = X_BT0.linear() * (Eigen::AngleAxisd(0.25 * std::sin(phi), Eigen::Vector3d::UnitX()) *
                                      Eigen::AngleAxisd(0.15 * std::sin(2 * phi), Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(0.3 * std::sin(phi), Eigen::Vector3d::UnitZ()))
                                         .toRotationMatrix();
    path.targets.push_back(X_BT * X_FT.inverse());
  }
  return path;
}

const TeleopPath& rm65Path() {
  static const TeleopPath path = teleopPath(rm65b(), degrees({0, 20, 70, 0, 60, 0}));
  return path;
}

const TeleopPath& rm75Path() {
  static const TeleopPath path = teleopPath(rm75b(), degrees({0, 20, 0, 90, 0, 60, 0}));
  return path;
}

// What every teleop-step benchmark records: per-iteration times, successes, and the answers of
// the first lap for the accuracy check.
struct StepRecord {
  std::vector<double> us;
  std::size_t solved = 0;
  std::vector<JointVector> first_lap;

  void publish(benchmark::State& state, const SerialChain& arm, const TeleopPath& path) {
    double worst_position = 0.0, worst_rotation = 0.0;
    for (std::size_t k = 0; k < first_lap.size(); ++k) {
      const Pose reached = arm.forward(first_lap[k]);
      worst_position = std::max(worst_position, (reached.translation() - path.targets[k].translation()).norm());
      worst_rotation = std::max(worst_rotation, rotationAngle(reached.linear().transpose() * path.targets[k].linear()));
    }
    state.counters["success"] = us.empty() ? 0.0 : static_cast<double>(solved) / static_cast<double>(us.size());
    state.counters["max_position_error_mm"] = worst_position;
    state.counters["max_rotation_error_deg"] = worst_rotation * kDegPerRad;
    state.counters["p50_us"] = percentile(us, 0.5);
    state.counters["p99_us"] = percentile(us, 0.99);
  }
};

// Walks the path, timing each solve(target, seed, answer) -> solved; a solved step's answer
// seeds the next one, as teleoperation seeds each cycle with the last command.
template <class Solve>
void runTeleopPath(benchmark::State& state, const SerialChain& arm, const TeleopPath& path, Solve solve) {
  JointVector q = path.start, answer(arm.dof());
  StepRecord record;
  record.us.reserve(1 << 20);
  std::size_t k = 0;
  for (auto _ : state) {
    const Pose& target = path.targets[k];
    const auto t0 = Clock::now();
    const bool ok = solve(target, q, answer);
    record.us.push_back(microseconds(Clock::now() - t0));
    if (ok) {
      ++record.solved;
      q = answer;
    }
    if (record.first_lap.size() < path.targets.size()) record.first_lap.push_back(q);
    k = (k + 1) % path.targets.size();
  }
  record.publish(state, arm, path);
}

void runContinuousIk(benchmark::State& state, const SerialChain& arm, const TeleopPath& path) {
  const ContinuousIk solver(arm);
  runTeleopPath(state, arm, path, [&](const Pose& target, const JointVector& seed, JointVector& answer) {
    IkResult r = solver.solve(target, seed);
    if (r.ok()) answer = std::move(r.joints);
    return r.ok();
  });
}

void BM_IkRm65TeleopStep(benchmark::State& state) { runContinuousIk(state, rm65b(), rm65Path()); }
BENCHMARK(BM_IkRm65TeleopStep)->Unit(benchmark::kMicrosecond);

void BM_IkRm75TeleopStep(benchmark::State& state) { runContinuousIk(state, rm75b(), rm75Path()); }
BENCHMARK(BM_IkRm75TeleopStep)->Unit(benchmark::kMicrosecond);

#ifdef PAMC_HAVE_KDL
void BM_KdlLmaTeleopStep(benchmark::State& state) {
  const SerialChain arm = rm65b();
  const TeleopPath& path = rm65Path();
  // Argument 0: KDL's default weights; 1: rotation weighted by the arm's reach (0.61 m), as
  // ContinuousIk's and our damped least-squares residual weigh it.
  pamc::bench::KdlLma kdl(arm, state.range(0) == 0 ? 0.01 : arm.lengthScaleMm() * pamc::bench::kMetrePerMm);
  // The KDL chain must be the DH table's arm, or the comparison means nothing.
  std::mt19937_64 rng(5);
  for (int n = 0; n < 100; ++n) {
    JointVector q(6);
    for (int i = 0; i < 6; ++i) q[i] = std::uniform_real_distribution<double>(-2.0, 2.0)(rng);
    const Pose a = arm.forward(q), b = kdl.forward(q);
    if ((a.translation() - b.translation()).norm() > 1e-6 || rotationAngle(a.linear().transpose() * b.linear()) > 1e-9) {
      state.SkipWithError("the KDL chain disagrees with the DH table's forward kinematics");
      return;
    }
  }
  runTeleopPath(state, arm, path, [&](const Pose& target, const JointVector& seed, JointVector& answer) {
    return kdl.solve(target, seed, answer);
  });
}
BENCHMARK(BM_KdlLmaTeleopStep)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
#endif

// All (up to 8) closed-form solutions of one pose.
void BM_IkRm65SolveAll(benchmark::State& state) {
  const auto ik = Rm65AnalyticIk::forChain(rm65b());
  const TeleopPath& path = rm65Path();
  std::size_t k = 0, solutions = 0;
  for (auto _ : state) {
    const auto all = ik->solveAll(path.targets[k]);
    solutions += all.size();
    benchmark::DoNotOptimize(all.data());
    k = (k + 1) % path.targets.size();
  }
  state.counters["solutions"] = static_cast<double>(solutions) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_IkRm65SolveAll)->Unit(benchmark::kMicrosecond);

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

void runDampedLeastSquares(benchmark::State& state, double seed_spread_rad) {
  const SerialChain arm = rm65b();
  const std::vector<Problem> set = problems(arm, seed_spread_rad, 2000);
  std::vector<double> us;
  us.reserve(1 << 20);
  std::size_t i = 0, solved = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const IkResult r = solveInverseKinematics(arm, set[i].target, set[i].seed);
    us.push_back(microseconds(Clock::now() - t0));
    solved += r.ok();
    i = (i + 1) % set.size();
  }
  state.counters["success"] = static_cast<double>(solved) / static_cast<double>(us.size());
  state.counters["p50_us"] = percentile(us, 0.5);
  state.counters["p99_us"] = percentile(us, 0.99);
}

void BM_IkRm65NearbySeed(benchmark::State& state) { runDampedLeastSquares(state, 0.3); }
BENCHMARK(BM_IkRm65NearbySeed)->Unit(benchmark::kMicrosecond);

void BM_IkRm65ArbitrarySeed(benchmark::State& state) { runDampedLeastSquares(state, 6.3); }
BENCHMARK(BM_IkRm65ArbitrarySeed)->Unit(benchmark::kMicrosecond);

void BM_FkRm65(benchmark::State& state) {
  const SerialChain arm = rm65b();
  const JointVector q = JointVector::Constant(6, 0.4);
  for (auto _ : state) benchmark::DoNotOptimize(arm.forward(q));
}
BENCHMARK(BM_FkRm65);

}  // namespace
