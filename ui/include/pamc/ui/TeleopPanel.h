#pragma once
// The teleoperation panel: mode (aligned or relative) and translation scale, the state machine
// in plain words (DISABLED, ARMED, ALIGNING, ENGAGED, HALTED: reason), Arm/Disarm, a
// hold-to-engage button (and the Space key held: the dead-man), Confirm alignment, speed and
// limit usage bars from TeleopStatus::usage, and a log of every halt. Its emergency stop
// (emergencyStopButton(), meant for an always-visible toolbar, and the Esc key anywhere in the
// app) stops the robot at once, with or without teleoperation running.
//
// It drives a devices::TeleopLoop built at Arm from the session's shared devices, the active
// calibration's X_WB and the studio configuration; the loop runs on its own thread and this
// panel only posts operator actions and reads status() from a timer. The loop ends (robot
// stopped) when a device disconnects or the active calibration changes. Releasing the key or
// the button, or the app losing focus, releases the dead-man. GUI thread only.

#include "pamc/core/StudioConfig.h"
#include "pamc/devices/teleop/TeleopLoop.h"

#include <QDockWidget>

#include <functional>
#include <memory>

class QComboBox;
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
  TeleopPanel(DeviceSession* session, CalibrationStore* store, std::function<core::StudioConfig()> config,
              QWidget* parent = nullptr);
  ~TeleopPanel() override;

  QPushButton* emergencyStopButton() const { return estop_; }

  // The operator actions (buttons and keys call these).
  bool arm();  // false with the reason in the log when preconditions fail
  void disarm();
  void engage();
  void release();
  void confirmAlignment();
  void emergencyStop();

  bool loopRunning() const { return static_cast<bool>(loop_); }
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
  void log(const QString& line);

  DeviceSession* session_;
  CalibrationStore* store_;
  std::function<core::StudioConfig()> config_;
  std::unique_ptr<devices::TeleopLoop> loop_;
  devices::TeleopStatus status_;
  bool engaged_ = false;  // the dead-man is held

  QComboBox* mode_;
  QDoubleSpinBox* scale_;
  QLabel* state_;
  QLabel* notice_;
  QPushButton* arm_;
  QPushButton* engage_;
  QPushButton* confirm_;
  QPushButton* estop_;
  QProgressBar* linear_;
  QProgressBar* angular_;
  QProgressBar* jointSpeed_;
  QProgressBar* jointAcceleration_;
  QLabel* condition_;
  QListWidget* halts_;
  QTimer* timer_;
};

}  // namespace pamc::ui
