// The threaded teleoperation pipeline against the simulated studio in real time (300 Hz tracker,
// 100 Hz robot states, targets streamed at 50 Hz), the operator sweeping a circle, engaged for
// the whole session of PAMC_TELEOP_SESSION_S seconds (default 60; 600 for the soak).
//
// Reported: frames taken by the loop against the frames the tracker acquired in the session,
// dropped frames (queue full), halts (each printed with its reason; the operator re-engages after
// each, and halted_fraction is the share of the session spent halted); the latency from a frame's
// arrival at the loop (the tracker handler) to its target computed, for every frame, and to the
// target sent to the robot, for the frames that were streamed; that latency split into waiting
// for the loop thread and computing; the frame's age at its target (acquisition, on the tracker's
// clock mapped by the smallest delay, to target: late deliveries by the simulator show here, the
// tracker's constant 4 ms latency does not); the resident memory sampled every PAMC_TELEOP_RSS_SAMPLE_S
// seconds (default 10): first, last and largest sample; and the 1-minute load average at the
// start and the end, and the worst oversleep of a 1 ms sleeper thread (stall_max_ms): the machine
// is shared, and the latencies include everyone else's scheduling.
#include "pamc/devices/sim/SimulatedDevices.h"
#include "pamc/devices/teleop/TeleopLoop.h"

#include "DeadmanHolder.h"

#include "BenchEnvironment.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdint>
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

using pamc::bench::envSeconds;
using pamc::bench::loadAverage;

// Latencies in 10 us bins up to 200 ms, allocated up front, so the bench's own bookkeeping does
// not grow the resident memory it measures.
class Histogram {
 public:
  static constexpr double kBinMs = 0.01;
  Histogram() : bins_(20000, 0) {}
  void add(double ms) {
    ++bins_[std::min(bins_.size() - 1, static_cast<std::size_t>(std::max(0.0, ms) / kBinMs))];
    ++count_;
    max_ = std::max(max_, ms);
  }
  // The upper edge of the bin holding the p-quantile.
  double quantile(double p) const {
    if (count_ == 0) return 0.0;
    const auto target = static_cast<std::uint64_t>(std::ceil(p * static_cast<double>(count_)));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < bins_.size(); ++i)
      if ((seen += bins_[i]) >= target) return static_cast<double>(i + 1) * kBinMs;
    return max_;
  }
  std::uint64_t count() const { return count_; }
  double max() const { return max_; }

 private:
  std::vector<std::uint64_t> bins_;
  std::uint64_t count_ = 0;
  double max_ = 0.0;
};

// A thread that sleeps 1 ms at a time and records how late it wakes: stalls of the whole
// machine (or of this process) show up here as well as in the pipeline.
class StallMeter {
 public:
  StallMeter() : thread_([this] {
      auto last = std::chrono::steady_clock::now();
      while (running_) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        const auto now = std::chrono::steady_clock::now();
        const double late_ms = std::chrono::duration<double, std::milli>(now - last).count() - 1.0;
        last = now;
        double seen = worst_ms_.load();
        while (late_ms > seen && !worst_ms_.compare_exchange_weak(seen, late_ms)) {}
        if (late_ms > 20.0) ++stalls_over_20ms_;
      }
    }) {}
  ~StallMeter() {
    running_ = false;
    thread_.join();
  }
  double worstMs() const { return worst_ms_; }
  int stallsOver20Ms() const { return stalls_over_20ms_; }

 private:
  std::atomic<bool> running_{true};
  std::atomic<double> worst_ms_{0.0};
  std::atomic<int> stalls_over_20ms_{0};
  std::thread thread_;
};

