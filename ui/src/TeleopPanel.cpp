#include "pamc/ui/TeleopPanel.h"

#include "pamc/ui/CalibrationStore.h"
#include "pamc/ui/DeviceSession.h"

#include <QApplication>
#include <QComboBox>
#include <QDateTime>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QKeyEvent>
#include <QLabel>
#include <QListWidget>
#include <QProgressBar>
#include <QPushButton>
#include <QTimer>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

namespace pamc::ui {

namespace {

QString stateColour(core::TeleopState state) {
  switch (state) {
    case core::TeleopState::Disabled: return QStringLiteral("#808080");
    case core::TeleopState::Armed: return QStringLiteral("#c08a00");
    case core::TeleopState::Aligning: return QStringLiteral("#2a7fd4");
    case core::TeleopState::Engaged: return QStringLiteral("#2e9e44");
    case core::TeleopState::Halted: return QStringLiteral("#d23030");
  }
  return {};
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
  const QString sheet = percent >= 90 ? QStringLiteral("QProgressBar::chunk { background: #d23030; }") : QString();
  if (bar->styleSheet() != sheet) bar->setStyleSheet(sheet);
}

}  // namespace

TeleopPanel::TeleopPanel(DeviceSession* session, CalibrationStore* store, std::function<core::StudioConfig()> config,
                         QWidget* parent)
    : QDockWidget(tr("Teleoperation"), parent),
      session_(session),
      store_(store),
      config_(std::move(config)),
      timer_(new QTimer(this)) {
  setObjectName(QStringLiteral("TeleopPanel"));
  auto* body = new QWidget(this);
  auto* grid = new QGridLayout(body);

  // Column 0: state and controls.
  auto* controls = new QVBoxLayout;
  state_ = new QLabel(body);
  state_->setObjectName(QStringLiteral("teleopState"));
  state_->setWordWrap(true);
  state_->setMinimumWidth(260);
  controls->addWidget(state_);
  notice_ = new QLabel(body);
  notice_->setObjectName(QStringLiteral("teleopNotice"));
  notice_->setWordWrap(true);
  controls->addWidget(notice_);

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

  arm_ = new QPushButton(tr("Arm"), body);
  arm_->setObjectName(QStringLiteral("teleopArm"));
  engage_ = new QPushButton(tr("Hold to engage (Space)"), body);
  engage_->setObjectName(QStringLiteral("teleopEngage"));
  engage_->setMinimumHeight(44);
  engage_->setFocusPolicy(Qt::NoFocus);  // Space is the dead-man, never a click on a focused button
  confirm_ = new QPushButton(tr("Confirm alignment"), body);
  confirm_->setObjectName(QStringLiteral("teleopConfirmAlignment"));
  controls->addWidget(arm_);
  controls->addWidget(engage_);
  controls->addWidget(confirm_);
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
  grid->addLayout(usage, 0, 1);

  // Column 2: halts.
  auto* logBox = new QVBoxLayout;
  logBox->addWidget(new QLabel(tr("Halts"), body));
  halts_ = new QListWidget(body);
  halts_->setObjectName(QStringLiteral("teleopHalts"));
  halts_->setMinimumWidth(280);
  logBox->addWidget(halts_);
  grid->addLayout(logBox, 0, 2);
  grid->setColumnStretch(2, 1);
  setWidget(body);

  // The emergency stop lives in the main window's toolbar: created here, parented there.
  estop_ = new QPushButton(tr("EMERGENCY STOP (Esc)"), this);
  estop_->hide();  // until a toolbar takes it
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
  connect(session_, &DeviceSession::devicesChanged, this, [this] {
    if (loop_ && (!session_->hasTracker() || !session_->hasRobot())) endLoop(tr("a device was disconnected"));
  });
  connect(store_, &CalibrationStore::activeChanged, this, [this] {
    if (loop_) endLoop(tr("the active calibration changed: arm again"));
  });
  qApp->installEventFilter(this);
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
  if (!loop_) {
    try {
      loop_ = std::make_unique<devices::TeleopLoop>(session_->sharedTracker(), session_->sharedRobot(), config_(),
                                                    store_->active()->result.X_WB);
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
  engaged_ = true;
  if (!loop_) return;
  const auto mode = static_cast<core::TeleopMode>(mode_->currentData().toInt());
  loop_->engage(mode, scale_->value());
}

void TeleopPanel::release() {
  engaged_ = false;
  if (loop_) loop_->release();
}

void TeleopPanel::confirmAlignment() {
  if (loop_) loop_->confirmAlignment();
}

void TeleopPanel::emergencyStop() {
  engaged_ = false;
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
  engaged_ = false;
  status_ = devices::TeleopStatus{};
  log(tr("teleoperation ended: %1").arg(why));
  refresh();
}

void TeleopPanel::log(const QString& line) {
  halts_->insertItem(0, QStringLiteral("%1  %2").arg(QDateTime::currentDateTime().toString(QStringLiteral("HH:mm:ss.zzz")), line));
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
    for (const devices::HaltEvent& h : loop_->takeHalts()) log(tr("HALT: %1").arg(QString::fromStdString(h.reason)));
  }
  state_->setText(QStringLiteral("<span style='font-size:18px; font-weight:bold; color:%1'>%2</span>")
                      .arg(stateColour(status_.state), stateText().toHtmlEscaped()));
  notice_->setText(!loop_ ? tr("Not running: Arm starts teleoperation (needs both devices and an active calibration).")
                          : QString::fromStdString(status_.notice));
  const bool running = static_cast<bool>(loop_);
  const bool active = running && status_.state != core::TeleopState::Disabled && status_.state != core::TeleopState::Halted;
  arm_->setText(active ? tr("Disarm") : tr("Arm"));
  engage_->setEnabled(running && status_.state != core::TeleopState::Disabled);
  confirm_->setEnabled(running && status_.state == core::TeleopState::Aligning);
  mode_->setEnabled(!engaged_);
  scale_->setEnabled(!engaged_);
  setUsage(linear_, status_.usage.linear_speed);
  setUsage(angular_, status_.usage.angular_speed);
  setUsage(jointSpeed_, status_.usage.joint_speed);
  setUsage(jointAcceleration_, status_.usage.joint_acceleration);
  condition_->setText(status_.usage.condition_number > 0 ? QString::number(status_.usage.condition_number, 'f', 1)
                                                         : QStringLiteral("-"));
  const bool changed = before.has_value() != status_.last_command.has_value() ||
                       (before && status_.last_command && before->size() == status_.last_command->size() &&
                        *before != *status_.last_command);
  if (changed) emit commandChanged();
}

bool TeleopPanel::eventFilter(QObject* watched, QEvent* event) {
  switch (event->type()) {
    case QEvent::KeyPress:
    case QEvent::KeyRelease: {
      // Keys typed in this panel's window only (not in a dialog or another top-level window).
      auto* target = qobject_cast<QWidget*>(watched);
      const QWidget* home = parentWidget() ? parentWidget()->window() : window();
      if (!target || (target->window() != window() && target->window() != home)) break;
      auto* key = static_cast<QKeyEvent*>(event);
      if (key->key() == Qt::Key_Escape && event->type() == QEvent::KeyPress) {
        emergencyStop();
        return true;
      }
      if (key->key() == Qt::Key_Space && loop_) {
        if (!key->isAutoRepeat()) {
          if (event->type() == QEvent::KeyPress) engage();
          else release();
        }
        return true;
      }
      break;
    }
    case QEvent::ApplicationDeactivate:
      if (engaged_) release();  // a key release that goes to another application must not keep it engaged
      break;
    default:
      break;
  }
  return QDockWidget::eventFilter(watched, event);
}

}  // namespace pamc::ui
