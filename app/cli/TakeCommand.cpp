#include "CliArgs.h"
#include "Commands.h"
#include "StopSignals.h"

#include "pamc/core/CalibrationResult.h"
#include "pamc/core/Errors.h"
#include "pamc/core/Formats.h"
#include "pamc/core/StudioConfig.h"
#include "pamc/core/Units.h"
#include "pamc/core/takes/Take.h"
#include "pamc/devices/DeviceFactory.h"
#include "pamc/devices/EventLog.h"
#include "pamc/devices/takes/TakePlayer.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>
#include <vector>

namespace pamc::cli {
namespace {

double numberOption(const CliArgs& options, const char* option, double fallback, double min, double max) {
  const auto text = options.value(option);
  if (!text) return fallback;
  char* end = nullptr;
  const double value = std::strtod(text->c_str(), &end);
  if (end == text->c_str() || *end != '\0' || !std::isfinite(value) || value < min || value > max)
    throw UsageError(std::string("take play: ") + option + " must be a number in [" + std::to_string(min) + ", " +
                     std::to_string(max) + "], got \"" + *text + "\"");
  return value;
}

nlohmann::json degrees(const core::JointVector& rad) {
  nlohmann::json out = nlohmann::json::array();
  for (int j = 0; j < rad.size(); ++j) out.push_back(std::round(rad[j] * core::kDegPerRad * 1000.0) / 1000.0);
  return out;
}

core::SerialChain chainOf(const std::string& model) {
  const auto chain = core::robotModelByName(model);
  if (!chain) throw core::InputError("unknown robot model " + model);
  return *chain;
}

// take info TAKE.json [--config STUDIO.json]: the figures against the studio's caps (the
// defaults without a configuration), as one JSON object.
int runTakeInfo(const std::vector<std::string>& args) {
  const CliArgs options(args, {"--config"});
  if (options.positional().size() != 1) throw UsageError("take info: expected one TAKE.json");
  const core::Take take = core::readTake(options.positional().front());
  core::StudioConfig config;
  if (const auto path = options.value("--config")) config = core::readStudioConfig(*path);
  const core::SerialChain chain = chainOf(take.robot_model);
  const core::TakeFigures f = core::takeFigures(take, chain, core::takeCaps(chain, config.safety), config.X_FT);
  nlohmann::json out = {{"name", take.name},
                        {"robot_model", take.robot_model},
                        {"interpolation", take.interpolation == core::TakeInterpolation::Smooth ? "smooth" : "linear"},
                        {"duration_s", take.duration()},
                        {"points", f.points},
                        {"peak_joint_speeds_deg_s", degrees(f.peak_speed_rad_s)},
                        {"peak_joint_accelerations_deg_s2", degrees(f.peak_acceleration_rad_s2)},
                        {"fastest_speed_factor", f.fastest_speed},
                        {"limited_by", f.fastest_limit}};
  std::cout << out.dump() << std::endl;
  return 0;
}

// take make --keyframes KEYS.json --path joint|camera [--config STUDIO.json] --out TAKE.json: a
// keyframed take (core::keyframedTake) for the configuration's robot, timed within its caps.
// KEYS.json: {"keyframes": [{"t": s, "joints_deg": [...]}, ...]}. The take is named after the
// output file; an existing file is never overwritten.
int runTakeMake(const std::vector<std::string>& args) {
  const CliArgs options(args, {"--keyframes", "--path", "--config", "--out"});
  if (!options.positional().empty()) throw UsageError("take make: unexpected argument " + options.positional().front());
  const std::string keys_path = options.required("--keyframes");
  const std::string path_name = options.required("--path");
  const std::filesystem::path out = options.required("--out");
  if (path_name != "joint" && path_name != "camera")
    throw UsageError("take make: --path must be joint or camera, got \"" + path_name + "\"");
  const core::KeyframePath path = path_name == "camera" ? core::KeyframePath::Camera : core::KeyframePath::Joint;
  if (std::filesystem::exists(out)) throw core::InputError("take make: " + out.string() + " exists (a take is never overwritten)");
  core::StudioConfig config;
  if (const auto config_path = options.value("--config")) config = core::readStudioConfig(*config_path);
  const core::SerialChain chain = chainOf(config.robot_model);

  // The keyframes, each error naming the file, the keyframe and the key.
  const nlohmann::json doc = core::readJsonFile(keys_path);
  const auto reject = [&](const std::string& where, const std::string& why) {
    throw core::InputError(keys_path + ": " + where + ": " + why);
  };
  if (!doc.is_object()) reject("top level", "expected an object {\"keyframes\": [...]}");
  for (const auto& [key, value] : doc.items())
    if (key != "keyframes") reject(key, "unknown key (expected only \"keyframes\")");
  if (!doc.contains("keyframes") || !doc["keyframes"].is_array()) reject("keyframes", "expected an array of {\"t\", \"joints_deg\"}");
  const nlohmann::json& list = doc["keyframes"];
  if (list.size() < 2) reject("keyframes", "a take needs at least 2 keyframes, got " + std::to_string(list.size()));
  std::vector<core::TakePoint> keyframes;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = "keyframes[" + std::to_string(i) + "]";
    const nlohmann::json& k = list[i];
    if (!k.is_object()) reject(where, "expected an object {\"t\", \"joints_deg\"}");
    for (const auto& [key, value] : k.items())
      if (key != "t" && key != "joints_deg") reject(where + "." + key, "unknown key (expected \"t\" and \"joints_deg\")");
    if (!k.contains("t") || !k["t"].is_number() || !std::isfinite(k["t"].get<double>()))
      reject(where + ".t", "expected a finite number of seconds");
    const double t = k["t"].get<double>();
    if (i == 0 && t != 0.0) reject(where + ".t", "the first keyframe must be at t = 0, got " + k["t"].dump());
    if (i > 0 && !(t > keyframes.back().t_s)) reject(where + ".t", "t must increase strictly: " + k["t"].dump() + " after " + list[i - 1]["t"].dump());
    if (!k.contains("joints_deg") || !k["joints_deg"].is_array() || k["joints_deg"].size() != static_cast<std::size_t>(chain.dof()))
      reject(where + ".joints_deg", "expected " + std::to_string(chain.dof()) + " joint angles in degrees for " + chain.name());
    core::JointVector q(chain.dof());
    for (int j = 0; j < chain.dof(); ++j) {
      const nlohmann::json& angle = k["joints_deg"][static_cast<std::size_t>(j)];
      if (!angle.is_number() || !std::isfinite(angle.get<double>()))
        reject(where + ".joints_deg[" + std::to_string(j) + "]", "expected a finite number, got " + angle.dump());
      q[j] = angle.get<double>() * core::kRadPerDeg;
    }
    if (const auto outside = chain.limitViolation(q)) reject(where + ".joints_deg", *outside);
    keyframes.push_back({t, q});
  }

