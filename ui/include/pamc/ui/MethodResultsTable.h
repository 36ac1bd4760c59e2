#pragma once
// The multi-pose wizard's results: one row per calibration method, side by side (base position
// and rotation, residuals, uncertainty, holdout, mount check, status or the reason it refused);
// the recommended method (core::kDefaultMethod, ml) in bold on green, refusals in red.
// Read-only, one row selected at a time. GUI thread only.

#include "pamc/core/Calibration.h"
#include "pamc/core/CalibrationResult.h"

#include <QString>
#include <QTableWidget>

#include <optional>
#include <vector>

namespace pamc::ui {

// One method's answer to the samples, or why it refused them.
struct MethodOutcome {
  core::Method method = core::Method::Ml;
  std::optional<core::CalibrationResult> result;
  QString refusal;
};

class MethodResultsTable : public QTableWidget {
  Q_OBJECT

 public:
  enum Column { MethodCol, BaseCol, RotationCol, ResidualCol, UncertaintyCol, HoldoutCol, MountCol, StatusCol, Columns };

  explicit MethodResultsTable(QWidget* parent = nullptr);

  // Shows these outcomes (an empty list clears the table); the selection is cleared.
  void setOutcomes(const std::vector<MethodOutcome>& outcomes);
  // The selected row, -1 when none.
  int selectedRow() const;
  // Selects the row of that method, when it is listed.
  void selectMethod(core::Method method);

 private:
  std::vector<core::Method> methods_;  // by row
};

}  // namespace pamc::ui
