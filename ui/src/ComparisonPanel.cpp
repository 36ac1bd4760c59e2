#include "pamc/ui/ComparisonPanel.h"

#include "pamc/core/Errors.h"
#include "pamc/core/Formats.h"
#include "pamc/ui/CalibrationStore.h"
#include "pamc/ui/charts/ComparisonCharts.h"

#include <QChart>
#include <QChartView>
#include <QComboBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QTabWidget>
#include <QTableWidget>
#include <QVBoxLayout>

#include <cmath>

namespace pamc::ui {
namespace {

QString cell(const std::optional<core::Spread>& s, double core::Spread::*field) {
  if (!s) return QStringLiteral("\u2013");
  const double v = (*s).*field;
  return std::isfinite(v) ? QString::number(v, 'g', 4) : QStringLiteral("\u2013");
}

QDoubleSpinBox* spin(double lo, double hi, int decimals, double value, const QString& suffix) {
  auto* box = new QDoubleSpinBox;
  box->setRange(lo, hi);
  box->setDecimals(decimals);
  box->setValue(value);
  box->setSuffix(suffix);
  return box;
}

}  // namespace

ComparisonPanel::ComparisonPanel(CalibrationStore* store, QWidget* parent)
    : QDockWidget(tr("Comparison"), parent), store_(store) {
  setObjectName(QStringLiteral("ComparisonPanel"));
  auto* body = new QWidget;
  auto* layout = new QVBoxLayout(body);
  auto* controls = new QHBoxLayout;
  controls->addWidget(new QLabel(tr("Reference:")));
  reference_ = new QComboBox;
  reference_->setObjectName(QStringLiteral("comparisonReference"));
  controls->addWidget(reference_, 1);
  auto* refreshButton = new QPushButton(tr("Refresh"));
  auto* manualButton = new QPushButton(tr("Manual entry\u2026"));
  auto* exportButton = new QPushButton(tr("Export\u2026"));
  controls->addWidget(refreshButton);
  controls->addWidget(manualButton);
  controls->addWidget(exportButton);
  layout->addLayout(controls);
  message_ = new QLabel;
  message_->setWordWrap(true);
  layout->addWidget(message_);

  table_ = new QTableWidget(0, 17);
  table_->setObjectName(QStringLiteral("comparisonTable"));
  table_->setHorizontalHeaderLabels({tr("method"), tr("runs"), tr("ok"), tr("refused"), tr("failed"),
                                     tr("dp mean (mm)"), tr("dp std"), tr("dp CV"), tr("d\u03b8 mean (deg)"),
                                     tr("d\u03b8 std"), tr("d\u03b8 CV"), tr("time mean (s)"), tr("time std"),
                                     tr("time CV"), tr("compute mean (ms)"), tr("compute std"), tr("compute CV")});
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->verticalHeader()->hide();
  tabs_ = new QTabWidget;
  tabs_->addTab(table_, tr("Table"));
  stabilityView_ = new QChartView;
  stabilityView_->setRenderHint(QPainter::Antialiasing);
  deviationView_ = new QChartView;
  deviationView_->setRenderHint(QPainter::Antialiasing);
  tabs_->addTab(stabilityView_, tr("Stability (fig. 8)"));
  tabs_->addTab(deviationView_, tr("Deviation (fig. 9)"));
  layout->addWidget(tabs_, 1);
  setWidget(body);

  connect(refreshButton, &QPushButton::clicked, this, [this] { refresh(); });
  connect(manualButton, &QPushButton::clicked, this, [this] { askManualEntry(); });
  connect(exportButton, &QPushButton::clicked, this, [this] { askExport(); });
  connect(reference_, &QComboBox::activated, this, [this](int index) {
    referenceFile_ = reference_->itemData(index).toString();
    refresh();
  });
  connect(store_, &CalibrationStore::saved, this, [this] { refresh(); });
  connect(this, &QDockWidget::visibilityChanged, this, [this](bool visible) {
    if (visible) refresh();
  });
  refresh();
}

QString ComparisonPanel::message() const { return message_->text(); }

void ComparisonPanel::setReferenceFile(const QString& path) {
  referenceFile_ = path;
  refresh();
}

bool ComparisonPanel::refresh() {
  runs_.clear();
  report_.reset();
  QStringList unreadable;
  const QDir folder(store_->historyFolder());
  const QStringList files = folder.entryList({QStringLiteral("*.json")}, QDir::Files, QDir::Name);
  for (const QString& name : files) {
    try {
      runs_.push_back(core::report::readRun(folder.filePath(name).toStdString()));
    } catch (const std::exception& e) {
      unreadable << QString::fromUtf8(e.what());
    }
  }
  fillReferences();
  QString note = unreadable.isEmpty() ? QString() : tr(" Skipped %n unreadable file(s): ", nullptr, static_cast<int>(unreadable.size())) + unreadable.join(QStringLiteral("; "));
  if (runs_.empty()) {
    message_->setText(tr("No calibration in the history (%1) yet.").arg(store_->historyFolder()) + note);
    showReport();
    return false;
  }
  try {
    core::report::Reference reference;
    if (referenceFile_.isEmpty()) {
      reference = core::report::pamcMeanReference(runs_);
    } else {
      reference = {core::readResult(referenceFile_.toStdString()).X_WB,
                   "reference result " + QFileInfo(referenceFile_).fileName().toStdString()};
    }
    report_ = core::report::compareRuns(runs_, reference);
    message_->setText(tr("%n calibration(s) from the history; reference: %1.", nullptr, static_cast<int>(runs_.size()))
                          .arg(QString::fromStdString(reference.description)) + note);
  } catch (const std::exception& e) {
    message_->setText(QString::fromUtf8(e.what()) + note);
  }
  showReport();
  return report_.has_value();
}

void ComparisonPanel::fillReferences() {
  reference_->clear();
  reference_->addItem(tr("Mean of the PAMC results"), QString());
  for (const auto& run : runs_)
    if (run.result)
      reference_->addItem(QFileInfo(QString::fromStdString(run.source)).fileName(), QString::fromStdString(run.source));
  const int index = reference_->findData(referenceFile_);
  reference_->setCurrentIndex(index >= 0 ? index : 0);
  if (index < 0) referenceFile_.clear();
}

void ComparisonPanel::showReport() {
  table_->setRowCount(0);
  const core::report::ComparisonReport empty;
  const core::report::ComparisonReport& report = report_ ? *report_ : empty;
  table_->setRowCount(static_cast<int>(report.methods.size()));
  for (int row = 0; row < table_->rowCount(); ++row) {
    const auto& m = report.methods[static_cast<std::size_t>(row)];
    QStringList cells{QString::fromStdString(m.group), QString::number(m.runs), QString::number(m.ok),
                      QString::number(m.refused), QString::number(m.failed)};
    for (const auto* s : {&m.dp_mm, &m.dtheta_deg, &m.duration_s, &m.compute_ms})
      cells << cell(*s, &core::Spread::mean) << cell(*s, &core::Spread::std) << cell(*s, &core::Spread::cv);
    for (int c = 0; c < cells.size(); ++c) table_->setItem(row, c, new QTableWidgetItem(cells[c]));
    if (!m.messages.empty()) table_->item(row, 0)->setToolTip(QString::fromStdString(m.messages.front()));
  }
  table_->resizeColumnsToContents();
  // The view owns the chart it is given and releases (does not delete) the one it had.
  for (auto [view, chart] : {std::pair{stabilityView_, makeStabilityChart(report).release()},
                             std::pair{deviationView_, makeDeviationChart(report).release()}}) {
    QChart* previous = view->chart();
    view->setChart(chart);
    delete previous;
  }
}

bool ComparisonPanel::exportCsv(const QString& path, QString* error) const {
  if (!report_) {
    if (error) *error = tr("No report to export: %1").arg(message());
    return false;
  }
  try {
    core::writeFileAtomically(path.toStdString(), core::report::reportCsv(*report_));
    return true;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return false;
  }
}

bool ComparisonPanel::exportPng(int which, const QString& path, QString* error) const {
  if (!report_ || (which != 8 && which != 9)) {
    if (error) *error = report_ ? tr("No figure %1 (8 or 9)").arg(which) : tr("No report to export: %1").arg(message());
    return false;
  }
  const auto chart = which == 8 ? makeStabilityChart(*report_) : makeDeviationChart(*report_);
  const QByteArray png = chartToPng(*chart);
  try {
    if (png.isEmpty()) throw std::runtime_error("the chart could not be encoded as PNG");
    core::writeFileAtomically(path.toStdString(), png.toStdString());
    return true;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return false;
  }
}

bool ComparisonPanel::addManual(const core::report::ManualEntry& entry, QString* error) {
  try {
    const QString path = store_->save(core::report::manualResult(entry), error);
    if (path.isEmpty()) return false;
    refresh();
    return true;
  } catch (const core::InputError& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return false;
  }
}

void ComparisonPanel::askManualEntry() {
  QDialog dialog(this);
  dialog.setWindowTitle(tr("Manual calibration"));
  auto* form = new QFormLayout(&dialog);
  form->addRow(new QLabel(tr("The robot base B measured by hand in the reference W. Rotation as the studio shows "
                             "it: an angle in degrees about an axis (x, y, z).")));
  QDoubleSpinBox* p[3];
  QDoubleSpinBox* a[3];
  for (int k = 0; k < 3; ++k) p[k] = spin(-1e5, 1e5, 2, 0.0, tr(" mm"));
  for (int k = 0; k < 3; ++k) a[k] = spin(-1.0, 1.0, 3, k == 2 ? 1.0 : 0.0, QString());
  auto* angle = spin(-360.0, 360.0, 3, 0.0, tr("\u00b0"));
  auto* tolMm = spin(0.0, 1e4, 2, 2.0, tr(" mm"));
  auto* tolDeg = spin(0.0, 180.0, 3, 1.0, tr("\u00b0"));
  auto* seconds = spin(0.0, 1e5, 1, 0.0, tr(" s"));
  form->addRow(tr("Position x, y, z (mm)"), [&] {
    auto* row = new QWidget;
    auto* h = new QHBoxLayout(row);
    for (auto* b : p) h->addWidget(b);
    return row;
  }());
  form->addRow(tr("Rotation angle (deg)"), angle);
  form->addRow(tr("about axis x, y, z"), [&] {
    auto* row = new QWidget;
    auto* h = new QHBoxLayout(row);
    for (auto* b : a) h->addWidget(b);
    return row;
  }());
  form->addRow(tr("Tolerance, position (1 sigma)"), tolMm);
  form->addRow(tr("Tolerance, rotation (1 sigma)"), tolDeg);
  form->addRow(tr("Time taken (0: not recorded)"), seconds);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Save | QDialogButtonBox::Cancel);
  form->addRow(buttons);
  connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
  if (dialog.exec() != QDialog::Accepted) return;
  core::report::ManualEntry entry;
  for (int k = 0; k < 3; ++k) entry.position_mm[k] = p[k]->value(), entry.axis[k] = a[k]->value();
  entry.angle_deg = angle->value();
  entry.tolerance_mm = tolMm->value();
  entry.tolerance_deg = tolDeg->value();
  if (seconds->value() > 0.0) entry.duration_s = seconds->value();
  QString error;
  if (!addManual(entry, &error)) QMessageBox::warning(this, tr("Manual calibration"), error);
}

void ComparisonPanel::askExport() {
  const QString folder = QFileDialog::getExistingDirectory(this, tr("Export the comparison to a folder"));
  if (folder.isEmpty()) return;
  const QDir dir(folder);
  QString error;
  if (!exportCsv(dir.filePath(QStringLiteral("report.csv")), &error) ||
      !exportPng(8, dir.filePath(QStringLiteral("fig8.png")), &error) ||
      !exportPng(9, dir.filePath(QStringLiteral("fig9.png")), &error))
    QMessageBox::warning(this, tr("Export"), error);
}

}  // namespace pamc::ui
