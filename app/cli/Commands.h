#pragma once
// The subcommands of pamc-cli. Each takes the words after its name, writes its result to
// stdout and its one-line errors to stderr, and returns the process exit code of the contract:
// 0 success, 2 unusable input (or a usage error), 3 data that cannot determine the answer,
// 1 any other failure (for example an output file that cannot be written).

#include <nlohmann/json_fwd.hpp>

#include <filesystem>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

namespace pamc::devices {
struct StudioTruth;
}

namespace pamc::core::report {
struct ComparisonReport;
}

namespace pamc::cli {

struct Command {
  std::string_view name;
  std::string_view synopsis;  // the usage line shown by --help
  std::string_view summary;   // one sentence
  int (*run)(const std::vector<std::string>& args);
};

int runCalibrate(const std::vector<std::string>& args);
int runCompare(const std::vector<std::string>& args);
int runTrack(const std::vector<std::string>& args);
int runRobot(const std::vector<std::string>& args);
int runSimulate(const std::vector<std::string>& args);
int runFakeTracker(const std::vector<std::string>& args);
int runFakeRobot(const std::vector<std::string>& args);
int runTeleop(const std::vector<std::string>& args);
int runCapture(const std::vector<std::string>& args);
int runTrackCamera(const std::vector<std::string>& args);
int runTake(const std::vector<std::string>& args);
int runExperiment(const std::vector<std::string>& args);
int runReport(const std::vector<std::string>& args);

// The simulated studio's hidden answer as pamc-sim-truth/1 (base_in_world, crbm_in_flange, ...):
// what `simulate --truth` and `fake-tracker --truth` write (SimulateCommand.cpp).
nlohmann::json studioTruthJson(const devices::StudioTruth& truth);

// Writes report.csv, report.html (every method), fig8.png and fig9.png (the methods named in
// figure_methods, all when empty) into dir (ReportCommand.cpp).
void writeComparisonReport(const std::filesystem::path& dir, const core::report::ComparisonReport& report,
                           const std::vector<std::string>& figure_methods = {});

}  // namespace pamc::cli
