// pamc-cli teleop end to end: on the simulated studio, and against the simulated OpenIGTLink
// tracker and Realman controller over loopback sockets.
#include "CliRunner.h"

#include "pamc/core/Formats.h"
#include "pamc/core/StudioConfig.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <csignal>
#include <functional>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace pamc::core;
using namespace pamc::testing;
namespace fs = std::filesystem;

namespace {

class TeleopCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pamc-teleop-cli-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<nlohmann::json> lines(const std::string& out) {
    std::vector<nlohmann::json> parsed;
    std::istringstream in(out);
    for (std::string line; std::getline(in, line);) parsed.push_back(nlohmann::json::parse(line));
    return parsed;
  }
  fs::path dir_;
};

}  // namespace

TEST_F(TeleopCli, RunsEngagedOnTheSimulatedStudioAndReportsEverySecond) {
  const fs::path samples = dir_ / "samples.json", result = dir_ / "result.json";
  ASSERT_EQ(runCli("simulate --scenario pamc --out " + samples.string()).exit_code, 0);
  ASSERT_EQ(runCli("calibrate --method pamc --input " + samples.string() + " --output " + result.string()).exit_code, 0);
  // No occlusions: a hidden gripper rightly halts teleoperation, which is tested elsewhere.
  const CliRun run = runCli("teleop --tracker 'sim://?motion=circle&occlusions=0' --robot sim:// --calibration " + result.string() +
                            " --duration 3.2");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<nlohmann::json> out = lines(run.out);
  int reports = 0;
  for (const nlohmann::json& line : out) {
    if (!line.contains("state")) continue;
    ++reports;
    EXPECT_EQ(line["state"], "engaged") << run.out;
    EXPECT_GT(line["rate_hz"].get<double>(), 150.0) << line.dump();
    EXPECT_GE(line["max_joint_speed_deg_s"].get<double>(), 0.0);
  }
  EXPECT_EQ(reports, 3) << run.out;
}

TEST_F(TeleopCli, BadArgumentsAreRefusedWithExitTwo) {
  EXPECT_EQ(runCli("teleop --tracker sim:// --robot sim://").exit_code, 2);  // no calibration
  const CliRun mode = runCli("teleop --tracker sim:// --robot sim:// --calibration x.json --mode wild");
  EXPECT_EQ(mode.exit_code, 2);
  writeFileAtomically(dir_ / "studio.json", R"({"format": "pamc-studio/1", "safety": {"max_linear_speed_mm_s": -1}})");
  CalibrationResult r;
  r.method = "pamc";
  writeResult(dir_ / "r.json", r);
  const CliRun config = runCli("teleop --tracker sim:// --robot sim:// --calibration " + (dir_ / "r.json").string() +
                               " --config " + (dir_ / "studio.json").string());
  EXPECT_EQ(config.exit_code, 2);
  EXPECT_NE(config.err.find("safety.max_linear_speed_mm_s"), std::string::npos) << config.err;
}

TEST_F(TeleopCli, DrivesTheFakeControllerFromTheFakeTrackerOverSockets) {
  // The two fake servers simulate separate scenes, so the drift watch (which needs the CRBM on
  // this very robot) is off; the calibration only has to be a valid pose.
  const int base_port = 20000 + ::getpid() % 20000;
  const std::string tracker_port = std::to_string(base_port), robot_port = std::to_string(base_port + 1);
  const std::string cli = std::string(PAMC_BINARY_DIR) + "/bin/pamc-cli";
  std::thread tracker([&] { std::system((cli + " fake-tracker --source 'sim://?occlusions=0' --port " + tracker_port + " --duration 6 >/dev/null 2>&1").c_str()); });
  std::thread robot([&] { std::system((cli + " fake-robot --port " + robot_port + " --duration 6 >/dev/null 2>&1").c_str()); });
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  StudioConfig config;
  config.drift_body.reset();
  // Three processes share the machine with the rest of the suite: wide time limits keep a
  // scheduling hiccup from halting (the limits are tested in simulated time elsewhere).
  config.safety.max_data_age_ms = 400.0;
  config.safety.robot_ack_timeout_ms = 1000.0;
  writeStudioConfig(dir_ / "studio.json", config);
  CalibrationResult r;
  r.method = "manual";
  r.X_WB = makePose(Eigen::Matrix3d::Identity(), {0, 0, 0});
  writeResult(dir_ / "r.json", r);
  const CliRun run = runCli("teleop --tracker igtl://127.0.0.1:" + tracker_port + " --robot realman://127.0.0.1:" +
                            robot_port + " --calibration " + (dir_ / "r.json").string() + " --config " +
                            (dir_ / "studio.json").string() + " --duration 2.5");
  tracker.join();
  robot.join();
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<nlohmann::json> out = lines(run.out);
  ASSERT_FALSE(out.empty());
  bool engaged = false;
  for (const nlohmann::json& line : out)
    if (line.contains("state") && line["state"] == "engaged") engaged = true;
  EXPECT_TRUE(engaged) << run.out;
}

