#include "pamc/ui/TeleopPanel.h"

#include "pamc/ui/CalibrationStore.h"
#include "pamc/ui/DeviceSession.h"
#include "pamc/ui/Theme.h"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDateTime>
#include <QFileInfo>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QKeyEvent>
#include <QLabel>
#include <QListWidget>
#include <QProgressBar>
#include <QPushButton>
#include <QTimer>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>
#include <exception>
#include <optional>

namespace pamc::ui {

namespace {

Signal stateSignal(core::TeleopState state) {
  switch (state) {
    case core::TeleopState::Disabled: return Signal::Neutral;
    case core::TeleopState::Armed: return Signal::Warning;
    case core::TeleopState::Aligning: return Signal::Info;
    case core::TeleopState::Engaged: return Signal::Good;
    case core::TeleopState::Halted: return Signal::Danger;
  }
  return Signal::Neutral;
}

QProgressBar* usageBar(QWidget* parent, const QString& objectName) {
  auto* bar = new QProgressBar(parent);
  bar->setObjectName(objectName);
  bar->setRange(0, 100);
  bar->setValue(0);
  bar->setFormat(QStringLiteral("%p%"));
  return bar;
}

void setUsage(QProgressBar* bar, double fraction) {
  const int percent = std::isfinite(fraction) ? static_cast<int>(std::lround(std::clamp(fraction, 0.0, 1.0) * 100)) : 0;
  bar->setValue(percent);
  // Restyling repolishes the widget: only when the colour changes.
  const QString sheet =
      percent >= 90
          ? QStringLiteral("QProgressBar::chunk { background: %1; }").arg(signalColourName(Signal::Danger, bar->palette()))
          : QString();
  if (bar->styleSheet() != sheet) bar->setStyleSheet(sheet);
}

}  // namespace

TeleopPanel::TeleopPanel(DeviceSession* session, CalibrationStore* store, std::function<core::StudioConfig()> config,
                         QWidget* parent)
    : QDockWidget(tr("Teleoperation"), parent),
      session_(session),
      store_(store),
      config_(std::move(config)),
      hold_(new DeadmanHold(this, [this] {
        if (loop_) loop_->heartbeat();
      }, this)),
      timer_(new QTimer(this)) {
  setObjectName(QStringLiteral("TeleopPanel"));
  auto* body = new QWidget(this);
  auto* grid = new QGridLayout(body);

  // Column 0: state and controls.
  auto* controls = new QVBoxLayout;
  state_ = new QLabel(body);
  state_->setObjectName(QStringLiteral("teleopState"));
  state_->setWordWrap(true);
  state_->setMinimumWidth(200);
  controls->addWidget(state_);
  notice_ = new QLabel(body);
  notice_->setObjectName(QStringLiteral("teleopNotice"));
  notice_->setWordWrap(true);
  controls->addWidget(notice_);
  blocker_ = new QLabel(body);
  blocker_->setObjectName(QStringLiteral("teleopEngageBlocker"));
  blocker_->setWordWrap(true);
  blocker_->hide();
  controls->addWidget(blocker_);

  auto* form = new QFormLayout;
  mode_ = new QComboBox(body);
  mode_->setObjectName(QStringLiteral("teleopMode"));
  mode_->addItem(tr("Relative (clutch)"), static_cast<int>(core::TeleopMode::Relative));
  mode_->addItem(tr("Aligned (absolute attitude)"), static_cast<int>(core::TeleopMode::Aligned));
  const core::StudioConfig initial = config_();
  mode_->setCurrentIndex(initial.teleop_mode == core::TeleopMode::Aligned ? 1 : 0);
  scale_ = new QDoubleSpinBox(body);
  scale_->setObjectName(QStringLiteral("teleopScale"));
  scale_->setRange(0.05, 2.0);
  scale_->setSingleStep(0.05);
  scale_->setDecimals(2);
  scale_->setValue(std::clamp(initial.translation_scale, 0.05, 2.0));
  scale_->setToolTip(tr("Robot camera motion per millimetre of gripper motion"));
  form->addRow(tr("Mode"), mode_);
  form->addRow(tr("Scale"), scale_);
  controls->addLayout(form);
  reduced_ = new QCheckBox(tr("Reduced speed (camera at most %1 mm/s)").arg(initial.safety.reduced_speed_mm_s, 0, 'f', 0),
                           body);
  reduced_->setObjectName(QStringLiteral("teleopReducedSpeed"));
  reduced_->setChecked(true);  // on at the first engagement after connecting
  reduced_->setFocusPolicy(Qt::NoFocus);  // Space is the dead-man, never a toggle
  controls->addWidget(reduced_);

  arm_ = new QPushButton(tr("Arm"), body);
  arm_->setObjectName(QStringLiteral("teleopArm"));
  engage_ = new QPushButton(tr("Hold to engage (Space)"), body);
  engage_->setObjectName(QStringLiteral("teleopEngage"));
  engage_->setMinimumHeight(44);
  engage_->setFocusPolicy(Qt::NoFocus);  // Space is the dead-man, never a click on a focused button
  confirm_ = new QPushButton(tr("Confirm alignment"), body);
  confirm_->setObjectName(QStringLiteral("teleopConfirmAlignment"));
  // Arm and Confirm share a row (a laptop screen's bottom dock is short); engage stays large.
  auto* armRow = new QHBoxLayout;
  armRow->addWidget(arm_, 1);
  armRow->addWidget(confirm_, 1);
  controls->addLayout(armRow);
  controls->addWidget(engage_);
  controls->addStretch(1);
  grid->addLayout(controls, 0, 0);

  // Column 1: limit usage.
  auto* usage = new QFormLayout;
  linear_ = usageBar(body, QStringLiteral("usageLinear"));
  angular_ = usageBar(body, QStringLiteral("usageAngular"));
  jointSpeed_ = usageBar(body, QStringLiteral("usageJointSpeed"));
  jointAcceleration_ = usageBar(body, QStringLiteral("usageJointAcceleration"));
  condition_ = new QLabel(QStringLiteral("-"), body);
  condition_->setObjectName(QStringLiteral("usageCondition"));
  usage->addRow(tr("Linear speed"), linear_);
  usage->addRow(tr("Angular speed"), angular_);
  usage->addRow(tr("Joint speed"), jointSpeed_);
  usage->addRow(tr("Joint accel."), jointAcceleration_);
  usage->addRow(tr("Condition no."), condition_);
  clearance_ = new QLabel(QStringLiteral("-"), body);
  clearance_->setObjectName(QStringLiteral("teleopClearance"));
  clearance_->setWordWrap(true);
  clearance_->setToolTip(tr("The smallest distance between the arm (links, camera volume) and anything it must not "
                            "touch, for the last target streamed"));
  usage->addRow(tr("Clearance"), clearance_);
  grid->addLayout(usage, 0, 1);

  // Column 2: halts.
  auto* logBox = new QVBoxLayout;
  logBox->addWidget(new QLabel(tr("Halts"), body));
  halts_ = new QListWidget(body);
  halts_->setObjectName(QStringLiteral("teleopHalts"));
  halts_->setMinimumWidth(220);
  // Long reasons wrap at word breaks instead of being cut at the list's edge.
  halts_->setWordWrap(true);
  halts_->setTextElideMode(Qt::ElideNone);
  halts_->setResizeMode(QListView::Adjust);
  halts_->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  logBox->addWidget(halts_);
  grid->addLayout(logBox, 0, 2);
  grid->setColumnStretch(2, 1);
  setWidget(body);

  // The emergency stop lives in the main window's safety strip: created here, parented there.
  estop_ = new QPushButton(tr("EMERGENCY STOP (Esc)"), this);
  estop_->hide();  // until the strip takes it
  estop_->setObjectName(QStringLiteral("emergencyStop"));
  estop_->setMinimumSize(240, 48);
  estop_->setFocusPolicy(Qt::NoFocus);
  estop_->setStyleSheet(QStringLiteral(
      "QPushButton { background: #c41e1e; color: white; font-weight: bold; font-size: 15px; border: 2px solid #7a0c0c;"
      " border-radius: 6px; padding: 4px 12px; } QPushButton:pressed { background: #8a1010; }"));

  connect(arm_, &QPushButton::clicked, this, [this] {
    if (loop_ && status_.state != core::TeleopState::Disabled && status_.state != core::TeleopState::Halted) disarm();
    else arm();
  });
  connect(engage_, &QPushButton::pressed, this, &TeleopPanel::engage);
  connect(engage_, &QPushButton::released, this, &TeleopPanel::release);
  connect(confirm_, &QPushButton::clicked, this, &TeleopPanel::confirmAlignment);
  connect(estop_, &QPushButton::pressed, this, &TeleopPanel::emergencyStop);
  connect(reduced_, &QCheckBox::toggled, this, [this](bool on) {
    if (loop_) loop_->setReducedSpeed(on);
  });
  connect(session_, &DeviceSession::devicesChanged, this, [this] {
    if (loop_ && (!session_->hasTracker() || !session_->hasRobot())) endLoop(tr("a device was disconnected"));
    reduced_->setChecked(true);  // a new connection starts at reduced speed again
  });
  hold_->setSpaceActive([this] { return loop_ != nullptr; });
  connect(hold_, &DeadmanHold::pressed, this, [this] {
    if (!loop_) return;
    const auto mode = static_cast<core::TeleopMode>(mode_->currentData().toInt());
    loop_->engage(mode, scale_->value());  // counts as the first heartbeat
    // Applied after the engagement, so the operator's choice holds whatever the loop's default.
    loop_->setReducedSpeed(reduced_->isChecked());
  });
  connect(hold_, &DeadmanHold::released, this, &TeleopPanel::holdReleased);
  connect(store_, &CalibrationStore::activeChanged, this, [this] {
    if (loop_) endLoop(tr("the active calibration changed: arm again"));
  });
  qApp->installEventFilter(this);
  // The Esc key reaches the emergency stop through this filter in every window, dialogs included;
  // a platform's native dialog would take the keyboard outside Qt, so every dialog is Qt's own.
  QCoreApplication::setAttribute(Qt::AA_DontUseNativeDialogs);
  timer_->setInterval(50);
  connect(timer_, &QTimer::timeout, this, &TeleopPanel::refresh);
  timer_->start();
  refresh();
}

TeleopPanel::~TeleopPanel() {
  qApp->removeEventFilter(this);
  if (loop_) loop_->stop();
}

bool TeleopPanel::arm() {
  if (!session_->hasTracker() || !session_->hasRobot()) {
    log(tr("Arm refused: connect a tracker and a robot first"));
    return false;
  }
  if (!store_->active()) {
    log(tr("Arm refused: no active calibration (calibrate and Apply first)"));
    return false;
  }
  if (!session_->latestRobotState()) {
    log(tr("Arm refused: no robot state yet"));
    return false;
  }
  if (const QString busy = armCheck_ ? armCheck_() : QString(); !busy.isEmpty()) {
    log(tr("Arm refused: %1").arg(busy));
    return false;
  }
  if (!loop_) {
    try {
      const core::StudioConfig config = config_();
      loop_ = std::make_unique<devices::TeleopLoop>(session_->sharedTracker(), session_->sharedRobot(), config,
                                                    store_->active()->result.X_WB);
      loopLimits_ = config.safety;
      hold_->setTimeoutMs(loopLimits_.deadman_timeout_ms);
      if (events_) loop_->setEventLog(events_);
      if (targetObserver_) loop_->setTargetObserver(targetObserver_);
      loop_->start();
    } catch (const std::exception& e) {
      loop_.reset();
      log(tr("Arm refused: %1").arg(QString::fromUtf8(e.what())));
      return false;
    }
  }
  loop_->arm();
  return true;
}

void TeleopPanel::setEventLog(std::shared_ptr<devices::EventLog> log) {
  events_ = std::move(log);
  eventBytesRead_ = -1;
  eventsShown_ = 0;
  eventReadFailed_ = false;
  readFailures_ = 0;
  unconfirmed_.clear();
  if (loop_) loop_->setEventLog(events_);
  readEventLog();
}

void TeleopPanel::setTargetObserver(std::function<void(double t_s, const core::JointVector& joints)> observer) {
  targetObserver_ = std::move(observer);
  if (loop_) loop_->setTargetObserver(targetObserver_);
}

bool TeleopPanel::reducedSpeed() const { return reduced_->isChecked(); }

void TeleopPanel::disarm() {
  if (!loop_) return;
  release();
  loop_->disarm();
  loop_->stop();
  loop_.reset();
  status_ = devices::TeleopStatus{};
  refresh();
}

void TeleopPanel::engage() {
  // A dialog or popup already open would take the release: no hold starts under one.
  hold_->press();
}

void TeleopPanel::release() {
  hold_->cancel();
  if (loop_) loop_->release();
}

void TeleopPanel::holdReleased(const QString& why) {
  if (loop_) loop_->release();
  if (why.isEmpty()) return;
  engage_->setDown(false);  // the button never sees its mouse release under a dialog
  log(tr("released: %1").arg(why));
}

void TeleopPanel::confirmAlignment() {
  if (loop_) loop_->confirmAlignment();
}

void TeleopPanel::emergencyStop() {
  hold_->cancel();
  emit emergencyStopped();
  if (loop_) {
    loop_->emergencyStop();  // sends the robot's immediate stop from this thread at once
  } else if (auto robot = session_->sharedRobot()) {
    robot->stopMotion(devices::StopKind::Immediate);
    log(tr("emergency stop: robot stop sent (teleoperation not running)"));
  } else {
    log(tr("emergency stop: no robot connected"));
  }
  refresh();
}

void TeleopPanel::endLoop(const QString& why) {
  if (!loop_) return;
  if (auto robot = session_->sharedRobot()) robot->stopMotion(devices::StopKind::Immediate);
  loop_->stop();
  loop_.reset();
  hold_->cancel();
  status_ = devices::TeleopStatus{};
  log(tr("teleoperation ended: %1").arg(why));
  refresh();
}

void TeleopPanel::log(const QString& line, const QDateTime& when) {
  auto* item = new QListWidgetItem(
      QStringLiteral("%1  %2").arg(when.toLocalTime().toString(QStringLiteral("HH:mm:ss.zzz")), line));
  item->setToolTip(item->text());  // the whole line, however the list is sized
  halts_->insertItem(0, item);
}

void TeleopPanel::log(const QString& line) { log(line, QDateTime::currentDateTime()); }

void TeleopPanel::readEventLog() {
  if (!events_ || eventReadFailed_) return;
  const QFileInfo file(QString::fromStdString(events_->path().string()));
  const std::int64_t bytes = file.exists() ? file.size() : -1;
  if (bytes == eventBytesRead_) return;
  std::vector<devices::Event> events;
  try {
    events = devices::readEventLog(events_->path());
  } catch (const std::exception& e) {
    // A line being written as it is read fails once; a file that stays unreadable is said, and
    // the halts come from the loop's memory from then on.
    if (++readFailures_ < kReadAttempts) return;
    eventReadFailed_ = true;
    log(tr("event log not readable, halts from memory only: %1").arg(QString::fromUtf8(e.what())));
    for (const devices::HaltEvent& h : unconfirmed_) log(tr("HALT: %1").arg(QString::fromStdString(h.reason)));
    unconfirmed_.clear();
    return;
  }
  eventBytesRead_ = bytes;
  readFailures_ = 0;
  unconfirmed_.clear();
  for (std::size_t i = eventsShown_; i < events.size(); ++i) {
    const devices::Event& event = events[i];
    // Halts and e-stops, and what the operator did not ask for: an arm refused, a release by
    // the loop itself (the operator's own let-go is not listed).
    const QString detail = QString::fromStdString(event.detail);
    QString line;
    if (event.kind == devices::EventKind::Halt) line = tr("HALT: %1").arg(detail);
    else if (event.kind == devices::EventKind::EStop) line = tr("E-STOP: %1").arg(detail);
    else if (event.kind == devices::EventKind::Arm && detail.startsWith(QStringLiteral("refused")))
      line = tr("ARM %1").arg(detail);
    else if (event.kind == devices::EventKind::Release && detail != QStringLiteral("dead-man let go"))
      line = tr("RELEASED: %1").arg(detail);
    else continue;
    QDateTime when = QDateTime::fromString(QString::fromStdString(event.time), Qt::ISODateWithMs);
    if (!when.isValid()) when = QDateTime::currentDateTime();
    log(line, when);
  }
  eventsShown_ = events.size();
}

void TeleopPanel::showClearance() {
  if (!status_.clearance) {
    clearance_->setText(QStringLiteral("-"));
    clearance_->setStyleSheet(QString());
    return;
  }
  const core::Clearance& c = *status_.clearance;
  const QString distance = std::isfinite(c.distance_mm) ? tr("%1 mm").arg(c.distance_mm, 0, 'f', 0) : tr("clear");
  clearance_->setText(c.between.empty() ? distance
                                        : tr("%1 between %2").arg(distance, QString::fromStdString(c.between)));
  const std::optional<Signal> colour =
      c.distance_mm <= loopLimits_.min_clearance_mm ? std::optional(Signal::Danger)
      : c.distance_mm <= loopLimits_.min_clearance_mm + loopLimits_.clearance_slowdown_mm ? std::optional(Signal::Warning)
                                                                                          : std::nullopt;
  const QString sheet =
      colour ? QStringLiteral("color: %1; font-weight: bold;").arg(signalColourName(*colour, palette())) : QString();
  if (clearance_->styleSheet() != sheet) clearance_->setStyleSheet(sheet);
}

QStringList TeleopPanel::haltLog() const {
  QStringList lines;
  for (int i = 0; i < halts_->count(); ++i) lines << halts_->item(i)->text();
  return lines;
}

QString TeleopPanel::stateText() const {
  const QString name = QString::fromLatin1(core::teleopStateName(status_.state).data(),
                                           static_cast<int>(core::teleopStateName(status_.state).size()))
                           .toUpper();
  if (status_.state == core::TeleopState::Halted && !status_.halt_reason.empty())
    return tr("%1: %2").arg(name, QString::fromStdString(status_.halt_reason));
  return name;
}

void TeleopPanel::refresh() {
  const std::optional<core::JointVector> before = status_.last_command;
  if (loop_) {
    status_ = loop_->status();
    // With an event log the halts are read back from its file (below); the loop's memory is
    // drained either way.
    const std::vector<devices::HaltEvent> halts = loop_->takeHalts();
    if (!events_ || eventReadFailed_)
      for (const devices::HaltEvent& h : halts) log(tr("HALT: %1").arg(QString::fromStdString(h.reason)));
    else
      unconfirmed_.insert(unconfirmed_.end(), halts.begin(), halts.end());
  }
  readEventLog();
  state_->setText(QStringLiteral("<span style='font-size:18px; font-weight:bold; color:%1'>%2</span>")
                      .arg(signalColourName(stateSignal(status_.state), palette()), stateText().toHtmlEscaped()));
  notice_->setText(!loop_ ? tr("Not running: Arm starts teleoperation (needs both devices and an active calibration).")
                          : QString::fromStdString(status_.notice));
  blocker_->setText(tr("Cannot engage: %1").arg(QString::fromStdString(status_.engage_blocker)));
  blocker_->setVisible(loop_ && !status_.engage_blocker.empty());
  const QString blockerSheet = QStringLiteral("color: %1;").arg(signalColourName(Signal::Danger, palette()));
  if (blocker_->styleSheet() != blockerSheet) blocker_->setStyleSheet(blockerSheet);
  const bool running = static_cast<bool>(loop_);
  const bool active = running && status_.state != core::TeleopState::Disabled && status_.state != core::TeleopState::Halted;
  arm_->setText(active ? tr("Disarm") : tr("Arm"));
  engage_->setEnabled(running && status_.state != core::TeleopState::Disabled);
  confirm_->setEnabled(running && status_.state == core::TeleopState::Aligning);
  mode_->setEnabled(!hold_->held());
  scale_->setEnabled(!hold_->held());
  setUsage(linear_, status_.usage.linear_speed);
  setUsage(angular_, status_.usage.angular_speed);
  setUsage(jointSpeed_, status_.usage.joint_speed);
  setUsage(jointAcceleration_, status_.usage.joint_acceleration);
  condition_->setText(status_.usage.condition_number > 0 ? QString::number(status_.usage.condition_number, 'f', 1)
                                                         : QStringLiteral("-"));
  showClearance();
  const bool changed = before.has_value() != status_.last_command.has_value() ||
                       (before && status_.last_command && before->size() == status_.last_command->size() &&
                        *before != *status_.last_command);
  if (changed) emit commandChanged();
}

bool TeleopPanel::eventFilter(QObject* watched, QEvent* event) {
  // The dead-man's keys and focus rules are DeadmanHold's; the emergency stop's key is here.
  const QWidget* home = parentWidget() ? parentWidget()->window() : window();
  auto* target = qobject_cast<QWidget*>(watched);
  auto ours = [&](const QWidget* w) { return w && (w == home || w == window()); };
  if ((event->type() == QEvent::KeyPress || event->type() == QEvent::KeyRelease) && target &&
      static_cast<QKeyEvent*>(event)->key() == Qt::Key_Escape) {
    if (event->type() == QEvent::KeyRelease) {
      lastEscape_ = nullptr;
    } else {
      // The emergency stop works in every window of the app: a modal dialog blocks the safety
      // strip's button, never the key. In a dialog the key also does what it does there (closes
      // it), so the event goes on; an event climbing the parents stops once.
      if (event != lastEscape_) {
        lastEscape_ = event;
        emergencyStop();
      }
      if (ours(target->window())) return true;
    }
  }
  return QDockWidget::eventFilter(watched, event);
}

}  // namespace pamc::ui
