// pamc-cli take end to end against the fake Realman controller over a socket: a take recorded
// by teleop --record-take (driven by the fake OpenIGTLink tracker), its take info, and take play
// on a fresh controller, checked against what that controller received (--log); without --yes
// nothing moves (exit 2); a speed over the fastest that fits is refused before any motion.
#include "CliRunner.h"

#include "pamc/core/Formats.h"
#include "pamc/core/StudioConfig.h"
#include "pamc/core/Units.h"
#include "pamc/core/takes/Take.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <sstream>

using namespace pamc::core;
using namespace pamc::testing;
namespace fs = std::filesystem;

namespace {

// The fake controller's default posture has J5 at 10 degrees, near the wrist singularity, where
// the governor refuses steps that raise the condition number: the takes recorded here start
// from the simulated robot's resting posture instead.
const std::string kAwayFromSingular = "0,-20,100,0,70,0";

std::vector<nlohmann::json> lines(const std::string& out) {
  std::vector<nlohmann::json> parsed;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) parsed.push_back(nlohmann::json::parse(line));
  return parsed;
}

// A fake server started with --port 0: its process and the port it printed.
struct Server {
  std::unique_ptr<CliProcess> process;
  int port = 0;
};

Server startServer(const std::string& args, const fs::path& dir, const std::string& tag) {
  Server s;
  s.process = std::make_unique<CliProcess>(args, dir / (tag + ".out"), dir / (tag + ".err"));
  s.process->waitForOutput(
      [&](const std::string& out) {
        const auto line = out.find('\n');
        if (line == std::string::npos) return false;
        s.port = nlohmann::json::parse(out.substr(0, line)).at("port").get<int>();
        return true;
      },
      10.0);
  return s;
}

std::vector<nlohmann::json> stopRobot(Server& robot, const fs::path& log) {
  robot.process->signal(SIGINT);
  EXPECT_EQ(robot.process->wait(10.0), 0);
  return lines(slurp(log));
}

int count(const std::vector<nlohmann::json>& log, const std::string& command) {
  int n = 0;
  for (const nlohmann::json& c : log) n += c.at("command") == command;
  return n;
}

class TakeCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pamc-take-cli-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // The tracker's simulated studio and the fake controller are separate scenes: the drift
    // watch is off, the calibration only has to be a pose; wide time limits for a loaded machine.
    StudioConfig config;
    config.drift_body.reset();
    config.safety.max_data_age_ms = 400.0;
    config.safety.robot_ack_timeout_ms = 1000.0;
    writeStudioConfig(dir_ / "studio.json", config);
    CalibrationResult r;
    r.method = "manual";
    r.X_WB = makePose(Eigen::Matrix3d::Identity(), {0, 0, 0});
    writeResult(dir_ / "r.json", r);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string config() const { return " --config " + (dir_ / "studio.json").string(); }
  fs::path dir_;
};

}  // namespace

