// pamc-cli capture against the fake servers over loopback sockets: a fake Realman controller and
// a fake OpenIGTLink tracker whose simulated arm follows that controller (so the tracker sees the
// CRBM on the arm being driven) and which sends every body in its own message with its own
// timestamp. Capture in place and through planned postures (--poses N --yes), then calibrate the
// files and compare the base with the simulated truth; --poses without --yes moves nothing; a
// controller reporting a tool frame the configuration does not know is refused naming both poses;
// SIGINT mid-drive stops the robot and exits 130.
#include "CliRunner.h"

#include "pamc/core/Deviation.h"
#include "pamc/core/Formats.h"
#include "pamc/core/StudioConfig.h"
#include "pamc/core/Units.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sstream>

using namespace pamc::core;
using namespace pamc::testing;
namespace fs = std::filesystem;

namespace {

std::vector<nlohmann::json> jsonLines(const std::string& text) {
  std::vector<nlohmann::json> parsed;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) parsed.push_back(nlohmann::json::parse(line));
  return parsed;
}

// The port a fake server prints as its first line, 0 when it does not within the timeout.
int portOf(CliProcess& server) {
  int port = 0;
  server.waitForOutput(
      [&](const std::string& out) {
        const auto line = out.find('\n');
        if (line == std::string::npos) return false;
        port = nlohmann::json::parse(out.substr(0, line)).at("port").get<int>();
        return true;
      },
      10.0);
  return port;
}

class CaptureCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pamc-capture-cli-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    writeStudioConfig(config(), StudioConfig{});
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A fake controller (with fake-robot options) and a fake tracker following it.
  void startServers(const std::string& robot_options = "") {
    robot_ = std::make_unique<CliProcess>("fake-robot --port 0 --duration 120 --log " + (dir_ / "robot.jsonl").string() +
                                              " " + robot_options,
                                          dir_ / "robot.out", dir_ / "robot.err");
    robot_port_ = portOf(*robot_);
    ASSERT_GT(robot_port_, 0) << slurp(dir_ / "robot.err");
    tracker_ = std::make_unique<CliProcess>(
        "fake-tracker --port 0 --duration 120 --source 'sim://?seed=7&occlusions=0&glitches=0' --separate-bodies "
        "--follow-robot realman://127.0.0.1:" + std::to_string(robot_port_) + " --truth " + truth().string(),
        dir_ / "tracker.out", dir_ / "tracker.err");
    tracker_port_ = portOf(*tracker_);
    ASSERT_GT(tracker_port_, 0) << slurp(dir_ / "tracker.err");
  }
  // The commands the fake controller received, once it has ended.
  std::vector<nlohmann::json> stopRobot() {
    robot_->signal(SIGINT);
    EXPECT_EQ(robot_->wait(10.0), 0) << slurp(dir_ / "robot.err");
    return jsonLines(slurp(dir_ / "robot.jsonl"));
  }
  std::string devices() const {
    return "--tracker igtl://127.0.0.1:" + std::to_string(tracker_port_) + " --robot 'realman://127.0.0.1:" +
           std::to_string(robot_port_) + "?timeout_ms=1000' --config " + config().string();
  }
  fs::path config() const { return dir_ / "studio.json"; }
  fs::path truth() const { return dir_ / "truth.json"; }
  Pose trueX_WB() const { return poseFromJson(nlohmann::json::parse(slurp(truth())).at("base_in_world"), "truth"); }

  // calibrate on the file; the base's deviation from the truth.
  Deviation calibrateAgainstTruth(const fs::path& samples, const std::string& method, int* used = nullptr) {
    const CliRun run = runCli("calibrate --method " + method + " --input " + samples.string());
    EXPECT_EQ(run.exit_code, 0) << run.err;
    if (run.exit_code != 0) return {1e9, 1e9};
    const nlohmann::json result = nlohmann::json::parse(run.out);
    if (used) *used = result.at("samples_used").get<int>();
    return deviationBetween(poseFromJson(result.at("base_in_world"), "result"), trueX_WB());
  }

  fs::path dir_;
  std::unique_ptr<CliProcess> robot_, tracker_;
  int robot_port_ = 0, tracker_port_ = 0;
};

