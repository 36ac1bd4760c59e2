#include "pamc/ui/DevicePanel.h"

#include "pamc/ui/DeviceSession.h"
#include "pamc/ui/Theme.h"

#include <QComboBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QTimer>
#include <QVBoxLayout>

namespace pamc::ui {

namespace {

QString linkText(devices::Link link) {
  switch (link) {
    case devices::Link::Disconnected: return QObject::tr("disconnected");
    case devices::Link::Connecting: return QObject::tr("connecting...");
    case devices::Link::Connected: return QObject::tr("connected");
    case devices::Link::Failed: return QObject::tr("FAILED");
  }
  return {};
}

Signal linkSignal(devices::Link link) {
  switch (link) {
    case devices::Link::Connected: return Signal::Good;
    case devices::Link::Connecting: return Signal::Warning;
    case devices::Link::Failed: return Signal::Danger;
    case devices::Link::Disconnected: break;
  }
  return Signal::Neutral;
}

}  // namespace

DevicePanel::DevicePanel(DeviceSession* session, QWidget* parent)
    : QDockWidget(tr("Devices"), parent), session_(session), timer_(new QTimer(this)) {
  setObjectName(QStringLiteral("DevicePanel"));
  auto* body = new QWidget(this);
  auto* layout = new QVBoxLayout(body);
  layout->addWidget(makeRow(tracker_, tr("Tracker"), QStringLiteral("tracker"),
                            {QStringLiteral("sim://"), QStringLiteral("igtl://127.0.0.1:18944"),
                             QStringLiteral("igtl://127.0.0.1:18944?tdata=1"), QStringLiteral("replay://session.jsonl")}));
  layout->addWidget(makeRow(robot_, tr("Robot"), QStringLiteral("robot"),
                            {QStringLiteral("sim://"), QStringLiteral("realman://192.168.1.18:8080"),
                             QStringLiteral("replay://session.jsonl")}));
  layout->addStretch(1);
  setWidget(body);

  connect(tracker_.button, &QPushButton::clicked, this, [this] {
    if (session_->hasTracker()) session_->disconnectTracker();
    else connectTracker();
    refresh();
  });
  connect(robot_.button, &QPushButton::clicked, this, [this] {
    if (session_->hasRobot()) session_->disconnectRobot();
    else connectRobot();
    refresh();
  });
  connect(session_, &DeviceSession::devicesChanged, this, &DevicePanel::refresh);
  timer_->setInterval(250);
  connect(timer_, &QTimer::timeout, this, &DevicePanel::refresh);
  timer_->start();
  refresh();
}

QWidget* DevicePanel::makeRow(Row& row, const QString& title, const QString& prefix, const QStringList& presets) {
  auto* box = new QGroupBox(title, this);
  auto* form = new QFormLayout(box);
  row.uri = new QComboBox(box);
  row.uri->setObjectName(prefix + QStringLiteral("Uri"));
  row.uri->setEditable(true);
  row.uri->addItems(presets);
  row.uri->setInsertPolicy(QComboBox::NoInsert);
  row.uri->setToolTip(tr("sim:// simulated studio, igtl://HOST:PORT OpenIGTLink, realman://HOST:PORT, "
                         "replay://FILE recorded session"));
  row.uri->setMinimumContentsLength(14);  // the left column of a laptop screen
  row.button = new QPushButton(tr("Connect"), box);
  row.button->setObjectName(prefix + QStringLiteral("Connect"));
  row.description = new QLabel(box);
  row.description->setWordWrap(true);
  row.link = new QLabel(box);
  row.link->setObjectName(prefix + QStringLiteral("Link"));
  row.rate = new QLabel(box);
  row.rate->setObjectName(prefix + QStringLiteral("Rate"));
  row.latency = new QLabel(box);
  row.latency->setObjectName(prefix + QStringLiteral("Latency"));
  row.error = new QLabel(box);
  row.error->setObjectName(prefix + QStringLiteral("Error"));
  row.error->setWordWrap(true);
  row.error->setTextInteractionFlags(Qt::TextSelectableByMouse);
  form->addRow(tr("Source"), row.uri);
  form->addRow(QString(), row.button);
  form->addRow(tr("Device"), row.description);
  form->addRow(tr("Link"), row.link);
  form->addRow(tr("Rate"), row.rate);
  form->addRow(tr("Latency"), row.latency);
  form->addRow(tr("Error"), row.error);
  return box;
}

void DevicePanel::setTrackerUri(const QString& uri) { tracker_.uri->setCurrentText(uri); }
void DevicePanel::setRobotUri(const QString& uri) { robot_.uri->setCurrentText(uri); }
QString DevicePanel::trackerUri() const { return tracker_.uri->currentText().trimmed(); }
QString DevicePanel::robotUri() const { return robot_.uri->currentText().trimmed(); }

bool DevicePanel::connectTracker() {
  QString error;
  const bool ok = session_->connectTracker(trackerUri(), &error);
  tracker_.openError = ok ? QString() : error;
  refresh();
  return ok;
}

bool DevicePanel::connectRobot() {
  QString error;
  const bool ok = session_->connectRobot(robotUri(), &error);
  robot_.openError = ok ? QString() : error;
  refresh();
  return ok;
}

void DevicePanel::refresh() {
  const QPalette colours = palette();
  auto show = [&colours](Row& row, bool connected, const devices::DeviceStatus& status, const QString& description) {
    row.button->setText(connected ? tr("Disconnect") : tr("Connect"));
    row.uri->setEnabled(!connected);
    row.description->setText(connected ? description : tr("none"));
    const devices::Link link = connected ? status.link : (row.openError.isEmpty() ? devices::Link::Disconnected
                                                                                    : devices::Link::Failed);
    row.link->setText(QStringLiteral("<b><span style='color:%1'>%2</span></b>").arg(signalColourName(linkSignal(link), colours), linkText(link)));
    row.rate->setText(connected ? tr("%1 Hz").arg(status.rate_hz, 0, 'f', 0) : QStringLiteral("-"));
    row.latency->setText(connected ? tr("%1 ms").arg(status.latency_ms, 0, 'f', 1) : QStringLiteral("-"));
    const QString error = connected ? QString::fromStdString(status.last_error) : row.openError;
    row.error->setText(error.isEmpty() ? tr("none") : error);
    const QString sheet =
        error.isEmpty() ? QString() : QStringLiteral("color: %1;").arg(signalColourName(Signal::Danger, colours));
    if (row.error->styleSheet() != sheet) row.error->setStyleSheet(sheet);
  };
  show(tracker_, session_->hasTracker(), session_->trackerStatus(), session_->trackerDescription());
  show(robot_, session_->hasRobot(), session_->robotStatus(), session_->robotDescription());
}

}  // namespace pamc::ui
