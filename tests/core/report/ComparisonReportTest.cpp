// The comparison report from the fixed results in tests/data/report/, against values computed by
// hand (sample standard deviation, n - 1).
#include "pamc/core/Errors.h"
#include "pamc/core/Formats.h"
#include "pamc/core/report/ComparisonReport.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>

using namespace pamc::core;
using namespace pamc::core::report;

namespace {

const std::filesystem::path kData = std::filesystem::path(PAMC_SOURCE_DIR) / "tests/data/report";

std::vector<RunRecord> storedRuns() {
  std::vector<RunRecord> runs;
  for (const char* name : {"pamc-1.json", "pamc-2.json", "pamc-3.json", "manual-1.json", "manual-2.json",
                           "tsai-lenz-p02-1.json", "tsai-lenz-p02-2.json", "tsai-lenz-p06-1.json",
                           "tsai-lenz-p06-2.json", "shah-1.json"})
    runs.push_back(readRun(kData / name));
  return runs;
}

const MethodSummary& row(const ComparisonReport& report, const std::string& group) {
  for (const MethodSummary& m : report.methods)
    if (m.group == group) return m;
  throw std::runtime_error("no row " + group);
}

}  // namespace

TEST(ComparisonReport, GroupsByMethodAndPostures) {
  const ComparisonReport r = compareRuns(storedRuns(), pamcMeanReference(storedRuns()));
  std::vector<std::string> groups;
  for (const auto& m : r.methods) groups.push_back(m.group);
  // manual first, then pamc, then the multi-pose methods in the contract's order by postures.
  // shah-1.json has no "postures" key: 5 samples used + 1 outlier = 6 postures.
  EXPECT_EQ(groups, (std::vector<std::string>{"manual", "pamc", "tsai-lenz, 2 postures", "tsai-lenz, 6 postures",
                                              "shah, 6 postures"}));
}

