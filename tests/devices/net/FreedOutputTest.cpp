// The FreeD D1 camera-pose output over UDP on loopback: packets read with the decoder written
// from the published layout and compared with the model's camera pose at the instant each one
// describes; a steady rate whatever the robot's state rate; nothing sent (and why) while the
// robot is disconnected, silent or uncalibrated; send failures counted and named.
#include "FreedD1Decoder.h"
#include "NetTestSupport.h"
#include "TestTiming.h"
#include "UdpReceiver.h"

#include "pamc/core/Errors.h"
#include "pamc/core/Units.h"
#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/devices/net/FreedOutput.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <numbers>
#include <thread>

namespace pamc::devices {
namespace {

using pamc::testing::attitudeError;
using pamc::testing::attitudeFromAngles;
using pamc::testing::decodeD1;
using pamc::testing::UdpReceiver;
using pamc::devices::testing::waitFor;

constexpr double kRobotClockOffsetS = 1000.0;  // the robot's clock runs 1000 s ahead of ours

double steadyNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The arm's true motion, on the robot's clock: every joint on a slow sine about a posture.
core::JointVector trueJoints(double t_robot_s) {
  core::JointVector q(6);
  const double base[6] = {0.1, -0.4, 1.6, 0.2, 1.1, -0.3};
  for (int i = 0; i < 6; ++i) q[i] = base[i] + 0.3 * std::sin(std::numbers::pi * 0.5 * t_robot_s + i);
  return q;
}

// A robot that reports trueJoints() at a given rate on its own clock, and whose link the test sets.
class ScriptedRobot final : public Robot {
 public:
  explicit ScriptedRobot(double rate_hz) : period_s_(1.0 / rate_hz) {}
  ~ScriptedRobot() override { stop(); }
  std::string describe() const override { return "scripted"; }
  void start(StateHandler handler) override {
    handler_ = std::move(handler);
    running_ = true;
    thread_ = std::thread([this] {
      auto next = std::chrono::steady_clock::now();
      while (running_) {
        if (reporting_) {
          RobotState s;
          s.t_s = steadyNow() + kRobotClockOffsetS;
          const core::JointVector q = trueJoints(s.t_s);
          s.joints_rad.assign(q.data(), q.data() + q.size());
          {
            std::lock_guard lock(mutex_);
            latest_ = s;
          }
          if (handler_) handler_(s);
        }
        next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(period_s_));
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
    s.link = connected_ ? Link::Connected : Link::Disconnected;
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

  std::atomic<bool> connected_{true};
  std::atomic<bool> reporting_{true};

 private:
  const double period_s_;
  StateHandler handler_;
  std::atomic<bool> running_{false};
  std::thread thread_;
  mutable std::mutex mutex_;
  std::optional<RobotState> latest_;
};

struct Rig {
  core::SerialChain chain = *core::robotModelByName("rm65b");
  core::Pose X_FT = core::makePose(core::expSO3({90.0 * core::kRadPerDeg, 0.0, 0.0}), {0.0, -60.0, 40.0});
  core::Pose X_WB = core::makePose(core::expSO3({0.02, -0.01, 0.6}), {650.0, 420.0, -300.0});
  core::Pose X_WS = core::makePose(core::expSO3({0.0, 0.0, -0.4}), {-1200.0, 300.0, -800.0});

  core::Pose modelCamera(double t_robot_s) const {
    return core::cameraInStudio(X_WS, X_WB, chain.forward(trueJoints(t_robot_s)), X_FT);
  }
  FreedOutputOptions options(std::uint16_t port, double delay_ms) const {
    FreedOutputOptions o;
    o.freed.host = "127.0.0.1";
    o.freed.port = port;
    o.freed.camera_id = 9;
    o.freed.rate_hz = 50.0;
    o.freed.X_WS = X_WS;
    o.freed.delay_ms = delay_ms;
    return o;
  }
};

class Samples {
 public:
  std::function<void(const FreedSample&)> observer() {
    return [this](const FreedSample& s) {
      std::lock_guard lock(mutex_);
      samples_.push_back(s);
    };
  }
  std::vector<FreedSample> all() const {
    std::lock_guard lock(mutex_);
    return samples_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<FreedSample> samples_;
};

TEST(FreedOutput, LoopbackPacketsCarryTheModelsCameraPoseAtTheirInstant) {
  const Rig rig;
  UdpReceiver receiver;
  auto robot = std::make_shared<ScriptedRobot>(100.0);
  FreedOutput output(robot, rig.chain, rig.X_FT, rig.options(receiver.port(), 30.0));
  Samples samples;
  output.setObserver(samples.observer());
  output.setCalibration(rig.X_WB);
  robot->start([&](const RobotState& s) { output.addState(s); });
  ASSERT_TRUE(output.start()) << output.status().last_error;

  std::vector<pamc::testing::Datagram> received;
  const double until = steadyNow() + 1.5;
  while (steadyNow() < until)
    if (auto d = receiver.receive()) received.push_back(*d);
  output.stop();
  robot->stop();

  const std::vector<FreedSample> sent = samples.all();
  ASSERT_GE(sent.size(), 40u);
  ASSERT_GE(received.size(), sent.size() - 2);  // the last ones may be in flight at the stop
  const FreedOutputStatus status = output.status();
  EXPECT_EQ(status.packets_sent, sent.size());
  EXPECT_EQ(status.send_failures, 0u) << status.last_error;
  for (std::size_t i = 0; i < received.size(); ++i) {
    ASSERT_EQ(received[i].bytes, std::vector<std::uint8_t>(sent[i].packet.begin(), sent[i].packet.end())) << i;
    std::string why;
    const auto d = decodeD1(received[i].bytes, &why);
    ASSERT_TRUE(d) << why;
    EXPECT_EQ(d->camera_id, 9);
    EXPECT_EQ(d->zoom, 0u);
    EXPECT_EQ(d->focus, 0u);
    EXPECT_NEAR(sent[i].t_sent_s - sent[i].t_pose_s, 0.030, 1e-9);
    // The model's camera where the arm truly was at the packet's instant (the robot's clock).
    const core::Pose truth = rig.modelCamera(sent[i].t_pose_s + kRobotClockOffsetS);
    EXPECT_LT((d->position_mm - truth.translation()).norm(), 0.2) << "packet " << i;
    EXPECT_LT(attitudeError(attitudeFromAngles(d->pan_deg, d->tilt_deg, d->roll_deg), truth.linear()), 2e-4)
        << "packet " << i;
  }
}

TEST(FreedOutput, RateIsSteadyWhateverTheRobotsStateRate) {
  const Rig rig;
  for (const double state_rate : {10.0, 250.0}) {
    UdpReceiver receiver;
    auto robot = std::make_shared<ScriptedRobot>(state_rate);
    FreedOutput output(robot, rig.chain, rig.X_FT, rig.options(receiver.port(), 0.0));
    output.setCalibration(rig.X_WB);
    robot->start([&](const RobotState& s) { output.addState(s); });
    ASSERT_TRUE(output.start());
    ASSERT_TRUE(waitFor([&] { return output.status().sending; }));
    std::vector<double> arrivals;
    const double until = steadyNow() + 1.0;
    while (steadyNow() < until)
      if (auto d = receiver.receive()) arrivals.push_back(d->t_s);
    output.stop();
    robot->stop();
    if (!pamc::testing::kRealTime) continue;
    // On a shared machine a tick can be skipped now and then (the benchmark measures the jitter):
    // about 50 a second, on a 20 ms beat.
    EXPECT_GE(arrivals.size(), 42u) << state_rate << " Hz states";
    EXPECT_LE(arrivals.size(), 52u) << state_rate << " Hz states";
    ASSERT_GE(arrivals.size(), 3u);
    std::vector<double> intervals;
    for (std::size_t i = 1; i < arrivals.size(); ++i) intervals.push_back(arrivals[i] - arrivals[i - 1]);
    std::nth_element(intervals.begin(), intervals.begin() + static_cast<std::ptrdiff_t>(intervals.size() / 2), intervals.end());
    EXPECT_NEAR(intervals[intervals.size() / 2], 0.020, 0.002) << state_rate << " Hz states: median interval";
  }
}

TEST(FreedOutput, NothingIsSentWhileTheRobotIsDisconnectedSilentOrUncalibrated) {
  const Rig rig;
  UdpReceiver receiver(0, 0.05);
  auto robot = std::make_shared<ScriptedRobot>(100.0);
  robot->connected_ = false;
  FreedOutput output(robot, rig.chain, rig.X_FT, rig.options(receiver.port(), 0.0));
  EXPECT_EQ(output.status().idle_reason, "output off");
  robot->start([&](const RobotState& s) { output.addState(s); });
  ASSERT_TRUE(output.start());
  // Packets that arrive within the next `seconds`.
  const auto countFor = [&](double seconds) {
    int n = 0;
    const double until = steadyNow() + seconds;
    while (steadyNow() < until)
      if (receiver.receive()) ++n;
    return n;
  };
  const auto idleWith = [&](const std::string& words) {
    return waitFor([&] { return output.status().idle_reason.find(words) != std::string::npos; });
  };

  ASSERT_TRUE(idleWith("robot not connected")) << output.status().idle_reason;
  EXPECT_EQ(countFor(0.2), 0);

  robot->connected_ = true;
  ASSERT_TRUE(idleWith("no calibration active")) << output.status().idle_reason;
  EXPECT_EQ(countFor(0.2), 0);
  EXPECT_EQ(output.status().packets_sent, 0u);

  output.setCalibration(rig.X_WB);
  ASSERT_TRUE(waitFor([&] { return output.status().sending; }));
  EXPECT_GT(countFor(0.2), 5);
  EXPECT_TRUE(output.status().idle_reason.empty());

  robot->reporting_ = false;  // the controller goes quiet with the link up
  ASSERT_TRUE(idleWith("robot states stale")) << output.status().idle_reason;
  countFor(0.05);  // what was on its way
  EXPECT_EQ(countFor(0.2), 0);

  robot->reporting_ = true;
  ASSERT_TRUE(waitFor([&] { return output.status().sending; }));
  output.setCalibration(std::nullopt);
  ASSERT_TRUE(idleWith("no calibration active"));
  output.stop();
  robot->stop();
  EXPECT_FALSE(output.status().on);
  EXPECT_EQ(output.status().idle_reason, "output off");
}

TEST(FreedOutput, JointsThatDoNotFitTheModelAreSaidAndNotSent) {
  const Rig rig;
  UdpReceiver receiver(0, 0.05);
  FreedOutput output(nullptr, rig.chain, rig.X_FT, rig.options(receiver.port(), 0.0));
  output.setRobotConnected(true);
  output.setCalibration(rig.X_WB);
  RobotState s;
  s.t_s = 5.0;
  s.joints_rad = {0.1, 0.2, 0.3};
  output.addState(s);
  std::string why;
  EXPECT_FALSE(output.cameraPoseAt(steadyNow(), &why));
  EXPECT_EQ(why, "the robot reports 3 joints, the model 6");
}

TEST(FreedOutput, SendFailuresAreCountedAndNamedAndTheOutputGoesOn) {
  const Rig rig;
  std::uint16_t closed_port = 0;
  {
    UdpReceiver gone;  // a port that was just free: nothing listens there any more
    closed_port = gone.port();
  }
  auto robot = std::make_shared<ScriptedRobot>(100.0);
  FreedOutput output(robot, rig.chain, rig.X_FT, rig.options(closed_port, 0.0));
  output.setCalibration(rig.X_WB);
  robot->start([&](const RobotState& s) { output.addState(s); });
  ASSERT_TRUE(output.start());
  ASSERT_TRUE(waitFor([&] { return output.status().send_failures >= 2; }));
  const FreedOutputStatus s = output.status();
  EXPECT_NE(s.last_error.find("refused"), std::string::npos) << s.last_error;
  EXPECT_TRUE(s.on);
  output.stop();
  robot->stop();
}

TEST(FreedOutput, ABadDestinationOrSettingIsRefusedUpFront) {
  const Rig rig;
  FreedOutputOptions o = rig.options(40000, 0.0);
  o.freed.host = "no-such-host.invalid";
  FreedOutput output(nullptr, rig.chain, rig.X_FT, o);
  EXPECT_FALSE(output.start());
  EXPECT_NE(output.status().last_error.find("no-such-host.invalid"), std::string::npos) << output.status().last_error;
  EXPECT_FALSE(output.status().on);
  o = rig.options(40000, 0.0);
  o.freed.rate_hz = 120.0;
  EXPECT_THROW(FreedOutput(nullptr, rig.chain, rig.X_FT, o), core::InputError);
}

}  // namespace
}  // namespace pamc::devices
