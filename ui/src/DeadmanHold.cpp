#include "pamc/ui/DeadmanHold.h"

#include <QApplication>
#include <QFocusEvent>
#include <QKeyEvent>
#include <QTimer>
#include <QWidget>

namespace pamc::ui {

DeadmanHold::DeadmanHold(QWidget* home, std::function<void()> beat, QObject* parent)
    : QObject(parent), home_(home), beat_(std::move(beat)), timer_(new QTimer(this)) {
  timer_->setInterval(kHeartbeatMs);
  timer_->setTimerType(Qt::PreciseTimer);
  connect(timer_, &QTimer::timeout, this, &DeadmanHold::tick);
  connect(qApp, &QGuiApplication::applicationStateChanged, this, [this](Qt::ApplicationState state) {
    if (state != Qt::ApplicationActive && held_) releaseBecause(tr("the application became inactive"));
  });
  qApp->installEventFilter(this);
}

DeadmanHold::~DeadmanHold() { qApp->removeEventFilter(this); }

bool DeadmanHold::press() {
  if (QApplication::activeModalWidget() || QApplication::activePopupWidget()) return false;
  if (held_) return true;
  held_ = true;
  sinceBeat_.start();
  timer_->start();
  emit pressed();
  if (held_ && beat_) beat_();
  return held_;
}

void DeadmanHold::end(const QString& why) {
  if (!held_) return;
  held_ = false;
  timer_->stop();
  emit released(why);
}

void DeadmanHold::cancel() {
  held_ = false;
  timer_->stop();
}

void DeadmanHold::tick() {
  if (!held_) {
    timer_->stop();
    return;
  }
  if (QApplication::activeModalWidget()) return releaseBecause(tr("a dialog is open"));
  const qint64 gap = sinceBeat_.restart();
  if (gap > static_cast<qint64>(timeoutMs_)) {
    // The robot side has let go by itself: a late beat must not look like a hold that never ended.
    return releaseBecause(tr("the app did not respond for %1 ms (dead-man timeout %2 ms): press again")
                              .arg(gap)
                              .arg(timeoutMs_, 0, 'f', 0));
  }
  if (beat_) beat_();
}

bool DeadmanHold::ours(const QWidget* window) const {
  if (!window || !home_) return false;
  const QWidget* main = home_->parentWidget() ? home_->parentWidget()->window() : home_->window();
  return window == main || window == home_->window();
}

bool DeadmanHold::eventFilter(QObject* watched, QEvent* event) {
  auto* target = qobject_cast<QWidget*>(watched);
  switch (event->type()) {
    case QEvent::KeyPress:
    case QEvent::KeyRelease: {
      auto* key = static_cast<QKeyEvent*>(event);
      if (!target || key->key() != Qt::Key_Space) break;
      const bool inHome = ours(target->window());
      if (key->isAutoRepeat()) {
        if (inHome && (held_ || (spaceActive_ && spaceActive_()))) return true;
        break;
      }
      if (event->type() == QEvent::KeyRelease) {
        // A release anywhere lets go (it may reach another window).
        if (!held_) break;
        release();
        return inHome;
      }
      if (inHome && spaceActive_ && spaceActive_()) {
        press();
        return true;
      }
      break;
    }
    case QEvent::Show:
      if (held_ && target && target->isWindow() && (target->isModal() || target->windowType() == Qt::Popup))
        releaseBecause(target->isModal() ? tr("a dialog opened") : tr("a menu opened"));
      break;
    case QEvent::WindowDeactivate:
      if (held_ && ours(target) && !ours(QApplication::activeWindow())) releaseBecause(tr("the window lost focus"));
      break;
    case QEvent::FocusOut:
      if (held_ && target && ours(target->window()) &&
          static_cast<QFocusEvent*>(event)->reason() == Qt::ActiveWindowFocusReason &&
          !ours(QApplication::activeWindow()))
        releaseBecause(tr("the window lost focus"));
      break;
    case QEvent::ApplicationDeactivate:
      if (held_) releaseBecause(tr("the application was deactivated"));
      break;
    default:
      break;
  }
  return QObject::eventFilter(watched, event);
}

}  // namespace pamc::ui
