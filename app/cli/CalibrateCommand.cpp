#include "CliArgs.h"
#include "Commands.h"

#include "pamc/core/Calibration.h"
#include "pamc/core/Errors.h"
#include "pamc/core/Formats.h"

#include <nlohmann/json.hpp>

#include <iostream>

namespace pamc::cli {

int runCalibrate(const std::vector<std::string>& args) {
  using namespace pamc::core;
  const CliArgs options(args, {"--input", "--method", "--output"});
  if (!options.positional().empty())
    throw UsageError("calibrate: unexpected argument " + options.positional().front());
  const std::string method_name = options.value("--method").value_or("pamc");
  const auto method = methodFromName(method_name);
  if (!method) throw UsageError("calibrate: unknown method \"" + method_name + "\"");

  const SampleSet samples = readSamples(options.required("--input"));
  const CalibrationResult result = calibrate(samples, *method);
  if (const auto output = options.value("--output")) writeResult(*output, result);
  std::cout << resultToJson(result).dump(1) << '\n';
  return 0;
}

}  // namespace pamc::cli
