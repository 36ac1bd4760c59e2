// Repeatability of takes on the simulated studio in real time: one keyframed take (about 2 s,
// near the robot's resting posture) played PAMC_TAKE_PLAYS times (default 10) by the take player,
// through the safety governor at 50 Hz, going back to the start between plays.
//
// Reported, at matching times (a 20 ms grid over the take's duration, from each play's start;
// the studio sampled every millisecond, interpolated there): the camera pose's spread over the
// plays, each play against the plays' mean pose, mean and worst, in mm and deg, for
//   true_*      the camera's real pose in the simulation (the model's truth), and
//   reported_*  the pose from the joints the robot reports (with its encoder noise, 0.002 deg per
//               joint one sigma: the robot's own repeatability as the software sees it);
// how far the streamed targets strayed from the take at their take time (camera, worst: nonzero
// only where the governor limited a step, after a late cycle); and the timing: the jitter of the stream's period while playing (standard deviation and worst
// deviation from 20 ms) and the spread of each play's duration (first to last target, max - min,
// ms). The machine is shared: late cycles of the player's thread show in both.
#include "pamc/core/Units.h"
#include "pamc/devices/sim/SimulatedDevices.h"
#include "pamc/devices/takes/TakePlayer.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <vector>

using namespace pamc;
using namespace pamc::devices;