TEST_F(TakeCli, RecordsATakeWithTeleopThenInfoAndPlayItOnTheFakeController) {
  const fs::path take_path = dir_ / "circle.json", events = dir_ / "events.jsonl";
  {
    const fs::path log = dir_ / "record-robot.jsonl";
    Server robot = startServer("fake-robot --port 0 --duration 60 --joints " + kAwayFromSingular + " --log " + log.string(), dir_, "record-robot");
    Server tracker = startServer("fake-tracker --port 0 --source 'sim://?motion=circle&occlusions=0' --duration 60", dir_, "tracker");
    ASSERT_GT(robot.port, 0);
    ASSERT_GT(tracker.port, 0);
    const CliRun run = runCli("teleop --tracker igtl://127.0.0.1:" + std::to_string(tracker.port) +
                              " --robot 'realman://127.0.0.1:" + std::to_string(robot.port) + "?timeout_ms=1000' --calibration " +
                              (dir_ / "r.json").string() + config() + " --duration 3 --record-take " + take_path.string() +
                              " --events " + events.string());
    tracker.process->signal(SIGINT);
    tracker.process->wait(10.0);
    ASSERT_EQ(run.exit_code, 0) << run.err << run.out;
    const std::vector<nlohmann::json> received = stopRobot(robot, log);
    // The take is what the controller received while teleoperated, in order.
    const Take take = readTake(take_path);
    EXPECT_EQ(take.interpolation, TakeInterpolation::Linear);
    EXPECT_EQ(take.name, "circle");
    ASSERT_GT(take.points.size(), 40u);
    EXPECT_GT(count(received, "movej_canfd"), 40);
    std::vector<nlohmann::json> streamed;
    for (const nlohmann::json& c : received)
      if (c.at("command") == "movej_canfd") streamed.push_back(c.at("joints_deg"));
    ASSERT_GE(streamed.size(), take.points.size());
    for (int j = 0; j < 6; ++j)
      EXPECT_NEAR(streamed.back()[j].get<double>(), take.points.back().joints_rad[j] * kDegPerRad, 0.0015) << j;
    // Never overwritten.
    const CliRun again = runCli("teleop --tracker sim:// --robot sim:// --calibration " + (dir_ / "r.json").string() +
                                " --record-take " + take_path.string());
    EXPECT_EQ(again.exit_code, 2);
    EXPECT_NE(again.err.find("never overwritten"), std::string::npos) << again.err;
  }
  bool recorded_event = false;
  for (const nlohmann::json& e : lines(slurp(events)))
    if (e.at("kind") == "take" && e.at("detail").get<std::string>().starts_with("recorded take \"circle\"")) recorded_event = true;
  EXPECT_TRUE(recorded_event) << slurp(events);

  const CliRun info = runCli("take info " + take_path.string() + config());
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const nlohmann::json figures = nlohmann::json::parse(info.out);
  EXPECT_EQ(figures.at("points").get<std::size_t>(), readTake(take_path).points.size());
  EXPECT_GT(figures.at("duration_s").get<double>(), 1.0);
  ASSERT_EQ(figures.at("peak_joint_speeds_deg_s").size(), 6u);
  ASSERT_EQ(figures.at("peak_joint_accelerations_deg_s2").size(), 6u);
  const double fastest = figures.at("fastest_speed_factor").get<double>();
  ASSERT_GT(fastest, 0.0) << info.out;
  // A recorded take plays at the speed it was recorded, unless teleoperation stopped dead in it
  // (a halt, or the run ending while the arm moved): then at the fastest factor that fits.
  char speed_text[32];
  std::snprintf(speed_text, sizeof speed_text, " --speed %.2f", std::min(1.0, fastest));
  const std::string speed = speed_text;

  // Without --yes: exit 2, nothing moves.
  {
    const fs::path log = dir_ / "noyes-robot.jsonl";
    Server robot = startServer("fake-robot --port 0 --duration 60 --joints " + kAwayFromSingular + " --log " + log.string(), dir_, "noyes-robot");
    const CliRun run = runCli("take play --robot 'realman://127.0.0.1:" + std::to_string(robot.port) +
                              "?timeout_ms=1000' --take " + take_path.string() + config() + speed);
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_NE(run.err.find("--yes"), std::string::npos) << run.err;
    if (fastest < 3.9) {
      const CliRun fast = runCli("take play --robot 'realman://127.0.0.1:" + std::to_string(robot.port) +
                                 "?timeout_ms=1000' --take " + take_path.string() + config() + " --yes --speed 4");
      EXPECT_EQ(fast.exit_code, 2) << fast.err;
      EXPECT_NE(fast.err.find("the fastest speed factor that fits is"), std::string::npos) << fast.err;
    }
    const std::vector<nlohmann::json> received = stopRobot(robot, log);
    EXPECT_EQ(count(received, "movej_canfd"), 0);
    EXPECT_EQ(count(received, "movej"), 0);
  }

  // With --yes: to the start, then the take to its end; the last target is the take's last point.
  const fs::path log = dir_ / "play-robot.jsonl", play_events = dir_ / "play-events.jsonl";
  Server robot = startServer("fake-robot --port 0 --duration 60 --joints " + kAwayFromSingular + " --log " + log.string(), dir_, "play-robot");
  const CliRun run = runCli("take play --robot 'realman://127.0.0.1:" + std::to_string(robot.port) +
                            "?timeout_ms=1000' --take " + take_path.string() + config() + speed + " --yes --events " +
                            play_events.string());
  const std::vector<nlohmann::json> received = stopRobot(robot, log);
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out;
  const std::vector<nlohmann::json> out = lines(run.out);
  ASSERT_FALSE(out.empty());
  for (const nlohmann::json& line : out) {
    EXPECT_TRUE(line.contains("t") && line.contains("state") && line.contains("progress")) << line.dump();
    EXPECT_EQ(line.size(), 3u) << line.dump();
  }
  EXPECT_EQ(out.back().at("state"), "done");
  EXPECT_DOUBLE_EQ(out.back().at("progress").get<double>(), 1.0);
  const Take take = readTake(take_path);
  std::vector<nlohmann::json> streamed;
  for (const nlohmann::json& c : received)
    if (c.at("command") == "movej_canfd") streamed.push_back(c.at("joints_deg"));
  EXPECT_GE(streamed.size(), take.points.size());
  ASSERT_FALSE(streamed.empty());
  // At rest at the last point: within the player's 0.001 deg, and the wire's 0.0005.
  for (int j = 0; j < 6; ++j)
    EXPECT_NEAR(streamed.back()[j].get<double>(), take.points.back().joints_rad[j] * kDegPerRad, 0.002) << j;
  bool played = false;
  for (const nlohmann::json& e : lines(slurp(play_events)))
    if (e.at("kind") == "take" && e.at("detail").get<std::string>().find("played to the end") != std::string::npos) played = true;
  EXPECT_TRUE(played) << slurp(play_events);
}

