#include "pamc/ui/Studio.h"

#include "pamc/core/Errors.h"
#include "pamc/core/Formats.h"
#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/core/safety/CollisionModel.h"
#include "pamc/ui/CalibrationPanel.h"
#include "pamc/ui/CalibrationStore.h"
#include "pamc/ui/ComparisonPanel.h"
#include "pamc/ui/DemoScene.h"
#include "pamc/ui/DevicePanel.h"
#include "pamc/ui/DeviceSession.h"
#include "pamc/ui/DeviationChart.h"
#include "pamc/ui/MainWindow.h"
#include "pamc/ui/MultiPosePanel.h"
#include "pamc/ui/OutputPanel.h"
#include "pamc/ui/SceneModel.h"
#include "pamc/ui/SceneView.h"
#include "pamc/ui/TakesPanel.h"
#include "pamc/ui/TeleopPanel.h"

#include "pamc/ui/SceneModelUpdater.h"

#include <QAction>
#include <QCloseEvent>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QFontDatabase>
#include <QLabel>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QSettings>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTimer>
#include <QVBoxLayout>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <exception>

namespace pamc::ui {

namespace {

QString defaultHistoryFolder() {
  return QDir(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation)).filePath(QStringLiteral("calibrations"));
}

// XDG base directories: a relative value is invalid and ignored.
QString stateHome() {
  const QString xdg = qEnvironmentVariable("XDG_STATE_HOME");
  if (!xdg.isEmpty() && QDir::isAbsolutePath(xdg)) return xdg;
  return QDir(QDir::homePath()).filePath(QStringLiteral(".local/state"));
}

QString calibrationText(const ActiveCalibration& active) {
  return QObject::tr("X_WB from %1 (created %2), %3")
      .arg(QString::fromStdString(active.result.method), QString::fromStdString(active.result.created),
           active.path.isEmpty() ? QObject::tr("not saved") : QDir::toNativeSeparators(active.path));
}

}  // namespace

QString Studio::sessionEventLogPath(const QDateTime& start) {
  const QDir folder(QDir(stateHome()).filePath(QStringLiteral("pamc-studio")));
  const QString stem = QStringLiteral("events-%1").arg(start.toString(QStringLiteral("yyyyMMdd-HHmmss")));
  // One file per session: a second session started within the same second gets a suffix.
  QString path = folder.filePath(stem + QStringLiteral(".jsonl"));
  for (int n = 2; QFileInfo::exists(path); ++n) path = folder.filePath(QStringLiteral("%1-%2.jsonl").arg(stem).arg(n));
  return path;
}

