// Repeatability of takes on the simulated studio in real time: one keyframed take (about 2 s,
// near the robot's resting posture) played PAMC_TAKE_PLAYS times (default 10) by the take player,
// through the safety governor at 50 Hz, going back to the start between plays. The argument
// interp_ms is the simulated controller's stream interpolation (SimulatedRobotConfig::
// stream_interpolation_s): 20, the default, for a controller that interpolates each target over
// the nominal period; 0 for the top-speed stair-step, for comparison.
//
// Measured without adding error of its own: the simulation's true trajectory comes from the
// studio's motion observer (the knots of its piecewise-linear joint motion, on the studio's
// clock, so the true joints are exact at any instant); each play's start (take time 0, from the
// player's stream: t0 = t - take_t at speed 1) is mapped onto the studio's clock by the runner's
// own mapping (studioTimeAt); the robot's reported states carry their studio time.
//
// Reported, with take time tau measured from each play's start:
//   true_*        the camera's real pose over the plays, on a 1 ms grid over the take's duration:
//                 each play against the plays' mean pose at tau, mean and worst, mm and deg;
//   reported_*    each state the robot reported during a play (its joints with encoder noise,
//                 0.002 deg per joint one sigma: what the software sees) against the plays' mean
//                 true pose at that state's tau, mean, rms and worst;
//   floor_*       the robot's own floor, measured the same way: as many states reported with the
//                 arm at rest after the plays, each against the true pose at rest. The reported
//                 spread is floor + excess (excess_mean_mm, with its standard error
//                 excess_se_mm: within noise when |excess| is within about 2 se);
//   stream timing the take player's stream while playing, on its clock: the period's deviation
//                 from 20 ms (sd, p99 and max of |deviation|), and how late targets reached the
//                 studio after the one before (its clock: arrival_late_p99_ms, _max_ms, what the
//                 interpolating controller turns into pose error: speed times lateness);
//                 duration_spread_ms: each play's first to last target, max - min;
//   target_off_take_worst_*: streamed targets against the take at their take time (nonzero only
//                 where the governor limited a step);
//   true_clean_*: the true spread over the take times at which no play had a target reach the
//                 studio over 0.25 ms late within two periods (true_clean_fraction of the
//                 grid): the spread of a steady stream, for attribution, not instead of true_*;
//   true_worst_predicted_mm: the worst the late arrivals alone explain (lateness times the
//                 camera's speed in the take there; camera_speed_max_mm_s: the take's fastest);
//   probe_late_p99_ms, _max_ms: how late a real-time thread that only sleeps to 1 ms deadlines
//                 wakes meanwhile (the machine's own scheduling); late_cycles: the player's
//                 cycles over 0.5 ms late, late_cycles_shared_with_probe: those where the probe was
//                 late too (over 0.25 ms, within the 25 ms before): lateness of the machine's;
//   state_gaps: reported states the bench's 2 ms poll missed (they are left out, not guessed);
//   realtime_thread: the player's thread got SCHED_FIFO; load_start/load_end: the 1-minute load
//                 average (the machine is shared: late cycles of the player's thread show).
//
// Run: build/bin/pamc_bench_takes --benchmark_filter=interp_ms:20 (about a minute: the plays,
// then as long at rest for the floor).
#include "pamc/core/Units.h"
#include "pamc/devices/RealtimeThread.h"
#include "pamc/devices/sim/SimulatedDevices.h"
#include "pamc/devices/takes/TakePlayer.h"

#include "BenchEnvironment.h"
#include "Percentile.h"

#include <benchmark/benchmark.h>

#include "JointSamples.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

using namespace pamc;
using namespace pamc::devices;

namespace {

using pamc::testing::degrees;

struct Knot {
  double t_s = 0.0;
  core::JointVector q;
  MotionKnot why = MotionKnot::Command;
};

// The true joints at studio time t: linear between the motion's knots, held outside them.
core::JointVector trueJointsAt(const std::vector<Knot>& knots, double t) {
  const auto next = std::upper_bound(knots.begin(), knots.end(), t, [](double x, const Knot& k) { return x < k.t_s; });
  if (next == knots.begin()) return next->q;
  if (next == knots.end()) return knots.back().q;
  const Knot& a = *(next - 1);
  const Knot& b = *next;
  return a.q + (b.q - a.q) * ((t - a.t_s) / (b.t_s - a.t_s));
}

struct Reported {
  double t_s = 0.0;  // studio time
  core::JointVector q;
};

struct MeanPose {
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
};
MeanPose meanOf(const std::vector<core::Pose>& poses) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  for (const core::Pose& X : poses) {
    p += X.translation();
    R += X.linear();
  }
  return {p / static_cast<double>(poses.size()), core::nearestRotation(R)};
}