namespace {

core::JointVector deg(std::initializer_list<double> values) {
  core::JointVector q(static_cast<Eigen::Index>(values.size()));
  int i = 0;
  for (double v : values) q[i++] = v * core::kRadPerDeg;
  return q;
}

struct Sample {
  double t_s = 0.0;
  double take_t_s = 0.0;
  core::JointVector q_true, q_reported;
};

core::JointVector interpolate(const std::vector<Sample>& play, double tau, bool reported) {
  const auto next = std::lower_bound(play.begin(), play.end(), tau, [](const Sample& s, double t) { return s.take_t_s < t; });
  const auto& pick = [&](const Sample& s) { return reported ? s.q_reported : s.q_true; };
  if (next == play.begin()) return pick(*next);
  if (next == play.end()) return pick(play.back());
  const Sample& a = *(next - 1);
  const Sample& b = *next;
  const double w = b.take_t_s > a.take_t_s ? (tau - a.take_t_s) / (b.take_t_s - a.take_t_s) : 0.0;
  return (1.0 - w) * pick(a) + w * pick(b);
}

// Each play's camera pose against the plays' mean at every grid time: mean and worst (mm, deg).
struct Spread {
  double mean_mm = 0.0, worst_mm = 0.0, mean_deg = 0.0, worst_deg = 0.0;
};
Spread spreadOf(const std::vector<std::vector<Sample>>& plays, const core::SerialChain& chain, const core::Pose& X_FT,
                double duration, bool reported) {
  Spread s;
  int n = 0;
  for (double tau = 0.0; tau <= duration + 1e-9; tau += 0.02) {
    std::vector<core::Pose> poses;
    Eigen::Vector3d p_mean = Eigen::Vector3d::Zero();
    Eigen::Matrix3d R_sum = Eigen::Matrix3d::Zero();
    for (const auto& play : plays) {
      poses.push_back(chain.forward(interpolate(play, tau, reported)) * X_FT);
      p_mean += poses.back().translation();
      R_sum += poses.back().linear();
    }
    p_mean /= static_cast<double>(poses.size());
    const Eigen::Matrix3d R_mean = core::nearestRotation(R_sum);
    for (const core::Pose& X : poses) {
      const double mm = (X.translation() - p_mean).norm();
      const double dg = core::rotationAngle(R_mean.transpose() * X.linear()) * core::kDegPerRad;
      s.mean_mm += mm;
      s.mean_deg += dg;
      s.worst_mm = std::max(s.worst_mm, mm);
      s.worst_deg = std::max(s.worst_deg, dg);
      ++n;
    }
  }
  s.mean_mm /= n;
  s.mean_deg /= n;
  return s;
}

void BM_TakeRepeatability(benchmark::State& state) {
  const char* env = std::getenv("PAMC_TAKE_PLAYS");
  const int plays_wanted = env && std::atoi(env) > 1 ? std::atoi(env) : 10;
  for (auto _ : state) {
    auto runner = std::make_shared<SimulatedStudioRunner>();
    const core::Pose X_FT = runner->withStudio([](SimulatedStudio& s) { return s.truth().X_FT; });
    core::StudioConfig config;
    config.X_FT = X_FT;
    const core::SerialChain chain = *core::robotModelByName(config.robot_model);
    core::Take take = core::smoothTake({{0.0, deg({5, -20, 100, 0, 70, 0})},
                                        {0.7, deg({20, -10, 92, 8, 78, 12})},
                                        {1.4, deg({30, -28, 108, -5, 62, 20})},
                                        {2.0, deg({25, -22, 102, 0, 68, 15})}},
                                       chain, core::takeCaps(chain, config.safety), config.X_FT);
    take.name = "repeatability";
    const std::shared_ptr<Robot> robot = runner->robot();  // one handle: dropping one stops the robot
    TakePlayer player(robot, config, take);
    std::mutex mutex;
    std::vector<double> starts(static_cast<std::size_t>(plays_wanted), -1.0);  // each play's t0 (steady clock)
    std::vector<double> ends(static_cast<std::size_t>(plays_wanted), -1.0);
    std::vector<double> periods;
    double last_t = -1.0;
    int last_loop = 0;
    double target_worst_mm = 0.0, target_worst_deg = 0.0;
    const core::TakePath path(take);
    player.setStreamObserver([&](const StreamedTarget& t) {
      if (t.phase != TakePhase::Playing || t.loop < 1 || t.loop > plays_wanted) {
        last_t = -1.0;
        return;
      }
      // The target against the take at its take time: nonzero only where the governor limited the step.
      const core::Pose X_target = chain.forward(t.joints) * X_FT, X_take = chain.forward(path.at(t.take_t_s)) * X_FT;
      std::lock_guard lock(mutex);
      target_worst_mm = std::max(target_worst_mm, (X_target.translation() - X_take.translation()).norm());
      target_worst_deg = std::max(target_worst_deg, core::rotationAngle(X_take.linear().transpose() * X_target.linear()) * core::kDegPerRad);
      const auto l = static_cast<std::size_t>(t.loop - 1);
      if (starts[l] < 0.0) starts[l] = t.t_s - t.take_t_s;  // take time is (now - t0) * speed, speed 1
      ends[l] = t.t_s;
      if (last_t >= 0.0 && t.loop == last_loop) periods.push_back(t.t_s - last_t);
      last_t = t.t_s;
      last_loop = t.loop;
    });
    // The camera as it is, every millisecond: the simulation's true joints and the robot's
    // latest reported ones, on the player's clock.
    std::vector<Sample> timeline;
    std::atomic<bool> sampling{true};
    std::thread sampler([&] {
      const SteadyClock clock;
      while (sampling) {
        const core::JointVector q_true = runner->withStudio([](SimulatedStudio& s) { return core::JointVector(s.trueJoints()); });
        const std::optional<RobotState> reported = robot->latestState();
        if (reported)
          timeline.push_back({clock.now(), 0.0, q_true,
                              Eigen::Map<const core::JointVector>(reported->joints_rad.data(),
                                                                  static_cast<Eigen::Index>(reported->joints_rad.size()))});
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    });
    player.start();
    while (!robot->latestState()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (const std::string why = player.play({1.0, plays_wanted}); !why.empty()) {
      sampling = false;
      sampler.join();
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
    player.stop();
    sampling = false;
    sampler.join();
    // Each play's samples at its elapsed time since its start (take time at 1x).
    std::vector<std::vector<Sample>> plays(static_cast<std::size_t>(plays_wanted));
    for (const Sample& sample : timeline)
      for (std::size_t l = 0; l < plays.size(); ++l)
        if (starts[l] >= 0.0 && sample.t_s >= starts[l] - 0.05 && sample.t_s <= starts[l] + take.duration() + 0.05) {
          Sample at = sample;
          at.take_t_s = sample.t_s - starts[l];
          plays[l].push_back(at);
        }
    if (status.phase != TakePhase::Done) {
      state.SkipWithError(("the take did not play to the end: " + status.halt_reason).c_str());
      return;
    }

    const Spread truth = spreadOf(plays, chain, X_FT, take.duration(), false);
    const Spread reported = spreadOf(plays, chain, X_FT, take.duration(), true);
    double sum2 = 0.0, worst = 0.0;
    for (double p : periods) {
      sum2 += (p - 0.02) * (p - 0.02);
      worst = std::max(worst, std::abs(p - 0.02));
    }
    double shortest = 1e9, longest = 0.0;
    for (std::size_t l = 0; l < plays.size(); ++l) {
      const double d = ends[l] - starts[l];
      shortest = std::min(shortest, d);
      longest = std::max(longest, d);
    }
    state.counters["plays"] = plays_wanted;
    state.counters["take_s"] = take.duration();
    state.counters["true_mean_mm"] = truth.mean_mm;
    state.counters["true_worst_mm"] = truth.worst_mm;
    state.counters["true_mean_deg"] = truth.mean_deg;
    state.counters["true_worst_deg"] = truth.worst_deg;
    state.counters["reported_mean_mm"] = reported.mean_mm;
    state.counters["reported_worst_mm"] = reported.worst_mm;
    state.counters["reported_mean_deg"] = reported.mean_deg;
    state.counters["reported_worst_deg"] = reported.worst_deg;
    state.counters["target_off_take_worst_mm"] = target_worst_mm;
    state.counters["target_off_take_worst_deg"] = target_worst_deg;
    state.counters["period_jitter_sd_ms"] = periods.empty() ? 0.0 : std::sqrt(sum2 / periods.size()) * 1e3;
    state.counters["period_jitter_max_ms"] = worst * 1e3;
    state.counters["duration_spread_ms"] = (longest - shortest) * 1e3;
  }
}
BENCHMARK(BM_TakeRepeatability)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
