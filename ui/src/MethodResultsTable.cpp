#include "pamc/ui/MethodResultsTable.h"

#include "pamc/core/Units.h"

#include <QHeaderView>

using pamc::core::kDegPerRad;

namespace pamc::ui {

namespace {

QString mmDeg(double mm, double rad, int mmDigits = 3, int degDigits = 4) {
  return QStringLiteral("%1 mm, %2°").arg(mm, 0, 'f', mmDigits).arg(rad * kDegPerRad, 0, 'f', degDigits);
}

QString rotationText(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d omega = core::logSO3(R);
  const double angle = omega.norm();
  const Eigen::Vector3d axis = angle > 1e-12 ? Eigen::Vector3d(omega / angle) : Eigen::Vector3d::UnitZ();
  return QStringLiteral("%1° about (%2, %3, %4)")
      .arg(angle * kDegPerRad, 0, 'f', 3)
      .arg(axis.x(), 0, 'f', 3)
      .arg(axis.y(), 0, 'f', 3)
      .arg(axis.z(), 0, 'f', 3);
}

}  // namespace

MethodResultsTable::MethodResultsTable(QWidget* parent) : QTableWidget(0, Columns, parent) {
  setObjectName(QStringLiteral("multiPoseResults"));
  setHorizontalHeaderLabels({tr("Method"), tr("Base p (mm)"), tr("Base rotation"), tr("Residual RMS"),
                             tr("Uncertainty (1σ)"), tr("Holdout RMS"), tr("Mount check"), tr("Status")});
  setSelectionBehavior(QAbstractItemView::SelectRows);
  setSelectionMode(QAbstractItemView::SingleSelection);
  setEditTriggers(QAbstractItemView::NoEditTriggers);
  verticalHeader()->setVisible(false);
  horizontalHeader()->setStretchLastSection(true);
  setMinimumHeight(200);
}

void MethodResultsTable::setOutcomes(const std::vector<MethodOutcome>& outcomes) {
  clearContents();
  clearSelection();
  methods_.clear();
  setRowCount(static_cast<int>(outcomes.size()));
  for (int row = 0; row < static_cast<int>(outcomes.size()); ++row) {
    const MethodOutcome& o = outcomes[static_cast<std::size_t>(row)];
    methods_.push_back(o.method);
    const bool recommended = o.method == core::kDefaultMethod;
    QStringList cells(Columns, QStringLiteral("—"));
    cells[MethodCol] = QString::fromUtf8(core::methodName(o.method).data(),
                                         static_cast<int>(core::methodName(o.method).size()));
    if (o.result) {
      const core::CalibrationResult& r = *o.result;
      const Eigen::Vector3d p = r.X_WB.translation();
      cells[BaseCol] = QStringLiteral("%1, %2, %3").arg(p.x(), 0, 'f', 2).arg(p.y(), 0, 'f', 2).arg(p.z(), 0, 'f', 2);
      cells[RotationCol] = rotationText(r.X_WB.linear());
      cells[ResidualCol] = mmDeg(r.residual_position_rms_mm, r.residual_rotation_rms_rad);
      cells[UncertaintyCol] = mmDeg(r.uncertainty_position_mm, r.uncertainty_rotation_rad);
      if (r.holdout)
        cells[HoldoutCol] = tr("%1 (%2 folds)").arg(mmDeg(r.holdout->position_rms_mm, r.holdout->rotation_rms_rad)).arg(r.holdout->folds);
      if (r.mount_check) cells[MountCol] = mmDeg(r.mount_check->position_mm, r.mount_check->rotation_rad);
      QString status = recommended ? tr("recommended") : tr("solved");
      if (!r.outliers.empty()) status += tr(", %n outlier(s)", nullptr, static_cast<int>(r.outliers.size()));
      for (const std::string& w : r.warnings) status += tr("; warning: %1").arg(QString::fromStdString(w));
      cells[StatusCol] = status;
    } else {
      cells[StatusCol] = tr("refused: %1").arg(o.refusal);
    }
    for (int col = 0; col < Columns; ++col) {
      auto* item = new QTableWidgetItem(cells[col]);
      item->setToolTip(cells[col]);
      if (recommended) {
        QFont font = item->font();
        font.setBold(true);
        item->setFont(font);
        item->setBackground(QColor(46, 158, 68, 70));
      } else if (!o.result) {
        item->setForeground(QColor(210, 48, 48));
      }
      setItem(row, col, item);
    }
  }
  resizeColumnsToContents();
}

int MethodResultsTable::selectedRow() const {
  const auto rows = selectionModel()->selectedRows();
  if (rows.isEmpty()) return -1;
  const int row = rows.first().row();
  return row >= 0 && row < static_cast<int>(methods_.size()) ? row : -1;
}

void MethodResultsTable::selectMethod(core::Method method) {
  for (int row = 0; row < static_cast<int>(methods_.size()); ++row)
    if (methods_[static_cast<std::size_t>(row)] == method) selectRow(row);
}

}  // namespace pamc::ui
