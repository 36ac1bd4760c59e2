#include "pamc/ui/OutputPanel.h"

#include "pamc/core/Errors.h"
#include "pamc/core/kinematics/SerialChain.h"

#include <QCheckBox>
#include <QFormLayout>
#include <QLabel>
#include <QLineEdit>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QTimer>

namespace pamc::ui {

namespace {

// "HOST:PORT", the port after the last colon.
bool parseDestination(const QString& text, std::string& host, int& port) {
  const int colon = text.lastIndexOf(QLatin1Char(':'));
  if (colon <= 0) return false;
  bool ok = false;
  port = text.mid(colon + 1).toInt(&ok);
  host = text.left(colon).trimmed().toStdString();
  return ok && port >= 1 && port <= 65535 && !host.empty();
}

}  // namespace

OutputPanel::OutputPanel(QWidget* parent)
    : QDockWidget(tr("Output"), parent),
      on_(new QCheckBox(tr("Send the camera pose (FreeD D1)"))),
      destination_(new QLineEdit),
      cameraId_(new QSpinBox),
      rate_(new QSpinBox),
      state_(new QLabel),
      packets_(new QLabel),
      error_(new QLabel),
      timer_(new QTimer(this)) {
  setObjectName(QStringLiteral("OutputPanel"));
  on_->setObjectName(QStringLiteral("outputOn"));
  destination_->setObjectName(QStringLiteral("outputDestination"));
  destination_->setToolTip(tr("HOST:PORT of the render engine (UDP)"));
  cameraId_->setObjectName(QStringLiteral("outputCameraId"));
  cameraId_->setRange(0, 255);
  rate_->setObjectName(QStringLiteral("outputRate"));
  rate_->setRange(25, 100);
  rate_->setSuffix(tr(" Hz"));
  state_->setObjectName(QStringLiteral("outputState"));
  state_->setWordWrap(true);
  packets_->setObjectName(QStringLiteral("outputPackets"));
  error_->setObjectName(QStringLiteral("outputError"));
  error_->setWordWrap(true);

  auto* body = new QWidget(this);
  auto* form = new QFormLayout(body);
  form->addRow(on_);
  form->addRow(tr("Destination"), destination_);
  form->addRow(tr("Camera id"), cameraId_);
  form->addRow(tr("Rate"), rate_);
  form->addRow(tr("State"), state_);
  form->addRow(tr("Packets sent"), packets_);
  form->addRow(tr("Last error"), error_);
  setWidget(body);
  setConfig(config_);

  connect(on_, &QCheckBox::toggled, this, [this](bool on) { setOn(on); });
  connect(destination_, &QLineEdit::editingFinished, this, [this] {
    if (isOn()) restart();
  });
  connect(cameraId_, &QSpinBox::valueChanged, this, [this] {
    if (isOn()) restart();
  });
  connect(rate_, &QSpinBox::valueChanged, this, [this] {
    if (isOn()) restart();
  });
  timer_->setInterval(250);
  connect(timer_, &QTimer::timeout, this, &OutputPanel::refresh);
  timer_->start();
  refresh();
}

OutputPanel::~OutputPanel() = default;

void OutputPanel::setConfig(const core::StudioConfig& config) {
  config_ = config;
  {
    const QSignalBlocker a(destination_), b(cameraId_), c(rate_);
    destination_->setText(QString::fromStdString(config.freed.host) + QLatin1Char(':') + QString::number(config.freed.port));
    cameraId_->setValue(config.freed.camera_id);
    rate_->setValue(static_cast<int>(std::lround(config.freed.rate_hz)));
  }
  if (isOn()) restart();
}

void OutputPanel::setRobot(std::shared_ptr<devices::Robot> robot) {
  if (robot == robot_) return;
  robot_ = std::move(robot);
  if (isOn()) restart();
}

void OutputPanel::setCalibration(std::optional<core::Pose> X_WB) {
  X_WB_ = X_WB;
  if (output_) output_->setCalibration(X_WB_);
  refresh();
}

bool OutputPanel::setOn(bool on) {
  const bool ok = on ? restart() : (output_.reset(), problem_.clear(), true);
  {
    const QSignalBlocker block(on_);
    on_->setChecked(isOn());
  }
  refresh();
  return ok;
}

bool OutputPanel::isOn() const { return output_ != nullptr; }

bool OutputPanel::restart() {
  output_.reset();
  problem_.clear();
  devices::FreedOutputOptions options;
  options.freed = config_.freed;
  if (!parseDestination(destination_->text(), options.freed.host, options.freed.port)) {
    problem_ = tr("destination must be HOST:PORT, got \"%1\"").arg(destination_->text());
    return false;
  }
  options.freed.camera_id = cameraId_->value();
  options.freed.rate_hz = rate_->value();
  const auto chain = core::robotModelByName(config_.robot_model);
  if (!chain) {
    problem_ = tr("unknown robot model \"%1\"").arg(QString::fromStdString(config_.robot_model));
    return false;
  }
  try {
    auto output = std::make_unique<devices::FreedOutput>(robot_, *chain, config_.X_FT, options);
    output->setCalibration(X_WB_);
    if (!output->start()) {
      problem_ = QString::fromStdString(output->status().idle_reason);
      return false;
    }
    output_ = std::move(output);
  } catch (const core::InputError& e) {
    problem_ = QString::fromUtf8(e.what());
    return false;
  }
  return true;
}

std::optional<devices::FreedOutputStatus> OutputPanel::outputStatus() const {
  if (!output_) return std::nullopt;
  return output_->status();
}

QString OutputPanel::statusText() const {
  if (!output_) return problem_.isEmpty() ? tr("Off") : tr("Off: %1").arg(problem_);
  const devices::FreedOutputStatus s = output_->status();
  if (s.sending)
    return tr("Sending to %1 at %2 Hz").arg(QString::fromStdString(s.destination)).arg(s.measured_rate_hz, 0, 'f', 1);
  return tr("Not sending: %1").arg(QString::fromStdString(s.idle_reason));
}

void OutputPanel::refresh() {
  state_->setText(statusText());
  const auto s = outputStatus();
  packets_->setText(s ? QString::number(s->packets_sent) : QStringLiteral("-"));
  error_->setText(s && !s->last_error.empty() ? QString::fromStdString(s->last_error) : problem_);
  if (s && !s->realtime_thread)
    state_->setToolTip(tr("The output thread runs without real-time scheduling (no permission): "
                          "expect more timing jitter on a loaded machine."));
  else
    state_->setToolTip({});
}

}  // namespace pamc::ui