Studio::Studio(MainWindow* window, StudioStartup startup)
    : QObject(window),
      window_(window),
      startup_(std::move(startup)),
      statusTimer_(new QTimer(this)),
      eventLogLabel_(new QLabel(window)) {
  QString history = defaultHistoryFolder();
  if (startup_.useSettings) history = QSettings().value(QStringLiteral("calibration/historyFolder"), history).toString();
  if (startup_.historyFolder) history = *startup_.historyFolder;

  // The dark palette unless the operator chose the light one (View menu or --theme).
  Theme theme = Theme::Dark;
  if (startup_.useSettings)
    theme = themeFromName(QSettings().value(QStringLiteral("view/theme")).toString()).value_or(Theme::Dark);
  if (startup_.theme) theme = *startup_.theme;
  window_->setTheme(theme);
  connect(window_, &MainWindow::themeChanged, this, [this](Theme chosen) {
    if (startup_.useSettings) QSettings().setValue(QStringLiteral("view/theme"), themeName(chosen));
  });

  session_ = new DeviceSession(this);
  store_ = new CalibrationStore(history, this);
  auto config = [this] { return config_; };
  devicePanel_ = new DevicePanel(session_, window_);
  calibrationPanel_ = new CalibrationPanel(session_, store_, config, window_);
  teleopPanel_ = new TeleopPanel(session_, store_, config, window_);
  multiPosePanel_ = new MultiPosePanel(session_, store_, window_->sceneModel(), config, window_);
  deviationChart_ = new DeviationChart(session_, store_, config, window_);
  calibrationPanel_->setWindowTitle(tr("PAMC"));
  auto* comparisonPanel = new ComparisonPanel(store_, window_);
  outputPanel_ = new OutputPanel(window_);
  outputPanel_->setConfig(config_);
  takesPanel_ = new TakesPanel(session_, store_, config, window_);
  // The default layout (View > Reset Layout), one line a panel: devices on the left, the
  // calibration methods as tabs on the right, teleoperation and the live deviation side by side
  // at the bottom. New panels go in the same way (a tab behind one of these, or an area).
  window_->addPanel(devicePanel_, Qt::LeftDockWidgetArea);
  window_->addPanel(calibrationPanel_, Qt::RightDockWidgetArea);
  window_->addPanel(multiPosePanel_, Qt::RightDockWidgetArea, calibrationPanel_);
  window_->addPanel(comparisonPanel, Qt::RightDockWidgetArea, calibrationPanel_);
  // Takes in the right column (tall enough for its list, keyframes and timeline), so that the
  // teleoperation panel stays in sight while a take is recorded.
  window_->addPanel(takesPanel_, Qt::RightDockWidgetArea, calibrationPanel_);
  window_->addPanel(teleopPanel_, Qt::BottomDockWidgetArea, nullptr, 3);
  window_->addPanel(outputPanel_, Qt::BottomDockWidgetArea, teleopPanel_);
  window_->addPanel(deviationChart_, Qt::BottomDockWidgetArea, nullptr, 2);
  // The emergency stop: in the window's safety strip, never in a dock.
  window_->setEmergencyStop(teleopPanel_->emergencyStopButton());
  window_->resetLayout();
  eventLogLabel_->setObjectName(QStringLiteral("EventLogStatus"));
  window_->statusBar()->addPermanentWidget(eventLogLabel_);
  openEventLog();
  teleopPanel_->setEventLog(events_);
  takesPanel_->setEventLog(events_);
  // The camera tracking output (FreeD) follows the robot and the active calibration.
  connect(session_, &DeviceSession::devicesChanged, outputPanel_, [this] { outputPanel_->setRobot(session_->sharedRobot()); });
  connect(store_, &CalibrationStore::activeChanged, outputPanel_, [this] {
    outputPanel_->setCalibration(store_->active() ? std::optional<core::Pose>(store_->active()->result.X_WB) : std::nullopt);
  });
  // The multi-pose drive and teleoperation never command the robot together; any stop ends both.
  multiPosePanel_->setRobotBusyCheck([this] {
    if (teleopPanel_->loopRunning()) return tr("teleoperation is armed; disarm it first");
    if (takesPanel_->playActive()) return tr("a take is playing (or ready to play); stop it first");
    return QString();
  });
  connect(teleopPanel_, &TeleopPanel::emergencyStopped, multiPosePanel_, &MultiPosePanel::stop);
  // Takes: teleoperation's targets are recorded; a take plays only while nothing else drives the
  // robot (and teleoperation does not arm while a take owns it); the e-stop ends a play at once.
  teleopPanel_->setTargetObserver(
      [recorder = takesPanel_->recorder()](double t_s, const core::JointVector& q) { recorder->add(t_s, q); });
  takesPanel_->setTeleopRunning([this] { return teleopPanel_->loopRunning(); });
  takesPanel_->setRobotBusyCheck([this] {
    if (teleopPanel_->loopRunning()) return tr("teleoperation is armed; disarm it first");
    if (multiPosePanel_->isDriving()) return tr("a multi-pose drive is under way");
    return QString();
  });
  teleopPanel_->setArmCheck([this] {
    return takesPanel_->playActive() ? tr("a take is playing (or ready to play); stop it first") : QString();
  });
  connect(teleopPanel_, &TeleopPanel::emergencyStopped, takesPanel_, &TakesPanel::emergencyStop);

  createFileActions();
  // The scene is fed by its own steady timer (SceneModelUpdater), not by the session's poll.
  sceneFeed_ = new SceneModelUpdater(session_, window_->sceneModel(), this);
  // A robot_urdf that cannot be drawn (or strays from the model) is said, never fatal.
  connect(sceneFeed_, &SceneModelUpdater::robotGeometryProblem, this,
          [this](const QString& message) { window_->statusBar()->showMessage(tr("3D view: %1").arg(message), 30000); });
  sceneFeed_->setConfig(config_);
  sceneFeed_->setTeleopDriving([this] {
    const core::TeleopState teleop = teleopPanel_->status().state;
    return teleop == core::TeleopState::Engaged || teleop == core::TeleopState::Aligning;
  });
  connect(sceneFeed_, &SceneModelUpdater::liveSceneReady, this,
          [this] { window_->sceneView()->setCameraPreset(CameraPreset::Oblique); });
  connect(session_, &DeviceSession::connectFailed, this,
          [this](const QString& device, const QString& uri, const QString& reason) {
            record(devices::EventKind::Device, tr("%1 not connected: %2: %3").arg(device, uri, reason));
          });
  connect(session_, &DeviceSession::devicesChanged, this, [this] {
    recordDeviceChanges();
    sceneFeed_->devicesChanged();
    updateBase();
    updateStatus();
  });
  connect(store_, &CalibrationStore::activeChanged, this, [this] {
    if (const auto& active = store_->active()) {
      record(devices::EventKind::Calibration,
             loadingCalibration_.isEmpty()
                 ? tr("applied %1").arg(calibrationText(*active))
                 : tr("loaded %1 and applied %2").arg(QDir::toNativeSeparators(loadingCalibration_), calibrationText(*active)));
    } else {
      record(devices::EventKind::Calibration, tr("no calibration active"));
    }
    rebuildCollisionModel();
    sceneFeed_->reframe();  // the robot moved to its calibrated place: frame again
    updateBase();
    updateStatus();
    if (startup_.useSettings)
      QSettings().setValue(QStringLiteral("calibration/active"), store_->active() ? store_->active()->path : QString());
  });
  connect(teleopPanel_, &TeleopPanel::commandChanged, this, [this] {
    sceneFeed_->setCommandedJoints(teleopPanel_->status().last_command);
  });
  // The scrubbed take's posture as the ghost arm.
  connect(takesPanel_, &TakesPanel::ghostChanged, this, [this] { sceneFeed_->setGhostPosture(takesPanel_->ghostPosture()); });
  statusTimer_->setInterval(1000);
  connect(statusTimer_, &QTimer::timeout, this, &Studio::updateStatus);
  statusTimer_->start();
  window_->installEventFilter(this);
  rebuildCollisionModel();
}