TEST_F(TakeCli, InfoAndPlayRefuseBadInputWithExitTwo) {
  std::ofstream(dir_ / "bad.json") << R"({"format": "pamc-take/1", "robot_model": "rm65b", "points": [{"t": 0, "joints_deg": [0, 0, 0, 0, 0, 0]}, {"t": 0, "joints_deg": [0, 0, 0, 0, 0, 0]}]})";
  const CliRun info = runCli("take info " + (dir_ / "bad.json").string());
  EXPECT_EQ(info.exit_code, 2);
  EXPECT_NE(info.err.find("bad.json: points[1].t"), std::string::npos) << info.err;
  EXPECT_EQ(runCli("take").exit_code, 2);
  EXPECT_EQ(runCli("take wind").exit_code, 2);
  EXPECT_EQ(runCli("take play --robot sim://").exit_code, 2);  // no --take
}

// Ctrl-C during take play: the robot is slow-stopped, no target after the stop, the halt
// "interrupted" is printed, exit 130.
TEST_F(TakeCli, SigintDuringPlaySlowStopsTheRobotAndExits130) {
  Take take;
  take.name = "long";
  take.interpolation = TakeInterpolation::Smooth;
  const auto deg = [](std::initializer_list<double> values) {
    JointVector q(static_cast<Eigen::Index>(values.size()));
    int i = 0;
    for (double v : values) q[i++] = v * kRadPerDeg;
    return q;
  };
  // The fake controller starts at (10, 30, 10, 30, 10, 30) degrees.
  take.points = {{0.0, deg({10, 30, 10, 30, 10, 30})}, {4.0, deg({30, 35, 15, 30, 20, 40})}, {8.0, deg({10, 30, 10, 30, 10, 30})}};
  const fs::path take_path = dir_ / "long.json", log = dir_ / "robot.jsonl";
  writeTake(take_path, take);
  Server robot = startServer("fake-robot --port 0 --duration 60 --log " + log.string(), dir_, "robot");
  ASSERT_GT(robot.port, 0);
  CliProcess play("take play --robot 'realman://127.0.0.1:" + std::to_string(robot.port) + "?timeout_ms=1000' --take " +
                      take_path.string() + config() + " --yes",
                  dir_ / "play.out", dir_ / "play.err");
  ASSERT_TRUE(play.waitForOutput([](const std::string& out) { return out.find("\"playing\"") != std::string::npos; }, 20.0))
      << play.out() << slurp(dir_ / "play.err");
  play.signal(SIGINT);
  EXPECT_EQ(play.wait(10.0), 130) << slurp(dir_ / "play.err");
  const std::vector<nlohmann::json> out = lines(play.out());
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out.back().at("halt"), "interrupted") << play.out();
  const std::vector<nlohmann::json> received = stopRobot(robot, log);
  std::ptrdiff_t last_target = -1, last_slow_stop = -1, i = 0;
  for (const nlohmann::json& c : received) {
    if (c.at("command") == "movej_canfd") last_target = i;
    if (c.at("command") == "set_arm_slow_stop") last_slow_stop = i;
    ++i;
  }
  EXPECT_GE(last_target, 0);
  EXPECT_GT(last_slow_stop, last_target) << "a movej_canfd reached the controller after set_arm_slow_stop";
}

