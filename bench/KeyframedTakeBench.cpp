// Making a keyframed take, as the Takes panel does when the operator adds a keyframe or switches
// the path: a 30 s take through 7 keyframes of the RM65-B (a slow sweep around the resting
// posture), joined in camera space (core::keyframedTake with KeyframePath::Camera: the camera
// spline, a continuous IK solve and a condition number per sample, then smoothTake's spline
// through the samples and its timing checks) and, for comparison, in joint space (the spline
// through the 7 keyframes alone). Also the TakePath of the camera take (its sparse spline solve
// through every sample), which every player and `take info` builds. Time per call; counters: the
// take's points and duration.
#include "pamc/core/StudioConfig.h"
#include "pamc/core/Units.h"
#include "pamc/core/takes/Take.h"

#include <benchmark/benchmark.h>

#include "JointSamples.h"

#include <initializer_list>
#include <vector>

using namespace pamc::core;

namespace {

using pamc::testing::degrees;

std::vector<TakePoint> sweep() {
  return {{0.0, degrees({-30, -20, 100, 0, 70, 0})},  {5.0, degrees({-20, -10, 95, 10, 75, 10})},
          {10.0, degrees({-10, -25, 105, 5, 65, 20})}, {15.0, degrees({0, -15, 90, -5, 80, 10})},
          {20.0, degrees({10, -30, 110, 0, 60, 0})},   {25.0, degrees({20, -20, 100, 10, 70, -10})},
          {30.0, degrees({30, -15, 95, 0, 75, 0})}};
}

void run(benchmark::State& state, KeyframePath path) {
  const SerialChain chain = rm65b();
  const TakeCaps caps = takeCaps(chain, SafetyLimits());
  const Pose X_FT = StudioConfig().X_FT;
  const std::vector<TakePoint> keys = sweep();
  Take take;
  for (auto _ : state) {
    take = keyframedTake(keys, path, chain, caps, X_FT, 0.9);
    benchmark::DoNotOptimize(take.points.data());
  }
  state.counters["points"] = static_cast<double>(take.points.size());
  state.counters["duration_s"] = take.duration();
}

void BM_KeyframedTakeCamera(benchmark::State& state) { run(state, KeyframePath::Camera); }
void BM_KeyframedTakeJoint(benchmark::State& state) { run(state, KeyframePath::Joint); }

void BM_TakePathOfCameraTake(benchmark::State& state) {
  const SerialChain chain = rm65b();
  const Take take = keyframedTake(sweep(), KeyframePath::Camera, chain, takeCaps(chain, SafetyLimits()), StudioConfig().X_FT, 0.9);
  for (auto _ : state) {
    const TakePath path(take);
    benchmark::DoNotOptimize(path.duration());
  }
  state.counters["points"] = static_cast<double>(take.points.size());
}

}  // namespace

BENCHMARK(BM_KeyframedTakeCamera)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KeyframedTakeJoint)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TakePathOfCameraTake)->Unit(benchmark::kMillisecond);