void Studio::openEventLog() {
  const QString path = sessionEventLogPath(QDateTime::currentDateTime());
  try {
    events_ = std::make_shared<devices::EventLog>(path.toStdString());
    eventLogError_.clear();
    eventLogLabel_->setText(tr("Events: %1").arg(QFileInfo(path).fileName()));
    eventLogLabel_->setToolTip(tr("This session's event log: %1").arg(QDir::toNativeSeparators(path)));
    eventLogLabel_->setStyleSheet(QString());
  } catch (const std::exception& e) {
    // Never fatal: the app runs without its log, and says so.
    events_.reset();
    eventLogError_ = QString::fromUtf8(e.what());
    std::fprintf(stderr, "pamc-studio: event log not written: %s\n", e.what());
    eventLogLabel_->setText(tr("Event log OFF"));
    eventLogLabel_->setToolTip(tr("The session's event log could not be opened: %1").arg(eventLogError_));
    eventLogLabel_->setStyleSheet(
        QStringLiteral("color: %1; font-weight: bold;").arg(signalColourName(Signal::Danger, window_->palette())));
    window_->statusBar()->showMessage(tr("Event log not written: %1").arg(eventLogError_), 30000);
  }
}

void Studio::record(devices::EventKind kind, const QString& detail) {
  if (events_) events_->record(kind, detail.toStdString());
}

void Studio::recordDeviceChanges() {
  auto watch = [this](DeviceSeen& seen, const QString& name, bool connected, const QString& uri,
                      const devices::DeviceStatus& status) {
    if (connected != seen.connected || (connected && uri != seen.uri)) {
      if (seen.connected) record(devices::EventKind::Device, tr("%1 disconnected: %2").arg(name, seen.uri));
      if (connected) record(devices::EventKind::Device, tr("%1 connected: %2").arg(name, uri));
      seen = DeviceSeen{connected, uri, devices::Link::Disconnected};
    }
    if (!connected || status.link == seen.link) return;
    if (status.link == devices::Link::Failed)
      record(devices::EventKind::Device,
             tr("%1 link failed: %2: %3")
                 .arg(name, uri, status.last_error.empty() ? tr("no reason given") : QString::fromStdString(status.last_error)));
    else if (status.link == devices::Link::Connected && seen.link == devices::Link::Failed)
      record(devices::EventKind::Device, tr("%1 link restored: %2").arg(name, uri));
    seen.link = status.link;
  };
  watch(trackerSeen_, tr("tracker"), session_->hasTracker(), session_->trackerUri(), session_->trackerStatus());
  watch(robotSeen_, tr("robot"), session_->hasRobot(), session_->robotUri(), session_->robotStatus());
}

