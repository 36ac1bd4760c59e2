#include "pamc/devices/sim/SimulatedDevices.h"

#include "pamc/devices/Clock.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numbers>
#include <thread>

using namespace pamc;
using namespace pamc::devices;
using namespace std::chrono_literals;

namespace {

template <typename Pred>
bool waitFor(Pred pred, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(2ms);
  }
  return true;
}

}  // namespace

TEST(SimulatedDevices, TrackerAndRobotShareOneStudio) {
  auto runner = std::make_shared<SimulatedStudioRunner>(SimulatedStudioConfig{}, 5.0);
  auto tracker = runner->tracker();
  auto robot = runner->robot();
  std::mutex mutex;
  std::vector<TrackerFrame> frames;
  std::atomic<int> states{0};
  tracker->start([&](const TrackerFrame& f) {
    std::lock_guard lock(mutex);
    frames.push_back(f);
  });
  robot->start([&](const RobotState&) { ++states; });
  ASSERT_TRUE(waitFor([&] { std::lock_guard lock(mutex); return frames.size() >= 200; }, 5000ms));
  ASSERT_TRUE(waitFor([&] { return states >= 5; }, 5000ms));
  EXPECT_EQ(tracker->status().link, Link::Connected);
  EXPECT_GT(tracker->status().rate_hz, 0.0);

  const std::vector<double> target = {0.2, -0.1, 1.0, 0.0, 0.8, 0.3};
  ASSERT_TRUE(robot->moveJoints(target, 1.0)) << robot->status().last_error;
  ASSERT_TRUE(waitFor([&] {
    const auto s = robot->latestState();
    return s && !s->moving && std::abs(s->joints_rad[2] - 1.0) < 1e-3;
  }, 5000ms));
  EXPECT_FALSE(robot->moveJoints({0, 0, 9.0, 0, 0, 0}, 1.0));
  EXPECT_NE(robot->status().last_error.find("0x1002"), std::string::npos) << robot->status().last_error;
  EXPECT_TRUE(robot->clearError());

  // The CRBM the tracker sees follows the robot's flange: the median over 150 frames taken after
  // the arrival (one frame alone carries about 1 mm of noise from W's rotation noise, and glitches).
  const auto state = robot->latestState();
  ASSERT_TRUE(state);
  std::size_t arrived_at;
  {
    std::lock_guard lock(mutex);
    arrived_at = frames.size();
  }
  ASSERT_TRUE(waitFor([&] { std::lock_guard lock(mutex); return frames.size() >= arrived_at + 150; }, 5000ms));
  std::vector<double> xs, ys, zs;
  {
    std::lock_guard lock(mutex);
    for (std::size_t i = arrived_at; i < frames.size(); ++i)
      if (const auto X_WTc = bodyInReference(frames[i], kCrbmBody, kReferenceBody)) {
        xs.push_back(X_WTc->translation().x());
        ys.push_back(X_WTc->translation().y());
        zs.push_back(X_WTc->translation().z());
      }
  }
  ASSERT_GT(xs.size(), 50u);
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const Eigen::Vector3d seen(median(xs), median(ys), median(zs));
  const auto truth = runner->withStudio([](SimulatedStudio& s) { return s.truth(); });
  ASSERT_TRUE(state->X_BF.has_value());
  EXPECT_LT((seen - (truth.X_WB * *state->X_BF * truth.X_FTc).translation()).norm(), 1.0);

  tracker->stop();
  std::size_t count;
  {
    std::lock_guard lock(mutex);
    count = frames.size();
  }
  std::this_thread::sleep_for(50ms);
  {
    std::lock_guard lock(mutex);
    EXPECT_EQ(frames.size(), count) << "no frame after stop() returned";
  }
  EXPECT_EQ(tracker->status().link, Link::Disconnected);
  robot->stop();
}

