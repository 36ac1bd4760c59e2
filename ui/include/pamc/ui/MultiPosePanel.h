#pragma once
// The multi-pose calibration wizard: for a marker body on the flange whose mount is unknown (a
// GRBM, or the CRBM as a cross-check), it plans well-conditioned postures with the core planner
// for the configured robot model and workspace (shown as ghost flanges in the 3D view), drives
// the robot through them after the operator has confirmed, and at each posture waits until the
// robot's joints AND the marker body have been still for the settle time, then captures one
// sample: the robust mean of N frames of the body in W, paired with a robot state measured
// during those frames (never one from before the robot settled). Robots the app does not drive
// are calibrated with "Capture here" at postures the operator chooses.
//
// The plan is made clear of the whole-arm collision model (core::CollisionModel: links, camera
// volume, floor, keep-out boxes; the planner drops postures and orders moves with it), and before
// the robot moves every straight joint move of the drive, from where the robot stands through the
// planned poses, is checked again with the configuration then in force; a move that would come
// closer than safety.min_clearance_mm is refused with the reason, and nothing moves.
//
// Observability (core handeye/Observability.h) is shown live after every sample, in the core's
// words: what rotation is still missing. Solve runs every multi-pose method of core::calibrate()
// and lists them side by side (base, residuals, uncertainty, holdout, mount check, or the reason
// a method refused); the recommended method (ml) is highlighted and selected. Save writes the
// selected result into the history (never overwriting), Apply makes it active, as in the PAMC
// panel.
//
// Stop ends the drive at once (an immediate stop to the robot) and keeps the samples taken;
// Drive resumes with the next pose not yet captured. A device that disconnects, a robot error, a
// robot that stops short of its target or a body that stays out of sight ends the drive with the
// reason shown; the samples taken stay. The drive itself is devices::CaptureSequencer (the same
// sequence `pamc-cli capture` runs: moves, stillness, frames, the controller's pose checked against
// the model at every frame), stepped by a GUI-thread timer that feeds it the session's frames and
// robot state: the GUI never waits on a device. The results are a MethodResultsTable. Planning and solving run on a worker thread (they
// take seconds) with their progress shown (which method, n of m); Cancel stops a solve between
// methods and keeps nothing of it, and the GUI stays responsive meanwhile. The QObject API is GUI
// thread only; the worker sees copies of the samples and the request, never the panel.

#include "pamc/core/Calibration.h"
#include "pamc/core/CalibrationResult.h"
#include "pamc/core/Samples.h"
#include "pamc/core/StudioConfig.h"
#include "pamc/core/handeye/Observability.h"
#include "pamc/core/handeye/PosePlanner.h"
#include "pamc/devices/Robot.h"
#include "pamc/devices/capture/CaptureSequencer.h"
#include "pamc/ui/MethodResultsTable.h"
#include "pamc/ui/Theme.h"

#include <QDockWidget>
#include <QFutureWatcher>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTimer;

namespace pamc::ui {

class CalibrationStore;
class DeviceSession;
class SceneModel;

class MultiPosePanel : public QDockWidget {
  Q_OBJECT

 public:
  // Planning and Solving: the worker thread computes; the others: a drive or a capture.
  enum class Phase { Idle, Planning, Solving, Moving, Settling, Capturing };

  using MethodOutcome = pamc::ui::MethodOutcome;

  // scene (may be null) gets the planned poses; config is read when planning and capturing.
  MultiPosePanel(DeviceSession* session, CalibrationStore* store, SceneModel* scene,
                 std::function<core::StudioConfig()> config, QWidget* parent = nullptr);
  ~MultiPosePanel() override;

  // Settings of the next plan and captures.
  int poseCount() const;
  void setPoseCount(int poses);
  int framesPerPose() const;
  void setFramesPerPose(int frames);
  int settleMs() const;
  void setSettleMs(int ms);
  double speedFraction() const;
  void setSpeedFraction(double fraction);
  QString markerBody() const;  // default: the configuration's CRBM
  void setMarkerBody(const QString& name);

  // Asked before the robot moves; true goes ahead. The default asks with a message box.
  void setDriveConfirmation(std::function<bool(const QString& question)> confirm);
  // What Solve runs for each method, on the worker thread (core::calibrate by default; a test
  // slows it down to watch the progress and to cancel between methods). It must be thread-safe.
  using Solver = std::function<core::CalibrationResult(const core::SampleSet&, core::Method)>;
  void setSolver(Solver solver);
  // Why the robot may not be driven now (e.g. teleoperation is armed), empty when it may; checked
  // before a drive and at every step of one (a reason ends the drive and stops the robot).
  void setRobotBusyCheck(std::function<QString()> busy);

