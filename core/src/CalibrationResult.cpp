#include "pamc/core/CalibrationResult.h"

#include "pamc/core/Samples.h"

#include <chrono>
#include <ctime>

namespace pamc::core {

std::vector<SampleResidual> residualsOf(const SampleSet& set, const Pose& X_WB, const Pose& X_FM) {
  std::vector<SampleResidual> residuals;
  residuals.reserve(set.samples.size());
  for (const Sample& s : set.samples) {
    const Pose X_WM_predicted = X_WB * s.X_BF * X_FM;
    residuals.push_back({(s.X_WM.translation() - X_WM_predicted.translation()).norm(),
                         rotationAngle(X_WM_predicted.linear().transpose() * s.X_WM.linear())});
  }
  return residuals;
}

std::string utcTimestampNow() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

}  // namespace pamc::core
