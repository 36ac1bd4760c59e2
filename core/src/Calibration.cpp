#include "pamc/core/Calibration.h"

#include "pamc/core/Pamc.h"
#include "pamc/core/handeye/HandEyeCalibration.h"

#include <algorithm>
#include <array>
#include <chrono>

namespace pamc::core {
namespace {

struct MethodEntry {
  Method method;
  std::string_view name;
};

constexpr std::array kMethods{
    MethodEntry{Method::Pamc, "pamc"},
    MethodEntry{Method::TsaiLenz, "tsai-lenz"},
    MethodEntry{Method::ParkMartin, "park-martin"},
    MethodEntry{Method::Horaud, "horaud"},
    MethodEntry{Method::Daniilidis, "daniilidis"},
    MethodEntry{Method::Shah, "shah"},
    MethodEntry{Method::Li, "li"},
    MethodEntry{Method::Ml, "ml"},
};

constexpr std::array<Method, kMethods.size()> kMethodList = [] {
  std::array<Method, kMethods.size()> list{};
  for (std::size_t i = 0; i < kMethods.size(); ++i) list[i] = kMethods[i].method;
  return list;
}();

CalibrationResult run(const SampleSet& set, Method method) {
  switch (method) {
    case Method::Pamc: return calibratePamc(set);
    case Method::TsaiLenz: return handeye::calibrateClosedForm(set, handeye::ClosedFormSolver::TsaiLenz);
    case Method::ParkMartin: return handeye::calibrateClosedForm(set, handeye::ClosedFormSolver::ParkMartin);
    case Method::Horaud: return handeye::calibrateClosedForm(set, handeye::ClosedFormSolver::Horaud);
    case Method::Daniilidis: return handeye::calibrateClosedForm(set, handeye::ClosedFormSolver::Daniilidis);
    case Method::Shah: return handeye::calibrateClosedForm(set, handeye::ClosedFormSolver::Shah);
    case Method::Li: return handeye::calibrateClosedForm(set, handeye::ClosedFormSolver::Li);
    case Method::Ml: return handeye::calibrateMaximumLikelihood(set);
  }
  return calibratePamc(set);  // unreachable: every enumerator is handled above
}

// Robot postures among the inliers: flange poses closer than 1 mm and 0.1 degree are one posture
// (PAMC's frames at a standstill), farther ones are distinct.
int posturesAmongInliers(const SampleSet& set, const std::vector<int>& outliers) {
  constexpr double kSamePositionMm = 1.0, kSameRotationRad = 0.1 * 3.14159265358979323846 / 180.0;
  std::vector<Pose> postures;
  for (std::size_t i = 0; i < set.samples.size(); ++i) {
    if (std::binary_search(outliers.begin(), outliers.end(), static_cast<int>(i))) continue;
    const Pose& X_BF = set.samples[i].X_BF;
    const bool seen = std::any_of(postures.begin(), postures.end(), [&](const Pose& p) {
      return (p.translation() - X_BF.translation()).norm() < kSamePositionMm &&
             rotationAngle(p.linear().transpose() * X_BF.linear()) < kSameRotationRad;
    });
    if (!seen) postures.push_back(X_BF);
  }
  return static_cast<int>(postures.size());
}

}  // namespace

std::span<const Method> allMethods() { return kMethodList; }

std::string_view methodName(Method method) {
  for (const MethodEntry& entry : kMethods)
    if (entry.method == method) return entry.name;
  return "unknown";
}

std::optional<Method> methodFromName(std::string_view name) {
  for (const MethodEntry& entry : kMethods)
    if (entry.name == name) return entry.method;
  return std::nullopt;
}

CalibrationResult calibrate(const SampleSet& set, Method method) {
  const auto start = std::chrono::steady_clock::now();
  CalibrationResult result = run(set, method);
  result.compute_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (result.created.empty()) result.created = utcTimestampNow();
  result.postures = posturesAmongInliers(set, result.outliers);
  return result;
}

}  // namespace pamc::core