  core::Take take;
  try {
    take = core::keyframedTake(keyframes, path, chain, core::takeCaps(chain, config.safety), config.X_FT);
  } catch (const core::InputError& e) {
    throw core::InputError(keys_path + ": " + e.what());  // "keyframes: keyframe 3 is in another arm configuration ..."
  }
  take.name = out.stem().string();
  take.created = core::utcTimestampNow();
  core::writeTake(out, take);
  std::cout << nlohmann::json{{"take", out.string()},
                              {"path", core::keyframePathName(path)},
                              {"keyframes", keyframes.size()},
                              {"points", take.points.size()},
                              {"duration_s", take.duration()}}
                   .dump()
            << std::endl;
  return 0;
}

// take play: see frames-and-formats.md. The CLI is the operator holding the dead-man for the
// whole play (a heartbeat every 10 ms); --yes is the operator's confirmation of the move to the
// start. A status line every second, a line at every halt, and a last status line at the end.
int runTakePlay(const std::vector<std::string>& args) {
  const CliArgs options(args, {"--robot", "--take", "--config", "--calibration", "--speed", "--loop", "--events"},
                        {"--yes"});
  if (!options.positional().empty()) throw UsageError("take play: unexpected argument " + options.positional().front());
  const std::string take_path = options.required("--take");
  const std::string robot_uri = options.required("--robot");
  const core::Take take = core::readTake(take_path);
  core::StudioConfig config;
  if (const auto path = options.value("--config")) config = core::readStudioConfig(*path);
  std::optional<core::Pose> X_WB;
  if (const auto path = options.value("--calibration")) X_WB = core::readResult(*path).X_WB;
  const double speed = numberOption(options, "--speed", 1.0, 0.0, 1e6);
  const double loops = numberOption(options, "--loop", 1.0, 1.0, 1e6);
  if (loops != std::floor(loops)) throw UsageError("take play: --loop must be a whole number, got " + *options.value("--loop"));
  std::shared_ptr<devices::EventLog> events;
  if (const auto path = options.value("--events")) {
    try {
      events = std::make_shared<devices::EventLog>(*path);
    } catch (const std::runtime_error& e) {
      throw core::InputError(std::string("take play --events: ") + e.what());
    }
  }

  const StopSignals signals;
  devices::DeviceContext context;
  const auto robot = devices::openRobot(robot_uri, context);
  devices::TakePlayer player(robot, config, take, X_WB);
  player.setEventLog(events);
  // Refused before any motion: a cap the take breaks at this speed, or no confirmation.
  if (const std::string why = player.refusal(speed); !why.empty()) {
    if (events) events->record(devices::EventKind::Take, "refused take \"" + take.name + "\": " + why);
    std::cerr << "pamc-cli: take play: " << why << '\n';
    return 2;
  }
  if (!options.has("--yes")) {
    std::cerr << "pamc-cli: take play: the move to the take's start needs the operator's confirmation (--yes); "
                 "nothing moved\n";
    return 2;
  }

  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const auto print = [&](const nlohmann::json& line) { std::cout << line.dump() << std::endl; };
  const auto printHalts = [&] {
    for (const devices::HaltEvent& halt : player.takeHalts()) print({{"t", elapsed()}, {"halt", halt.reason}});
  };
  const auto printStatus = [&] {
    const devices::TakePlayStatus status = player.status();
    print({{"t", elapsed()}, {"state", devices::takePhaseName(status.phase)}, {"progress", status.progress}});
  };
  const auto endRun = [&] {
    player.stop();
    if (events) events->record(devices::EventKind::Device, "robot " + robot->describe() + ": disconnected");
  };

  player.start();
  while (!robot->latestState() && elapsed() < 5.0 && !signals.raised())
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (!signals.raised()) {
    if (const std::string why = player.play({speed, static_cast<int>(loops)}); !why.empty()) {
      std::cerr << "pamc-cli: take play: " << why << '\n';
      endRun();
      return 2;
    }
  }
  double next_report = 1.0;
  while (!player.finished()) {
    if (signals.raised()) {
      // The operator let go: the player slow-stops the arm where it is, no target after that.
      player.stopPlay(std::string("interrupted (") + signals.name() + ")");
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
      while (!player.finished() && player.status().phase != devices::TakePhase::Idle &&
             std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      slowStopAfterSignal(*robot, signals, events.get(), "take play");
      printHalts();
      print({{"t", elapsed()}, {"halt", "interrupted"}});
      endRun();
      return 130;
    }
    player.heartbeat();  // the dead-man, held: every 10 ms, well inside safety.deadman_timeout_ms
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    printHalts();
    if (elapsed() >= next_report) {
      printStatus();
      next_report += 1.0;
    }
  }
  printHalts();
  printStatus();
  const bool done = player.status().phase == devices::TakePhase::Done;
  endRun();
  return done ? 0 : 4;
}

}  // namespace

int runTake(const std::vector<std::string>& args) {
  if (args.empty()) throw UsageError("take: expected play, info or make");
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args.front() == "play") return runTakePlay(rest);
  if (args.front() == "info") return runTakeInfo(rest);
  if (args.front() == "make") return runTakeMake(rest);
  throw UsageError("take: expected play, info or make, got \"" + args.front() + "\"");
}

}  // namespace pamc::cli
