#pragma once
// The comparison report's two figures as Qt Charts, in the spirit of the paper's:
//  - figure 8 ("stability"): a radar chart, one closed polygon per method over three axes, CV of
//    dp, CV of dtheta and the mean operator time; each axis is scaled to the largest value of any
//    method on it, so the smaller the polygon the better (the axis titles give the scale);
//  - figure 9 ("deviation"): bars of the mean dp (mm) and mean dtheta (deg) per method against
//    the report's reference, with methods that never produced a result named as refused.
// The studio's comparison page shows them in QChartViews; pamc-cli renders them to PNG.
//
// Usage: std::unique_ptr<QChart> chart = makeStabilityChart(report);
//        QByteArray png = chartToPng(*chart, QSize(1400, 900));
// GUI thread only (a QApplication must exist).

#include "pamc/core/report/ComparisonReport.h"

#include <QByteArray>
#include <QImage>
#include <QSize>

#include <memory>

QT_BEGIN_NAMESPACE
class QChart;
QT_END_NAMESPACE

namespace pamc::ui {

inline constexpr QSize kFigureSize{1400, 900};

std::unique_ptr<QChart> makeStabilityChart(const core::report::ComparisonReport& report);
std::unique_ptr<QChart> makeDeviationChart(const core::report::ComparisonReport& report);

// Draws the chart at the size on a white background (the chart is resized to it).
QImage renderChart(QChart& chart, QSize size = kFigureSize);
// The same, encoded as PNG; empty if encoding fails.
QByteArray chartToPng(QChart& chart, QSize size = kFigureSize);

}  // namespace pamc::ui