  // The button actions, for tests and shortcuts; false when refused (the reason is shown).
  // planPoses() and solve() start the work on the worker thread: planned(ok) and solved() say
  // when it is done.
  bool planPoses();
  bool drive();
  void stop();         // immediate stop; the samples taken stay; cancels a plan or a solve
  bool captureHere();  // one sample at the robot's current posture (not driven by the app)
  bool solve();
  void cancelWork();   // a plan or a solve in progress: stopped (between methods), nothing kept
  void clearSamples();
  bool save();
  bool apply();

  Phase phase() const { return phase_; }
  bool isBusy() const { return phase_ != Phase::Idle; }
  bool isWorking() const { return phase_ == Phase::Planning || phase_ == Phase::Solving; }
  bool isDriving() const { return driving_; }
  const std::optional<core::handeye::PosePlan>& plan() const { return plan_; }
  int nextPose() const { return nextPose_; }  // index of the next planned pose to capture
  const core::SampleSet& samples() const { return samples_; }
  const std::optional<core::handeye::ObservabilityReport>& observability() const { return observability_; }
  const std::vector<MethodOutcome>& outcomes() const { return outcomes_; }
  // The row Save and Apply act on (ml after a solve, when it succeeded), or nullopt.
  std::optional<core::CalibrationResult> selectedResult() const;
  std::optional<core::Method> selectedMethod() const;
  void selectMethod(core::Method method);

  QString message() const;
  QString observabilityText() const;

 signals:
  void planned(bool ok);  // a plan arrived (true) or the planner refused (false); not after Cancel
  void sampleCaptured(int samples);
  void driveFinished(bool completed);  // all planned poses captured (true), or stopped/failed
  void solved();

 private:
  struct PlanOutcome {
    std::optional<core::handeye::PosePlan> plan;
    QString error;
  };
  void finishPlan(const PlanOutcome& outcome);
  void finishSolve(std::vector<MethodOutcome> outcomes);
  void showWork(const QString& text, int done, int total);
  void endWork();
  // Why the drive from `from` through `moves` planned poses from `firstPose` on (-1: all the
  // rest) is unsafe (the first straight joint move that loses clearance, in words), or empty when
  // every move is clear.
  QString pathProblem(const std::vector<double>& from, int firstPose, int moves = -1) const;
  void step();
  // A sequence for the marker body with the panel's settings: averaged samples, settling.
  std::unique_ptr<devices::CaptureSequencer> makeSequencer();
  void startSequencer();
  void takeSamples();
  void finishSequence();
  void fail(const QString& why);
  void setMessage(const QString& text, std::optional<Signal> signal = std::nullopt);
  void updateObservability();
  void updateTable();
  void updateScene();
  void updateButtons();
  bool checkDevices(bool needRobotCommands);

  DeviceSession* session_;
  CalibrationStore* store_;
  SceneModel* scene_;
  std::function<core::StudioConfig()> config_;
  std::function<bool(const QString&)> confirm_;
  std::function<QString()> busy_;
  Solver solver_;

  QSpinBox* poses_;
  QSpinBox* frames_;
  QSpinBox* settle_;
  QDoubleSpinBox* speed_;
  QComboBox* body_;
  QPushButton* plan_button_;
  QPushButton* drive_;
  QPushButton* stop_;
  QPushButton* capture_;
  QPushButton* solve_;
  QPushButton* clear_;
  QPushButton* save_;
  QPushButton* apply_;
  QPushButton* cancel_;
  QProgressBar* progress_;
  QProgressBar* work_;
  QLabel* message_;
  QLabel* planInfo_;
  QLabel* observabilityLabel_;
  MethodResultsTable* table_;
  QTimer* timer_;
  QFutureWatcher<PlanOutcome>* planWatcher_ = nullptr;
  QFutureWatcher<std::vector<MethodOutcome>>* solveWatcher_ = nullptr;

  core::StudioConfig captureConfig_;
  std::optional<core::handeye::PosePlan> plan_;
  core::Pose planX_WB_ = core::Pose::Identity();  // the base the plan was made for
  std::string planBody_;  // the marker body the plan and the samples are for
  core::SampleSet samples_;
  std::optional<core::handeye::ObservabilityReport> observability_;
  std::vector<MethodOutcome> outcomes_;
  std::map<int, QString> savedPaths_;  // by row of outcomes_

  // The drive or capture in progress.
  Phase phase_ = Phase::Idle;
  bool driving_ = false;
  int nextPose_ = 0;
  std::unique_ptr<devices::CaptureSequencer> sequencer_;
  std::size_t sequencerSamples_ = 0;  // of the sequencer's samples, those already in samples_
  std::uint64_t lastSequence_ = 0;
  qint64 driveStartedMs_ = 0;
};

}  // namespace pamc::ui
