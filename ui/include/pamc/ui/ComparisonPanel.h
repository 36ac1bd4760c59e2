#pragma once
// The studio's comparison page: the paper's comparison of methods (core::report) computed from
// the calibration history (every pamc-result/1 in CalibrationStore's folder), as a table per
// method (mean, std, CV of dp and dtheta against the reference, of the operator time and the
// compute time, refused and failed counts) and the two figures (pamc::charts). The reference is
// the mean of the PAMC results, as in the paper, or any result of the history. Export writes the
// CSV and the charts as PNG. "Manual entry" stores an operator-measured base pose as a result
// with "method": "manual" (core::report::manualResult), so hand calibrations enter the table.
//
// The history is re-read when Refresh is pressed, when the store saves, and when the page is
// shown. GUI thread only.

#include "pamc/core/report/ComparisonReport.h"
#include "pamc/core/report/ManualCalibration.h"

#include <QDockWidget>

#include <optional>

class QComboBox;
class QLabel;
class QTableWidget;
class QTabWidget;

QT_BEGIN_NAMESPACE
class QChartView;
QT_END_NAMESPACE

namespace pamc::ui {

class CalibrationStore;

class ComparisonPanel : public QDockWidget {
  Q_OBJECT

 public:
  explicit ComparisonPanel(CalibrationStore* store, QWidget* parent = nullptr);

  // Re-reads the history and recomputes the report; false (reason in message()) when no report
  // can be made (empty history, no PAMC result for the default reference).
  bool refresh();
  const std::optional<core::report::ComparisonReport>& report() const { return report_; }
  int runCount() const { return static_cast<int>(runs_.size()); }
  QString message() const;
  QTableWidget* table() const { return table_; }

  // Selects the reference: empty for the mean of the PAMC results, else a history file path.
  void setReferenceFile(const QString& path);

  bool exportCsv(const QString& path, QString* error = nullptr) const;
  // which: 8 (stability radar) or 9 (deviation bars).
  bool exportPng(int which, const QString& path, QString* error = nullptr) const;

  // Saves a manual calibration into the history (and refreshes); false with the reason.
  bool addManual(const core::report::ManualEntry& entry, QString* error = nullptr);

 private:
  void showReport();
  void fillReferences();
  void askManualEntry();
  void askExport();

  CalibrationStore* store_;
  std::vector<core::report::RunRecord> runs_;
  std::optional<core::report::ComparisonReport> report_;
  QString referenceFile_;
  QComboBox* reference_;
  QLabel* message_;
  QTableWidget* table_;
  QTabWidget* tabs_;
  QChartView* stabilityView_;
  QChartView* deviationView_;
};

}  // namespace pamc::ui
