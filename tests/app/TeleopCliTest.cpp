// pamc-cli teleop end to end: on the simulated studio, and against the simulated OpenIGTLink
// tracker and Realman controller over loopback sockets.
#include "CliRunner.h"

#include "pamc/core/Formats.h"
#include "pamc/core/StudioConfig.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <csignal>
#include <sstream>
#include <thread>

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
