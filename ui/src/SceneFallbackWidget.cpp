#include "SceneFallbackWidget.h"

#include "pamc/ui/SceneModel.h"

#include <QHeaderView>
#include <QLabel>
#include <QTableWidget>
#include <QTimer>
#include <QVBoxLayout>

#include <cmath>

namespace pamc::ui {
namespace {

void setRow(QTableWidget* table, int row, const QString& item, const Eigen::Vector3d& p_W,
            const QString& note) {
  const QStringList cells = {item, QString::number(p_W.x(), 'f', 1), QString::number(p_W.y(), 'f', 1),
                             QString::number(p_W.z(), 'f', 1), note};
  for (int column = 0; column < cells.size(); ++column) {
    auto* cell = new QTableWidgetItem(cells[column]);
    cell->setFlags(Qt::ItemIsEnabled | Qt::ItemIsSelectable);
    if (column >= 1 && column <= 3) cell->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
    table->setItem(row, column, cell);
  }
}

}  // namespace

SceneFallbackWidget::SceneFallbackWidget(SceneModel* model, const QString& reason, QWidget* parent)
    : QWidget(parent), model_(model) {
  setObjectName(QStringLiteral("SceneViewFallback"));
  auto* layout = new QVBoxLayout(this);
  reason_ = new QLabel(tr("3D view unavailable: %1").arg(reason), this);
  reason_->setObjectName(QStringLiteral("SceneViewFallbackReason"));
  reason_->setWordWrap(true);
  table_ = new QTableWidget(0, 5, this);
  table_->setObjectName(QStringLiteral("SceneViewFallbackTable"));
  table_->setHorizontalHeaderLabels({tr("Item"), tr("x (mm)"), tr("y (mm)"), tr("z (mm)"), tr("Note")});
  table_->verticalHeader()->hide();
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  layout->addWidget(reason_);
  layout->addWidget(table_, 1);

  refreshTimer_ = new QTimer(this);
  refreshTimer_->setSingleShot(true);
  refreshTimer_->setInterval(100);
  connect(refreshTimer_, &QTimer::timeout, this, &SceneFallbackWidget::refreshNow);
  refreshNow();
}

QString SceneFallbackWidget::reason() const { return reason_->text(); }

void SceneFallbackWidget::scheduleRefresh() {
  if (!refreshTimer_->isActive()) refreshTimer_->start();
}

void SceneFallbackWidget::refreshNow() {
  table_->setRowCount(0);
  if (!model_) return;
  const SceneModel& model = *model_;
  int rows = static_cast<int>(model.frames().size() + model.trackedBodies().size());
  const bool hasRobot = !model.robotJointFrames().empty();
  const bool hasGhost = model.ghostFlange().has_value();
  const bool hasClearance = model.clearance().has_value();
  rows += (hasRobot ? 1 : 0) + (hasGhost ? 1 : 0) + (hasClearance ? 1 : 0) + static_cast<int>(model.keepOutBoxes().size());
  table_->setRowCount(rows);
  int row = 0;
  for (const auto& [name, X_WFrame] : model.frames())
    setRow(table_, row++, QString::fromStdString(name), X_WFrame.translation(), tr("frame"));
  for (const auto& [name, body] : model.trackedBodies()) {
    setRow(table_, row++, QString::fromStdString(name), body.X_WBody.translation(),
           body.visible ? tr("tracked body, %n marker(s)", nullptr, static_cast<int>(body.markers_mm.size()))
                        : tr("tracked body, not visible"));
  }
  if (hasRobot) {
    const auto& joints = model.robotJointFrames();
    setRow(table_, row++, tr("robot"), model.X_WB() * joints.back().translation(),
           tr("end of the chain (last of %n joint frames)", nullptr, static_cast<int>(joints.size())));
  }
  if (hasGhost)
    setRow(table_, row++, tr("ghost"), model.X_WB() * model.ghostFlange()->translation(),
           tr("commanded flange"));
  for (const core::KeepOutBox& box : model.keepOutBoxes()) {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& corner : model.keepOutCornersInWorld(box)) centre += corner / 8.0;
    const Eigen::Vector3d size = box.max_mm - box.min_mm;
    setRow(table_, row++, QString::fromStdString(box.name), centre,
           tr("keep-out box given in %1, %2 x %3 x %4 mm")
               .arg(box.frame == core::KeepOutBox::Frame::Base ? QStringLiteral("B") : QStringLiteral("W"))
               .arg(size.x(), 0, 'f', 0)
               .arg(size.y(), 0, 'f', 0)
               .arg(size.z(), 0, 'f', 0));
  }
  if (hasClearance) {
    const core::Clearance& c = model.clearance()->clearance;
    const Eigen::Vector3d at = model.X_WB() * (0.5 * (model.clearance()->first_mm + model.clearance()->second_mm));
    setRow(table_, row++, tr("clearance"), at,
           std::isfinite(c.distance_mm) ? tr("%1 mm: %2").arg(c.distance_mm, 0, 'f', 0).arg(QString::fromStdString(c.between))
                                        : tr("clear"));
  }
  table_->resizeColumnsToContents();
}

}  // namespace pamc::ui
