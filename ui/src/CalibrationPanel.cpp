#include "pamc/ui/CalibrationPanel.h"

#include "pamc/ui/Theme.h"

#include "pamc/core/Calibration.h"
#include "pamc/core/Deviation.h"
#include "pamc/core/Errors.h"
#include "pamc/ui/CalibrationStore.h"
#include "pamc/ui/DeviceSession.h"

#include <QDateTime>
#include <QDir>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QTimer>
#include <QVBoxLayout>

#include <chrono>
#include <cmath>
#include <numbers>
#include "pamc/core/Units.h"

using pamc::core::kDegPerRad;

namespace pamc::ui {

namespace {

constexpr double kVisibilityTimeoutS = 3.0;  // no usable frame for this long: abort

qint64 nowMs() { return QDateTime::currentMSecsSinceEpoch(); }
// The capture sequencer's clock: monotonic seconds.
double nowS() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// Which of the two bodies the frame does not show, or empty.
QString missingBody(const devices::TrackerFrame& frame, const core::StudioConfig& config) {
  auto visible = [&frame](const std::string& name) {
    const auto it = frame.bodies.find(name);
    return it != frame.bodies.end() && it->second.has_value();
  };
  QStringList missing;
  if (!visible(config.crbm_body)) missing << QObject::tr("the CRBM \"%1\"").arg(QString::fromStdString(config.crbm_body));
  if (!visible(config.reference_body))
    missing << QObject::tr("the reference W \"%1\"").arg(QString::fromStdString(config.reference_body));
  return missing.join(QObject::tr(" and "));
}

QString poseText(const core::Pose& X) {
  const Eigen::Vector3d p = X.translation();
  const Eigen::Vector3d omega = core::logSO3(X.rotation());
  const double angle = omega.norm();
  const Eigen::Vector3d axis = angle > 1e-12 ? Eigen::Vector3d(omega / angle) : Eigen::Vector3d::UnitZ();
  return QObject::tr("p = (%1, %2, %3) mm<br>R = %4&deg; about (%5, %6, %7)")
      .arg(p.x(), 0, 'f', 2).arg(p.y(), 0, 'f', 2).arg(p.z(), 0, 'f', 2)
      .arg(angle * kDegPerRad, 0, 'f', 3)
      .arg(axis.x(), 0, 'f', 3).arg(axis.y(), 0, 'f', 3).arg(axis.z(), 0, 'f', 3);
}

}  // namespace

CalibrationPanel::CalibrationPanel(DeviceSession* session, CalibrationStore* store,
                                   std::function<core::StudioConfig()> config, QWidget* parent)
    : QDockWidget(tr("Calibration"), parent),
      session_(session),
      store_(store),
      config_(std::move(config)),
      timer_(new QTimer(this)) {
  setObjectName(QStringLiteral("CalibrationPanel"));
  auto* body = new QWidget(this);
  auto* layout = new QVBoxLayout(body);

  auto* title = new QLabel(tr("<b>One-click PAMC</b>: CRBM on the flange, reference W in view, robot still."), body);
  title->setWordWrap(true);
  layout->addWidget(title);

  auto* form = new QFormLayout;
  frames_ = new QSpinBox(body);
  frames_->setObjectName(QStringLiteral("calibrationFrames"));
  frames_->setRange(1, 3000);
  frames_->setValue(30);
  frames_->setSuffix(tr(" frames"));
  frames_->setToolTip(tr("Tracker frames averaged (robust SE(3) mean) into X_WB"));
  form->addRow(tr("Average"), frames_);
  layout->addLayout(form);

  auto* buttons = new QHBoxLayout;
  calibrate_ = new QPushButton(tr("Calibrate (PAMC)"), body);
  calibrate_->setObjectName(QStringLiteral("calibrateButton"));
  calibrate_->setDefault(true);
  cancel_ = new QPushButton(tr("Cancel"), body);
  cancel_->setObjectName(QStringLiteral("calibrationCancel"));
  buttons->addWidget(calibrate_, 1);
  buttons->addWidget(cancel_);
  layout->addLayout(buttons);

  progress_ = new QProgressBar(body);
  progress_->setObjectName(QStringLiteral("calibrationProgress"));
  progress_->setRange(0, frames_->value());
  progress_->setValue(0);
  progress_->setFormat(tr("%v / %m frames"));
  layout->addWidget(progress_);

  message_ = new QLabel(tr("Ready."), body);
  message_->setObjectName(QStringLiteral("calibrationMessage"));
  message_->setWordWrap(true);
  message_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(message_);

  details_ = new QLabel(body);
  details_->setObjectName(QStringLiteral("calibrationResult"));
  details_->setWordWrap(true);
  details_->setTextFormat(Qt::RichText);
  details_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(details_);

  auto* keep = new QHBoxLayout;
  save_ = new QPushButton(tr("Save"), body);
  save_->setObjectName(QStringLiteral("calibrationSave"));
  save_->setToolTip(tr("Write a new pamc-result/1 file into the history folder"));
  apply_ = new QPushButton(tr("Apply"), body);
  apply_->setObjectName(QStringLiteral("calibrationApply"));
  apply_->setToolTip(tr("Make this X_WB the active calibration (3D view, teleoperation)"));
  keep->addWidget(save_);
  keep->addWidget(apply_);
  layout->addLayout(keep);
  layout->addStretch(1);
  setWidget(body);

  connect(calibrate_, &QPushButton::clicked, this, [this] { startCalibration(); });
  connect(cancel_, &QPushButton::clicked, this, &CalibrationPanel::cancel);
  connect(save_, &QPushButton::clicked, this, [this] { save(); });
  connect(apply_, &QPushButton::clicked, this, [this] { apply(); });
  connect(frames_, &QSpinBox::valueChanged, this, [this](int n) {
    if (!capturing_) progress_->setRange(0, n);
  });
  connect(session_, &DeviceSession::devicesChanged, this, [this] {
    if (capturing_ && (!session_->hasTracker() || !session_->hasRobot()))
      fail(tr("A device was disconnected during the capture."));
    updateButtons();
  });
  timer_->setInterval(20);
  connect(timer_, &QTimer::timeout, this, &CalibrationPanel::step);
  updateButtons();
}

int CalibrationPanel::frameCount() const { return frames_->value(); }
void CalibrationPanel::setFrameCount(int frames) { frames_->setValue(frames); }
bool CalibrationPanel::isCapturing() const { return capturing_; }
QString CalibrationPanel::message() const { return message_->text(); }

bool CalibrationPanel::startCalibration() {
  if (capturing_) return false;
  captureConfig_ = config_();
  if (!session_->hasTracker() || !session_->hasRobot()) {
    fail(tr("Connect a tracker and a robot first (Devices panel)."));
    return false;
  }
  const auto frame = session_->latestFrame();
  if (!frame) {
    fail(tr("No tracker frame has arrived yet: check the tracker's link."));
    return false;
  }
  if (const QString missing = missingBody(*frame, captureConfig_); !missing.isEmpty()) {
    fail(tr("Not visible: %1. Bring it into the tracker's view.").arg(missing));
    return false;
  }
  const auto state = session_->latestRobotState();
  if (!state) {
    fail(tr("No robot state has arrived yet: check the robot's link."));
    return false;
  }
  if (state->moving) {
    fail(tr("The robot is moving: wait until it stands still."));
    return false;
  }
  if (state->error_code != 0) {
    fail(tr("The robot reports error 0x%1: clear it first.").arg(state->error_code, 0, 16));
    return false;
  }
  // The studio's capture sequence in place: every frame a sample paired with the controller's
  // flange pose, checked against the model at every frame; a robot that moves ends it.
  devices::CaptureOptions options;
  options.body = captureConfig_.crbm_body;
  options.frames = frames_->value();
  options.settle_s.reset();
  options.body_timeout_s = kVisibilityTimeoutS;
  try {
    sequencer_ = std::make_unique<devices::CaptureSequencer>(captureConfig_, options);
  } catch (const std::exception& e) {
    fail(QString::fromUtf8(e.what()));
    return false;
  }
  lastSequence_ = session_->lastSequence();
  sequencer_->startHere(nowS(), *state);
  if (sequencer_->finished()) {
    fail(QString::fromStdString(sequencer_->failure()));
    return false;
  }
  samples_ = core::SampleSet{};
  samples_.X_FTc = captureConfig_.X_FTc;
  samples_.X_FTc_tolerance = captureConfig_.crbm_tolerance;
  startedMs_ = nowMs();
  capturing_ = true;
  result_.reset();
  savedPath_.clear();
  details_->clear();
  progress_->setRange(0, frames_->value());
  progress_->setValue(0);
  message_->setStyleSheet(QString());
  message_->setText(tr("Capturing: keep the robot still..."));
  timer_->start();
  updateButtons();
  return true;
}

void CalibrationPanel::step() {
  if (!capturing_ || !sequencer_) return;
  for (const SequencedFrame& f : session_->framesSince(lastSequence_)) {
    lastSequence_ = f.sequence;
    sequencer_->addFrame(f.frame);
  }
  sequencer_->step(nowS(), session_->latestRobotState());
  progress_->setValue(sequencer_->phase() == devices::CaptureSequencer::Phase::Done
                          ? static_cast<int>(sequencer_->samples().size())
                          : sequencer_->framesInProgress());
  if (sequencer_->phase() == devices::CaptureSequencer::Phase::Done) {
    samples_.samples = sequencer_->samples();
    return finish();
  }
  if (sequencer_->phase() != devices::CaptureSequencer::Phase::Failed) return;
  QString why = QString::fromStdString(sequencer_->failure());
  if (why.startsWith(QStringLiteral("No usable frame"))) {
    const auto frame = session_->latestFrame();
    const QString missing = frame ? missingBody(*frame, captureConfig_) : tr("every body (no frames)");
    why += tr(" Not visible now: %1.").arg(missing.isEmpty() ? tr("none (intermittently)") : missing);
  }
  fail(why);
}

void CalibrationPanel::cancel() {
  if (!capturing_) return;
  fail(tr("Cancelled; nothing was kept."));
}

void CalibrationPanel::fail(const QString& why) {
  const bool wasCapturing = capturing_;
  if (sequencer_) sequencer_->cancel(why.toStdString());
  capturing_ = false;
  timer_->stop();
  message_->setStyleSheet(QStringLiteral("color: %1;").arg(signalColourName(Signal::Danger, palette())));
  message_->setText(why);
  updateButtons();
  if (wasCapturing) emit finished(false);
}

void CalibrationPanel::finish() {
  capturing_ = false;
  timer_->stop();
  try {
    core::CalibrationResult result = core::calibrate(samples_, core::Method::Pamc);
    result.created = core::utcTimestampNow();
    result.duration_s = static_cast<double>(nowMs() - startedMs_) / 1000.0;
    result_ = std::move(result);
  } catch (const std::exception& e) {
    fail(tr("Calibration refused: %1").arg(QString::fromUtf8(e.what())));
    return;
  }
  message_->setStyleSheet(QStringLiteral("color: %1;").arg(signalColourName(Signal::Good, palette())));
  message_->setText(tr("Calibrated from %1 frames in %2 s. Save keeps it; Apply makes it active.")
                        .arg(samples_.samples.size())
                        .arg(result_->duration_s.value_or(0.0), 0, 'f', 1));
  showResult();
  updateButtons();
  emit finished(true);
}

void CalibrationPanel::showResult() {
  const core::CalibrationResult& r = *result_;
  QString html = tr("<b>X_WB</b> (robot base in W)<br>%1<br>").arg(poseText(r.X_WB));
  html += tr("Samples used: %1 of %2").arg(r.samples_used).arg(samples_.samples.size());
  if (!r.outliers.empty()) html += tr(" (%1 rejected as glitches)").arg(r.outliers.size());
  html += tr("<br>Residual (RMS): %1 mm, %2&deg;")
              .arg(r.residual_position_rms_mm, 0, 'f', 3)
              .arg(r.residual_rotation_rms_rad * kDegPerRad, 0, 'f', 4);
  html += tr("<br>Uncertainty (1 sigma): %1 mm, %2&deg;")
              .arg(r.uncertainty_position_mm, 0, 'f', 3)
              .arg(r.uncertainty_rotation_rad * kDegPerRad, 0, 'f', 4);
  std::optional<std::pair<core::CalibrationResult, QString>> previous;
  if (store_->active()) previous = std::make_pair(store_->active()->result, store_->active()->path);
  else previous = store_->newestSaved();
  if (previous) {
    const core::Deviation d = core::deviationBetween(previous->first.X_WB, r.X_WB);
    const QString name = previous->second.isEmpty() ? tr("the active calibration") : QFileInfo(previous->second).fileName();
    html += tr("<br><b>Deviation from %1</b> (%2): dp = %3 mm (eq. 6), d&theta; = %4&deg; (eq. 7)")
                .arg(name, QString::fromStdString(previous->first.created))
                .arg(d.position_mm, 0, 'f', 3)
                .arg(d.rotation_rad * kDegPerRad, 0, 'f', 4);
  } else {
    html += tr("<br>No previous calibration to compare with.");
  }
  for (const std::string& w : r.warnings) html += tr("<br><span style='color:%1'>Warning: %2</span>").arg(signalColourName(Signal::Warning, palette()), QString::fromStdString(w).toHtmlEscaped());
  details_->setText(html);
}

bool CalibrationPanel::save() {
  if (!result_) return false;
  QString error;
  const QString path = store_->save(*result_, &error);
  if (path.isEmpty()) {
    message_->setStyleSheet(QStringLiteral("color: %1;").arg(signalColourName(Signal::Danger, palette())));
    message_->setText(tr("Not saved: %1").arg(error));
    return false;
  }
  savedPath_ = path;
  message_->setStyleSheet(QString());
  message_->setText(tr("Saved as %1").arg(QDir::toNativeSeparators(path)));
  updateButtons();
  return true;
}

bool CalibrationPanel::apply() {
  if (!result_) return false;
  store_->apply(*result_, savedPath_);
  message_->setStyleSheet(QString());
  message_->setText(savedPath_.isEmpty() ? tr("Applied (not saved yet).") : tr("Applied %1.").arg(QFileInfo(savedPath_).fileName()));
  updateButtons();
  return true;
}

void CalibrationPanel::updateButtons() {
  calibrate_->setEnabled(!capturing_);
  frames_->setEnabled(!capturing_);
  cancel_->setEnabled(capturing_);
  save_->setEnabled(!capturing_ && result_ && savedPath_.isEmpty());
  apply_->setEnabled(!capturing_ && result_.has_value());
}

}  // namespace pamc::ui