// take make: a keyframed take from KEYS.json in joint or camera space, written atomically and
// never over an existing file; bad keyframes and another arm configuration exit 2 naming them.
TEST_F(TakeCli, MakeWritesAKeyframedTakeInJointOrCameraSpaceAndRefusesBadKeyframes) {
  const fs::path keys = dir_ / "keys.json";
  std::ofstream(keys) << R"({"keyframes": [{"t": 0, "joints_deg": [0, -20, 100, 0, 70, 0]},
                                          {"t": 1.5, "joints_deg": [20, -10, 95, 10, 75, 10]},
                                          {"t": 3, "joints_deg": [30, -25, 105, 0, 65, 20]}]})";
  for (const std::string path : {"joint", "camera"}) {
    const fs::path out = dir_ / (path + ".json");
    const CliRun made = runCli("take make --keyframes " + keys.string() + " --path " + path + config() + " --out " + out.string());
    ASSERT_EQ(made.exit_code, 0) << made.err;
    const nlohmann::json line = nlohmann::json::parse(made.out);
    EXPECT_EQ(line.at("path"), path);
    EXPECT_EQ(line.at("keyframes"), 3);
    const Take take = readTake(out);
    EXPECT_EQ(take.name, path);
    EXPECT_EQ(take.interpolation, TakeInterpolation::Smooth);
    EXPECT_GE(take.duration(), 3.0);
    EXPECT_EQ(take.points.size(), line.at("points").get<std::size_t>());
    EXPECT_EQ(path == "joint", take.points.size() == 3u) << take.points.size();  // the camera path is sampled densely
    // Never overwritten.
    const CliRun again = runCli("take make --keyframes " + keys.string() + " --path " + path + " --out " + out.string());
    EXPECT_EQ(again.exit_code, 2);
    EXPECT_NE(again.err.find("exists"), std::string::npos) << again.err;
    EXPECT_EQ(readTake(out).points.size(), take.points.size());
  }
  // Keyframe 3 in another arm configuration (keyframe 2's pose with the wrist flipped).
  std::ofstream(dir_ / "flipped.json") << R"({"keyframes": [{"t": 0, "joints_deg": [0, -20, 100, -10, 70, 15]},
                                                            {"t": 1, "joints_deg": [10, -15, 95, -5, 75, 20]},
                                                            {"t": 2, "joints_deg": [10, -15, 95, 175, -75, 200]}]})";
  const CliRun flipped = runCli("take make --keyframes " + (dir_ / "flipped.json").string() + " --path camera --out " +
                                (dir_ / "f.json").string());
  EXPECT_EQ(flipped.exit_code, 2);
  EXPECT_NE(flipped.err.find("flipped.json: keyframes: keyframe 3 is in another arm configuration"), std::string::npos) << flipped.err;
  EXPECT_FALSE(fs::exists(dir_ / "f.json"));
  // Bad input names the file, the keyframe and the key.
  std::ofstream(dir_ / "bad.json") << R"({"keyframes": [{"t": 0, "joints_deg": [0, -20, 100, 0, 70, 0]}, {"t": 0, "joints_deg": [0, -20, 100, 0, 70, 0]}]})";
  const CliRun bad = runCli("take make --keyframes " + (dir_ / "bad.json").string() + " --path joint --out " + (dir_ / "b.json").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.json: keyframes[1].t: t must increase strictly"), std::string::npos) << bad.err;
  EXPECT_EQ(runCli("take make --keyframes " + keys.string() + " --path spline --out " + (dir_ / "s.json").string()).exit_code, 2);
}
