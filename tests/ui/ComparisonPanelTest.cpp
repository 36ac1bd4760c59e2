// The studio's comparison page on the offscreen platform: the table from a history folder, the
// reference choice, CSV and PNG export, manual entry into the history.
#include "pamc/core/Formats.h"
#include "pamc/ui/CalibrationStore.h"
#include "pamc/ui/ComparisonPanel.h"

#include <QChartView>
#include <QFile>
#include <QImage>
#include <QTableWidget>
#include <QTemporaryDir>

#include <gtest/gtest.h>

#include <filesystem>

using namespace pamc;

namespace {

const std::filesystem::path kData = std::filesystem::path(PAMC_SOURCE_DIR) / "tests/data/report";

// A history folder holding the stored report results (without the extra reference file).
void fillHistory(const QString& folder) {
  for (const char* name : {"pamc-1.json", "pamc-2.json", "pamc-3.json", "manual-1.json", "manual-2.json",
                           "tsai-lenz-p02-1.json", "tsai-lenz-p02-2.json", "tsai-lenz-p06-1.json"})
    std::filesystem::copy_file(kData / name, std::filesystem::path(folder.toStdString()) / name);
}

QString text(QTableWidget* table, int row, int column) { return table->item(row, column)->text(); }

}  // namespace

TEST(ComparisonPanel, ShowsThePaperTableFromTheHistory) {
  QTemporaryDir dir;
  fillHistory(dir.path());
  ui::CalibrationStore store(dir.path());
  ui::ComparisonPanel panel(&store);
  panel.show();
  ASSERT_TRUE(panel.report().has_value()) << panel.message().toStdString();
  EXPECT_EQ(panel.runCount(), 8);
  QTableWidget* table = panel.table();
  ASSERT_EQ(table->rowCount(), 4);  // manual, pamc, tsai-lenz 2 postures, tsai-lenz 6 postures
  EXPECT_EQ(text(table, 0, 0), "manual");
  EXPECT_EQ(text(table, 0, 5), "5.5");     // dp mean, by hand in ComparisonReportTest
  EXPECT_EQ(text(table, 0, 10), "0.4714");  // dtheta CV
  EXPECT_EQ(text(table, 1, 0), "pamc");
  EXPECT_EQ(text(table, 1, 7), "0.866");   // dp CV
  EXPECT_EQ(text(table, 2, 3), "2");       // two refusals of Tsai-Lenz with 2 postures
  EXPECT_TRUE(panel.message().contains("SE(3) mean of 3 PAMC results")) << panel.message().toStdString();
  EXPECT_FALSE(panel.findChildren<QChartView*>().isEmpty());
}

TEST(ComparisonPanel, ReferenceFromTheHistoryAndExports) {
  QTemporaryDir dir;
  fillHistory(dir.path());
  ui::CalibrationStore store(dir.path());
  ui::ComparisonPanel panel(&store);
  panel.setReferenceFile(dir.filePath("pamc-1.json"));  // (1,0,0): PAMC dp 0, 2, 1
  ASSERT_TRUE(panel.report().has_value());
  EXPECT_EQ(text(panel.table(), 1, 5), "1");
  EXPECT_EQ(text(panel.table(), 1, 7), "1");

  QTemporaryDir out;
  QString error;
  ASSERT_TRUE(panel.exportCsv(out.filePath("report.csv"), &error)) << error.toStdString();
  QFile csv(out.filePath("report.csv"));
  ASSERT_TRUE(csv.open(QIODevice::ReadOnly));
  EXPECT_TRUE(csv.readAll().startsWith("group,method,postures,runs,ok,refused,failed,"));
  for (int which : {8, 9}) {
    const QString path = out.filePath(QStringLiteral("fig%1.png").arg(which));
    ASSERT_TRUE(panel.exportPng(which, path, &error)) << error.toStdString();
    QImage image;
    ASSERT_TRUE(image.load(path, "PNG"));
    EXPECT_EQ(image.size(), QSize(1400, 900));
  }
  EXPECT_FALSE(panel.exportPng(7, out.filePath("fig7.png"), &error));
}

TEST(ComparisonPanel, ManualEntryIsSavedAndCounted) {
  QTemporaryDir dir;
  fillHistory(dir.path());
  ui::CalibrationStore store(dir.path());
  ui::ComparisonPanel panel(&store);
  core::report::ManualEntry entry;
  entry.position_mm = {0.0, 0.0, 8.0};
  entry.tolerance_mm = 2.0;
  entry.duration_s = 50.0;
  QString error;
  ASSERT_TRUE(panel.addManual(entry, &error)) << error.toStdString();
  ASSERT_TRUE(panel.report().has_value());
  EXPECT_EQ(text(panel.table(), 0, 1), "3");  // manual runs: two stored + the new one
  // dp = 5, 6, 8: mean 6.333
  EXPECT_EQ(text(panel.table(), 0, 5), "6.333");
  core::report::ManualEntry bad;
  bad.tolerance_deg = -1.0;
  EXPECT_FALSE(panel.addManual(bad, &error));
  EXPECT_TRUE(error.contains("tolerance")) << error.toStdString();
}

TEST(ComparisonPanel, EmptyHistorySaysSo) {
  QTemporaryDir dir;
  ui::CalibrationStore store(dir.path());
  ui::ComparisonPanel panel(&store);
  EXPECT_FALSE(panel.report().has_value());
  EXPECT_EQ(panel.table()->rowCount(), 0);
  EXPECT_TRUE(panel.message().contains("No calibration")) << panel.message().toStdString();
}