TEST_F(CaptureCli, CapturesInPlaceAndThroughPlannedPosesThenCalibratesToTheTruth) {
  startServers();
  // In place: 30 frames, the robot never commanded.
  const fs::path here = dir_ / "here.json";
  const CliRun in_place = runCli("capture " + devices() + " --out " + here.string());
  ASSERT_EQ(in_place.exit_code, 0) << in_place.err;
  const nlohmann::json samples = nlohmann::json::parse(slurp(here));
  EXPECT_EQ(samples.at("format"), "pamc-samples/1");
  EXPECT_EQ(samples.at("samples").size(), 30u);
  ASSERT_TRUE(samples.contains("body_in_flange"));
  EXPECT_TRUE(poseFromJson(samples.at("body_in_flange"), "b").isApprox(StudioConfig{}.X_FTc, 1e-9));
  int used = 0;
  const Deviation pamc = calibrateAgainstTruth(here, "pamc", &used);
  std::printf("capture in place (30 frames) -> calibrate pamc: base vs truth dp %.3f mm, dtheta %.4f deg, %d samples used\n",
              pamc.position_mm, pamc.rotation_rad * kDegPerRad, used);
  EXPECT_LT(pamc.position_mm, 1.0);
  EXPECT_LT(pamc.rotation_rad * kDegPerRad, 0.1);

  // Planned postures, confirmed: driven, settled, captured.
  const fs::path posed = dir_ / "poses.json";
  const CliRun drive = runCli("capture " + devices() + " --poses 6 --yes --frames 10 --timeout 10 --out " + posed.string());
  ASSERT_EQ(drive.exit_code, 0) << drive.err << drive.out;
  const std::vector<nlohmann::json> lines = jsonLines(drive.out);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.front().at("planned"), 6);
  EXPECT_EQ(nlohmann::json::parse(slurp(posed)).at("samples").size(), 6u);
  const Deviation ml = calibrateAgainstTruth(posed, "ml", &used);
  std::printf("capture --poses 6 --yes --frames 10 -> calibrate ml: base vs truth dp %.3f mm, dtheta %.4f deg, %d samples used\n",
              ml.position_mm, ml.rotation_rad * kDegPerRad, used);
  EXPECT_LT(ml.position_mm, 3.0);
  EXPECT_LT(ml.rotation_rad * kDegPerRad, 0.2);
  const Deviation posed_pamc = calibrateAgainstTruth(posed, "pamc", &used);
  std::printf("same 6 postures -> calibrate pamc: base vs truth dp %.3f mm, dtheta %.4f deg\n", posed_pamc.position_mm,
              posed_pamc.rotation_rad * kDegPerRad);
  EXPECT_LT(posed_pamc.position_mm, 1.0);

  int movej = 0;
  for (const nlohmann::json& c : stopRobot())
    if (c.at("command") == "movej") ++movej;
  EXPECT_EQ(movej, 6);
}

TEST_F(CaptureCli, PosesWithoutYesMoveNothingAndExitTwo) {
  startServers();
  const CliRun run = runCli("capture " + devices() + " --poses 4 --out " + (dir_ / "s.json").string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--yes"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir_ / "s.json"));
  for (const nlohmann::json& c : stopRobot()) {
    EXPECT_NE(c.at("command"), "movej") << c.dump();
    EXPECT_NE(c.at("command"), "movej_canfd") << c.dump();
  }
}

TEST_F(CaptureCli, AToolFrameTheConfigurationDoesNotKnowIsRefusedNamingBothPoses) {
  startServers("--tool 0,0,30");
  const CliRun run = runCli("capture " + devices() + " --out " + (dir_ / "s.json").string());
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("controller's flange pose ("), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("the model's ("), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir_ / "s.json"));
  // Configured as robot_tool_in_flange: accepted, and the samples carry the flange.
  StudioConfig config;
  config.X_F_tool = makePose(Eigen::Matrix3d::Identity(), {0.0, 0.0, 30.0});
  writeStudioConfig(this->config(), config);
  const CliRun ok = runCli("capture " + devices() + " --frames 10 --out " + (dir_ / "s.json").string());
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_LT(calibrateAgainstTruth(dir_ / "s.json", "pamc").position_mm, 1.0);
}

TEST_F(CaptureCli, SigintMidDriveStopsTheRobotAndExits130) {
  startServers();
  CliProcess capture("capture " + devices() + " --poses 5 --yes --frames 10 --out " + (dir_ / "s.json").string(),
                     dir_ / "capture.out", dir_ / "capture.err");
  // The plan is printed just before the first move.
  ASSERT_TRUE(capture.waitForOutput([](const std::string& out) { return out.find("\"planned\"") != std::string::npos; }, 60.0))
      << slurp(dir_ / "capture.err");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  capture.signal(SIGINT);
  EXPECT_EQ(capture.wait(10.0), 130) << slurp(dir_ / "capture.err");
  EXPECT_FALSE(fs::exists(dir_ / "s.json"));
  std::ptrdiff_t last_move = -1, last_stop = -1, i = 0;
  for (const nlohmann::json& c : stopRobot()) {
    if (c.at("command") == "movej") last_move = i;
    if (c.at("command") == "set_arm_slow_stop" || c.at("command") == "set_arm_stop") last_stop = i;
    ++i;
  }
  EXPECT_GE(last_move, 0);
  EXPECT_GT(last_stop, last_move) << "no stop after the last move";
}

}  // namespace
