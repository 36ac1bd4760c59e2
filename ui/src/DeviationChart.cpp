#include "pamc/ui/DeviationChart.h"

#include "pamc/ui/CalibrationStore.h"
#include "pamc/ui/DeviceSession.h"
#include "pamc/ui/Theme.h"

#include "RobotPose.h"

#include <QChart>
#include <QChartView>
#include <QElapsedTimer>
#include <QEvent>
#include <QLabel>
#include <QLineSeries>
#include <QPen>
#include <QTimer>
#include <QVBoxLayout>
#include <QValueAxis>

#include <algorithm>
#include <vector>
#include <numbers>
#include "pamc/core/Units.h"

using pamc::core::kDegPerRad;

namespace pamc::ui {

namespace {
}

struct DeviationChart::Impl {
  QChart* chart = new QChart;
  QLineSeries* position = new QLineSeries;
  QLineSeries* rotation = new QLineSeries;
  QLineSeries* positionLimit = new QLineSeries;
  QLineSeries* rotationLimit = new QLineSeries;
  QValueAxis* time = new QValueAxis;
  QValueAxis* mm = new QValueAxis;
  QValueAxis* deg = new QValueAxis;
  QElapsedTimer clock;
  double positionThreshold = 0.0, rotationThreshold = 0.0;

  void trim(double now) {
    for (QLineSeries* s : {position, rotation}) {
      int old = 0;
      while (old < s->count() && s->at(old).x() < now - kWindowS) ++old;
      if (old > 0) s->removePoints(0, old);
    }
  }

