#pragma once
// The paper's comparison of calibration methods (section 3, figures 8 and 9) over repeated runs:
// per method the deviation of every result's base pose X_WB from a reference (equations 6 and 7),
// its mean, standard deviation and CV = std / mean, the same for the operator time and the
// compute time, and how many runs were refused or failed. Used by `pamc-cli experiment`,
// `pamc-cli report` and the studio's comparison page, so all three compute the same numbers.
//
// Usage: std::vector<RunRecord> runs = ...readRun(path)...;
//        ComparisonReport r = compareRuns(runs, pamcMeanReference(runs));
//        writeFileAtomically("report.csv", reportCsv(r));

#include "pamc/core/CalibrationResult.h"
#include "pamc/core/Deviation.h"

#include <nlohmann/json_fwd.hpp>

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace pamc::core::report {

// A run that produced no result is written as a small file of this kind, so that refusals are
// counted rather than silently dropped.
inline constexpr const char* kRunFailureFormat = "pamc-run-failure/1";

enum class RunOutcome { Ok, Refused, Failed };  // Refused: exit 3 (unobservable); Failed: any other
std::string_view outcomeName(RunOutcome outcome);  // "ok", "refused", "failed"

// One calibration attempt.
struct RunRecord {
  std::string method;
  int postures = 0;  // robot postures the run used; 0 when unknown
  RunOutcome outcome = RunOutcome::Ok;
  std::optional<CalibrationResult> result;  // set exactly when outcome is Ok
  std::string message;                      // why it was refused or failed
  std::optional<double> duration_s;         // operator time, also for runs without a result
  std::string source;                       // the file it came from, if any
};

// A run with a result. Postures: `postures` when given (> 0), else the result's own `postures`;
// for older multi-pose results without it, every sample (samples_used + outliers).
RunRecord runFromResult(CalibrationResult result, int postures = 0, std::string source = {});

// pamc-run-failure/1 <-> RunRecord (outcome refused or failed).
nlohmann::json failureToJson(const RunRecord& run);
// A pamc-result/1 or a pamc-run-failure/1 document.
RunRecord runFromJson(const nlohmann::json& doc, const std::string& source);
RunRecord readRun(const std::filesystem::path& path);

// The row a run counts in: "pamc", "manual", or e.g. "tsai-lenz, 2 postures" for the multi-pose
// methods (their stability depends on the postures, so each count is its own row).
std::string groupOf(const RunRecord& run);

struct Reference {
  Pose X_WB = Pose::Identity();
  std::string description;  // e.g. "mean of 20 PAMC results" or the reference file's name
};

// The SE(3) mean (core::poseMean) of the base poses of every successful PAMC run, as the paper
// takes it for ground truth. Throws InputError when there is none.
Reference pamcMeanReference(std::span<const RunRecord> runs);

struct MethodSummary {
  std::string group;
  std::string method;
  int postures = 0;  // 0 when the group mixes counts or none is known
  int runs = 0, ok = 0, refused = 0, failed = 0;
  // Over the successful runs; empty when no run has the value. dtheta in degrees.
  std::optional<Spread> dp_mm, dtheta_deg, duration_s, compute_ms;
  std::vector<std::string> messages;  // distinct refusal and failure reasons
};

struct ComparisonReport {
  Reference reference;
  std::vector<MethodSummary> methods;  // manual, pamc, then the multi-pose methods by postures
};

ComparisonReport compareRuns(std::span<const RunRecord> runs, const Reference& reference);

// One header line, then one line per method (columns documented in the header); empty fields
// where a value does not exist (no run, or CV of a zero mean).
std::string reportCsv(const ComparisonReport& report);

// A chart already rendered to PNG, to embed in the HTML page as a data URI.
struct Figure {
  std::string title;
  std::string caption;
  std::string png;  // the PNG file's bytes
};

// A self-contained page: the reference, the tables and the figures (no external resource).
std::string reportHtml(const ComparisonReport& report, std::span<const Figure> figures,
                       std::string_view title = "PAMC comparison");

std::string base64Encode(std::string_view bytes);

}  // namespace pamc::core::report
