// The FreeD D1 camera-pose output's timing: the output at 50 Hz to a UDP receiver on loopback for
// a session of PAMC_FREED_SESSION_S seconds (default 60), fed by a robot reporting 100 Hz states
// on its own thread (each state through forward kinematics, as the real output does).
//
// Reported: the interval jitter |interval - 1/rate| between consecutive packets, p50, p99 and max,
// both as the output sent them (its tick times) and as the receiver got them (arrival times, so
// the loopback and the receiver's scheduling are in); the mean rate; packets, ticks skipped
// (deadlines missed by more than a period), send failures; the 1-minute load average at the start
// and the end (the machine is shared: the figures include everyone else's scheduling).
//
// Run: PAMC_FREED_SESSION_S=60 build/bin/pamc_bench_freed_output (both variants, 2 x 60 s), or
// --benchmark_filter=realtime:1 for the output as it runs by default.
#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/devices/net/FreedOutput.h"

#include "Percentile.h"
#include "UdpReceiver.h"

#include "BenchEnvironment.h"

#include <benchmark/benchmark.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <thread>

using namespace pamc;
using namespace pamc::devices;

namespace {

double steadyNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

using pamc::bench::envSeconds;
using pamc::bench::loadAverage;

// 100 Hz joint states of a slow sweep, on the steady clock.
class SweepingRobot final : public Robot {
 public:
  ~SweepingRobot() override { stop(); }
  std::string describe() const override { return "sweep"; }
  void start(StateHandler handler) override {
    running_ = true;
    thread_ = std::thread([this, handler = std::move(handler)] {
      auto next = std::chrono::steady_clock::now();
      while (running_) {
        RobotState s;
        s.t_s = steadyNow();
        for (int i = 0; i < 6; ++i) s.joints_rad.push_back(0.5 + 0.3 * std::sin(0.5 * s.t_s + i));
        {
          std::lock_guard lock(mutex_);
          latest_ = s;
        }
        handler(s);
        next += std::chrono::milliseconds(10);
        std::this_thread::sleep_until(next);
      }
    });
  }
  void stop() override {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }
  DeviceStatus status() const override {
    DeviceStatus s;
    s.link = Link::Connected;
    return s;
  }
  std::optional<RobotState> latestState() const override {
    std::lock_guard lock(mutex_);
    return latest_;
  }
  bool moveJoints(const std::vector<double>&, double) override { return false; }
  bool streamJoints(const std::vector<double>&) override { return false; }
  bool stopMotion(StopKind) override { return false; }
  void enableStreaming() override {}
  bool clearError() override { return false; }

 private:
  std::atomic<bool> running_{false};
  std::thread thread_;
  mutable std::mutex mutex_;
  std::optional<RobotState> latest_;
};

struct Jitter {
  double p50_ms = 0.0, p99_ms = 0.0, max_ms = 0.0;
};

Jitter jitterOf(const std::vector<double>& times_s, double period_s) {
  std::vector<double> deviations;
  for (std::size_t i = 1; i < times_s.size(); ++i)
    deviations.push_back(std::abs(times_s[i] - times_s[i - 1] - period_s) * 1000.0);
  Jitter j;
  if (deviations.empty()) return j;
  j.max_ms = *std::max_element(deviations.begin(), deviations.end());
  j.p99_ms = bench::percentile(deviations, 0.99);
  j.p50_ms = bench::percentile(deviations, 0.5);
  return j;
}

void BM_FreedOutputJitter(benchmark::State& state) {
  const double rate_hz = static_cast<double>(state.range(0));
  const double session_s = static_cast<double>(state.range(1));
  const bool realtime = state.range(2) != 0;
  const double period_s = 1.0 / rate_hz;
  for (auto _ : state) {
    const double load_start = loadAverage();
    testing::UdpReceiver receiver(0, 0.2);
    auto robot = std::make_shared<SweepingRobot>();
    FreedOutputOptions options;
    options.freed.host = "127.0.0.1";
    options.freed.port = receiver.port();
    options.freed.rate_hz = rate_hz;
    options.realtime_thread = realtime;
    FreedOutput output(robot, *core::robotModelByName("rm65b"), core::Pose::Identity(), options);
    output.setCalibration(core::Pose::Identity());
    std::mutex mutex;
    std::vector<double> sent;
    sent.reserve(static_cast<std::size_t>(session_s * rate_hz) + 100);
    output.setObserver([&](const FreedSample& s) {
      std::lock_guard lock(mutex);
      sent.push_back(s.t_sent_s);
    });
    robot->start([&](const RobotState& s) { output.addState(s); });
    std::vector<double> arrived;
    arrived.reserve(sent.capacity());
    if (!output.start()) {
      state.SkipWithError(output.status().last_error.c_str());
      return;
    }
    // The first packets wait for the first state: the session starts at the first arrival.
    double end = 0.0;
    while (end == 0.0 || steadyNow() < end) {
      if (auto d = receiver.receive()) {
        if (arrived.empty()) end = d->t_s + session_s;
        arrived.push_back(d->t_s);
      } else if (end == 0.0 && !output.status().on) {
        break;
      }
    }
    output.stop();
    robot->stop();
    const FreedOutputStatus status = output.status();
    std::lock_guard lock(mutex);
    const Jitter at_send = jitterOf(sent, period_s), at_arrival = jitterOf(arrived, period_s);
    state.counters["packets"] = static_cast<double>(arrived.size());
    state.counters["rate_hz"] =
        arrived.size() > 1 ? static_cast<double>(arrived.size() - 1) / (arrived.back() - arrived.front()) : 0.0;
    state.counters["send_jitter_p50_ms"] = at_send.p50_ms;
    state.counters["send_jitter_p99_ms"] = at_send.p99_ms;
    state.counters["send_jitter_max_ms"] = at_send.max_ms;
    state.counters["recv_jitter_p50_ms"] = at_arrival.p50_ms;
    state.counters["recv_jitter_p99_ms"] = at_arrival.p99_ms;
    state.counters["recv_jitter_max_ms"] = at_arrival.max_ms;
    state.counters["skipped_ticks"] = static_cast<double>(status.skipped_ticks);
    state.counters["realtime_thread"] = status.realtime_thread ? 1.0 : 0.0;
    state.counters["send_failures"] = static_cast<double>(status.send_failures);
    state.counters["load_start"] = load_start;
    state.counters["load_end"] = loadAverage();
  }
}
// Arguments: rate (Hz), session (s; PAMC_FREED_SESSION_S overrides the default 60), and whether
// the output asks for a real-time thread (1, its default) or runs as an ordinary one (0).
BENCHMARK(BM_FreedOutputJitter)
    ->Apply([](benchmark::internal::Benchmark* b) {
      const auto session = static_cast<std::int64_t>(envSeconds("PAMC_FREED_SESSION_S", 60.0));
      b->Args({50, session, 1});
      b->Args({50, session, 0});
    })
    ->ArgNames({"rate_hz", "session_s", "realtime"})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
