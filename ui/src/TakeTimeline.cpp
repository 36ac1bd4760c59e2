#include "pamc/ui/TakeTimeline.h"

#include "pamc/ui/Theme.h"

#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>

#include <algorithm>
#include <cmath>

namespace pamc::ui {

namespace {

constexpr int kMargin = 10;  // left and right, room for the handle and the labels
// Where the bar lies vertically: ticks above it, the scale's labels under it.
constexpr int kTop = 16, kBarHeight = 14, kLabels = 16;

// A scale step of 1, 2 or 5 times a power of ten that puts labels at least minGap px apart.
double scaleStep(double duration_s, int width_px, int minGap_px) {
  const double seconds = duration_s * minGap_px / std::max(1, width_px);
  const double power = std::pow(10.0, std::floor(std::log10(std::max(seconds, 1e-3))));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * power >= seconds) return m * power;
  return 10.0 * power;
}

}  // namespace

TakeTimeline::TakeTimeline(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("takeTimeline"));
  setMouseTracking(false);
  setToolTip(tr("Drag along the take to see the robot's posture at that time as a ghost in the 3D view"));
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
}

QSize TakeTimeline::sizeHint() const { return {360, kTop + kBarHeight + kLabels + 6}; }
QSize TakeTimeline::minimumSizeHint() const { return {160, kTop + kBarHeight + kLabels + 6}; }

QRect TakeTimeline::bar() const { return {kMargin, kTop, std::max(1, width() - 2 * kMargin), kBarHeight}; }

double TakeTimeline::timeAt(int x) const {
  if (duration_ <= 0.0) return 0.0;
  const QRect b = bar();
  return std::clamp(static_cast<double>(x - b.left()) / b.width(), 0.0, 1.0) * duration_;
}

int TakeTimeline::xAt(double t_s) const {
  const QRect b = bar();
  if (duration_ <= 0.0) return b.left();
  return b.left() + static_cast<int>(std::lround(std::clamp(t_s / duration_, 0.0, 1.0) * b.width()));
}

void TakeTimeline::setTake(double duration_s, std::vector<double> ticks_s) {
  duration_ = std::isfinite(duration_s) && duration_s > 0.0 ? duration_s : 0.0;
  ticks_ = duration_ > 0.0 ? std::move(ticks_s) : std::vector<double>{};
  playhead_.reset();
  dragging_ = false;
  const bool hadScrub = scrub_.has_value();
  scrub_.reset();
  setCursor(duration_ > 0.0 ? Qt::SizeHorCursor : Qt::ArrowCursor);
  update();
  if (hadScrub) emit scrubCleared();
}

void TakeTimeline::setScrubTime(std::optional<double> t_s) {
  if (!t_s || duration_ <= 0.0 || !std::isfinite(*t_s)) {
    if (!scrub_) return;
    scrub_.reset();
    update();
    emit scrubCleared();
    return;
  }
  scrub_ = std::clamp(*t_s, 0.0, duration_);
  update();
  emit scrubbed(*scrub_);
}

void TakeTimeline::setPlayhead(std::optional<double> t_s) {
  if (t_s && duration_ > 0.0) t_s = std::clamp(*t_s, 0.0, duration_);
  else t_s.reset();
  if (t_s == playhead_) return;
  playhead_ = t_s;
  update();
}

void TakeTimeline::mousePressEvent(QMouseEvent* event) {
  if (event->button() != Qt::LeftButton || duration_ <= 0.0) return QWidget::mousePressEvent(event);
  dragging_ = true;
  setScrubTime(timeAt(static_cast<int>(event->position().x())));
}

void TakeTimeline::mouseMoveEvent(QMouseEvent* event) {
  if (dragging_) setScrubTime(timeAt(static_cast<int>(event->position().x())));
  QWidget::mouseMoveEvent(event);
}

void TakeTimeline::mouseReleaseEvent(QMouseEvent* event) {
  if (event->button() == Qt::LeftButton) dragging_ = false;
  QWidget::mouseReleaseEvent(event);
}

void TakeTimeline::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  const QPalette& pal = palette();
  const QRect b = bar();
  p.setPen(QPen(pal.color(QPalette::Mid), 1));
  p.setBrush(pal.color(QPalette::Base));
  p.drawRoundedRect(b, 3, 3);
  if (duration_ <= 0.0) {
    p.setPen(pal.color(QPalette::PlaceholderText));
    p.drawText(b, Qt::AlignCenter, tr("no take selected"));
    return;
  }
  // The take's span, filled.
  QColor span = signalColour(Signal::Info, pal);
  span.setAlpha(70);
  p.fillRect(b.adjusted(1, 1, -1, -1), span);

  // The seconds scale under the bar.
  const double step = scaleStep(duration_, b.width(), 48);
  QFont small = font();
  small.setPointSizeF(std::max(6.5, small.pointSizeF() * 0.85));
  p.setFont(small);
  p.setPen(pal.color(QPalette::WindowText));
  for (int i = 0; i * step <= duration_ + 1e-9; ++i) {
    const double t = i * step;
    const int x = xAt(t);
    p.drawLine(x, b.bottom() + 1, x, b.bottom() + 4);
    const QString label = step < 1.0 ? QString::number(t, 'f', step < 0.1 ? 2 : 1) : QString::number(t, 'f', 0);
    const QRect text(x - 24, b.bottom() + 4, 48, kLabels);
    p.drawText(text, Qt::AlignHCenter | Qt::AlignTop, label + (i == 0 ? QStringLiteral(" s") : QString()));
  }

  // The points: tall ticks for a few (keyframes), short faint ones when dense (a recording).
  const bool dense = static_cast<int>(ticks_.size()) * 4 > b.width();
  QColor tick = signalColour(Signal::Info, pal);
  if (dense) tick.setAlpha(90);
  p.setPen(QPen(tick, dense ? 1.0 : 2.0));
  for (double t : ticks_) {
    const int x = xAt(t);
    if (dense) {
      p.drawLine(x, b.top() + 3, x, b.bottom() - 3);
    } else {
      p.drawLine(x, b.top() - 7, x, b.bottom());
      p.setBrush(tick);
      p.drawEllipse(QPointF(x, b.top() - 8), 3.0, 3.0);
    }
  }

  // The playhead of a play.
  if (playhead_) {
    const int x = xAt(*playhead_);
    p.setPen(QPen(signalColour(Signal::Good, pal), 2.5));
    p.drawLine(x, b.top() - 2, x, b.bottom() + 2);
  }
  // The scrub handle with its time.
  if (scrub_) {
    const int x = xAt(*scrub_);
    const QColor handle(255, 170, 40);  // the ghost's colour in the 3D view (SceneStyle)
    p.setPen(QPen(handle, 2.0));
    p.drawLine(x, 0, x, b.bottom() + 2);
    QPainterPath knob;
    knob.moveTo(x - 5, 0);
    knob.lineTo(x + 5, 0);
    knob.lineTo(x, 7);
    knob.closeSubpath();
    p.fillPath(knob, handle);
    p.setPen(handle);
    const QString label = QStringLiteral("%1 s").arg(*scrub_, 0, 'f', 2);
    const int w = p.fontMetrics().horizontalAdvance(label) + 6;
    const int left = std::clamp(x + 7, 0, std::max(0, width() - w));
    p.drawText(QRect(left == x + 7 ? left : x - 7 - w, 0, w, kTop - 2), Qt::AlignVCenter | Qt::AlignLeft, label);
  }
}

}  // namespace pamc::ui