bool Studio::loadCalibration(const QString& path, QString* error) {
  loadingCalibration_ = path;
  const bool loaded = store_->applyFile(path, error);
  loadingCalibration_.clear();
  if (!loaded)
    record(devices::EventKind::Calibration, tr("not loaded: %1").arg(error ? *error : QDir::toNativeSeparators(path)));
  return loaded;
}

void Studio::rebuildCollisionModel() {
  sceneFeed_->setCollisionModel(nullptr);
  collision_.reset();
  const auto chain = core::robotModelByName(config_.robot_model);
  if (!chain) return;
  core::SafetyLimits limits = config_.safety;
  core::Pose X_WB = core::Pose::Identity();
  if (store_->active()) {
    X_WB = store_->active()->result.X_WB;
  } else {
    // Without a calibration nobody knows where the base is in W: boxes given in W are left out.
    std::erase_if(limits.keep_out, [](const core::KeepOutBox& box) { return box.frame == core::KeepOutBox::Frame::World; });
  }
  try {
    collision_ = std::make_unique<core::CollisionModel>(*chain, limits, X_WB, config_.X_FT);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pamc-studio: no collision model for the clearance display: %s\n", e.what());
  }
  sceneFeed_->setCollisionModel(collision_.get());
}

Studio::~Studio() {
  window_->removeEventFilter(this);
  // Teleoperation, a take and a multi-pose drive end before the devices they drive are closed.
  teleopPanel_->disarm();
  takesPanel_->stopPlay();
  multiPosePanel_->stop();
}

void Studio::start() {
  QSettings settings;
  QString configFile = startup_.useSettings ? settings.value(QStringLiteral("studio/configFile")).toString() : QString();
  if (startup_.studioConfigPath) configFile = *startup_.studioConfigPath;
  if (!configFile.isEmpty()) {
    QString error;
    if (!openConfig(configFile, &error)) {
      std::fprintf(stderr, "pamc-studio: %s\n", qPrintable(error));
      window_->statusBar()->showMessage(tr("Studio configuration not loaded, defaults in use: %1").arg(error), 15000);
    }
  }

  // The static picture (with the bodies' marker layouts) until live data replaces it.
  try {
    const DemoSceneInfo demo = loadDemoScene(*window_->sceneModel(), config_);
    window_->setSceneDescription(tr("%1; robot model %2").arg(demo.description, demo.robotModel));
    sceneFeed_->applyConfiguredMarkers();  // the configuration's marker layouts over the example's
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pamc-studio: %s\n", e.what());
    window_->setSceneDescription(tr("Example scene not loaded: %1").arg(QString::fromUtf8(e.what())));
  }

  if (startup_.useSettings) {
    // A layout saved by another version (or none) leaves the default one, inside the screen.
    window_->restoreLayout(settings.value(QStringLiteral("window/geometry")).toByteArray(),
                           settings.value(QStringLiteral("window/state")).toByteArray());
    calibrationPanel_->setFrameCount(settings.value(QStringLiteral("calibration/frames"), 30).toInt());
    const QString active = settings.value(QStringLiteral("calibration/active")).toString();
    if (!active.isEmpty()) {
      QString error;
      if (!loadCalibration(active, &error))
        window_->statusBar()->showMessage(tr("Last calibration not restored: %1").arg(error), 15000);
    }
  }

  QString tracker = startup_.useSettings ? settings.value(QStringLiteral("devices/tracker")).toString() : QString();
  QString robot = startup_.useSettings ? settings.value(QStringLiteral("devices/robot")).toString() : QString();
  if (startup_.simulated || (tracker.isEmpty() && robot.isEmpty() && !startup_.trackerUri && !startup_.robotUri)) {
    tracker = robot = QStringLiteral("sim://");
  }
  if (startup_.trackerUri) tracker = *startup_.trackerUri;
  if (startup_.robotUri) robot = *startup_.robotUri;
  if (!tracker.isEmpty()) {
    devicePanel_->setTrackerUri(tracker);
    devicePanel_->connectTracker();
  }
  if (!robot.isEmpty()) {
    devicePanel_->setRobotUri(robot);
    devicePanel_->connectRobot();
  }
  updateBase();
  updateStatus();
}

