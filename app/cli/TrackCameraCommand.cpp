#include "CliArgs.h"
#include "CliNumbers.h"
#include "Commands.h"
#include "StopSignals.h"

#include "pamc/core/Errors.h"
#include "pamc/core/Formats.h"
#include "pamc/core/StudioConfig.h"
#include "pamc/core/Units.h"
#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/devices/DeviceFactory.h"
#include "pamc/devices/net/FreedOutput.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <thread>

namespace pamc::cli {

namespace {

// "HOST:PORT" (the port after the last colon), the port 1..65535.
std::pair<std::string, int> destination(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw UsageError("track-camera: --freed must be HOST:PORT, got \"" + text + "\"");
  const double port = parseNumber(text.substr(colon + 1), "track-camera: --freed port");
  if (port < 1 || port > 65535 || port != std::floor(port))
    throw UsageError("track-camera: --freed port must be a whole number in [1, 65535], got \"" + text.substr(colon + 1) + "\"");
  std::string host = text.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  return {host, static_cast<int>(port)};
}

double inRange(const CliArgs& options, const char* option, double fallback, double min, double max, bool whole) {
  const auto text = options.value(option);
  if (!text) return fallback;
  const double value = parseNumber(*text, std::string("track-camera: ") + option);
  if (value < min || value > max || (whole && value != std::floor(value)))
    throw UsageError(std::string("track-camera: ") + option + " must be " + (whole ? "a whole number" : "a number") +
                     " in [" + nlohmann::json(min).dump() + ", " + nlohmann::json(max).dump() + "], got \"" + *text + "\"");
  return value;
}

nlohmann::json cameraJson(const core::Pose& X_ST) {
  const core::CameraAngles a = core::freedAnglesOf(X_ST.linear());
  const Eigen::Vector3d p = X_ST.translation();
  return {{"pan_deg", a.pan_rad * core::kDegPerRad}, {"tilt_deg", a.tilt_rad * core::kDegPerRad},
          {"roll_deg", a.roll_rad * core::kDegPerRad}, {"x_mm", p.x()}, {"y_mm", p.y()}, {"z_mm", p.z()}};
}

}  // namespace

// Sends the camera pose as FreeD D1 over UDP (frames-and-formats.md, "Camera tracking output"):
// X_ST = X_WS^-1 * X_WB * X_BF * X_FT from the joints the robot reports, at a steady rate. JSON
// lines on stdout: one each second ({"t", "packets", "rate_hz", "sending", "camera" or "idle"}),
// one whenever the reason nothing is sent changes, and a summary at the end. Runs for --duration
// seconds, or until SIGINT/SIGTERM (exit 130). The robot is only read, never commanded.
int runTrackCamera(const std::vector<std::string>& args) {
  const CliArgs options(args, {"--robot", "--calibration", "--config", "--freed", "--camera-id", "--rate", "--duration"});
  if (!options.positional().empty())
    throw UsageError("track-camera: unexpected argument " + options.positional().front());
  const std::string robot_uri = options.required("--robot");
  const core::CalibrationResult calibration = core::readResult(options.required("--calibration"));
  core::StudioConfig config;
  if (const auto path = options.value("--config")) config = core::readStudioConfig(*path);
  devices::FreedOutputOptions output_options;
  output_options.freed = config.freed;
  std::tie(output_options.freed.host, output_options.freed.port) = destination(options.required("--freed"));
  output_options.freed.camera_id =
      static_cast<int>(inRange(options, "--camera-id", config.freed.camera_id, 0, 255, true));
  output_options.freed.rate_hz = inRange(options, "--rate", config.freed.rate_hz, 25, 100, false);
  const double duration_s = inRange(options, "--duration", std::numeric_limits<double>::infinity(), 0.0, 1e7, false);
  const auto chain = core::robotModelByName(config.robot_model);
  if (!chain) throw core::InputError("track-camera: unknown robot model \"" + config.robot_model + "\"");

  const StopSignals signals;
  devices::DeviceContext context;
  const auto robot = devices::openRobot(robot_uri, context);
  devices::FreedOutput output(robot, *chain, config.X_FT, output_options);
  output.setCalibration(calibration.X_WB);
  robot->start([&output](const devices::RobotState& state) { output.addState(state); });
  if (!output.start()) {
    robot->stop();
    throw core::InputError("track-camera: --freed " + options.required("--freed") + ": " + output.status().last_error);
  }

  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const auto print = [](const nlohmann::json& line) { std::cout << line.dump() << std::endl; };
  std::string idle_shown;
  std::string idle_before_stop;  // the final line says why nothing was sent, not "output off"
  double next_report = 1.0;
  const auto report = [&](bool final_line) {
    devices::FreedOutputStatus s = output.status();
    if (final_line) s.idle_reason = idle_before_stop;
    else idle_before_stop = s.sending ? std::string() : s.idle_reason;
    if (!final_line && !s.sending && s.idle_reason != idle_shown && s.idle_reason != "starting") {
      idle_shown = s.idle_reason;
      print({{"t", elapsed()}, {"idle", s.idle_reason}});
    }
    if (!final_line && elapsed() < next_report) return;
    next_report += 1.0;
    nlohmann::json line = {{"t", elapsed()}, {"packets", s.packets_sent}, {"rate_hz", s.measured_rate_hz},
                           {"sending", s.sending}};
    if (s.X_ST) line["camera"] = cameraJson(*s.X_ST);
    if (!s.sending && !s.idle_reason.empty()) line["idle"] = s.idle_reason;
    if (final_line) {
      line["send_failures"] = s.send_failures;
      line["skipped_ticks"] = s.skipped_ticks;
      line["realtime_thread"] = s.realtime_thread;
      line["destination"] = s.destination;
      line["camera_id"] = s.camera_id;
      if (!s.last_error.empty()) line["last_error"] = s.last_error;
    }
    print(line);
  };

  int exit_code = 0;
  while (elapsed() < duration_s) {
    if (signals.raised()) {
      exit_code = 130;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    report(false);
  }
  output.stop();
  robot->stop();
  if (exit_code == 130) print({{"t", elapsed()}, {"stopped", "interrupted"}});
  report(true);
  return exit_code;
}

}  // namespace pamc::cli