// The atomic stop on the simulated robot: a thread streams as fast as it can while another sends
// the immediate stop. Once stopMotion() has returned, the arm stands (a target that slipped
// through would move J6, which the stream sways) and every stream call is refused, saying why,
// until enableStreaming().
TEST(SimulatedDevices, AnImmediateStopLatchesTheStreamUntilEnabled) {
  auto runner = std::make_shared<SimulatedStudioRunner>(SimulatedStudioConfig{});
  auto robot = runner->robot();
  robot->start([](const RobotState&) {});
  ASSERT_TRUE(waitFor([&] { return robot->latestState().has_value(); }, 5000ms));
  const std::vector<double> base = robot->latestState()->joints_rad;
  const auto t0 = std::chrono::steady_clock::now();
  const auto target = [&] {  // J6 sways by up to 3 deg at 18 deg/s at most
    std::vector<double> q = base;
    q[5] += 0.05 * std::sin(2.0 * std::numbers::pi * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return q;
  };
  const auto trueJ6 = [&] { return runner->withStudio([](SimulatedStudio& s) { return s.trueJoints()[5]; }); };
  for (int round = 0; round < 5; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    std::atomic<bool> stopped{false}, quit{false};
    std::atomic<int> accepted{0}, refused_after_stop{0}, accepted_after_stop{0};
    std::thread streamer([&] {
      while (!quit) {
        const bool after_stop = stopped;
        const bool ok = robot->streamJoints(target());
        if (ok) ++accepted;
        if (after_stop) ++(ok ? accepted_after_stop : refused_after_stop);
      }
    });
    const bool streaming = waitFor([&] { return accepted >= 200; }, 5000ms);
    const bool stop_sent = robot->stopMotion(StopKind::Immediate);
    stopped = true;
    const double stopped_at = trueJ6();
    bool stood = true;
    for (int k = 0; k < 30; ++k) {  // the stream goes on trying for 60 ms
      std::this_thread::sleep_for(2ms);
      stood = stood && trueJ6() == stopped_at && !runner->withStudio([](SimulatedStudio& s) { return s.moving(); });
    }
    quit = true;
    streamer.join();
    ASSERT_TRUE(streaming) << robot->status().last_error;
    EXPECT_TRUE(stop_sent);
    EXPECT_TRUE(stood) << "a streamed target reached the arm after the stop";
    EXPECT_EQ(accepted_after_stop, 0);
    EXPECT_GT(refused_after_stop, 0);
    EXPECT_FALSE(robot->streamJoints(target()));
    EXPECT_NE(robot->status().last_error.find("immediate stop is latched"), std::string::npos) << robot->status().last_error;

    robot->enableStreaming();
    std::vector<double> away = base;
    away[5] = stopped_at + (stopped_at > base[5] ? -0.02 : 0.02);
    ASSERT_TRUE(robot->streamJoints(away)) << robot->status().last_error;
    ASSERT_TRUE(waitFor([&] { return std::abs(trueJ6() - away[5]) < 1e-9; }, 5000ms)) << "the stream moves the arm again";
  }
  // A slow stop stops the arm but does not latch.
  EXPECT_TRUE(robot->stopMotion(StopKind::Slow));
  EXPECT_TRUE(robot->streamJoints(target())) << robot->status().last_error;
  robot->stop();
}

TEST(SimulatedDevices, RestartsAfterStop) {
  auto runner = std::make_shared<SimulatedStudioRunner>(SimulatedStudioConfig{}, 10.0);
  auto tracker = runner->tracker();
  for (int round = 0; round < 3; ++round) {
    std::atomic<int> n{0};
    tracker->start([&](const TrackerFrame&) { ++n; });
    ASSERT_TRUE(waitFor([&] { return n >= 20; }, 5000ms)) << "round " << round;
    tracker->stop();
  }
}

// A command reaches the studio at the studio time of its arrival, not at the runner's last
// millisecond step: the streamed target's segment begins between the studio times of just before
// and just after the call. The reported states carry the studio time the runner maps wall time to.
TEST(SimulatedDevices, ACommandIsAppliedAtTheStudioTimeOfItsArrival) {
  auto runner = std::make_shared<SimulatedStudioRunner>(SimulatedStudioConfig{}, 1.0);
  auto robot = runner->robot();
  std::mutex mutex;
  std::vector<double> commands;
  runner->withStudio([&](SimulatedStudio& s) {
    s.setMotionObserver([&](double t, const core::JointVector&, MotionKnot why) {
      std::lock_guard lock(mutex);
      if (why == MotionKnot::Command) commands.push_back(t);
    });
  });
  robot->start([](const RobotState&) {});
  ASSERT_TRUE(waitFor([&] { return robot->latestState().has_value(); }, 5000ms));
  const SteadyClock steady;
  std::vector<double> q = robot->latestState()->joints_rad;
  for (int k = 0; k < 20; ++k) {
    std::this_thread::sleep_for(std::chrono::microseconds(1300 + 170 * k));  // off the runner's 1 ms steps
    q[0] += 0.002;
    const double before = runner->studioTimeAt(steady.now());
    ASSERT_TRUE(robot->streamJoints(q)) << robot->status().last_error;
    const double after = runner->studioTimeAt(steady.now());
    std::lock_guard lock(mutex);
    ASSERT_EQ(commands.size(), static_cast<std::size_t>(k + 1));
    EXPECT_GE(commands.back(), before) << "target " << k;
    EXPECT_LE(commands.back(), after) << "target " << k;
  }
  const RobotState state = *robot->latestState();
  EXPECT_LE(state.t_s, runner->studioTimeAt(steady.now()));
  EXPECT_GT(state.t_s, runner->studioTimeAt(steady.now()) - 0.5) << "reported 100 times a second";
  robot->stop();
  runner->withStudio([](SimulatedStudio& s) { s.setMotionObserver(nullptr); });
}
