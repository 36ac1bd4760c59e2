#include "CliArgs.h"
#include "CliNumbers.h"
#include "Commands.h"

#include "pamc/core/Formats.h"
#include "pamc/devices/sim/Scenarios.h"

#include <nlohmann/json.hpp>

#include <iostream>
#include <numbers>
#include "pamc/core/Units.h"

using pamc::core::kRadPerDeg;

namespace pamc::cli {

nlohmann::json studioTruthJson(const devices::StudioTruth& t) {
  const core::Pose error = t.X_FTc_design.inverse() * t.X_FTc;
  return {
      {"format", "pamc-sim-truth/1"},
      {"base_in_world", core::poseToJson(t.X_WB)},
      {"crbm_in_flange", core::poseToJson(t.X_FTc)},
      {"crbm_in_flange_design", core::poseToJson(t.X_FTc_design)},
      {"marker_in_flange", core::poseToJson(t.X_FM)},
      {"camera_in_flange", core::poseToJson(t.X_FT)},
      {"reference_in_camera", core::poseToJson(t.X_KW)},
      {"crbm_error_mm", error.translation().norm()},
      {"crbm_error_deg", core::rotationAngle(error.linear()) / kRadPerDeg},
  };
}

// simulate --scenario NAME --out SAMPLES.json [--truth TRUTH.json] [--seed N] [--count N]
//          [--crbm-error-mm X] [--crbm-error-deg X] [--noise-mm X] [--noise-deg X]
int runSimulate(const std::vector<std::string>& args) {
  const CliArgs options(args, {"--scenario", "--out", "--truth", "--seed", "--count", "--crbm-error-mm",
                               "--crbm-error-deg", "--noise-mm", "--noise-deg"});
  if (!options.positional().empty()) throw UsageError("simulate: unexpected argument " + options.positional().front());
  const std::string scenario = options.required("--scenario");
  const std::string out = options.required("--out");
  devices::SimulatedStudioConfig config;
  const auto nonNegative = [&](const char* option, double fallback) {
    const auto word = options.value(option);
    if (!word) return fallback;
    const double v = parseNumber(*word, std::string("simulate ") + option);
    if (v < 0.0) throw UsageError(std::string("simulate ") + option + ": must be >= 0, got " + *word);
    return v;
  };
  if (const auto seed = options.value("--seed")) config.seed = static_cast<std::uint64_t>(parseCount(*seed, "simulate --seed"));
  const int count = options.value("--count") ? parseCount(*options.value("--count"), "simulate --count") : 0;
  config.crbm_error_mm = nonNegative("--crbm-error-mm", config.crbm_error_mm);
  config.crbm_error_rad = nonNegative("--crbm-error-deg", config.crbm_error_rad / kRadPerDeg) * kRadPerDeg;
  config.tracker.noise_mm = nonNegative("--noise-mm", config.tracker.noise_mm);
  config.tracker.noise_rad = nonNegative("--noise-deg", config.tracker.noise_rad / kRadPerDeg) * kRadPerDeg;

  const devices::ScenarioCapture capture = devices::simulateScenario(scenario, config, count);
  core::writeSamples(out, capture.samples);
  if (const auto truth_path = options.value("--truth")) {
    nlohmann::json truth = studioTruthJson(capture.truth);
    truth["scenario"] = scenario;
    truth["seed"] = config.seed;
    truth["tracker_noise_mm"] = config.tracker.noise_mm;
    truth["tracker_noise_deg"] = config.tracker.noise_rad / kRadPerDeg;
    core::writeFileAtomically(*truth_path, truth.dump(1) + "\n");
  }
  std::cout << nlohmann::json{{"scenario", scenario}, {"samples", capture.samples.samples.size()}, {"out", out}}.dump()
            << '\n';
  return 0;
}

}  // namespace pamc::cli
