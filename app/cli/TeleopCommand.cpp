#include "CliArgs.h"
#include "Commands.h"
#include "StopSignals.h"

#include "pamc/core/Errors.h"
#include "pamc/core/Formats.h"
#include "pamc/core/StudioConfig.h"
#include "pamc/devices/DeviceFactory.h"
#include "pamc/devices/EventLog.h"
#include "pamc/devices/takes/TakeRecorder.h"
#include "pamc/devices/teleop/TeleopLoop.h"

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

namespace pamc::cli {

namespace {

// Records a device's link as it comes and goes: "robot realman://...: connected", "...: link
// lost: why", "...: cannot connect: why" (once until it connects).
class LinkWatch {
 public:
  LinkWatch(std::string what, std::shared_ptr<devices::EventLog> log) : what_(std::move(what)), log_(std::move(log)) {}
  void see(const devices::DeviceStatus& status) {
    if (!log_ || status.link == last_) return;
    const devices::Link before = last_;
    last_ = status.link;
    const std::string why = status.last_error.empty() ? std::string() : ": " + status.last_error;
    if (status.link == devices::Link::Connected) {
      failure_reported_ = false;
      log_->record(devices::EventKind::Device, what_ + ": connected");
    } else if (before == devices::Link::Connected) {
      log_->record(devices::EventKind::Device, what_ + ": link lost" + why);
    } else if (status.link == devices::Link::Failed && !failure_reported_) {
      failure_reported_ = true;
      log_->record(devices::EventKind::Device, what_ + ": cannot connect" + why);
    }
  }

 private:
  std::string what_;
  std::shared_ptr<devices::EventLog> log_;
  devices::Link last_ = devices::Link::Disconnected;
  bool failure_reported_ = false;
};

}  // namespace

// Runs the teleoperation loop headless, engaged from the start: a status line every second, a
// line at every halt and whenever the reason engagement is blocked changes, as JSON lines on
// stdout. The CLI is the operator holding the dead-man for the whole run, so it sends the
// heartbeat every 10 ms. SIGINT or SIGTERM releases, slow-stops the robot, prints the halt
// "interrupted" and exits 130 (frames-and-formats.md). --record-take keeps every joint target the
// robot accepted as a pamc-take/1 file (linear), written when the run ends, however it ends; an
// existing file is never overwritten.
int runTeleop(const std::vector<std::string>& args) {
  const CliArgs options(args, {"--tracker", "--robot", "--calibration", "--config", "--duration", "--mode", "--scale",
                               "--events", "--record-take"});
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
  std::shared_ptr<devices::EventLog> events;
  if (const auto path = options.value("--events")) {
    try {
      events = std::make_shared<devices::EventLog>(*path);
    } catch (const std::runtime_error& e) {
      throw core::InputError(std::string("teleop --events: ") + e.what());
    }
  }

  std::optional<std::filesystem::path> take_path;
  if (const auto path = options.value("--record-take")) {
    take_path = *path;
    if (std::filesystem::exists(*take_path))
      throw core::InputError("teleop --record-take: " + take_path->string() + " exists (a take is never overwritten)");
  }

  const StopSignals signals;
  devices::DeviceContext context;
  const auto tracker = devices::openTracker(options.required("--tracker"), context);
  const auto robot = devices::openRobot(options.required("--robot"), context);
  LinkWatch tracker_link("tracker " + tracker->describe(), events);
  LinkWatch robot_link("robot " + robot->describe(), events);
  devices::TeleopLoop loop(tracker, robot, config, calibration.X_WB);
  loop.setEventLog(events);
  const auto recorder = std::make_shared<devices::TakeRecorder>(config.robot_model);
  if (take_path) {
    loop.setTargetObserver([recorder](double t_s, const core::JointVector& q) { recorder->add(t_s, q); });
    recorder->start();
  }
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const auto print = [&](const nlohmann::json& line) { std::cout << line.dump() << std::endl; };
  const auto watchLinks = [&] {
    tracker_link.see(tracker->status());
    robot_link.see(robot->status());
  };
  const auto printHalts = [&] {
    for (const devices::HaltEvent& halt : loop.takeHalts()) print({{"t", elapsed()}, {"halt", halt.reason}});
  };
  // The take, when one is kept: false (and one line on stderr) when it cannot be written.
  const auto saveTake = [&] {
    if (!take_path) return true;
    const core::Take take = recorder->finish(take_path->stem().string());
    try {
      core::writeTake(*take_path, take);
    } catch (const std::exception& e) {
      std::cerr << "pamc-cli: teleop --record-take: " << e.what() << '\n';
      if (events) events->record(devices::EventKind::Take, std::string("take not recorded: ") + e.what());
      return false;
    }
    if (events)
      events->record(devices::EventKind::Take, "recorded take \"" + take.name + "\": " +
                                                   std::to_string(take.points.size()) + " points, " +
                                                   std::to_string(take.duration()) + " s, " + take_path->string());
    return true;
  };
  // Returns whether the take (when one is kept) was written.
  const auto endRun = [&] {
    loop.stop();
    const bool saved = saveTake();
    printHalts();
    if (events) {
      events->record(devices::EventKind::Device, "tracker " + tracker->describe() + ": disconnected");
      events->record(devices::EventKind::Device, "robot " + robot->describe() + ": disconnected");
    }
    return saved;
  };
  // The operator let go and the robot is slowed to a stop before anything else happens.
  const auto interrupted = [&] {
    loop.release();
    // The release is applied by the loop thread at its next cycle: no target follows it.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(250);
    while (std::chrono::steady_clock::now() < deadline) {
      const core::TeleopState state = loop.status().state;
      if (state != core::TeleopState::Engaged && state != core::TeleopState::Aligning) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    // A link that is down for a moment (a reconnect) gets the stop once it is back, for 1 s.
    slowStopAfterSignal(*robot, signals, events.get(), "teleop");
    printHalts();
    print({{"t", elapsed()}, {"halt", "interrupted"}});
    endRun();
    return 130;
  };

  loop.start();
  // Arm once the robot has reported its joints, then hold engage for the whole run.
  while (!robot->latestState() && elapsed() < std::min(duration_s, 5.0)) {
    if (signals.raised()) return interrupted();
    watchLinks();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  watchLinks();
  loop.arm();
  loop.engage(mode, scale);

  double next_report = 1.0;
  std::string blocker_shown;
  while (elapsed() < duration_s) {
    if (signals.raised()) return interrupted();
    loop.heartbeat();  // the dead-man, held: every 10 ms, well inside safety.deadman_timeout_ms
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    printHalts();
    watchLinks();
    const devices::TeleopStatus status = loop.status();
    if (status.engage_blocker != blocker_shown) {
      blocker_shown = status.engage_blocker;
      if (!blocker_shown.empty()) print({{"t", elapsed()}, {"engage_blocked", blocker_shown}});
    }
    if (elapsed() >= next_report) {
      print({{"t", elapsed()},
             {"state", core::teleopStateName(status.state)},
             {"rate_hz", status.cycle_rate_hz},
             {"max_joint_speed_deg_s", status.usage.max_joint_speed_deg_s}});
      next_report += 1.0;
    }
  }
  loop.release();
  return endRun() ? 0 : 1;
}

}  // namespace pamc::cli
