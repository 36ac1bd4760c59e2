// pamc-cli track-camera end to end: against `pamc-cli fake-robot` over TCP, the FreeD D1 packets
// it sends over UDP are read with the decoder written from the published layout and compared with
// the model's camera pose X_ST = X_WS^-1 * X_WB * X_BF(q) * X_FT of the joints the fake holds.
#include "CliRunner.h"
#include "FreedD1Decoder.h"
#include "UdpReceiver.h"

#include "pamc/core/Formats.h"
#include "pamc/core/StudioConfig.h"
#include "pamc/core/Units.h"
#include "pamc/core/kinematics/SerialChain.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <sstream>

using namespace pamc::core;
using namespace pamc::testing;
namespace fs = std::filesystem;

namespace {

class TrackCameraCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pamc-track-camera-cli-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::vector<nlohmann::json> lines(const std::string& out) {
    std::vector<nlohmann::json> parsed;
    std::istringstream in(out);
    for (std::string line; std::getline(in, line);) parsed.push_back(nlohmann::json::parse(line));
    return parsed;
  }
  // A fake controller holding the joints (degrees); its port.
  int startFakeRobot(std::unique_ptr<CliProcess>& robot, const std::string& joints_deg) {
    robot = std::make_unique<CliProcess>("fake-robot --port 0 --duration 60 --joints " + joints_deg, dir_ / "robot.out",
                                         dir_ / "robot.err");
    int port = 0;
    const bool listening = robot->waitForOutput(
        [&](const std::string& out) {
          const auto line = out.find('\n');
          if (line == std::string::npos) return false;
          port = nlohmann::json::parse(out.substr(0, line)).at("port").get<int>();
          return true;
        },
        10.0);
    return listening ? port : 0;
  }
  fs::path dir_;
};

}  // namespace

TEST_F(TrackCameraCli, SendsTheModelsCameraPoseAsFreedD1FromTheFakeController) {
  const std::vector<double> joints_deg{10.0, -30.0, 95.0, 15.0, 60.0, -20.0};
  std::unique_ptr<CliProcess> robot;
  const int robot_port = startFakeRobot(robot, "10,-30,95,15,60,-20");
  ASSERT_GT(robot_port, 0) << slurp(dir_ / "robot.err");

  StudioConfig config;
  config.freed.camera_id = 4;
  config.freed.X_WS = makePose(expSO3({0.0, 0.0, 0.8}), {-1500.0, 700.0, -1100.0});
  writeStudioConfig(dir_ / "studio.json", config);
  CalibrationResult calibration;
  calibration.method = "pamc";
  calibration.X_WB = makePose(expSO3({0.01, -0.02, 0.6}), {650.0, 420.0, -300.0});
  writeResult(dir_ / "result.json", calibration);

  UdpReceiver receiver(0, 0.1);
  CliProcess track("track-camera --robot realman://127.0.0.1:" + std::to_string(robot_port) + " --calibration " +
                       (dir_ / "result.json").string() + " --config " + (dir_ / "studio.json").string() +
                       " --freed 127.0.0.1:" + std::to_string(receiver.port()) + " --duration 2.5",
                   dir_ / "track.out", dir_ / "track.err");
  std::vector<Datagram> packets;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(8);
  int exit_code = -1;
  while (std::chrono::steady_clock::now() < deadline) {
    if (auto d = receiver.receive()) {
      packets.push_back(*d);
      continue;
    }
    exit_code = track.wait(0.02);
    if (exit_code != -1) break;
  }
  while (auto d = receiver.receive()) packets.push_back(*d);
  ASSERT_EQ(exit_code, 0) << slurp(dir_ / "track.err");
  robot->signal(SIGINT);
  robot->wait(10.0);

  // The model's camera where the fake controller holds the arm.
  const SerialChain chain = *robotModelByName("rm65b");
  JointVector q(6);
  for (int i = 0; i < 6; ++i) q[i] = joints_deg[static_cast<std::size_t>(i)] * kRadPerDeg;
  const Pose X_WS = studioConfigFromJson(studioConfigToJson(config), "x").freed.X_WS;  // as written
  const Pose X_ST = X_WS.inverse() * calibration.X_WB * chain.forward(q) * config.X_FT;
  const CameraAngles expected = freedAnglesOf(X_ST.linear());

  // About 50 a second once the controller answered (it connects within a few hundred ms).
  EXPECT_GE(packets.size(), 80u);
  EXPECT_LE(packets.size(), 130u);
  for (const Datagram& p : packets) {
    std::string why;
    const auto d = decodeD1(p.bytes, &why);
    ASSERT_TRUE(d) << why;
    EXPECT_EQ(d->camera_id, 4);
    // The controller reports joints in 0.001 deg: about 0.02 mm and 3e-5 rad at this reach.
    EXPECT_LT((d->position_mm - X_ST.translation()).norm(), 0.1);
    EXPECT_LT(attitudeError(attitudeFromAngles(d->pan_deg, d->tilt_deg, d->roll_deg), X_ST.linear()), 1e-4);
    EXPECT_NEAR(d->pan_deg, expected.pan_rad * kDegPerRad, 0.01);
    EXPECT_NEAR(d->tilt_deg, expected.tilt_rad * kDegPerRad, 0.01);
    EXPECT_NEAR(d->roll_deg, expected.roll_rad * kDegPerRad, 0.01);
  }

  // For the record (the test log): the first and last packets next to the model's pose.
  const auto print = [&](const char* what, const Datagram& p) {
    const auto d = decodeD1(p.bytes);
    if (!d) return;
    std::printf("%s packet: pan %.5f tilt %.5f roll %.5f deg, X %.3f Y %.3f Z %.3f mm\n", what, d->pan_deg, d->tilt_deg,
                d->roll_deg, d->position_mm.x(), d->position_mm.y(), d->position_mm.z());
  };
  if (!packets.empty()) {
    print("first", packets.front());
    print("last ", packets.back());
  }
  std::printf("model       : pan %.5f tilt %.5f roll %.5f deg, X %.3f Y %.3f Z %.3f mm (%zu packets)\n",
              expected.pan_rad * kDegPerRad, expected.tilt_rad * kDegPerRad, expected.roll_rad * kDegPerRad,
              X_ST.translation().x(), X_ST.translation().y(), X_ST.translation().z(), packets.size());

  const std::vector<nlohmann::json> out = lines(track.out());
  ASSERT_FALSE(out.empty());
  const nlohmann::json& summary = out.back();
  EXPECT_EQ(summary.at("packets").get<std::size_t>(), packets.size()) << summary.dump();
  EXPECT_EQ(summary.at("send_failures").get<int>(), 0);
  EXPECT_EQ(summary.at("camera_id").get<int>(), 4);
  ASSERT_TRUE(summary.contains("camera")) << summary.dump();
  EXPECT_NEAR(summary["camera"]["x_mm"].get<double>(), X_ST.translation().x(), 0.1);
  EXPECT_NEAR(summary["camera"]["pan_deg"].get<double>(), expected.pan_rad * kDegPerRad, 0.01);
  int reports = 0;
  for (const nlohmann::json& line : out) reports += line.contains("packets") ? 1 : 0;
  EXPECT_GE(reports, 3) << track.out();  // each second, and the summary
}

