#pragma once
// Live consistency of the active calibration: the robot-mounted drift body (the studio
// configuration's drift_body, default the CRBM) as the tracker sees it, X_WM, against where the
// calibration and the robot say it is, X_WB * X_BF * X_F_drift. Their deviation, dp (eq. 6, mm)
// and dtheta (eq. 7, degrees), is plotted over the last ~30 s with the configuration's drift
// thresholds as dashed lines; a calibration that has gone stale (the tracker or the base moved)
// shows as a curve above them.
//
// Why it exists: the operator must see at a glance whether X_WB still holds before trusting
// teleoperation. Updated from a 10 Hz timer (each point compares the mean pose of that tick's
// frames with the newest robot state), never per tracker frame. Nothing is plotted while
// no calibration is active or the body is out of sight (the label says which).
// Usage: new DeviationChart(session, store, config, parent) and dock it. GUI thread only.

#include "pamc/core/Deviation.h"
#include "pamc/core/StudioConfig.h"
#include "pamc/ui/Theme.h"

#include <QDockWidget>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

class QChart;
class QLabel;
class QTimer;

namespace pamc::ui {

class CalibrationStore;
class DeviceSession;

class DeviationChart : public QDockWidget {
  Q_OBJECT

 public:
  static constexpr double kWindowS = 30.0;
  static constexpr int kIntervalMs = 100;

  DeviationChart(DeviceSession* session, CalibrationStore* store, std::function<core::StudioConfig()> config,
                 QWidget* parent = nullptr);
  ~DeviationChart() override;

  // Points currently plotted (per series), the newest deviation, and the thresholds drawn.
  int pointCount() const;
  std::optional<core::Deviation> latest() const { return latest_; }
  double positionThresholdMm() const;
  double rotationThresholdDeg() const;
  QString statusText() const;
  // The chart drawn (Qt Charts): series "deviationPosition", "deviationRotation" and the threshold
  // lines "deviationPositionThreshold", "deviationRotationThreshold" by object name.
  QChart* chart() const;
  // Takes one point now (the timer does it every kIntervalMs).
  void sample();
  void clear();

 protected:
  void changeEvent(QEvent* event) override;

 private:
  struct Impl;
  void setStatus(const QString& text, std::optional<Signal> colour = std::nullopt);

  DeviceSession* session_;
  CalibrationStore* store_;
  std::function<core::StudioConfig()> config_;
  std::unique_ptr<Impl> d;
  QLabel* status_;
  QTimer* timer_;
  std::uint64_t lastSequence_ = 0;
  std::optional<core::Deviation> latest_;
};

}  // namespace pamc::ui