void Studio::saveSettings() {
  if (!startup_.useSettings) return;
  QSettings settings;
  settings.setValue(QStringLiteral("window/geometry"), window_->saveGeometry());
  settings.setValue(QStringLiteral("window/state"), window_->saveLayoutState());
  settings.setValue(QStringLiteral("view/theme"), themeName(window_->theme()));
  settings.setValue(QStringLiteral("devices/tracker"), devicePanel_->trackerUri());
  settings.setValue(QStringLiteral("devices/robot"), devicePanel_->robotUri());
  settings.setValue(QStringLiteral("calibration/frames"), calibrationPanel_->frameCount());
  settings.setValue(QStringLiteral("calibration/historyFolder"), store_->historyFolder());
  settings.setValue(QStringLiteral("calibration/active"), store_->active() ? store_->active()->path : QString());
  settings.setValue(QStringLiteral("studio/configFile"), configPath_);
}

bool Studio::eventFilter(QObject* watched, QEvent* event) {
  if (watched == window_ && event->type() == QEvent::Close) saveSettings();
  return QObject::eventFilter(watched, event);
}

bool Studio::openConfig(const QString& path, QString* error) {
  try {
    core::StudioConfig config = core::readStudioConfig(path.toStdString());
    if (!core::robotModelByName(config.robot_model))
      throw core::InputError(path.toStdString() + ": robot_model: unknown model \"" + config.robot_model + "\"");
    setConfig(config);
    configPath_ = path;
    if (startup_.useSettings) QSettings().setValue(QStringLiteral("studio/configFile"), path);
    return true;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return false;
  }
}

bool Studio::saveConfig(const QString& path, QString* error) {
  try {
    core::writeStudioConfig(path.toStdString(), config_);
    configPath_ = path;
    if (startup_.useSettings) QSettings().setValue(QStringLiteral("studio/configFile"), path);
    return true;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return false;
  }
}

void Studio::setConfig(const core::StudioConfig& config) {
  // A running loop was built from the old limits and mounts: it stops before they change.
  if (teleopPanel_->loopRunning()) teleopPanel_->disarm();
  if (takesPanel_->playActive()) takesPanel_->stopPlay();
  config_ = config;
  sceneFeed_->setConfig(config_);
  outputPanel_->setConfig(config_);
  takesPanel_->configChanged();
  if (const auto& errors = sceneFeed_->bodyGeometryErrors(); !errors.empty())
    window_->statusBar()->showMessage(
        tr("Body drawn without markers: %1").arg(QString::fromStdString(errors.front())), 15000);
  rebuildCollisionModel();
  updateScene();
}

void Studio::createFileActions() {
  auto* open = new QAction(tr("&Open Studio Configuration..."), this);
  open->setObjectName(QStringLiteral("actionOpenConfig"));
  open->setShortcut(QKeySequence::Open);
  auto* save = new QAction(tr("Save Studio Configuration &As..."), this);
  save->setObjectName(QStringLiteral("actionSaveConfig"));
  save->setShortcut(QKeySequence::SaveAs);
  auto* edit = new QAction(tr("&Edit Studio Configuration..."), this);
  edit->setObjectName(QStringLiteral("actionEditConfig"));
  auto* load = new QAction(tr("&Load Calibration..."), this);
  load->setObjectName(QStringLiteral("actionLoadCalibration"));
  connect(open, &QAction::triggered, this, [this] {
    const QString path = QFileDialog::getOpenFileName(window_, tr("Open Studio Configuration"), configPath_,
                                                      tr("Studio configuration (*.json)"));
    if (path.isEmpty()) return;
    QString error;
    if (!openConfig(path, &error)) QMessageBox::warning(window_, tr("Open Studio Configuration"), error);
  });
  connect(save, &QAction::triggered, this, [this] {
    const QString path = QFileDialog::getSaveFileName(
        window_, tr("Save Studio Configuration"), configPath_.isEmpty() ? QStringLiteral("studio.json") : configPath_,
        tr("Studio configuration (*.json)"));
    if (path.isEmpty()) return;
    QString error;
    if (!saveConfig(path, &error)) QMessageBox::warning(window_, tr("Save Studio Configuration"), error);
  });
  connect(edit, &QAction::triggered, this, &Studio::editConfig);
  connect(load, &QAction::triggered, this, [this] {
    const QString path = QFileDialog::getOpenFileName(window_, tr("Load Calibration"), store_->historyFolder(),
                                                      tr("Calibration results (*.json)"));
    if (path.isEmpty()) return;
    QString error;
    if (!loadCalibration(path, &error)) QMessageBox::warning(window_, tr("Load Calibration"), error);
  });
  window_->addFileActions({open, save, edit, load});
}