// Ctrl-C during teleoperation (issue 12: the CLI used to die on the signal with the arm still
// streaming): teleop against the simulated tracker drives the fake controller over a socket;
// SIGINT after the first status report must release, slow-stop the robot, print the halt
// "interrupted" and exit 130; the controller received set_arm_slow_stop and no joint target
// after it; and --events wrote contract lines for what happened.
TEST_F(TeleopCli, SigintSlowStopsTheRobotPrintsTheHaltAndExits130) {
  const fs::path robot_log = dir_ / "robot-commands.jsonl", events = dir_ / "events.jsonl";
  CliProcess robot("fake-robot --port 0 --duration 60 --log " + robot_log.string(), dir_ / "robot.out", dir_ / "robot.err");
  ASSERT_TRUE(robot.started());
  int port = 0;
  ASSERT_TRUE(robot.waitForOutput(
      [&](const std::string& out) {
        const auto line = out.find('\n');
        if (line == std::string::npos) return false;
        port = nlohmann::json::parse(out.substr(0, line)).at("port").get<int>();
        return true;
      },
      10.0))
      << slurp(dir_ / "robot.err");
  // The tracker's simulated studio and the fake controller are separate scenes: the drift watch
  // (which needs the CRBM on this very robot) is off, the calibration only has to be a pose.
  StudioConfig config;
  config.drift_body.reset();
  config.safety.max_data_age_ms = 400.0;  // a loaded machine must not halt this test early
  config.safety.robot_ack_timeout_ms = 1000.0;
  writeStudioConfig(dir_ / "studio.json", config);
  CalibrationResult r;
  r.method = "manual";
  r.X_WB = makePose(Eigen::Matrix3d::Identity(), {0, 0, 0});
  writeResult(dir_ / "r.json", r);

  // timeout_ms: a loaded machine must not drop the link to the controller either.
  CliProcess teleop("teleop --tracker 'sim://?motion=circle&occlusions=0' --robot 'realman://127.0.0.1:" +
                        std::to_string(port) + "?timeout_ms=1000' --calibration " + (dir_ / "r.json").string() + " --config " +
                        (dir_ / "studio.json").string() + " --duration 60 --events " + events.string(),
                    dir_ / "teleop.out", dir_ / "teleop.err");
  ASSERT_TRUE(teleop.started());
  // The first status line comes after a second engaged; then the operator presses Ctrl-C.
  ASSERT_TRUE(teleop.waitForOutput([](const std::string& out) { return out.find("\"state\"") != std::string::npos; }, 20.0))
      << teleop.out() << slurp(dir_ / "teleop.err");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  teleop.signal(SIGINT);
  const int exit_code = teleop.wait(10.0);
  const std::string err = slurp(dir_ / "teleop.err");
  EXPECT_EQ(exit_code, 130) << err;
  robot.signal(SIGINT);
  ASSERT_EQ(robot.wait(10.0), 0) << slurp(dir_ / "robot.err");

  const std::vector<nlohmann::json> out = lines(teleop.out());
  ASSERT_FALSE(out.empty()) << err;
  SCOPED_TRACE("teleop stdout:\n" + teleop.out() + "stderr:\n" + err);
  bool engaged = false;
  for (const nlohmann::json& line : out)
    if (line.contains("state") && line["state"] == "engaged") engaged = true;
  EXPECT_TRUE(engaged) << teleop.out();
  const auto halt = std::find_if(out.begin(), out.end(), [](const nlohmann::json& line) {
    return line.contains("halt") && line["halt"] == "interrupted";
  });
  ASSERT_NE(halt, out.end()) << "no {\"t\": s, \"halt\": \"interrupted\"} line";
  EXPECT_EQ(halt->size(), 2u);
  EXPECT_TRUE(halt->at("t").is_number());

  // What the controller received, in order.
  std::ptrdiff_t last_target = -1, last_slow_stop = -1, i = 0;
  for (const nlohmann::json& c : lines(slurp(robot_log))) {
    if (c.at("command") == "movej_canfd") last_target = i;
    if (c.at("command") == "set_arm_slow_stop") last_slow_stop = i;
    ++i;
  }
  EXPECT_GE(last_target, 0) << "teleoperation streamed joint targets to the controller";
  EXPECT_GE(last_slow_stop, 0) << "the controller never received set_arm_slow_stop";
  EXPECT_GT(last_slow_stop, last_target) << "a movej_canfd reached the controller after set_arm_slow_stop";

  // The event log: whole contract lines; the halt is there, and the devices coming and going.
  const std::set<std::string> kinds = {"arm", "disarm", "engage", "release", "halt", "estop", "mode", "calibration", "device", "take"};
  const std::regex iso(R"(\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}\.\d{3}Z)");
  std::set<std::string> seen;
  bool interrupted = false;
  double last_t = 0.0;
  const std::vector<nlohmann::json> logged = lines(slurp(events));
  for (const nlohmann::json& e : logged) {
    ASSERT_TRUE(e.is_object()) << e.dump();
    EXPECT_EQ(e.size(), 4u) << e.dump();
    ASSERT_TRUE(e.contains("time") && e["time"].is_string() && e.contains("t") && e["t"].is_number() &&
                e.contains("kind") && e["kind"].is_string() && e.contains("detail") && e["detail"].is_string())
        << e.dump();
    EXPECT_TRUE(std::regex_match(e["time"].get<std::string>(), iso)) << e.dump();
    EXPECT_GE(e["t"].get<double>(), last_t) << e.dump();
    last_t = e["t"].get<double>();
    const std::string kind = e["kind"];
    EXPECT_TRUE(kinds.contains(kind)) << e.dump();
    seen.insert(kind);
    if (kind == "halt" && e["detail"].get<std::string>().find("interrupted") != std::string::npos) interrupted = true;
  }
  EXPECT_TRUE(interrupted) << slurp(events);
  for (const char* kind : {"device", "arm", "engage"}) EXPECT_TRUE(seen.contains(kind)) << kind << "\n" << slurp(events);
}
