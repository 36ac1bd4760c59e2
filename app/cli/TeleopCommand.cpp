#include "CliArgs.h"
#include "Commands.h"

#include "pamc/core/Formats.h"
#include "pamc/core/StudioConfig.h"
#include "pamc/devices/DeviceFactory.h"
#include "pamc/devices/teleop/TeleopLoop.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <iostream>
#include <thread>

namespace pamc::cli {

// Runs the teleoperation loop headless, engaged from the start: a status line every second and
// a line at every halt, as JSON lines on stdout.
int runTeleop(const std::vector<std::string>& args) {
  const CliArgs options(args, {"--tracker", "--robot", "--calibration", "--config", "--duration", "--mode", "--scale"});
  if (!options.positional().empty()) throw UsageError("teleop: unexpected argument " + options.positional().front());
  const core::CalibrationResult calibration = core::readResult(options.required("--calibration"));
  core::StudioConfig config;
  if (const auto path = options.value("--config")) config = core::readStudioConfig(*path);
  const std::string mode_name = options.value("--mode").value_or("relative");
  if (mode_name != "aligned" && mode_name != "relative")
    throw UsageError("teleop: --mode must be aligned or relative, got \"" + mode_name + "\"");
  const core::TeleopMode mode = mode_name == "aligned" ? core::TeleopMode::Aligned : core::TeleopMode::Relative;
  const auto number = [&](const char* option, double fallback, double min, double max) {
    const auto text = options.value(option);
    if (!text) return fallback;
    char* end = nullptr;
    const double value = std::strtod(text->c_str(), &end);
    if (end == text->c_str() || *end != '\0' || !std::isfinite(value) || value < min || value > max)
      throw UsageError(std::string("teleop: ") + option + " must be a number in [" + std::to_string(min) + ", " +
                       std::to_string(max) + "], got \"" + *text + "\"");
    return value;
  };
  const double duration_s = number("--duration", 10.0, 0.0, 86400.0);
  const double scale = number("--scale", config.translation_scale, 0.01, 10.0);

  devices::DeviceContext context;
  const auto tracker = devices::openTracker(options.required("--tracker"), context);
  const auto robot = devices::openRobot(options.required("--robot"), context);
  devices::TeleopLoop loop(tracker, robot, config, calibration.X_WB);
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  loop.start();
  // Arm once the robot has reported its joints, then hold engage for the whole run.
  while (!robot->latestState() && elapsed() < std::min(duration_s, 5.0))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  loop.arm();
  loop.engage(mode, scale);

  double next_report = 1.0;
  const auto printHalts = [&] {
    for (const devices::HaltEvent& halt : loop.takeHalts())
      std::cout << nlohmann::json{{"t", elapsed()}, {"halt", halt.reason}}.dump() << std::endl;
  };
  while (elapsed() < duration_s) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    printHalts();
    if (elapsed() >= next_report) {
      const devices::TeleopStatus status = loop.status();
      std::cout << nlohmann::json{{"t", elapsed()},
                                  {"state", core::teleopStateName(status.state)},
                                  {"rate_hz", status.cycle_rate_hz},
                                  {"max_joint_speed_deg_s", status.usage.max_joint_speed_deg_s}}
                       .dump()
                << std::endl;
      next_report += 1.0;
    }
  }
  loop.release();
  loop.stop();
  printHalts();
  return 0;
}

}  // namespace pamc::cli
