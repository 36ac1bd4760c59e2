#pragma once
// The operator application put together on a MainWindow: the device session, the calibration
// history and the studio configuration, the device, calibration and teleoperation panels, the
// always-visible emergency stop in the window's safety strip, the live 3D scene and the persisted settings.
//
// Why it exists: MainWindow stays a thin shell and each panel does one job; this is the one
// place that wires them to each other and to the scene. The live scene is fed by a
// SceneModelUpdater on its own steady cadence (40 Hz while data arrives): tracked bodies relative to the reference W,
// the robot drawn by forward kinematics from its joint state and placed by the active
// calibration X_WB (at W while there is none, which the status bar says), the ghost of the
// commanded flange during teleoperation.
//
// Usage (pamc-studio's main, and the widget tests):
//   MainWindow window; Studio studio(&window, options); studio.start(); window.show();
// Settings (QSettings, the application's organisation and name): window geometry and dock
// layout (MainWindow::kLayoutVersion; another version's is not restored), the theme (dark unless
// chosen otherwise), the last tracker and robot URIs, the frame count, the history folder, the
// last studio configuration file and the active calibration file.
//
// Each session writes an event log (devices::EventLog, JSON lines) at
// $XDG_STATE_HOME/pamc-studio/events-YYYYMMDD-HHMMSS.jsonl (~/.local/state when unset): the
// teleoperation loop records arm, engage, release, halts and e-stops into it, the studio itself
// device connections, disconnections and failures (kind device) and calibrations loaded and
// applied (kind calibration), the Takes panel and its player the takes saved, recorded and
// played (kind take); the teleoperation panel shows the halts read back from it. A log
// that cannot be opened or written is said in the status bar, and the app goes on without it.
// The scene also shows the configuration's keep-out boxes and, while the robot moves, the arm's
// smallest clearance from the collision model. GUI thread only.

#include "pamc/core/StudioConfig.h"
#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/devices/DeviceStatus.h"
#include "pamc/devices/EventLog.h"
#include "pamc/ui/Theme.h"

#include <QDateTime>
#include <QObject>
#include <QString>

#include <memory>
#include <optional>

class QAction;
class QLabel;
class QTimer;

namespace pamc::core {
class CollisionModel;
}

namespace pamc::ui {

class CalibrationPanel;
class CalibrationStore;
class DevicePanel;
class DeviceSession;
class SceneModelUpdater;
class DeviationChart;
class MainWindow;
class MultiPosePanel;
class OutputPanel;
class TakesPanel;
class TeleopPanel;

struct StudioStartup {
  bool simulated = false;                 // --sim: connect tracker and robot to sim://
  std::optional<QString> trackerUri;      // explicit sources override the settings
  std::optional<QString> robotUri;
  std::optional<QString> historyFolder;   // where calibrations are saved
  std::optional<QString> studioConfigPath;
  std::optional<Theme> theme;             // --theme: else the saved choice, else dark
  bool useSettings = true;                // false: neither read nor write QSettings (tests)
};

class Studio : public QObject {
  Q_OBJECT

 public:
  Studio(MainWindow* window, StudioStartup startup = {});
  ~Studio() override;

  // Restores settings and connects the devices: the simulated studio with --sim or when no
  // source was ever configured, else the last (or the given) URIs.
  void start();
  // Writes the window layout and the choices to QSettings (also done when the window closes).
  void saveSettings();

  const core::StudioConfig& config() const { return config_; }
  QString configPath() const { return configPath_; }
  // Replaces the configuration from a pamc-studio/1 file; false with the reason (file, key).
  bool openConfig(const QString& path, QString* error = nullptr);
  bool saveConfig(const QString& path, QString* error = nullptr);
  // Replaces the configuration in memory (the edit dialog uses it).
  void setConfig(const core::StudioConfig& config);

  DeviceSession* session() const { return session_; }
  CalibrationStore* calibrations() const { return store_; }
  DevicePanel* devicePanel() const { return devicePanel_; }
  CalibrationPanel* calibrationPanel() const { return calibrationPanel_; }
  MultiPosePanel* multiPosePanel() const { return multiPosePanel_; }
  DeviationChart* deviationChart() const { return deviationChart_; }
  TeleopPanel* teleopPanel() const { return teleopPanel_; }
  TakesPanel* takesPanel() const { return takesPanel_; }
  SceneModelUpdater* sceneFeed() const { return sceneFeed_; }

  // Feeds the newest device data into the scene now (the session's updated() does it).
  void updateScene();

  // This session's event log, or nullptr when it could not be opened (eventLogError() says why).
  std::shared_ptr<devices::EventLog> eventLog() const { return events_; }
  QString eventLogError() const { return eventLogError_; }
  // Where a session started at `start` writes its events (the XDG state directory; a name
  // already taken gets a suffix, -2, -3, ...).
  static QString sessionEventLogPath(const QDateTime& start);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  struct DeviceSeen {
    bool connected = false;
    QString uri;
    devices::Link link = devices::Link::Disconnected;
  };
  void createFileActions();
  void updateBase();
  void updateStatus();
  void editConfig();
  void openEventLog();
  void record(devices::EventKind kind, const QString& detail);
  void recordDeviceChanges();
  bool loadCalibration(const QString& path, QString* error);
  void rebuildCollisionModel();

  MainWindow* window_;
  StudioStartup startup_;
  core::StudioConfig config_;
  QString configPath_;
  DeviceSession* session_;
  CalibrationStore* store_;
  DevicePanel* devicePanel_;
  CalibrationPanel* calibrationPanel_;
  MultiPosePanel* multiPosePanel_;
  DeviationChart* deviationChart_;
  TeleopPanel* teleopPanel_;
  OutputPanel* outputPanel_;  // the camera tracking output (FreeD D1)
  TakesPanel* takesPanel_;    // takes: record, keyframe, play (TakesPanel.h)
  QTimer* statusTimer_;
  QLabel* eventLogLabel_;
  std::shared_ptr<devices::EventLog> events_;
  QString eventLogError_;
  DeviceSeen trackerSeen_, robotSeen_;
  QString loadingCalibration_;  // the file being loaded, while it is applied
  std::unique_ptr<core::CollisionModel> collision_;  // for the clearance shown while moving
  SceneModelUpdater* sceneFeed_ = nullptr;  // device state into the scene (SceneModelUpdater.h)
};

}  // namespace pamc::ui
