#pragma once
// The Output panel: the camera pose out to a render engine as FreeD D1 over UDP
// (devices::FreedOutput). On/off, destination HOST:PORT, camera id and rate (from
// outputs.freed of the studio configuration, editable here for the session), and what the
// output reports: sending or why nothing is sent (robot not connected, no calibration active,
// ...), packets sent, the last error. Changing a setting while on restarts the output with it.
// Refreshed by a timer (reading the status only takes the output's lock).
//
// Usage: auto* panel = new OutputPanel(window); panel->setConfig(config);
//        panel->setRobot(session->sharedRobot()); panel->setCalibration(X_WB); panel->setOn(true);
// GUI thread only.

#include "pamc/core/StudioConfig.h"
#include "pamc/devices/Robot.h"
#include "pamc/devices/net/FreedOutput.h"

#include <QDockWidget>

#include <memory>
#include <optional>

class QCheckBox;
class QLabel;
class QLineEdit;
class QSpinBox;
class QTimer;

namespace pamc::ui {

class OutputPanel : public QDockWidget {
  Q_OBJECT

 public:
  explicit OutputPanel(QWidget* parent = nullptr);
  ~OutputPanel() override;

  // The robot model, camera mount and outputs.freed (destination, id, rate, studio frame, delay).
  void setConfig(const core::StudioConfig& config);
  void setRobot(std::shared_ptr<devices::Robot> robot);
  void setCalibration(std::optional<core::Pose> X_WB);

  // Turns the output on (false, with the reason shown, when the settings or the destination are
  // unusable) or off.
  bool setOn(bool on);
  bool isOn() const;
  std::optional<devices::FreedOutputStatus> outputStatus() const;
  // The status line as shown: "Sending to HOST:PORT at 50.0 Hz" or "Not sending: why".
  QString statusText() const;
  void refresh();

 private:
  bool restart();

  core::StudioConfig config_;
  std::shared_ptr<devices::Robot> robot_;
  std::optional<core::Pose> X_WB_;
  std::unique_ptr<devices::FreedOutput> output_;
  QString problem_;  // why the output could not be started
  QCheckBox* on_;
  QLineEdit* destination_;
  QSpinBox* cameraId_;
  QSpinBox* rate_;
  QLabel* state_;
  QLabel* packets_;
  QLabel* error_;
  QTimer* timer_;
};

}  // namespace pamc::ui
