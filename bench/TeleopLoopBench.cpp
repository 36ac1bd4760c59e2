// The threaded teleoperation pipeline against the simulated studio in real time: latency from
// a tracker frame's arrival to its joint target, dropped frames, and the process's resident
// memory before and after. One iteration is one session of PAMC_TELEOP_SESSION_S seconds
// (default 60), the operator sweeping a circle.
#include "pamc/devices/sim/SimulatedDevices.h"
#include "pamc/devices/teleop/TeleopLoop.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

using namespace pamc;
using namespace pamc::devices;

namespace {

double residentMiB() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0.0;
}

void BM_TeleopPipeline(benchmark::State& state) {
  const char* env = std::getenv("PAMC_TELEOP_SESSION_S");
  const double session_s = env ? std::atof(env) : 60.0;
  for (auto _ : state) {
    devices::StudioConfig scene;
    scene.gripper_motion = GripperMotion::Circle;
    scene.tracker.occlusions_per_s = 0.0;
    scene.tracker.glitches_per_s = 0.0;
    auto runner = std::make_shared<SimulatedStudioRunner>(scene);
    const StudioTruth truth = runner->withStudio([](SimulatedStudio& s) { return s.truth(); });
    core::StudioConfig config;
    config.X_FT = truth.X_FT;
    config.X_FTc = truth.X_FTc;
    TeleopLoop loop(runner->tracker(), runner->robot(), config, truth.X_WB);
    loop.start();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    loop.arm();
    loop.engage(core::TeleopMode::Relative, 1.0);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    loop.takeLatencies();
    const double rss_start = residentMiB();
    const TeleopStatus before = loop.status();
    std::this_thread::sleep_for(std::chrono::duration<double>(session_s));
    const TeleopStatus after = loop.status();
    std::vector<double> latencies = loop.takeLatencies();
    const double rss_end = residentMiB();
    loop.stop();
    std::sort(latencies.begin(), latencies.end());
    state.counters["frames"] = static_cast<double>(after.frames - before.frames);
    state.counters["dropped"] = static_cast<double>(after.dropped_frames - before.dropped_frames);
    const std::vector<HaltEvent> halts = loop.takeHalts();
    for (const HaltEvent& halt : halts) std::fprintf(stderr, "halt at %.3f s: %s\n", halt.t_s, halt.reason.c_str());
    state.counters["halts"] = static_cast<double>(halts.size());
    state.counters["median_ms"] = latencies.empty() ? 0.0 : latencies[latencies.size() / 2];
    state.counters["p99_ms"] = latencies.empty() ? 0.0 : latencies[latencies.size() * 99 / 100];
    state.counters["max_ms"] = latencies.empty() ? 0.0 : latencies.back();
    state.counters["rss_start_MiB"] = rss_start;
    state.counters["rss_end_MiB"] = rss_end;
  }
}
BENCHMARK(BM_TeleopPipeline)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
