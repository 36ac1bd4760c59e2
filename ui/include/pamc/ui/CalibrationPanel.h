#pragma once
// One-click PAMC calibration (the paper's eq. 3-4). Calibrate checks that the CRBM and the
// reference W are both visible and that the robot is still, then averages a configurable number
// of tracker frames (default 30) with a progress bar and a Cancel button, polling the session
// from a timer so the GUI never waits. It runs core::calibrate(..., Method::Pamc) and shows X_WB
// with its residual, its uncertainty and its deviation (eq. 6 and 7) from the previous
// calibration (the active one, else the newest saved). Save writes a new file into the history
// (CalibrationStore); Apply makes the result active.
//
// The capture is devices::CaptureSequencer in place (the sequence `pamc-cli capture` runs): each
// frame paired with the controller's reported flange pose, checked at every frame against the
// model's forward kinematics of the reported joints times robot_tool_in_flange. Capture aborts,
// with the reason shown, when the robot moves, the controller's pose disagrees with the model
// beyond robot_pose_tolerance (both poses named) or is missing, a body stays out of sight, or a
// device disconnects. The samples carry crbm_tolerance when configured. GUI thread only.

#include "pamc/core/CalibrationResult.h"
#include "pamc/core/Samples.h"
#include "pamc/core/StudioConfig.h"
#include "pamc/devices/capture/CaptureSequencer.h"

#include <QDockWidget>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

class QLabel;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTimer;

namespace pamc::ui {

class CalibrationStore;
class DeviceSession;

class CalibrationPanel : public QDockWidget {
  Q_OBJECT

 public:
  // config: the studio configuration in force (body names, X_FTc); it is read at each start.
  CalibrationPanel(DeviceSession* session, CalibrationStore* store, std::function<core::StudioConfig()> config,
                   QWidget* parent = nullptr);

  int frameCount() const;
  void setFrameCount(int frames);

  // The button actions, for tests and shortcuts.
  bool startCalibration();  // false when a pre-check failed (the reason is shown)
  void cancel();
  bool save();
  bool apply();

  bool isCapturing() const;
  const std::optional<core::CalibrationResult>& result() const { return result_; }
  QString message() const;  // the line under the buttons: progress, success or why it failed

 signals:
  void finished(bool ok);

 private:
  void step();
  void fail(const QString& why);
  void finish();
  void showResult();
  void updateButtons();

  DeviceSession* session_;
  CalibrationStore* store_;
  std::function<core::StudioConfig()> config_;

  QSpinBox* frames_;
  QPushButton* calibrate_;
  QPushButton* cancel_;
  QPushButton* save_;
  QPushButton* apply_;
  QProgressBar* progress_;
  QLabel* message_;
  QLabel* details_;
  QTimer* timer_;

  // The capture in progress.
  core::StudioConfig captureConfig_;
  core::SampleSet samples_;
  std::uint64_t lastSequence_ = 0;
  std::unique_ptr<devices::CaptureSequencer> sequencer_;  // the capture in progress (in place, every frame a sample)
  qint64 startedMs_ = 0;
  bool capturing_ = false;

  std::optional<core::CalibrationResult> result_;
  QString savedPath_;
};

}  // namespace pamc::ui