  void rescale(double now) {
    const double t0 = std::max(0.0, now - kWindowS);
    time->setRange(t0, std::max(t0 + kWindowS, now));
    positionLimit->replace({QPointF(t0, positionThreshold), QPointF(t0 + kWindowS * 2, positionThreshold)});
    rotationLimit->replace({QPointF(t0, rotationThreshold), QPointF(t0 + kWindowS * 2, rotationThreshold)});
    // The two threshold lines at different heights (2/3 and 2/5 of the plot), so both stay visible.
    double top = positionThreshold * 1.5, topDeg = rotationThreshold * 2.5;
    for (const QPointF& p : position->points()) top = std::max(top, p.y() * 1.1);
    for (const QPointF& p : rotation->points()) topDeg = std::max(topDeg, p.y() * 1.1);
    mm->setRange(0.0, top);
    deg->setRange(0.0, topDeg);
  }
};

DeviationChart::DeviationChart(DeviceSession* session, CalibrationStore* store,
                               std::function<core::StudioConfig()> config, QWidget* parent)
    : QDockWidget(tr("Live deviation"), parent),
      session_(session),
      store_(store),
      config_(std::move(config)),
      d(std::make_unique<Impl>()),
      timer_(new QTimer(this)) {
  setObjectName(QStringLiteral("DeviationChart"));
  auto* body = new QWidget(this);
  auto* layout = new QVBoxLayout(body);
  layout->setContentsMargins(2, 2, 2, 2);

  d->position->setName(tr("dp"));
  d->position->setObjectName(QStringLiteral("deviationPosition"));
  d->rotation->setName(tr("dθ"));
  d->rotation->setObjectName(QStringLiteral("deviationRotation"));
  d->positionLimit->setName(tr("dp limit"));
  d->positionLimit->setObjectName(QStringLiteral("deviationPositionThreshold"));
  d->rotationLimit->setName(tr("dθ limit"));
  d->rotationLimit->setObjectName(QStringLiteral("deviationRotationThreshold"));
  d->position->setPen(QPen(QColor(60, 140, 230), 2));
  d->rotation->setPen(QPen(QColor(230, 140, 40), 2));
  d->positionLimit->setPen(QPen(QColor(60, 140, 230), 1.5, Qt::DashLine));
  d->rotationLimit->setPen(QPen(QColor(230, 140, 40), 1.5, Qt::DashLine));

  d->time->setTitleText(tr("time (s)"));
  d->time->setLabelFormat(QStringLiteral("%.0f"));
  d->time->setTickCount(7);
  d->mm->setLabelFormat(QStringLiteral("%.1f"));
  d->deg->setLabelFormat(QStringLiteral("%.2f"));
  d->mm->setTitleText(tr("dp (mm, eq. 6)"));
  d->deg->setTitleText(tr("dθ (°, eq. 7)"));
  d->chart->addAxis(d->time, Qt::AlignBottom);
  d->chart->addAxis(d->mm, Qt::AlignLeft);
  d->chart->addAxis(d->deg, Qt::AlignRight);
  for (QLineSeries* s : {d->position, d->positionLimit}) {
    d->chart->addSeries(s);
    s->attachAxis(d->time);
    s->attachAxis(d->mm);
  }
  for (QLineSeries* s : {d->rotation, d->rotationLimit}) {
    d->chart->addSeries(s);
    s->attachAxis(d->time);
    s->attachAxis(d->deg);
  }
  d->chart->legend()->setAlignment(Qt::AlignTop);
  d->chart->setMargins(QMargins(2, 2, 2, 2));
  auto* view = new QChartView(d->chart, body);
  view->setObjectName(QStringLiteral("deviationChartView"));
  view->setRenderHint(QPainter::Antialiasing);
  view->setMinimumSize(260, 150);
  layout->addWidget(view, 1);
  status_ = new QLabel(body);
  status_->setObjectName(QStringLiteral("deviationStatus"));
  status_->setWordWrap(true);
  layout->addWidget(status_);
  setWidget(body);
  styleChart(*d->chart, palette());

  d->clock.start();
  const core::StudioConfig initial = config_();
  d->positionThreshold = initial.safety.drift_position_mm;
  d->rotationThreshold = initial.safety.drift_rotation_deg;
  d->rescale(0.0);
  setStatus(tr("No calibration active: nothing to compare."));
  connect(store_, &CalibrationStore::activeChanged, this, &DeviationChart::clear);
  timer_->setInterval(kIntervalMs);
  connect(timer_, &QTimer::timeout, this, &DeviationChart::sample);
  timer_->start();
}

DeviationChart::~DeviationChart() = default;

int DeviationChart::pointCount() const { return d->position->count(); }
double DeviationChart::positionThresholdMm() const { return d->positionThreshold; }
double DeviationChart::rotationThresholdDeg() const { return d->rotationThreshold; }
QString DeviationChart::statusText() const { return status_->text(); }
QChart* DeviationChart::chart() const { return d->chart; }

void DeviationChart::changeEvent(QEvent* event) {
  QDockWidget::changeEvent(event);
  // The chart is drawn on a graphics scene: it follows a new palette (theme) only when told.
  if (event->type() == QEvent::PaletteChange || event->type() == QEvent::ApplicationPaletteChange)
    styleChart(*d->chart, palette());
}

void DeviationChart::setStatus(const QString& text, std::optional<Signal> colour) {
  const QString sheet = colour ? QStringLiteral("color: %1;").arg(signalColourName(*colour, palette())) : QString();
  if (status_->styleSheet() != sheet) status_->setStyleSheet(sheet);
  status_->setText(text);
}

void DeviationChart::clear() {
  d->position->clear();
  d->rotation->clear();
  latest_.reset();
  lastSequence_ = session_->lastSequence();
}

void DeviationChart::sample() {
  const core::StudioConfig config = config_();
  d->positionThreshold = config.safety.drift_position_mm;
  d->rotationThreshold = config.safety.drift_rotation_deg;
  const double now = static_cast<double>(d->clock.elapsed()) / 1000.0;
  const auto frames = session_->framesSince(lastSequence_);
  if (!frames.empty()) lastSequence_ = frames.back().sequence;
  d->trim(now);
  d->rescale(now);
  if (!store_->active()) return setStatus(tr("No calibration active: nothing to compare."));
  if (!config.drift_body) return setStatus(tr("No drift body in the studio configuration."));
  const auto state = session_->latestRobotState();
  if (!state) return setStatus(tr("No robot state: nothing to predict the body from."), Signal::Warning);
  const std::optional<core::Pose> X_BF = flangeInBase(*state, config);
  if (!X_BF) return setStatus(tr("The robot state has no flange pose and its joints do not fit the model."), Signal::Warning);
  const core::Pose X_WM_predicted = store_->active()->result.X_WB * *X_BF * config.X_F_drift.value_or(config.X_FTc);
  // The mean pose of the tick's frames: W's rotation noise, times the lever to the body, would
  // otherwise show as a millimetre of jitter per frame.
  std::vector<core::Pose> seen;
  for (const SequencedFrame& f : frames)
    if (const auto X_WM = devices::bodyInReference(f.frame, *config.drift_body, config.reference_body))
      seen.push_back(*X_WM);
  const QString body = QString::fromStdString(*config.drift_body);
  if (seen.empty()) return setStatus(tr("\"%1\" or the reference W not in sight.").arg(body), Signal::Warning);
  latest_ = core::deviationBetween(core::poseMean(seen), X_WM_predicted);
  d->position->append(now, latest_->position_mm);
  d->rotation->append(now, latest_->rotation_rad * kDegPerRad);
  d->rescale(now);
  const bool over = latest_->position_mm > d->positionThreshold || latest_->rotation_rad * kDegPerRad > d->rotationThreshold;
  const QString text = tr("\"%1\": dp = %2 mm, dθ = %3° (thresholds %4 mm, %5°)%6")
                           .arg(body)
                           .arg(latest_->position_mm, 0, 'f', 2)
                           .arg(latest_->rotation_rad * kDegPerRad, 0, 'f', 3)
                           .arg(d->positionThreshold, 0, 'f', 1)
                           .arg(d->rotationThreshold, 0, 'f', 1)
                           .arg(over ? tr(": ABOVE THRESHOLD, the calibration does not hold") : QString());
  setStatus(text, over ? std::optional(Signal::Danger) : std::nullopt);
}

}  // namespace pamc::ui