TEST(ComparisonReport, PamcMeanReferenceMatchesHandValues) {
  const std::vector<RunRecord> runs = storedRuns();
  const Reference ref = pamcMeanReference(runs);
  // PAMC bases at (1,0,0), (-1,0,0), (0,0,0), all identity rotation: the mean is the origin.
  EXPECT_NEAR(ref.X_WB.translation().norm(), 0.0, 1e-12);
  EXPECT_NEAR(rotationAngle(ref.X_WB.linear()), 0.0, 1e-12);
  EXPECT_EQ(ref.description, "SE(3) mean of 3 PAMC results");
  const ComparisonReport r = compareRuns(runs, ref);

  const MethodSummary& pamc = row(r, "pamc");
  EXPECT_EQ(pamc.runs, 3);
  EXPECT_EQ(pamc.ok, 3);
  // dp = 1, 1, 0: mean 2/3; deviations 1/3, 1/3, -2/3, sum of squares 6/9, / 2 = 1/3,
  // std = sqrt(1/3) = 0.577350; CV = 0.577350 / 0.666667 = 0.866025.
  EXPECT_NEAR(pamc.dp_mm->mean, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(pamc.dp_mm->std, std::sqrt(1.0 / 3.0), 1e-12);
  EXPECT_NEAR(pamc.dp_mm->cv, 0.8660254037844386, 1e-12);
  // dtheta = 0, 0, 0: mean 0, std 0, CV undefined (NaN).
  EXPECT_NEAR(pamc.dtheta_deg->mean, 0.0, 1e-6);
  EXPECT_NEAR(pamc.dtheta_deg->std, 0.0, 1e-6);
  // time 0.1, 0.2, 0.3 s: mean 0.2, std 0.1, CV 0.5; compute 1, 2, 3 ms: mean 2, std 1, CV 0.5.
  EXPECT_NEAR(pamc.duration_s->mean, 0.2, 1e-12);
  EXPECT_NEAR(pamc.duration_s->std, 0.1, 1e-12);
  EXPECT_NEAR(pamc.duration_s->cv, 0.5, 1e-12);
  EXPECT_NEAR(pamc.compute_ms->mean, 2.0, 1e-12);
  EXPECT_NEAR(pamc.compute_ms->std, 1.0, 1e-12);
  EXPECT_NEAR(pamc.compute_ms->cv, 0.5, 1e-12);

  const MethodSummary& manual = row(r, "manual");
  EXPECT_EQ(manual.ok, 2);
  // dp = |(3,4,0)| = 5 and |(0,0,6)| = 6: mean 5.5, std |5 - 6| / sqrt(2) = 0.707107,
  // CV = 0.707107 / 5.5 = 0.128565.
  EXPECT_NEAR(manual.dp_mm->mean, 5.5, 1e-9);
  EXPECT_NEAR(manual.dp_mm->std, std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(manual.dp_mm->cv, std::sqrt(0.5) / 5.5, 1e-9);
  // dtheta = 10 deg (about z) and 20 deg (about x): mean 15, std 10 / sqrt(2) = 7.071068,
  // CV = 7.071068 / 15 = 0.471405.
  EXPECT_NEAR(manual.dtheta_deg->mean, 15.0, 1e-6);
  EXPECT_NEAR(manual.dtheta_deg->std, 10.0 / std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(manual.dtheta_deg->cv, 10.0 / std::sqrt(2.0) / 15.0, 1e-6);
  // time 30 and 40 s: mean 35, std 7.071068, CV 0.202031; no compute time recorded.
  EXPECT_NEAR(manual.duration_s->mean, 35.0, 1e-12);
  EXPECT_NEAR(manual.duration_s->cv, 10.0 / std::sqrt(2.0) / 35.0, 1e-12);
  EXPECT_FALSE(manual.compute_ms.has_value());

  // Two refusals, no result: counted, not dropped, with their reason.
  const MethodSummary& tl2 = row(r, "tsai-lenz, 2 postures");
  EXPECT_EQ(tl2.runs, 2);
  EXPECT_EQ(tl2.ok, 0);
  EXPECT_EQ(tl2.refused, 2);
  EXPECT_FALSE(tl2.dp_mm.has_value());
  ASSERT_EQ(tl2.messages.size(), 1u);
  EXPECT_NE(tl2.messages.front().find("exit 3"), std::string::npos);

  // One result at (0,2,0), 4 deg about y: dp 2, dtheta 4, std 0, CV 0; and one failed run.
  const MethodSummary& tl6 = row(r, "tsai-lenz, 6 postures");
  EXPECT_EQ(tl6.runs, 2);
  EXPECT_EQ(tl6.ok, 1);
  EXPECT_EQ(tl6.failed, 1);
  EXPECT_EQ(tl6.postures, 6);
  EXPECT_NEAR(tl6.dp_mm->mean, 2.0, 1e-9);
  EXPECT_NEAR(tl6.dtheta_deg->mean, 4.0, 1e-6);
  EXPECT_EQ(tl6.dp_mm->std, 0.0);
  EXPECT_EQ(tl6.dp_mm->cv, 0.0);
}

TEST(ComparisonReport, GivenReferenceChangesTheDeviations) {
  const Reference ref{readResult(kData / "reference-x1.json").X_WB, "x1"};
  const ComparisonReport r = compareRuns(storedRuns(), ref);
  // Against (1,0,0): PAMC dp = 0, 2, 1: mean 1, std 1, CV 1.
  const MethodSummary& pamc = row(r, "pamc");
  EXPECT_NEAR(pamc.dp_mm->mean, 1.0, 1e-12);
  EXPECT_NEAR(pamc.dp_mm->std, 1.0, 1e-12);
  EXPECT_NEAR(pamc.dp_mm->cv, 1.0, 1e-12);
  // Manual dp = |(2,4,0)| = sqrt(20) = 4.472136 and |(-1,0,6)| = sqrt(37) = 6.082763: mean 5.277449.
  EXPECT_NEAR(row(r, "manual").dp_mm->mean, (std::sqrt(20.0) + std::sqrt(37.0)) / 2.0, 1e-9);
}

TEST(ComparisonReport, CsvHasOneLinePerMethodWithHandValues) {
  const ComparisonReport r = compareRuns(storedRuns(), pamcMeanReference(storedRuns()));
  std::istringstream csv(reportCsv(r));
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.substr(0, 38), "group,method,postures,runs,ok,refused,");
  std::vector<std::string> lines;
  while (std::getline(csv, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 5u);
  // manual: dp 5.5 / 0.707107 / 0.128565, dtheta 15 / 7.07107 / 0.471405, time 35 / 7.07107 /
  // 0.202031, no compute.
  EXPECT_EQ(lines[0], "manual,manual,,2,2,0,0,5.5,0.707107,0.128565,15,7.07107,0.471405,35,7.07107,0.202031,,,");
  // pamc (no posture count in its files): dp 2/3 / sqrt(1/3) / 0.866025; dtheta 0 / 0 / empty
  // (CV of a zero mean); time 0.2 / 0.1 / 0.5; compute 2 / 1 / 0.5.
  EXPECT_EQ(lines[1], "pamc,pamc,,3,3,0,0,0.666667,0.57735,0.866025,0,0,,0.2,0.1,0.5,2,1,0.5");
  EXPECT_EQ(lines[2], "\"tsai-lenz, 2 postures\",tsai-lenz,2,2,0,2,0,,,,,,,,,,,,");
}

TEST(ComparisonReport, HtmlIsSelfContainedWithEmbeddedFigures) {
  const ComparisonReport r = compareRuns(storedRuns(), pamcMeanReference(storedRuns()));
  const Figure figure{"Figure 8.", "a <test> caption", std::string("\x89PNG\r\n", 6)};
  const std::string html = reportHtml(r, std::span(&figure, 1));
  EXPECT_NE(html.find("data:image/png;base64,iVBORw0K"), std::string::npos);
  EXPECT_NE(html.find("a &lt;test&gt; caption"), std::string::npos);
  EXPECT_NE(html.find("<td>tsai-lenz, 2 postures</td>"), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
}

TEST(ComparisonReport, Base64MatchesRfc4648Vectors) {
  EXPECT_EQ(base64Encode(""), "");
  EXPECT_EQ(base64Encode("f"), "Zg==");
  EXPECT_EQ(base64Encode("fo"), "Zm8=");
  EXPECT_EQ(base64Encode("foo"), "Zm9v");
  EXPECT_EQ(base64Encode("foobar"), "Zm9vYmFy");
}

TEST(ComparisonReport, FailureRecordsRoundTripAndBadFilesAreNamed) {
  RunRecord run;
  run.method = "li";
  run.postures = 2;
  run.outcome = RunOutcome::Refused;
  run.message = "exit 3: too little rotation";
  run.duration_s = 12.5;
  const RunRecord back = runFromJson(failureToJson(run), "mem.json");
  EXPECT_EQ(back.method, "li");
  EXPECT_EQ(back.postures, 2);
  EXPECT_EQ(back.outcome, RunOutcome::Refused);
  EXPECT_EQ(back.message, run.message);
  EXPECT_EQ(back.duration_s, 12.5);
  EXPECT_FALSE(back.result.has_value());

  nlohmann::json bad = failureToJson(run);
  bad["outcome"] = "maybe";
  try {
    runFromJson(bad, "bad.json");
    FAIL() << "accepted a bad outcome";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: outcome"), std::string::npos) << e.what();
  }
  bad = failureToJson(run);
  bad["format"] = "pamc-samples/1";
  EXPECT_THROW(runFromJson(bad, "bad.json"), InputError);
}

TEST(ComparisonReport, NoPamcResultMeansNoDefaultReference) {
  const std::vector<RunRecord> runs{readRun(kData / "manual-1.json")};
  EXPECT_THROW(pamcMeanReference(runs), InputError);
}