void BM_TeleopPipeline(benchmark::State& state) {
  const double session_s = envSeconds("PAMC_TELEOP_SESSION_S", 60.0);
  const double sample_s = envSeconds("PAMC_TELEOP_RSS_SAMPLE_S", 10.0);
  for (auto _ : state) {
    devices::SimulatedStudioConfig scene;
    scene.gripper_motion = GripperMotion::Circle;
    scene.tracker.occlusions_per_s = 0.0;
    scene.tracker.glitches_per_s = 0.0;
    const double tracker_rate_hz = scene.tracker.rate_hz;
    auto runner = std::make_shared<SimulatedStudioRunner>(scene);
    const StudioTruth truth = runner->withStudio([](SimulatedStudio& s) { return s.truth(); });
    core::StudioConfig config;
    config.X_FT = truth.X_FT;
    config.X_FTc = truth.X_FTc;
    Histogram total, sent, wait, compute, age;
    std::vector<double> rss;
    rss.reserve(static_cast<std::size_t>(session_s / sample_s) + 4);
    std::vector<HaltEvent> halts;
    halts.reserve(1000);
    StallMeter stalls;
    TeleopLoop loop(runner->tracker(), runner->robot(), config, truth.X_WB);
    loop.start();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    loop.arm();
    loop.engage(core::TeleopMode::Relative, 1.0);
    pamc::testing::DeadmanHolder hand(loop);  // the operator keeps holding engage
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    loop.takeLatencies();
    loop.takeHalts();
    const double load_start = loadAverage();
    const TeleopStatus before = loop.status();
    const double sim_start = runner->withStudio([](SimulatedStudio& s) { return s.time(); });
    rss.push_back(residentMiB());
    const auto begin = std::chrono::steady_clock::now();
    const auto end = begin + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(session_s));
    auto next_sample = begin + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(sample_s));
    int halted_polls = 0, polls = 0;
    for (auto now = begin; now < end; now = std::chrono::steady_clock::now()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      for (const LatencySample& s : loop.takeLatencies()) {
        total.add(s.total());
        wait.add(s.wait_ms);
        compute.add(s.compute_ms);
        age.add(s.frame_age_ms);
        if (s.streamed) sent.add(s.total());
      }
      for (HaltEvent& halt : loop.takeHalts()) halts.push_back(std::move(halt));
      ++polls;
      if (loop.status().state == core::TeleopState::Halted) {
        ++halted_polls;  // the operator re-engages, as at the studio
        loop.arm();
        loop.engage(core::TeleopMode::Relative, 1.0);
      }
      if (std::chrono::steady_clock::now() >= next_sample) {
        rss.push_back(residentMiB());
        next_sample += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(sample_s));
      }
    }
    const TeleopStatus after = loop.status();
    const double sim_end = runner->withStudio([](SimulatedStudio& s) { return s.time(); });
    const double load_end = loadAverage();
    loop.stop();
    rss.push_back(residentMiB());

    state.counters["frames"] = static_cast<double>(after.frames - before.frames);
    state.counters["frames_acquired"] = std::floor((sim_end - sim_start) * tracker_rate_hz);
    state.counters["skipped"] = static_cast<double>(after.skipped_frames - before.skipped_frames);
    for (const HaltEvent& halt : halts) std::fprintf(stderr, "halt at %.3f s: %s\n", halt.t_s, halt.reason.c_str());
    state.counters["halts"] = static_cast<double>(halts.size());
    state.counters["halted_fraction"] = polls ? static_cast<double>(halted_polls) / polls : 0.0;
    state.counters["median_ms"] = total.quantile(0.5);
    state.counters["p99_ms"] = total.quantile(0.99);
    state.counters["max_ms"] = total.max();
    state.counters["sent_p99_ms"] = sent.quantile(0.99);
    state.counters["sent_count"] = static_cast<double>(sent.count());
    state.counters["wait_p99_ms"] = wait.quantile(0.99);
    state.counters["compute_p99_ms"] = compute.quantile(0.99);
    state.counters["age_p99_ms"] = age.quantile(0.99);
    state.counters["age_max_ms"] = age.max();
    state.counters["stall_max_ms"] = stalls.worstMs();
    state.counters["stalls_over_20ms"] = stalls.stallsOver20Ms();
    state.counters["rss_first_MiB"] = rss.front();
    state.counters["rss_last_MiB"] = rss.back();
    state.counters["rss_max_MiB"] = *std::max_element(rss.begin(), rss.end());
    state.counters["load_start"] = load_start;
    state.counters["load_end"] = load_end;
    std::fprintf(stderr, "RSS every %.0f s (MiB):", sample_s);
    for (double r : rss) std::fprintf(stderr, " %.2f", r);
    std::fprintf(stderr, "\n");
  }
}
BENCHMARK(BM_TeleopPipeline)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
