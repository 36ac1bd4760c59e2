#include "CliArgs.h"
#include "Commands.h"

#include "pamc/core/Formats.h"
#include "pamc/core/report/ComparisonReport.h"
#include "pamc/ui/charts/ComparisonCharts.h"

#include <QApplication>
#include <QChart>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace pamc::cli {
namespace {

struct RenderedFigures {
  std::string fig8, fig9;
};

// The only place pamc-cli needs a GUI: a QApplication for as long as the charts are drawn, on
// the offscreen platform unless the caller chose another.
RenderedFigures renderFigures(const core::report::ComparisonReport& report) {
  if (std::getenv("QT_QPA_PLATFORM") == nullptr) ::setenv("QT_QPA_PLATFORM", "offscreen", 1);
  int argc = 1;
  char name[] = "pamc-cli";
  char* argv[] = {name, nullptr};
  std::unique_ptr<QApplication> app;
  if (QCoreApplication::instance() == nullptr) app = std::make_unique<QApplication>(argc, argv);
  RenderedFigures out;
  {
    const auto stability = ui::makeStabilityChart(report);
    const QByteArray png = ui::chartToPng(*stability);
    out.fig8.assign(png.constData(), static_cast<std::size_t>(png.size()));
  }
  {
    const auto deviation = ui::makeDeviationChart(report);
    const QByteArray png = ui::chartToPng(*deviation);
    out.fig9.assign(png.constData(), static_cast<std::size_t>(png.size()));
  }
  if (out.fig8.empty() || out.fig9.empty()) throw std::runtime_error("report: the charts could not be encoded as PNG");
  return out;
}

}  // namespace

void writeComparisonReport(const std::filesystem::path& dir, const core::report::ComparisonReport& report,
                           const std::vector<std::string>& figure_methods) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create the folder: " + ec.message());
  core::report::ComparisonReport drawn = report;
  if (!figure_methods.empty()) {
    std::erase_if(drawn.methods, [&](const core::report::MethodSummary& m) {
      return std::find(figure_methods.begin(), figure_methods.end(), m.method) == figure_methods.end();
    });
  }
  const RenderedFigures figures = renderFigures(drawn);
  const core::report::Figure embedded[] = {
      {"Figure 8.", "Stability and time: one polygon per method over CV of dp, CV of dtheta and mean operator time, "
                    "each axis scaled to its largest value (smaller is better).",
       figures.fig8},
      {"Figure 9.", "Mean position (dp, mm) and attitude (dtheta, deg) deviation of each method from the reference.",
       figures.fig9},
  };
  core::writeFileAtomically(dir / "report.csv", core::report::reportCsv(report));
  core::writeFileAtomically(dir / "report.html", core::report::reportHtml(report, embedded));
  core::writeFileAtomically(dir / "fig8.png", figures.fig8);
  core::writeFileAtomically(dir / "fig9.png", figures.fig9);
}

// report RESULTS... [--reference FILE] --out DIR [--figure-methods M,M,...]
int runReport(const std::vector<std::string>& args) {
  const CliArgs options(args, {"--reference", "--out", "--figure-methods"});
  if (options.positional().empty()) throw UsageError("report: give at least one result file");
  const std::filesystem::path out = options.required("--out");
  std::vector<core::report::RunRecord> runs;
  for (const std::string& path : options.positional()) runs.push_back(core::report::readRun(path));
  core::report::Reference reference;
  if (const auto file = options.value("--reference")) {
    reference = {core::readResult(*file).X_WB, "reference result " + std::filesystem::path(*file).filename().string()};
  } else {
    reference = core::report::pamcMeanReference(runs);
  }
  const core::report::ComparisonReport report = core::report::compareRuns(runs, reference);
  std::vector<std::string> figure_methods;
  if (const auto list = options.value("--figure-methods")) {
    std::stringstream words(*list);
    for (std::string m; std::getline(words, m, ',');)
      if (!m.empty()) figure_methods.push_back(m);
  }
  writeComparisonReport(out, report, figure_methods);
  nlohmann::json summary = {{"reference", reference.description}, {"runs", runs.size()}, {"out", out.string()}};
  for (const auto& m : report.methods) {
    nlohmann::json row = {{"group", m.group}, {"ok", m.ok}, {"refused", m.refused}, {"failed", m.failed}};
    if (m.dp_mm) row["dp_mean_mm"] = m.dp_mm->mean;
    if (m.dtheta_deg) row["dtheta_mean_deg"] = m.dtheta_deg->mean;
    summary["methods"].push_back(row);
  }
  std::cout << summary.dump() << '\n';
  return 0;
}

}  // namespace pamc::cli