TEST_F(TrackCameraCli, SendsNothingAndSaysWhyWithoutARobot) {
  CalibrationResult calibration;
  calibration.method = "pamc";
  writeResult(dir_ / "result.json", calibration);
  UdpReceiver receiver(0, 0.1);
  // Port 1 on loopback: nothing listens, the driver keeps trying.
  const CliRun run = runCli("track-camera --robot 'realman://127.0.0.1:1?timeout_ms=100' --calibration " +
                            (dir_ / "result.json").string() + " --freed 127.0.0.1:" + std::to_string(receiver.port()) +
                            " --duration 1.2");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_FALSE(receiver.receive());
  const std::vector<nlohmann::json> out = lines(run.out);
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out.back().at("packets").get<int>(), 0);
  EXPECT_NE(out.back().at("idle").get<std::string>().find("robot not connected"), std::string::npos) << run.out;
}

TEST_F(TrackCameraCli, BadArgumentsAreRefusedWithExitTwoNamingThem) {
  CalibrationResult calibration;
  calibration.method = "pamc";
  writeResult(dir_ / "result.json", calibration);
  const std::string base = "track-camera --robot sim:// --calibration " + (dir_ / "result.json").string();
  const CliRun no_freed = runCli(base);
  EXPECT_EQ(no_freed.exit_code, 2);
  EXPECT_NE(no_freed.err.find("--freed"), std::string::npos) << no_freed.err;
  const CliRun bad_port = runCli(base + " --freed 127.0.0.1:99999");
  EXPECT_EQ(bad_port.exit_code, 2);
  EXPECT_NE(bad_port.err.find("99999"), std::string::npos) << bad_port.err;
  const CliRun no_port = runCli(base + " --freed render-host");
  EXPECT_EQ(no_port.exit_code, 2);
  const CliRun rate = runCli(base + " --freed 127.0.0.1:40000 --rate 200");
  EXPECT_EQ(rate.exit_code, 2);
  EXPECT_NE(rate.err.find("--rate"), std::string::npos) << rate.err;
  const CliRun id = runCli(base + " --freed 127.0.0.1:40000 --camera-id 300");
  EXPECT_EQ(id.exit_code, 2);
  writeFileAtomically(dir_ / "studio.json", R"({"format": "pamc-studio/1", "outputs": {"freed": {"rate_hz": 10}}})");
  const CliRun config = runCli(base + " --freed 127.0.0.1:40000 --config " + (dir_ / "studio.json").string());
  EXPECT_EQ(config.exit_code, 2);
  EXPECT_NE(config.err.find("outputs.freed.rate_hz: 10 is out of range"), std::string::npos) << config.err;
}
