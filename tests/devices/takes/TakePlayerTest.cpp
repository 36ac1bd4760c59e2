// The take player against the simulated studio in real time: it goes to the start, plays to the
// end and stops there; an e-stop mid-take streams no target after it; a dead-man lapse halts; a
// speed factor over the fastest that fits is refused before any motion, and so is a move to the
// start that passes a singular posture or a keep-out box; the recorder keeps what
// teleoperation streams.
#include "pamc/core/Units.h"
#include "pamc/core/safety/CollisionModel.h"
#include "pamc/devices/sim/SimulatedDevices.h"
#include "pamc/devices/takes/TakePlayer.h"
#include "pamc/devices/takes/TakeRecorder.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>

using namespace pamc;
using namespace pamc::devices;

namespace {

core::JointVector deg(std::initializer_list<double> values) {
  core::JointVector q(static_cast<Eigen::Index>(values.size()));
  int i = 0;
  for (double v : values) q[i++] = v * core::kRadPerDeg;
  return q;
}

// A keyframed take near the simulated robot's resting posture (0, -20, 100, 0, 70, 0).
core::Take testTake(const core::StudioConfig& config) {
  const core::SerialChain chain = *core::robotModelByName(config.robot_model);
  core::Take take = core::smoothTake({{0.0, deg({5, -20, 100, 0, 70, 0})},
                                      {0.6, deg({15, -15, 95, 5, 75, 10})},
                                      {1.2, deg({20, -25, 105, 0, 65, 5})}},
                                     chain, core::takeCaps(chain, config.safety), config.X_FT);
  take.name = "test";
  return take;
}

struct Recorded {
  std::mutex mutex;
  std::vector<StreamedTarget> targets;
  void add(const StreamedTarget& t) {
    std::lock_guard lock(mutex);
    targets.push_back(t);
  }
  std::vector<StreamedTarget> all() {
    std::lock_guard lock(mutex);
    return targets;
  }
};

// Holds the dead-man until the play ends or the timeout; false at the timeout.
bool playOut(TakePlayer& player, double timeout_s, const std::function<void(double)>& each = {}) {
  const auto start = std::chrono::steady_clock::now();
  while (!player.finished()) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (t > timeout_s) return false;
    player.heartbeat();
    if (each) each(t);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

class TakePlayerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // Real time on a shared machine: a thread stalled for 100 ms must not halt a play early (the
    // timeouts themselves are tested in simulated time with the governor).
    config_.safety.robot_ack_timeout_ms = 1000.0;
    config_.safety.deadman_timeout_ms = 400.0;
    runner_ = std::make_shared<SimulatedStudioRunner>();
    robot_ = runner_->robot();
    take_ = testTake(config_);
  }
  void waitForState() {
    for (int i = 0; i < 200 && !robot_->latestState(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_TRUE(robot_->latestState());
  }
  core::JointVector trueJoints() {
    return runner_->withStudio([](SimulatedStudio& s) { return core::JointVector(s.trueJoints()); });
  }
  core::StudioConfig config_;
  std::shared_ptr<SimulatedStudioRunner> runner_;
  std::shared_ptr<Robot> robot_;
  core::Take take_;
};

}  // namespace

TEST_F(TakePlayerTest, GoesToTheStartThenPlaysToTheEndWithinTheCapsAndStopsThere) {
  TakePlayer player(robot_, config_, take_);
  Recorded recorded;
  player.setStreamObserver([&](const StreamedTarget& t) { recorded.add(t); });
  const auto log_path = std::filesystem::temp_directory_path() / ("pamc-take-events-" + std::to_string(::getpid()) + ".jsonl");
  auto events = std::make_shared<EventLog>(log_path);
  player.setEventLog(events);
  player.start();
  waitForState();
  ASSERT_EQ(player.play({1.0, 2}), "");
  ASSERT_TRUE(playOut(player, 30.0));
  const TakePlayStatus status = player.status();
  EXPECT_EQ(status.phase, TakePhase::Done) << status.halt_reason;
  EXPECT_DOUBLE_EQ(status.progress, 1.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_LT((trueJoints() - take_.points.back().joints_rad).cwiseAbs().maxCoeff(), 1e-6);
  player.stop();

  // Every phase streamed, both loops played; while playing, the targets follow the take (at its
  // own take time) and keep the caps.
  const std::vector<StreamedTarget> targets = recorded.all();
  const core::TakePath path(take_);
  const core::SerialChain chain = *core::robotModelByName(config_.robot_model);
  const core::TakeCaps caps = core::takeCaps(chain, config_.safety);
  bool to_start = false;
  int loops_seen = 0;
  double worst_lag_deg = 0.0;
  for (std::size_t i = 1; i < targets.size(); ++i) {
    const StreamedTarget& a = targets[i - 1];
    const StreamedTarget& b = targets[i];
    if (b.phase == TakePhase::ToStart) to_start = true;
    if (b.phase != TakePhase::Playing) continue;
    loops_seen = std::max(loops_seen, b.loop);
    worst_lag_deg = std::max(worst_lag_deg, (b.joints - path.at(b.take_t_s)).cwiseAbs().maxCoeff() * core::kDegPerRad);
    const core::JointVector v = (b.joints - a.joints) / (b.t_s - a.t_s);
    for (int j = 0; j < v.size(); ++j) EXPECT_LE(std::abs(v[j]), caps.joint_speed_rad_s[j] * (1 + 1e-6)) << j;
  }
  EXPECT_TRUE(to_start);
  EXPECT_EQ(loops_seen, 2);
  EXPECT_LT(worst_lag_deg, 0.05);
  const std::vector<Event> logged = readEventLog(log_path);
  std::filesystem::remove(log_path);
  int take_events = 0;
  bool done = false;
  for (const Event& e : logged) {
    if (e.kind != EventKind::Take) continue;
    ++take_events;
    if (e.detail.find("played to the end") != std::string::npos) done = true;
  }
  EXPECT_GE(take_events, 4);
  EXPECT_TRUE(done);
}

TEST_F(TakePlayerTest, NoTargetIsStreamedAfterAnEmergencyStopMidTake) {
  TakePlayer player(robot_, config_, take_);
  Recorded recorded;
  player.setStreamObserver([&](const StreamedTarget& t) { recorded.add(t); });
  player.start();
  waitForState();
  ASSERT_EQ(player.play({1.0, 1}), "");
  double estop_t = -1.0;
  std::shared_ptr<const Clock> clock = std::make_shared<SteadyClock>();
  ASSERT_TRUE(playOut(player, 20.0, [&](double) {
    if (estop_t < 0.0 && player.status().phase == TakePhase::Playing && player.status().take_t_s > 0.4) {
      estop_t = clock->now();
      player.emergencyStop();
    }
  }));
  ASSERT_GT(estop_t, 0.0);
  EXPECT_EQ(player.status().phase, TakePhase::Halted);
  EXPECT_EQ(player.status().halt_reason, "emergency stop");
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  for (const StreamedTarget& t : recorded.all()) EXPECT_LT(t.t_s, estop_t) << "a target after the e-stop";
  const std::vector<HaltEvent> halts = player.takeHalts();
  ASSERT_FALSE(halts.empty());
}

TEST_F(TakePlayerTest, ADeadmanLapseHaltsThePlay) {
  TakePlayer player(robot_, config_, take_);
  player.start();
  waitForState();
  ASSERT_EQ(player.play({1.0, 1}), "");
  // The operator holds until the take plays, then lets go.
  const auto start = std::chrono::steady_clock::now();
  while (player.status().phase != TakePhase::Playing &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(15)) {
    player.heartbeat();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(player.status().phase, TakePhase::Playing);
  for (int i = 0; i < 150 && !player.finished(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const TakePlayStatus status = player.status();
  EXPECT_EQ(status.phase, TakePhase::Halted);
  EXPECT_NE(status.halt_reason.find("dead-man"), std::string::npos) << status.halt_reason;
  EXPECT_LT(status.progress, 1.0);
}

TEST_F(TakePlayerTest, ASpeedOverTheFastestThatFitsIsRefusedBeforeAnyMotion) {
  TakePlayer player(robot_, config_, take_);
  Recorded recorded;
  player.setStreamObserver([&](const StreamedTarget& t) { recorded.add(t); });
  player.start();
  waitForState();
  const double fastest = player.figures().fastest_speed;
  ASSERT_GT(fastest, 1.0);
  ASSERT_LT(fastest, 3.9);
  const core::JointVector before = trueJoints();
  const std::string why = player.play({fastest + 0.1, 1});
  EXPECT_NE(why.find("fastest speed factor that fits is"), std::string::npos) << why;
  char text[16];
  std::snprintf(text, sizeof text, "%.2fx", fastest);
  EXPECT_NE(why.find(text), std::string::npos) << why;
  EXPECT_NE(player.play({5.0, 1}).find("outside"), std::string::npos);
  EXPECT_NE(player.play({1.0, 0}).find("loops"), std::string::npos);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_TRUE(recorded.all().empty());
  EXPECT_EQ(player.status().phase, TakePhase::Idle);
  EXPECT_LT((trueJoints() - before).cwiseAbs().maxCoeff(), 1e-12);
}

TEST_F(TakePlayerTest, AMoveToTheStartThroughAWristSingularityOrAKeepOutBoxIsRefusedBeforeAnyMotion) {
  // The robot rests at J5 = 70 deg; this take starts at J5 = -40 deg: the move to the start turns
  // J5 through 0, where the governor would stop the arm mid-move.
  const core::SerialChain chain = *core::robotModelByName(config_.robot_model);
  core::Take take = core::smoothTake({{0.0, deg({5, -20, 100, 0, -40, 0})}, {1.0, deg({10, -20, 100, 0, -45, 0})}}, chain,
                                     core::takeCaps(chain, config_.safety), config_.X_FT);
  take.name = "flipped";
  TakePlayer player(robot_, config_, take);
  Recorded recorded;
  player.setStreamObserver([&](const StreamedTarget& t) { recorded.add(t); });
  player.start();
  waitForState();
  ASSERT_EQ(player.refusal(1.0), "");  // the take itself fits
  const core::JointVector before = trueJoints();
  ASSERT_GT(before[4], 60.0 * core::kRadPerDeg);
  const std::string why = player.play({1.0, 1});
  EXPECT_NE(why.find("the move to the start passes near a singular posture: condition number "), std::string::npos) << why;
  EXPECT_NE(why.find("where the governor stops at 80"), std::string::npos) << why;
  EXPECT_NE(why.find(" s into the move to the start ("), std::string::npos) << why;
  std::printf("%s\n", why.c_str());
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_TRUE(recorded.all().empty());
  EXPECT_EQ(player.status().phase, TakePhase::Idle);
  EXPECT_EQ(player.status().streamed, 0u);
  EXPECT_LT((trueJoints() - before).cwiseAbs().maxCoeff(), 1e-12);

  // A keep-out box across the way (clear of the arm where it is and at the take's start) is
  // refused the same way, naming the box.
  core::StudioConfig boxed = config_;
  core::Take swing = core::smoothTake({{0.0, deg({150, -20, 100, 0, 70, 0})}, {1.0, deg({155, -20, 100, 0, 70, 0})}}, chain,
                                      core::takeCaps(chain, config_.safety), config_.X_FT);
  swing.name = "swing";
  const Eigen::Vector3d c = (chain.forward(deg({75, -20, 100, 0, 70, 0})) * config_.X_FT).translation();
  boxed.safety.keep_out.push_back({"light stand", core::KeepOutBox::Frame::Base, c - Eigen::Vector3d(20, 20, 20), c + Eigen::Vector3d(20, 20, 20)});
  const core::CollisionModel model(chain, boxed.safety, core::Pose::Identity(), boxed.X_FT);
  ASSERT_GT(model.clearance(before).distance_mm, boxed.safety.min_clearance_mm) << model.clearance(before).between;
  ASSERT_GT(model.clearance(swing.points.front().joints_rad).distance_mm, boxed.safety.min_clearance_mm);
  TakePlayer blocked(robot_, boxed, swing);
  blocked.setStreamObserver([&](const StreamedTarget& t) { recorded.add(t); });
  blocked.start();
  ASSERT_EQ(blocked.refusal(1.0), "");
  const std::string box = blocked.play({1.0, 1});
  EXPECT_NE(box.find("the move to the start is blocked: "), std::string::npos) << box;
  EXPECT_NE(box.find("light stand"), std::string::npos) << box;
  std::printf("%s\n", box.c_str());
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(blocked.status().streamed, 0u);
  EXPECT_TRUE(recorded.all().empty());
  EXPECT_LT((trueJoints() - before).cwiseAbs().maxCoeff(), 1e-12);
  blocked.stop();
  player.stop();
}

TEST(TakeRecorder, KeepsTargetsAsALinearTakeFromZero) {
  TakeRecorder recorder("rm65b");
  recorder.add(1.0, deg({0, -20, 100, 0, 70, 0}));  // not recording yet
  recorder.start();
  recorder.add(10.0, deg({0, -20, 100, 0, 70, 0}));
  recorder.add(10.02, deg({0.1, -20, 100, 0, 70, 0}));
  recorder.add(10.02, deg({0.2, -20, 100, 0, 70, 0}));  // not after the last: dropped
  recorder.add(10.04, deg({0.2, -20, 100, 0, 70, 0}));
  const core::Take take = recorder.finish("pan");
  ASSERT_EQ(take.points.size(), 3u);
  EXPECT_EQ(take.interpolation, core::TakeInterpolation::Linear);
  EXPECT_DOUBLE_EQ(take.points[0].t_s, 0.0);
  EXPECT_NEAR(take.points[2].t_s, 0.04, 1e-12);
  EXPECT_EQ(take.name, "pan");
  EXPECT_FALSE(take.created.empty());
  EXPECT_NO_THROW(core::validateTake(take, "recorded"));
  recorder.add(11.0, deg({0, -20, 100, 0, 70, 0}));
  EXPECT_FALSE(recorder.recording());
}