// Deviations of poses from references: mean, rms and worst, mm and deg.
struct Spread {
  double sum_mm = 0.0, sum2_mm = 0.0, worst_mm = 0.0, sum_deg = 0.0, worst_deg = 0.0;
  int n = 0;
  void add(const core::Pose& X, const MeanPose& reference) {
    const double mm = (X.translation() - reference.p).norm();
    const double dg = core::rotationAngle(reference.R.transpose() * X.linear()) * core::kDegPerRad;
    sum_mm += mm;
    sum2_mm += mm * mm;
    sum_deg += dg;
    worst_mm = std::max(worst_mm, mm);
    worst_deg = std::max(worst_deg, dg);
    ++n;
  }
  double mean_mm() const { return n ? sum_mm / n : 0.0; }
  double rms_mm() const { return n ? std::sqrt(sum2_mm / n) : 0.0; }
  double mean_deg() const { return n ? sum_deg / n : 0.0; }
  double variance_mm() const { return n > 1 ? (sum2_mm - sum_mm * sum_mm / n) / (n - 1) : 0.0; }
};

// sd, p99 and max of |x|.
struct Jitter {
  double sd = 0.0, p99 = 0.0, max = 0.0;
};
Jitter jitterOf(std::vector<double> deviations) {
  Jitter j;
  if (deviations.empty()) return j;
  double sum2 = 0.0;
  for (double& d : deviations) {
    sum2 += d * d;
    d = std::abs(d);
    j.max = std::max(j.max, d);
  }
  j.sd = std::sqrt(sum2 / static_cast<double>(deviations.size()));
  j.p99 = bench::percentile(deviations, 0.99);
  return j;
}

