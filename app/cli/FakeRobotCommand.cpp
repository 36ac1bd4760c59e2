#include "CliArgs.h"
#include "CliNumbers.h"
#include "Commands.h"

#include "pamc/devices/net/FakeRealmanController.h"

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>
#include <thread>
#include "pamc/core/Units.h"

using pamc::core::kRadPerDeg;

namespace pamc::cli {

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void onRobotSignal(int) { g_interrupted = true; }

}  // namespace

// A simulated Realman controller on a TCP port (FakeRealmanController). Runs until SIGINT/SIGTERM
// or --duration; prints {"port": P} on stdout once it listens (useful with --port 0). With
// --log FILE it writes, when it ends, every command it received as JSON lines in order:
// {"t": s since it started, "command": name} (and "joints_deg" for movej and movej_canfd). With
// --tool X,Y,Z[,RX,RY,RZ] it reports the pose of that tool frame (mm, rotation vector in degrees)
// instead of the flange's, as a controller with a tool frame set does.
int runFakeRobot(const std::vector<std::string>& args) {
  const CliArgs options(args, {"--port", "--host", "--model", "--joints", "--duration", "--log", "--tool"}, {"--pretty"});
  if (!options.positional().empty()) throw UsageError("fake-robot: unexpected argument " + options.positional().front());
  const double port = parseNumber(options.value("--port").value_or("8080"), "fake-robot --port");
  if (port < 0 || port > 65535 || port != static_cast<int>(port))
    throw UsageError("fake-robot --port: expected 0 to 65535, got \"" + *options.value("--port") + "\"");
  const double duration = parseNumber(options.value("--duration").value_or("0"), "fake-robot --duration");

  devices::FakeRealmanOptions controller_options;
  controller_options.host = options.value("--host").value_or("127.0.0.1");
  controller_options.port = static_cast<std::uint16_t>(port);
  controller_options.model = options.value("--model").value_or("rm65b");
  if (const auto joints = options.value("--joints")) {  // comma-separated degrees
    std::stringstream in(*joints);
    for (std::string word; std::getline(in, word, ',');)
      controller_options.initial_joints_rad.push_back(parseNumber(word, "fake-robot --joints") * kRadPerDeg);
  }
  if (const auto tool = options.value("--tool")) {  // x,y,z mm and a rotation vector rx,ry,rz in degrees
    std::vector<double> v;
    std::stringstream in(*tool);
    for (std::string word; std::getline(in, word, ',');) v.push_back(parseNumber(word, "fake-robot --tool"));
    if (v.size() != 3 && v.size() != 6)
      throw UsageError("fake-robot --tool: expected X,Y,Z[,RX,RY,RZ] (mm, rotation vector in degrees), got \"" + *tool + "\"");
    v.resize(6, 0.0);
    controller_options.reported_tool =
        core::makePose(core::expSO3(Eigen::Vector3d(v[3], v[4], v[5]) * kRadPerDeg), Eigen::Vector3d(v[0], v[1], v[2]));
  }
  std::unique_ptr<devices::FakeRealmanController> controller;
  try {
    controller = std::make_unique<devices::FakeRealmanController>(controller_options);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  controller->setPretty(options.has("--pretty"));
  controller->start();
  std::cout << nlohmann::json{{"port", controller->port()}}.dump() << '\n' << std::flush;
  std::cerr << "pamc-cli: fake-robot: simulated " << controller_options.model << " controller on "
            << controller_options.host << ':' << controller->port() << '\n';

  std::signal(SIGINT, onRobotSignal);
  std::signal(SIGTERM, onRobotSignal);
  const auto t0 = std::chrono::steady_clock::now();
  while (!g_interrupted &&
         (duration <= 0 || std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < duration))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  controller->stop();
  if (const auto log = options.value("--log")) {
    std::ofstream out(*log, std::ios::binary | std::ios::trunc);
    const double started = std::chrono::duration<double>(t0.time_since_epoch()).count();
    for (const devices::ReceivedCommand& c : controller->commandLog()) {
      nlohmann::json line = {{"t", c.t_s - started}, {"command", c.name}};
      if (!c.joints_rad.empty()) {
        std::vector<double> degrees;
        // As on the wire: 0.001 degree.
        for (const double q : c.joints_rad) degrees.push_back(std::round(q / kRadPerDeg * 1000.0) / 1000.0);
        line["joints_deg"] = degrees;
      }
      out << line.dump() << '\n';
    }
    if (!out.flush()) {
      std::cerr << "pamc-cli: fake-robot --log: cannot write " << *log << '\n';
      return 1;
    }
  }
  return 0;
}

}  // namespace pamc::cli