void Studio::editConfig() {
  QDialog dialog(window_);
  dialog.setWindowTitle(tr("Studio Configuration (pamc-studio/1)"));
  auto* layout = new QVBoxLayout(&dialog);
  auto* help = new QLabel(tr("Units are in the key names (mm, deg, ms). Unknown keys and out-of-range values are "
                             "refused with their name."),
                          &dialog);
  help->setWordWrap(true);
  auto* text = new QPlainTextEdit(&dialog);
  text->setFont(QFontDatabase::systemFont(QFontDatabase::FixedFont));
  text->setPlainText(QString::fromStdString(core::studioConfigToJson(config_).dump(2)));
  auto* error = new QLabel(&dialog);
  error->setWordWrap(true);
  error->setStyleSheet(QStringLiteral("color: %1;").arg(signalColourName(Signal::Danger, dialog.palette())));
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
  layout->addWidget(help);
  layout->addWidget(text, 1);
  layout->addWidget(error);
  layout->addWidget(buttons);
  dialog.resize(640, 720);
  connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
  connect(buttons, &QDialogButtonBox::accepted, &dialog, [&] {
    try {
      const std::string source = "edited configuration";
      const std::string content = text->toPlainText().toStdString();
      nlohmann::json doc;
      try {
        doc = nlohmann::json::parse(content);
      } catch (const nlohmann::json::parse_error& e) {
        throw core::InputError(source + ": not valid JSON: " + e.what());
      }
      core::StudioConfig config = core::studioConfigFromJson(doc, source);
      config.folder = config_.folder;  // body_geometry and robot_urdf paths stay relative to the opened file
      if (!core::robotModelByName(config.robot_model))
        throw core::InputError(source + ": robot_model: unknown model \"" + config.robot_model + "\"");
      setConfig(config);
      dialog.accept();
    } catch (const std::exception& e) {
      error->setText(QString::fromUtf8(e.what()));
    }
  });
  dialog.exec();
}

void Studio::updateBase() {
  SceneModel& model = *window_->sceneModel();
  if (store_->active()) model.setFrame(SceneModel::kBaseFrame, store_->active()->result.X_WB);
  else if (session_->hasRobot() || session_->hasTracker()) model.removeFrame(SceneModel::kBaseFrame);
  updateScene();
}

void Studio::updateScene() { sceneFeed_->update(); }

void Studio::updateStatus() {
  recordDeviceChanges();
  if (events_) {
    const std::string error = events_->lastError();
    if (!error.empty() && eventLogError_ != QString::fromStdString(error)) {
      eventLogError_ = QString::fromStdString(error);
      eventLogLabel_->setText(tr("Event log FAILING"));
      eventLogLabel_->setToolTip(eventLogError_);
      eventLogLabel_->setStyleSheet(
        QStringLiteral("color: %1; font-weight: bold;").arg(signalColourName(Signal::Danger, window_->palette())));
      window_->statusBar()->showMessage(tr("Event log not written: %1").arg(eventLogError_), 30000);
    }
  }
  window_->setCalibrationStatus(store_->statusText());
  if (!session_->hasTracker() && !session_->hasRobot()) return;  // the example's description stays
  QStringList parts;
  parts << tr("Live: tracker %1").arg(session_->hasTracker() ? session_->trackerUri() : tr("none"));
  parts << tr("robot %1").arg(session_->hasRobot() ? session_->robotUri() : tr("none"));
  if (!store_->active()) parts << tr("robot base not calibrated: drawn at W");
  window_->setSceneDescription(parts.join(QStringLiteral("; ")));
}

}  // namespace pamc::ui
