#pragma once
// The teleoperation panel: mode (aligned or relative) and translation scale, the state machine
// in plain words (DISABLED, ARMED, ALIGNING, ENGAGED, HALTED: reason), Arm/Disarm, a
// hold-to-engage button (and the Space key held: the dead-man), Confirm alignment, reduced speed,
// speed and limit usage bars from TeleopStatus::usage, the arm's smallest clearance, why it
// cannot engage, and the session's halts. Its emergency stop (emergencyStopButton(), meant for an
// always-visible safety strip, and the Esc key in every window of the app, modal dialogs included)
// stops the robot at once, with or without teleoperation running.
//
// The dead-man is a heartbeat (DeadmanHold): while Space or the button is held, a timer calls
// TeleopLoop::heartbeat() every kHeartbeatMs, and the loop releases by itself after
// safety.deadman_timeout_ms without one, so a stalled GUI thread lets go of the robot. The panel
// lets go at once when the main window loses focus or is deactivated, the application becomes
// inactive, a modal dialog or a popup opens (it would swallow the key release), or the heartbeat
// finds that the GUI thread stalled (the loop has released by then: the operator presses again).
//
// It drives a devices::TeleopLoop built at Arm from the session's shared devices, the active
// calibration's X_WB and the studio configuration; the loop runs on its own thread and this
// panel only posts operator actions and reads status() from a timer. The loop ends (robot
// stopped) when a device disconnects or the active calibration changes. With an event log
// (setEventLog) the loop records into it and the halts list is read back from its file; without
// one the halts come from the loop's memory. GUI thread only.

#include "pamc/core/StudioConfig.h"
#include "pamc/devices/EventLog.h"
#include "pamc/devices/teleop/TeleopLoop.h"

#include "pamc/ui/DeadmanHold.h"

#include <QDockWidget>

#include <cstdint>
#include <functional>
#include <memory>

class QCheckBox;
class QComboBox;
class QDateTime;
class QDoubleSpinBox;
class QLabel;
class QListWidget;
class QProgressBar;
class QPushButton;
class QTimer;

namespace pamc::ui {

class CalibrationStore;
class DeviceSession;

class TeleopPanel : public QDockWidget {
  Q_OBJECT

 public:
  // The heartbeat period while the dead-man is held: 25 Hz, above the loop's 20 Hz minimum.
  static constexpr int kHeartbeatMs = DeadmanHold::kHeartbeatMs;

  TeleopPanel(DeviceSession* session, CalibrationStore* store, std::function<core::StudioConfig()> config,
              QWidget* parent = nullptr);
  ~TeleopPanel() override;

  QPushButton* emergencyStopButton() const { return estop_; }

  // Where the loops this panel starts record their events, and where the halts list is read
  // from (nullptr: none, the halts come from the loop's memory).
  void setEventLog(std::shared_ptr<devices::EventLog> log);
  // Called on the loop's thread with every joint target the robot accepted (the Takes panel's
  // recorder: devices::TakeRecorder::add); given to the running loop and to every loop armed
  // after. Must be quick.
  void setTargetObserver(std::function<void(double t_s, const core::JointVector& joints)> observer);
  // Asked at Arm: a non-empty reason refuses it (another panel drives the robot: a take plays).
  void setArmCheck(std::function<QString()> check) { armCheck_ = std::move(check); }

  // The operator actions (buttons and keys call these).
  bool arm();  // false with the reason in the log when preconditions fail
  void disarm();
  void engage();
  void release();
  void confirmAlignment();
  void emergencyStop();

  bool loopRunning() const { return static_cast<bool>(loop_); }
  // The operator holds the dead-man (Space or the engage button) and the heartbeat runs.
  bool deadmanHeld() const { return hold_->held(); }
  bool reducedSpeed() const;
  // The loop's status (Disabled when no loop runs), as last read by the timer or refresh().
  const devices::TeleopStatus& status() const { return status_; }
  QString stateText() const;
  QStringList haltLog() const;
  void refresh();

 signals:
  // The commanded flange pose changed (nullopt: nothing commanded), for the 3D view's ghost.
  void commandChanged();
  // The emergency stop was used (button or Esc): anything else driving the robot stops too.
  void emergencyStopped();

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  void endLoop(const QString& why);
  void log(const QString& line, const QDateTime& when);
  void log(const QString& line);
  // The dead-man let go (why empty: the operator's release; else said in the log).
  void holdReleased(const QString& why);
  void readEventLog();
  void showClearance();

  DeviceSession* session_;
  CalibrationStore* store_;
  std::function<core::StudioConfig()> config_;
  std::unique_ptr<devices::TeleopLoop> loop_;
  core::SafetyLimits loopLimits_;  // those the running loop was built with
  devices::TeleopStatus status_;
  DeadmanHold* hold_;  // the dead-man: Space or the engage button held
  const QEvent* lastEscape_ = nullptr;  // one Esc press is one stop, however far it propagates
  std::shared_ptr<devices::EventLog> events_;
  std::function<void(double, const core::JointVector&)> targetObserver_;
  std::function<QString()> armCheck_;
  static constexpr int kReadAttempts = 3;  // failed reads in a row before the file is given up
  std::int64_t eventBytesRead_ = -1;  // size of the log file when last read
  std::size_t eventsShown_ = 0;       // events of the file already looked at
  int readFailures_ = 0;
  bool eventReadFailed_ = false;
  std::vector<devices::HaltEvent> unconfirmed_;  // from the loop's memory, not yet read from the file

  QComboBox* mode_;
  QDoubleSpinBox* scale_;
  QLabel* state_;
  QLabel* notice_;
  QLabel* blocker_;
  QCheckBox* reduced_;
  QPushButton* arm_;
  QPushButton* engage_;
  QPushButton* confirm_;
  QPushButton* estop_;
  QProgressBar* linear_;
  QProgressBar* angular_;
  QProgressBar* jointSpeed_;
  QProgressBar* jointAcceleration_;
  QLabel* condition_;
  QLabel* clearance_;
  QListWidget* halts_;
  QTimer* timer_;
};

}  // namespace pamc::ui
