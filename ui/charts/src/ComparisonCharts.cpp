#include "pamc/ui/charts/ComparisonCharts.h"

#include <QBarCategoryAxis>
#include <QBarSeries>
#include <QBarSet>
#include <QBuffer>
#include <QCategoryAxis>
#include <QChart>
#include <QCoreApplication>
#include <QGraphicsScene>
#include <QLineSeries>
#include <QPainter>
#include <QPolarChart>
#include <QValueAxis>

#include <algorithm>
#include <cmath>

namespace pamc::ui {
namespace {

using core::report::ComparisonReport;
using core::report::MethodSummary;

double valueOr0(const std::optional<core::Spread>& s, double core::Spread::*field) {
  if (!s) return 0.0;
  const double v = (*s).*field;
  return std::isfinite(v) ? v : 0.0;
}

QColor colourOf(std::size_t i, std::size_t n) {
  return QColor::fromHsv(static_cast<int>(360.0 * static_cast<double>(i) / static_cast<double>(std::max<std::size_t>(n, 1))) % 360,
                         210, 200);
}

QString axisTitle(const QString& what, double largest, const QString& unit) {
  return QStringLiteral("%1 (1 = %2%3)").arg(what).arg(largest, 0, 'g', 3).arg(unit);
}

}  // namespace

std::unique_ptr<QChart> makeStabilityChart(const ComparisonReport& report) {
  auto chart = std::make_unique<QPolarChart>();
  chart->setTitle(QStringLiteral("Stability and time per method (smaller is better; cf. the paper's figure 8)"));
  std::vector<const MethodSummary*> shown;
  double max_cv_dp = 0.0, max_cv_dtheta = 0.0, max_time = 0.0;
  for (const MethodSummary& m : report.methods) {
    if (m.ok == 0) continue;
    shown.push_back(&m);
    max_cv_dp = std::max(max_cv_dp, valueOr0(m.dp_mm, &core::Spread::cv));
    max_cv_dtheta = std::max(max_cv_dtheta, valueOr0(m.dtheta_deg, &core::Spread::cv));
    max_time = std::max(max_time, valueOr0(m.duration_s, &core::Spread::mean));
  }
  auto* angular = new QCategoryAxis;
  angular->setRange(0.0, 360.0);
  angular->setLabelsPosition(QCategoryAxis::AxisLabelsPositionOnValue);
  angular->append(axisTitle(QStringLiteral("CV of d\u03b8"), max_cv_dtheta, QString()), 120.0);
  angular->append(axisTitle(QStringLiteral("mean time"), max_time, QStringLiteral(" s")), 240.0);
  angular->append(axisTitle(QStringLiteral("CV of dp"), max_cv_dp, QString()), 360.0);
  auto* radial = new QValueAxis;
  radial->setRange(0.0, 1.0);
  radial->setTickCount(6);
  radial->setLabelFormat(QStringLiteral("%.1f"));
  chart->addAxis(angular, QPolarChart::PolarOrientationAngular);
  chart->addAxis(radial, QPolarChart::PolarOrientationRadial);
  const auto scaled = [](double v, double largest) { return largest > 0.0 ? v / largest : 0.0; };
  for (std::size_t i = 0; i < shown.size(); ++i) {
    const MethodSummary& m = *shown[i];
    const double a = scaled(valueOr0(m.dp_mm, &core::Spread::cv), max_cv_dp);
    const double b = scaled(valueOr0(m.dtheta_deg, &core::Spread::cv), max_cv_dtheta);
    const double c = scaled(valueOr0(m.duration_s, &core::Spread::mean), max_time);
    auto* polygon = new QLineSeries;
    QString name = QString::fromStdString(m.group);
    if (!m.duration_s) name += QStringLiteral(" (no time recorded)");
    polygon->setName(name);
    polygon->append({{0.0, a}, {120.0, b}, {240.0, c}, {360.0, a}});
    QPen pen(colourOf(i, shown.size()));
    pen.setWidthF(2.5);
    polygon->setPen(pen);
    polygon->setPointsVisible(true);
    chart->addSeries(polygon);
    polygon->attachAxis(angular);
    polygon->attachAxis(radial);
  }
  chart->legend()->setAlignment(Qt::AlignRight);
  return chart;
}

std::unique_ptr<QChart> makeDeviationChart(const ComparisonReport& report) {
  auto chart = std::make_unique<QChart>();
  chart->setTitle(QStringLiteral("Mean deviation from the reference: %1 (cf. the paper's figure 9)")
                      .arg(QString::fromStdString(report.reference.description)));
  auto* dp = new QBarSet(QStringLiteral("mean dp (mm), eq. 6"));
  auto* dtheta = new QBarSet(QStringLiteral("mean d\u03b8 (deg), eq. 7"));
  QStringList categories;
  double largest = 0.0;
  for (const MethodSummary& m : report.methods) {
    QString label = QString::fromStdString(m.group);
    if (m.ok == 0) label += QStringLiteral(" [%1 refused, %2 failed]").arg(m.refused).arg(m.failed);
    else if (m.refused + m.failed > 0) label += QStringLiteral(" [%1/%2 ok]").arg(m.ok).arg(m.runs);
    categories << label;
    const double a = valueOr0(m.dp_mm, &core::Spread::mean), b = valueOr0(m.dtheta_deg, &core::Spread::mean);
    *dp << a;
    *dtheta << b;
    largest = std::max({largest, a, b});
  }
  dp->setLabelColor(Qt::black);
  dtheta->setLabelColor(Qt::black);
  auto* series = new QBarSeries;
  series->append(dp);
  series->append(dtheta);
  series->setLabelsVisible(true);
  series->setLabelsPrecision(3);
  series->setLabelsAngle(-90.0);
  series->setLabelsPosition(QAbstractBarSeries::LabelsOutsideEnd);
  chart->addSeries(series);
  auto* x = new QBarCategoryAxis;
  x->append(categories);
  x->setLabelsAngle(-60);
  auto* y = new QValueAxis;
  y->setTitleText(QStringLiteral("mean deviation (mm | deg)"));
  y->setRange(0.0, largest > 0.0 ? largest * 1.2 : 1.0);
  chart->addAxis(x, Qt::AlignBottom);
  chart->addAxis(y, Qt::AlignLeft);
  series->attachAxis(x);
  series->attachAxis(y);
  chart->legend()->setAlignment(Qt::AlignTop);
  return chart;
}

QImage renderChart(QChart& chart, QSize size) {
  QGraphicsScene scene;
  QGraphicsScene* previous = chart.scene();
  if (previous) previous->removeItem(&chart);
  scene.addItem(&chart);
  chart.setPos(0.0, 0.0);
  chart.resize(QSizeF(size));
  scene.setSceneRect(QRectF(QPointF(0.0, 0.0), QSizeF(size)));
  QCoreApplication::sendPostedEvents();  // the chart lays itself out on posted events
  QImage image(size, QImage::Format_ARGB32_Premultiplied);
  image.fill(Qt::white);
  {
    QPainter painter(&image);
    painter.setRenderHint(QPainter::Antialiasing);
    scene.render(&painter, QRectF(image.rect()), scene.sceneRect());
  }
  scene.removeItem(&chart);
  if (previous) previous->addItem(&chart);
  return image;
}

QByteArray chartToPng(QChart& chart, QSize size) {
  const QImage image = renderChart(chart, size);
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  if (!image.save(&buffer, "PNG")) return {};
  return bytes;
}

}  // namespace pamc::ui
