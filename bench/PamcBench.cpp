// Speed of PAMC (equation 4) from one sample and from a 30-frame robust average, and of the
// chordal rotation mean. The paper quotes under 5 ms for PAMC; we aim for microseconds.
#include "pamc/core/Pamc.h"

#include "SyntheticScene.h"

#include <benchmark/benchmark.h>

using namespace pamc::core;
using namespace pamc::testing;

namespace {

SampleSet capture(int frames) {
  std::mt19937_64 rng(5);
  const Scene scene = randomScene(rng);
  const Pose X_BF = randomFlangePose(rng, 0.7);
  SampleSet set;
  set.X_FTc = scene.X_FM;
  for (int i = 0; i < frames; ++i) set.samples.push_back(observe(scene, X_BF, rng, 0.1, 0.05 * M_PI / 180));
  return set;
}

void BM_PamcEquation4(benchmark::State& state) {
  const SampleSet set = capture(1);
  for (auto _ : state)
    benchmark::DoNotOptimize(baseFromCrbm(set.samples[0].X_WM, set.samples[0].X_BF, *set.X_FTc));
}
BENCHMARK(BM_PamcEquation4);

void BM_PamcCalibrate(benchmark::State& state) {
  const SampleSet set = capture(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(calibratePamc(set));
}
BENCHMARK(BM_PamcCalibrate)->Arg(1)->Arg(30)->Arg(300)->Unit(benchmark::kMicrosecond);

void BM_RotationMean(benchmark::State& state) {
  const SampleSet set = capture(static_cast<int>(state.range(0)));
  std::vector<Eigen::Matrix3d> rotations;
  for (const Sample& s : set.samples) rotations.push_back(s.X_WM.linear());
  for (auto _ : state) benchmark::DoNotOptimize(rotationMean(rotations));
}
BENCHMARK(BM_RotationMean)->Arg(30)->Arg(300);

}  // namespace