void BM_TakeRepeatability(benchmark::State& state) {
  const char* env = std::getenv("PAMC_TAKE_PLAYS");
  const int plays_wanted = env && std::atoi(env) > 1 ? std::atoi(env) : 10;
  const double interpolation_s = static_cast<double>(state.range(0)) * 1e-3;
  const double period_s = 0.02;
  for (auto _ : state) {
    const double load_start = bench::loadAverage();
    SimulatedStudioConfig scene;
    scene.robot.stream_interpolation_s = interpolation_s;
    // The controller's thread at real-time priority, as a real controller is not held up by the host.
    auto runner = std::make_shared<SimulatedStudioRunner>(scene, 1.0, 100.0, true);
    const core::Pose X_FT = runner->withStudio([](SimulatedStudio& s) { return s.truth().X_FT; });
    core::StudioConfig config;
    config.X_FT = X_FT;
    const core::SerialChain chain = *core::robotModelByName(config.robot_model);
    core::Take take = core::smoothTake({{0.0, degrees({5, -20, 100, 0, 70, 0})},
                                        {0.7, degrees({20, -10, 92, 8, 78, 12})},
                                        {1.4, degrees({30, -28, 108, -5, 62, 20})},
                                        {2.0, degrees({25, -22, 102, 0, 68, 15})}},
                                       chain, core::takeCaps(chain, config.safety), config.X_FT);
    take.name = "repeatability";
    const double D = take.duration();

    // The true trajectory: every knot of the simulated arm's motion, on the studio's clock
    // (called under the runner's studio lock; read after the observer is removed).
    std::vector<Knot> knots;
    runner->withStudio([&](SimulatedStudio& s) {
      knots.push_back({s.time(), s.trueJoints(), MotionKnot::Stop});
      s.setMotionObserver([&knots](double t, const core::JointVector& q, MotionKnot why) { knots.push_back({t, q, why}); });
    });

    const std::shared_ptr<Robot> robot = runner->robot();  // one handle: dropping one stops the robot
    TakePlayer player(robot, config, take);
    std::mutex mutex;
    std::vector<double> starts(static_cast<std::size_t>(plays_wanted), -1.0);  // each play's t0 (steady clock)
    std::vector<double> ends(static_cast<std::size_t>(plays_wanted), -1.0);
    std::vector<double> period_deviations, period_times;  // and the steady time of each
    double last_t = -1.0;
    int last_loop = 0;
    double target_worst_mm = 0.0, target_worst_deg = 0.0;
    const core::TakePath path(take);
    player.setStreamObserver([&](const StreamedTarget& t) {
      std::lock_guard lock(mutex);
      if (t.phase != TakePhase::Playing || t.loop < 1 || t.loop > plays_wanted) {
        last_t = -1.0;
        return;
      }
      // The target against the take at its take time: nonzero only where the governor limited the step.
      const core::Pose X_target = chain.forward(t.joints) * X_FT, X_take = chain.forward(path.at(t.take_t_s)) * X_FT;
      target_worst_mm = std::max(target_worst_mm, (X_target.translation() - X_take.translation()).norm());
      target_worst_deg = std::max(target_worst_deg, core::rotationAngle(X_take.linear().transpose() * X_target.linear()) * core::kDegPerRad);
      const auto l = static_cast<std::size_t>(t.loop - 1);
      if (starts[l] < 0.0) starts[l] = t.t_s - t.take_t_s;  // take time is (now - t0) * speed, speed 1
      ends[l] = t.t_s;
      if (last_t >= 0.0 && t.loop == last_loop) {
        period_deviations.push_back(t.t_s - last_t - period_s);
        period_times.push_back(t.t_s);
      }
      last_t = t.t_s;
      last_loop = t.loop;
    });
    // The robot's reported states, each once (they carry their studio time; polled every 2 ms,
    // five times per state period; a state missed shows as a gap, counted).
    std::mutex reported_mutex;
    std::vector<Reported> reported;
    std::atomic<bool> polling{true};
    std::thread poller([&] {
      while (polling) {
        if (const std::optional<RobotState> s = robot->latestState()) {
          std::lock_guard lock(reported_mutex);
          if (reported.empty() || s->t_s > reported.back().t_s)
            reported.push_back({s->t_s, Eigen::Map<const core::JointVector>(s->joints_rad.data(),
                                                                            static_cast<Eigen::Index>(s->joints_rad.size()))});
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    });
    // A probe of the machine itself: a real-time thread that only sleeps to 1 ms deadlines and
    // notes how late it wakes (steady time, lateness). Lateness the player shares with it is the
    // machine's (a loaded or descheduled virtual CPU), not the player's.
    std::vector<std::pair<double, double>> probe;
    std::thread prober([&] {
      raiseThisThreadToRealtime();  // as the player's: granted or not alike
      auto next = std::chrono::steady_clock::now();
      while (polling) {
        next += std::chrono::milliseconds(1);
        std::this_thread::sleep_until(next);
        const auto woke = std::chrono::steady_clock::now();
        const double late = std::chrono::duration<double>(woke - next).count();
        probe.emplace_back(std::chrono::duration<double>(woke.time_since_epoch()).count(), late);
        if (woke - next > std::chrono::milliseconds(1)) next = woke;
      }
    });
    const auto finish = [&] {
      polling = false;
      poller.join();
      prober.join();
      runner->withStudio([](SimulatedStudio& s) { s.setMotionObserver(nullptr); });
      player.stop();
    };

    player.start();
    while (!robot->latestState()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (const std::string why = player.play({1.0, plays_wanted}); !why.empty()) {
      finish();
      state.SkipWithError(why.c_str());
      return;
    }
    // The operator holds the dead-man; a play that does not end within 30 s a take gives up.
    const auto started = std::chrono::steady_clock::now();
    while (!player.finished()) {
      player.heartbeat();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      if (waited > 30.0 * plays_wanted) {
        const TakePlayStatus stuck = player.status();
        std::fprintf(stderr, "stuck: phase %s, loop %d, take time %.2f s, %s\n",
                     std::string(takePhaseName(stuck.phase)).c_str(), stuck.loop, stuck.take_t_s, stuck.notice.c_str());
        player.stopPlay();
        break;
      }
    }
    const TakePlayStatus status = player.status();
    if (status.phase != TakePhase::Done) {
      finish();
      state.SkipWithError(("the take did not play to the end: " + status.halt_reason).c_str());
      return;
    }
    // Each play's start on the studio's clock (the runner's mapping, while its thread runs).
    std::vector<double> s0;
    {
      std::lock_guard lock(mutex);
      for (double t0 : starts) s0.push_back(runner->studioTimeAt(t0));
    }
    const auto inPlay = [&](double t) {
      for (double s : s0)
        if (t >= s && t <= s + D) return true;
      return false;
    };
    // The floor: the arm at rest at the take's end (from 0.1 s on: the last segment has arrived),
    // as many reported states as the plays gave.
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const double rest_from = runner->withStudio([](SimulatedStudio& s) { return s.time(); });
    std::size_t in_plays = 0;
    {
      std::lock_guard lock(reported_mutex);
      for (const Reported& r : reported) in_plays += inPlay(r.t_s);
    }
    const auto resting = std::chrono::steady_clock::now();
    for (;;) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      std::size_t at_rest = 0;
      {
        std::lock_guard lock(reported_mutex);
        for (const Reported& r : reported) at_rest += r.t_s >= rest_from;
      }
      if (at_rest >= in_plays || std::chrono::steady_clock::now() - resting > std::chrono::seconds(120)) break;
    }
    finish();
    const double load_end = bench::loadAverage();

    // When the targets reached the studio during the plays (command knots, its clock): lateness
    // against the one before (interval - period, only the late side), the interval's deviation, and
    // the targets over 0.25 ms late (studio time).
    std::vector<double> arrival_deviations, lateness, late_arrivals;
    {
      double previous = -1.0;
      for (const Knot& k : knots) {
        if (k.why != MotionKnot::Command) continue;
        if (!inPlay(k.t_s)) {
          previous = -1.0;
          continue;
        }
        if (previous >= 0.0) {
          const double deviation = k.t_s - previous - period_s;
          arrival_deviations.push_back(deviation);
          lateness.push_back(std::max(0.0, deviation));
          if (deviation > 0.00025) late_arrivals.push_back(k.t_s);
        }
        previous = k.t_s;
      }
    }
    // True spread on a 1 ms grid; and "clean": only the take times at which no play had a late
    // arrival within two periods (the arm waits before the late target comes and catches up over
    // the period after it): what is left when the stream is steady.
    Spread truth, clean;
    int grid = 0;
    std::vector<core::Pose> poses(s0.size());
    for (double tau = 0.0; tau <= D + 1e-9; tau += 0.001) {
      for (std::size_t l = 0; l < s0.size(); ++l) poses[l] = chain.forward(trueJointsAt(knots, s0[l] + tau)) * X_FT;
      const MeanPose mean = meanOf(poses);
      const bool steady = std::none_of(s0.begin(), s0.end(), [&](double s) {
        return std::any_of(late_arrivals.begin(), late_arrivals.end(),
                           [&](double a) { return a <= s + tau + 2 * period_s && a >= s + tau - 2 * period_s; });
      });
      ++grid;
      for (const core::Pose& X : poses) {
        truth.add(X, mean);
        if (steady) clean.add(X, mean);
      }
    }
    // Reported states during the plays against the plays' mean true pose at their take time; at
    // rest against the true pose at rest.
    Spread seen, at_rest;
    std::size_t gaps = 0;
    const core::JointVector q_rest = trueJointsAt(knots, rest_from);
    const MeanPose rest = meanOf({chain.forward(q_rest) * X_FT});
    for (std::size_t k = 0; k < reported.size(); ++k) {
      const Reported& r = reported[k];
      if (k > 0 && r.t_s - reported[k - 1].t_s > 1.5 * 0.01) ++gaps;
      const core::Pose X = chain.forward(r.q) * X_FT;
      if (r.t_s >= rest_from) {
        if (static_cast<std::size_t>(at_rest.n) < in_plays) at_rest.add(X, rest);
        continue;
      }
      for (double s : s0) {
        if (r.t_s < s || r.t_s > s + D) continue;
        const double tau = r.t_s - s;
        for (std::size_t l = 0; l < s0.size(); ++l) poses[l] = chain.forward(trueJointsAt(knots, s0[l] + tau)) * X_FT;
        seen.add(X, meanOf(poses));
      }
    }
    // Attribution: what the controller model predicts from the late arrivals alone (the arm
    // waits, behind by the lateness times the camera's speed there), against the true worst.
    const auto cameraSpeed = [&](double tau) {
      const double h = 0.001;
      const Eigen::Vector3d a = (chain.forward(path.at(std::max(0.0, tau - h))) * X_FT).translation();
      const Eigen::Vector3d b = (chain.forward(path.at(std::min(D, tau + h))) * X_FT).translation();
      return (b - a).norm() / (std::min(D, tau + h) - std::max(0.0, tau - h));
    };
    double predicted_worst_mm = 0.0, speed_max = 0.0;
    for (double tau = 0.0; tau <= D; tau += 0.005) speed_max = std::max(speed_max, cameraSpeed(tau));
    double previous = -1.0;
    for (const Knot& k : knots) {
      if (k.why != MotionKnot::Command) continue;
      const auto play = std::find_if(s0.begin(), s0.end(), [&](double s) { return k.t_s >= s && k.t_s <= s + D; });
      if (play == s0.end()) {
        previous = -1.0;
        continue;
      }
      if (previous >= 0.0 && k.t_s - previous > period_s)
        predicted_worst_mm = std::max(predicted_worst_mm, (k.t_s - previous - period_s) * cameraSpeed(k.t_s - *play - period_s));
      previous = k.t_s;
    }
    double shortest = 1e9, longest = 0.0;
    for (std::size_t l = 0; l < starts.size(); ++l) {
      shortest = std::min(shortest, ends[l] - starts[l]);
      longest = std::max(longest, ends[l] - starts[l]);
    }
    // The probe while playing, and how many of the player's late cycles (over 0.5 ms) the probe
    // shares (late over 0.25 ms itself within the 25 ms before).
    std::vector<double> probe_late;
    const double first_start = *std::min_element(starts.begin(), starts.end());
    const double last_end = *std::max_element(ends.begin(), ends.end());
    for (const auto& [t, late] : probe)
      if (t >= first_start && t <= last_end) probe_late.push_back(late);
    int late_cycles = 0, shared = 0;
    for (std::size_t i = 0; i < period_deviations.size(); ++i) {
      if (period_deviations[i] <= 0.0005) continue;
      ++late_cycles;
      const double t = period_times[i];
      shared += std::any_of(probe.begin(), probe.end(), [&](const auto& p) { return p.first >= t - 0.025 && p.first <= t && p.second > 0.00025; });
    }
    const Jitter probed = jitterOf(probe_late);
    const Jitter period = jitterOf(period_deviations), arrival = jitterOf(arrival_deviations), late = jitterOf(lateness);

    state.counters["plays"] = plays_wanted;
    state.counters["take_s"] = D;
    // <prefix>_mean_mm, _worst_mm, _mean_deg, _worst_deg (and the count and rms where asked).
    const auto spreadCounters = [&](const std::string& prefix, const Spread& spread, bool counted) {
      state.counters[prefix + "_mean_mm"] = spread.mean_mm();
      state.counters[prefix + "_worst_mm"] = spread.worst_mm;
      state.counters[prefix + "_mean_deg"] = spread.mean_deg();
      state.counters[prefix + "_worst_deg"] = spread.worst_deg;
      if (!counted) return;
      state.counters[prefix + "_states"] = spread.n;
      state.counters[prefix + "_rms_mm"] = spread.rms_mm();
    };
    spreadCounters("true", truth, false);
    spreadCounters("reported", seen, true);
    spreadCounters("floor", at_rest, true);
    state.counters["excess_mean_mm"] = seen.mean_mm() - at_rest.mean_mm();
    state.counters["excess_se_mm"] =
        seen.n > 1 && at_rest.n > 1 ? std::sqrt(seen.variance_mm() / seen.n + at_rest.variance_mm() / at_rest.n) : 0.0;
    spreadCounters("true_clean", clean, false);
    state.counters["true_clean_fraction"] = grid > 0 ? static_cast<double>(clean.n) / (grid * static_cast<double>(s0.size())) : 0.0;
    state.counters["true_worst_predicted_mm"] = predicted_worst_mm;
    state.counters["camera_speed_max_mm_s"] = speed_max;
    state.counters["state_gaps"] = static_cast<double>(gaps);
    state.counters["target_off_take_worst_mm"] = target_worst_mm;
    state.counters["target_off_take_worst_deg"] = target_worst_deg;
    state.counters["period_jitter_sd_ms"] = period.sd * 1e3;
    state.counters["period_jitter_p99_ms"] = period.p99 * 1e3;
    state.counters["period_jitter_max_ms"] = period.max * 1e3;
    state.counters["arrival_jitter_sd_ms"] = arrival.sd * 1e3;
    state.counters["arrival_late_p99_ms"] = late.p99 * 1e3;
    state.counters["arrival_late_max_ms"] = late.max * 1e3;
    state.counters["duration_spread_ms"] = (longest - shortest) * 1e3;
    state.counters["probe_late_p99_ms"] = probed.p99 * 1e3;
    state.counters["probe_late_max_ms"] = probed.max * 1e3;
    state.counters["late_cycles"] = late_cycles;
    state.counters["late_cycles_shared_with_probe"] = shared;
    state.counters["realtime_thread"] = status.realtime_thread ? 1.0 : 0.0;
    state.counters["load_start"] = load_start;
    state.counters["load_end"] = load_end;
  }
}
BENCHMARK(BM_TakeRepeatability)->ArgName("interp_ms")->Arg(20)->Arg(0)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
