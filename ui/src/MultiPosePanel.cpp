#include "pamc/ui/MultiPosePanel.h"

#include "pamc/core/Deviation.h"
#include "pamc/core/Errors.h"
#include "pamc/core/RobustStats.h"
#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/core/safety/CollisionModel.h"
#include "pamc/ui/CalibrationStore.h"
#include "pamc/ui/DeviceSession.h"
#include "pamc/ui/SceneModel.h"

#include <QComboBox>
#include <QDateTime>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QTimer>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include "pamc/core/Units.h"

using pamc::core::kDegPerRad;

namespace pamc::ui {

namespace {

qint64 nowMs() { return QDateTime::currentMSecsSinceEpoch(); }
// The sequencer's clock: monotonic seconds.
double nowS() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

QString mmDeg(double mm, double rad, int mmDigits = 3, int degDigits = 4) {
  return QStringLiteral("%1 mm, %2°").arg(mm, 0, 'f', mmDigits).arg(rad * kDegPerRad, 0, 'f', degDigits);
}

core::JointVector toJoints(const std::vector<double>& q) {
  return Eigen::Map<const core::JointVector>(q.data(), static_cast<Eigen::Index>(q.size()));
}
QString methodText(core::Method method) {
  const std::string_view name = core::methodName(method);
  return QString::fromUtf8(name.data(), static_cast<int>(name.size()));
}

}  // namespace

MultiPosePanel::MultiPosePanel(DeviceSession* session, CalibrationStore* store, SceneModel* scene,
                               std::function<core::StudioConfig()> config, QWidget* parent)
    : QDockWidget(tr("Multi-pose"), parent),
      session_(session),
      store_(store),
      scene_(scene),
      config_(std::move(config)),
      timer_(new QTimer(this)) {
  setObjectName(QStringLiteral("MultiPosePanel"));
  setSolver(nullptr);
  confirm_ = [this](const QString& question) {
    return QMessageBox::question(this, tr("Drive the robot"), question, QMessageBox::Yes | QMessageBox::No,
                                 QMessageBox::No) == QMessageBox::Yes;
  };
  auto* body = new QWidget(this);
  auto* layout = new QVBoxLayout(body);

  auto* title = new QLabel(tr("<b>Multi-pose calibration</b>: a marker body on the flange, its mount unknown; "
                              "the robot visits well-conditioned postures."),
                           body);
  title->setWordWrap(true);
  layout->addWidget(title);

  // Two columns of settings, so the results table keeps the height.
  auto* form = new QGridLayout;
  body_ = new QComboBox(body);
  body_->setObjectName(QStringLiteral("multiPoseBody"));
  body_->setEditable(true);
  body_->setToolTip(tr("The tracker body mounted on the flange"));
  form->addWidget(new QLabel(tr("Marker body"), body), 0, 0);
  form->addWidget(body_, 0, 1);
  poses_ = new QSpinBox(body);
  poses_->setObjectName(QStringLiteral("multiPoseCount"));
  poses_->setRange(3, 60);
  poses_->setValue(12);
  poses_->setSuffix(tr(" poses"));
  form->addWidget(new QLabel(tr("Plan"), body), 0, 2);
  form->addWidget(poses_, 0, 3);
  frames_ = new QSpinBox(body);
  frames_->setObjectName(QStringLiteral("multiPoseFrames"));
  frames_->setRange(1, 1000);
  frames_->setValue(10);
  frames_->setSuffix(tr(" frames"));
  frames_->setToolTip(tr("Tracker frames averaged into each sample"));
  form->addWidget(new QLabel(tr("Average"), body), 1, 0);
  form->addWidget(frames_, 1, 1);
  settle_ = new QSpinBox(body);
  settle_->setObjectName(QStringLiteral("multiPoseSettle"));
  settle_->setRange(0, 10000);
  settle_->setSingleStep(100);
  settle_->setValue(500);
  settle_->setSuffix(tr(" ms"));
  settle_->setToolTip(tr("How long the joints and the marker body must be still before a capture"));
  form->addWidget(new QLabel(tr("Settle"), body), 1, 2);
  form->addWidget(settle_, 1, 3);
  speed_ = new QDoubleSpinBox(body);
  speed_->setObjectName(QStringLiteral("multiPoseSpeed"));
  speed_->setRange(1.0, 100.0);
  speed_->setValue(20.0);
  speed_->setSuffix(tr(" % of max joint speed"));
  form->addWidget(new QLabel(tr("Speed"), body), 2, 0);
  form->addWidget(speed_, 2, 1, 1, 3);
  layout->addLayout(form);

  auto* row1 = new QHBoxLayout;
  plan_button_ = new QPushButton(tr("Plan poses"), body);
  plan_button_->setObjectName(QStringLiteral("multiPosePlan"));
  drive_ = new QPushButton(tr("Drive && capture..."), body);
  drive_->setObjectName(QStringLiteral("multiPoseDrive"));
  drive_->setToolTip(tr("Moves the robot through the planned poses after you confirm"));
  stop_ = new QPushButton(tr("Stop"), body);
  stop_->setObjectName(QStringLiteral("multiPoseStop"));
  stop_->setStyleSheet(QStringLiteral("QPushButton:enabled { background: #b02020; color: white; font-weight: bold; }"));
  row1->addWidget(plan_button_);
  row1->addWidget(drive_, 1);
  row1->addWidget(stop_);
  layout->addLayout(row1);
  auto* row2 = new QHBoxLayout;
  capture_ = new QPushButton(tr("Capture here"), body);
  capture_->setObjectName(QStringLiteral("multiPoseCaptureHere"));
  capture_->setToolTip(tr("One sample at the robot's current posture (robots the app does not drive)"));
  solve_ = new QPushButton(tr("Solve (all methods)"), body);
  solve_->setObjectName(QStringLiteral("multiPoseSolve"));
  clear_ = new QPushButton(tr("Clear samples"), body);
  clear_->setObjectName(QStringLiteral("multiPoseClear"));
  row2->addWidget(capture_);
  row2->addWidget(solve_, 1);
  row2->addWidget(clear_);
  layout->addLayout(row2);

  progress_ = new QProgressBar(body);
  progress_->setObjectName(QStringLiteral("multiPoseProgress"));
  progress_->setRange(0, 1);
  progress_->setValue(0);
  progress_->setFormat(tr("%v / %m poses"));
  layout->addWidget(progress_);
  // The worker's progress (planning, or which method of how many), with its Cancel.
  auto* working = new QHBoxLayout;
  work_ = new QProgressBar(body);
  work_->setObjectName(QStringLiteral("multiPoseWorkProgress"));
  work_->setRange(0, 1);
  work_->setValue(0);
  cancel_ = new QPushButton(tr("Cancel"), body);
  cancel_->setObjectName(QStringLiteral("multiPoseCancel"));
  cancel_->setToolTip(tr("Stops the plan or the solve (between methods); nothing of it is kept"));
  working->addWidget(work_, 1);
  working->addWidget(cancel_);
  layout->addLayout(working);
  work_->hide();
  cancel_->hide();

  message_ = new QLabel(tr("Plan the poses, or capture at postures of your own."), body);
  message_->setObjectName(QStringLiteral("multiPoseMessage"));
  message_->setWordWrap(true);
  message_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(message_);
  planInfo_ = new QLabel(body);
  planInfo_->setObjectName(QStringLiteral("multiPosePlanInfo"));
  planInfo_->setWordWrap(true);
  layout->addWidget(planInfo_);
  observabilityLabel_ = new QLabel(body);
  observabilityLabel_->setObjectName(QStringLiteral("multiPoseObservability"));
  observabilityLabel_->setWordWrap(true);
  observabilityLabel_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(observabilityLabel_);

  table_ = new MethodResultsTable(body);
  layout->addWidget(table_, 1);

  auto* keep = new QHBoxLayout;
  save_ = new QPushButton(tr("Save"), body);
  save_->setObjectName(QStringLiteral("multiPoseSave"));
  save_->setToolTip(tr("Write the selected method's result as a new file into the history folder"));
  apply_ = new QPushButton(tr("Apply"), body);
  apply_->setObjectName(QStringLiteral("multiPoseApply"));
  apply_->setToolTip(tr("Make the selected method's X_WB the active calibration"));
  keep->addWidget(save_);
  keep->addWidget(apply_);
  layout->addLayout(keep);
  setWidget(body);

  connect(plan_button_, &QPushButton::clicked, this, [this] { planPoses(); });
  connect(drive_, &QPushButton::clicked, this, [this] { drive(); });
  connect(stop_, &QPushButton::clicked, this, &MultiPosePanel::stop);
  connect(cancel_, &QPushButton::clicked, this, &MultiPosePanel::cancelWork);
  connect(capture_, &QPushButton::clicked, this, [this] { captureHere(); });
  connect(solve_, &QPushButton::clicked, this, [this] { solve(); });
  connect(clear_, &QPushButton::clicked, this, &MultiPosePanel::clearSamples);
  connect(save_, &QPushButton::clicked, this, [this] { save(); });
  connect(apply_, &QPushButton::clicked, this, [this] { apply(); });
  connect(table_, &QTableWidget::itemSelectionChanged, this, &MultiPosePanel::updateButtons);
  connect(session_, &DeviceSession::devicesChanged, this, [this] {
    if (isBusy() && !isWorking() && (!session_->hasTracker() || !session_->hasRobot()))
      fail(tr("A device was disconnected; the drive ended. %n sample(s) kept.", nullptr,
              static_cast<int>(samples_.samples.size())));
    updateButtons();
  });
  // The bodies the tracker knows, offered as marker bodies (the reference and the gripper are not
  // on the flange).
  connect(session_, &DeviceSession::updated, this, [this] {
    const auto frame = session_->latestFrame();
    if (!frame) return;
    const core::StudioConfig config = config_();
    for (const auto& [name, observation] : frame->bodies) {
      if (name == config.reference_body || name == config.gripper_body) continue;
      const QString text = QString::fromStdString(name);
      if (body_->findText(text) < 0) body_->addItem(text);
    }
  });
  timer_->setInterval(20);
  connect(timer_, &QTimer::timeout, this, &MultiPosePanel::step);

  const core::StudioConfig initial = config_();
  body_->addItem(QString::fromStdString(initial.crbm_body));
  updateObservability();
  updateButtons();
}

MultiPosePanel::~MultiPosePanel() {
  // A drive never outlives its panel; work in progress finishes on its own, unheard.
  if (sequencer_) sequencer_->cancel("the panel was closed");
  cancelWork();
}

int MultiPosePanel::poseCount() const { return poses_->value(); }
void MultiPosePanel::setPoseCount(int poses) { poses_->setValue(poses); }
int MultiPosePanel::framesPerPose() const { return frames_->value(); }
void MultiPosePanel::setFramesPerPose(int frames) { frames_->setValue(frames); }
int MultiPosePanel::settleMs() const { return settle_->value(); }
void MultiPosePanel::setSettleMs(int ms) { settle_->setValue(ms); }
double MultiPosePanel::speedFraction() const { return speed_->value() / 100.0; }
void MultiPosePanel::setSpeedFraction(double fraction) { speed_->setValue(fraction * 100.0); }
QString MultiPosePanel::markerBody() const { return body_->currentText().trimmed(); }
void MultiPosePanel::setMarkerBody(const QString& name) { body_->setCurrentText(name); }
void MultiPosePanel::setDriveConfirmation(std::function<bool(const QString&)> confirm) { confirm_ = std::move(confirm); }
void MultiPosePanel::setRobotBusyCheck(std::function<QString()> busy) { busy_ = std::move(busy); }
void MultiPosePanel::setSolver(Solver solver) {
  solver_ = solver ? std::move(solver) : Solver([](const core::SampleSet& set, core::Method method) {
    return core::calibrate(set, method);
  });
}
QString MultiPosePanel::message() const { return message_->text(); }
QString MultiPosePanel::observabilityText() const { return observabilityLabel_->text(); }

void MultiPosePanel::setMessage(const QString& text, std::optional<Signal> signal) {
  message_->setStyleSheet(signal ? QStringLiteral("color: %1;").arg(signalColourName(*signal, palette())) : QString());
  message_->setText(text);
}

bool MultiPosePanel::checkDevices(bool needRobotCommands) {
  if (!session_->hasTracker() || !session_->hasRobot()) {
    setMessage(tr("Connect a tracker and a robot first (Devices panel)."), Signal::Danger);
    return false;
  }
  const auto state = session_->latestRobotState();
  if (!state) {
    setMessage(tr("No robot state has arrived yet: check the robot's link."), Signal::Danger);
    return false;
  }
  if (state->error_code != 0) {
    setMessage(tr("The robot reports error 0x%1: clear it first.").arg(state->error_code, 0, 16), Signal::Danger);
    return false;
  }
  if (!session_->latestFrame()) {
    setMessage(tr("No tracker frame has arrived yet: check the tracker's link."), Signal::Danger);
    return false;
  }
  if (needRobotCommands && busy_) {
    if (const QString why = busy_(); !why.isEmpty()) {
      setMessage(tr("The robot cannot be driven now: %1").arg(why), Signal::Danger);
      return false;
    }
  }
  return true;
}

bool MultiPosePanel::planPoses() {
  if (isBusy()) return false;
  const core::StudioConfig config = config_();
  if (!checkDevices(false)) return false;
  const auto chain = core::robotModelByName(config.robot_model);
  if (!chain) {
    setMessage(tr("Unknown robot model \"%1\" in the studio configuration.").arg(QString::fromStdString(config.robot_model)),
               Signal::Danger);
    return false;
  }
  const std::string body = markerBody().toStdString();
  const auto frame = session_->latestFrame();
  const auto state = session_->latestRobotState();
  core::handeye::PlannerRequest request;
  try {
    request = devices::capturePlanRequest(*chain, config, *frame, *state, body, poseCount(),
                                          store_->active() ? std::optional(store_->active()->result.X_WB) : std::nullopt,
                                          static_cast<std::uint64_t>(samples_.samples.size() + 1));
  } catch (const core::InputError& e) {
    setMessage(QString::fromUtf8(e.what()), Signal::Danger);
    return false;
  }

  planWatcher_ = new QFutureWatcher<PlanOutcome>(this);
  connect(planWatcher_, &QFutureWatcherBase::finished, this, [this, watcher = planWatcher_, body, config] {
    watcher->deleteLater();
    // Cancelled: nothing is kept.
    if (watcher != planWatcher_ || watcher->isCanceled() || watcher->future().resultCount() == 0) return;
    planWatcher_ = nullptr;
    endWork();
    if (planBody_ != body) clearSamples();
    planBody_ = body;
    captureConfig_ = config;
    finishPlan(watcher->result());
  });
  planX_WB_ = request.X_WB_guess;
  phase_ = Phase::Planning;
  showWork(tr("Planning %1 poses").arg(request.poses), 0, 0);
  setMessage(tr("Planning %1 poses from %2 candidates...").arg(request.poses).arg(request.candidates));
  updateButtons();
  // The planner keeps every posture, and every straight move between them from where the robot
  // stands, clear of the collision model (devices::planCapturePoses, as `pamc-cli capture`).
  // (Moved in, not copied: GCC 12 warns a copied optional<JointVector> may be uninitialized.)
  planWatcher_->setFuture(QtConcurrent::run([chain = *chain, request = std::move(request), config,
                                             q_now = toJoints(state->joints_rad)] {
    PlanOutcome outcome;
    try {
      outcome.plan = devices::planCapturePoses(chain, config, request, q_now);
    } catch (const std::exception& e) {
      outcome.error = QString::fromUtf8(e.what());
    }
    return outcome;
  }));
  return true;
}

void MultiPosePanel::finishPlan(const PlanOutcome& outcome) {
  endWork();
  plan_ = outcome.plan;
  nextPose_ = 0;
  if (!plan_) {
    updateScene();
    setMessage(tr("No plan: %1").arg(outcome.error), Signal::Danger);
    updateButtons();
    emit planned(false);
    return;
  }
  QString info = tr("Planned %1 poses: predicted base uncertainty %2; smallest rotation between two poses %3°.")
                     .arg(plan_->poses.size())
                     .arg(mmDeg(plan_->predicted_position_mm, plan_->predicted_rotation_rad))
                     .arg(plan_->smallest_rotation_between_rad * kDegPerRad, 0, 'f', 1);
  for (const std::string& w : plan_->warnings) info += tr("\nPlan warning: %1").arg(QString::fromStdString(w));
  planInfo_->setText(info);
  progress_->setRange(0, static_cast<int>(plan_->poses.size()));
  progress_->setValue(0);
  setMessage(tr("Plan ready (shown as ghost flanges in the 3D view). Drive moves the robot through it."));
  updateScene();
  updateButtons();
  emit planned(true);
}

void MultiPosePanel::showWork(const QString& text, int done, int total) {
  work_->setRange(0, total);  // 0..0: busy, no count known
  work_->setValue(done);
  work_->setFormat(text);
  work_->show();
  cancel_->show();
  cancel_->setEnabled(true);
}

void MultiPosePanel::endWork() {
  phase_ = Phase::Idle;
  work_->hide();
  cancel_->hide();
}

void MultiPosePanel::cancelWork() {
  if (!isWorking()) return;
  const bool solving = phase_ == Phase::Solving;
  // The watchers are forgotten: whatever they deliver now is dropped. A solve stops before its
  // next method; a plan runs out on the worker, unheard.
  if (planWatcher_) planWatcher_->cancel();
  if (solveWatcher_) solveWatcher_->cancel();
  planWatcher_ = nullptr;
  solveWatcher_ = nullptr;
  endWork();
  setMessage(solving ? tr("Solve cancelled; nothing of it was kept.") : tr("Planning cancelled; the previous plan stays."),
             Signal::Warning);
  updateButtons();
}

QString MultiPosePanel::pathProblem(const std::vector<double>& from, int firstPose, int moves) const {
  const auto chain = core::robotModelByName(captureConfig_.robot_model);
  if (!chain) return tr("unknown robot model \"%1\"").arg(QString::fromStdString(captureConfig_.robot_model));
  if (static_cast<int>(from.size()) != chain->dof())
    return tr("the robot reports %1 joints, the model has %2").arg(from.size()).arg(chain->dof());
  const core::Pose X_WB = store_->active() ? store_->active()->result.X_WB : planX_WB_;
  try {
    const core::CollisionModel model(*chain, captureConfig_.safety, X_WB, captureConfig_.X_FT);
    std::vector<core::JointVector> poses;
    for (const auto& p : plan_->poses) poses.push_back(p.q);
    if (const auto problem = devices::drivePathProblem(model, toJoints(from), poses, firstPose, moves))
      return QString::fromStdString(*problem);
  } catch (const std::exception& e) {
    return tr("the collision model could not be built: %1").arg(QString::fromUtf8(e.what()));
  }
  return {};
}

bool MultiPosePanel::drive() {
  if (isBusy()) return false;
  if (!plan_) {
    setMessage(tr("Plan the poses first."), Signal::Danger);
    return false;
  }
  if (nextPose_ >= static_cast<int>(plan_->poses.size())) {
    setMessage(tr("Every planned pose is captured: Solve, or plan again."), Signal::Danger);
    return false;
  }
  if (!checkDevices(true)) return false;
  // Every straight joint move of the drive, checked before anything moves.
  captureConfig_ = config_();
  if (const QString problem = pathProblem(session_->latestRobotState()->joints_rad, nextPose_); !problem.isEmpty()) {
    setMessage(tr("Not driven: %1. Plan again, or move the robot clear first.").arg(problem), Signal::Danger);
    return false;
  }
  const int remaining = static_cast<int>(plan_->poses.size()) - nextPose_;
  const QString question =
      tr("The robot will move through %1 planned pose(s) at %2% of its maximum joint speed. Each joint move was "
         "checked against the collision model (the arm's links, the camera volume, the floor and %3 keep-out "
         "box(es), placed with %4); people and anything else in the studio were not.\n\nClear the robot's "
         "workspace and keep the Stop button or the emergency stop at hand.\n\nStart moving?")
          .arg(remaining)
          .arg(speed_->value(), 0, 'f', 0)
          .arg(captureConfig_.safety.keep_out.size())
          .arg(store_->active() ? tr("the active calibration") : tr("the planner's rough base estimate"));
  if (!confirm_ || !confirm_(question)) {
    setMessage(tr("Not started: the drive was not confirmed."));
    return false;
  }
  // The world may have changed while the question was open.
  if (!checkDevices(true)) return false;
  captureConfig_ = config_();
  auto robot = session_->sharedRobot();
  if (!robot) {
    setMessage(tr("The robot is not connected."), Signal::Danger);
    return false;
  }
  std::shared_ptr<const core::CollisionModel> collision;
  try {
    const auto chain = core::robotModelByName(captureConfig_.robot_model);
    if (!chain) throw core::InputError("unknown robot model \"" + captureConfig_.robot_model + "\"");
    const core::Pose X_WB = store_->active() ? store_->active()->result.X_WB : planX_WB_;
    collision = std::make_shared<const core::CollisionModel>(*chain, captureConfig_.safety, X_WB, captureConfig_.X_FT);
    sequencer_ = makeSequencer();
  } catch (const std::exception& e) {
    setMessage(tr("Not driven: %1").arg(QString::fromUtf8(e.what())), Signal::Danger);
    return false;
  }
  samples_.X_FTc = planBody_ == captureConfig_.crbm_body ? std::optional(captureConfig_.X_FTc) : std::nullopt;
  samples_.X_FTc_tolerance = planBody_ == captureConfig_.crbm_body ? captureConfig_.crbm_tolerance : std::nullopt;
  driving_ = true;
  driveStartedMs_ = nowMs();
  std::vector<core::JointVector> poses;
  for (const auto& p : plan_->poses) poses.push_back(p.q);
  lastSequence_ = session_->lastSequence();
  sequencer_->startDrive(robot, std::move(poses), nextPose_, std::move(collision), nowS(), *session_->latestRobotState());
  startSequencer();
  return driving_;
}

std::unique_ptr<devices::CaptureSequencer> MultiPosePanel::makeSequencer() {
  devices::CaptureOptions options;
  options.body = planBody_;
  options.frames = framesPerPose();
  options.average_per_pose = true;
  options.settle_s = settleMs() / 1000.0;
  options.speed_fraction = speedFraction();  // the sequencer caps it at safety.joint_speed_fraction
  return std::make_unique<devices::CaptureSequencer>(captureConfig_, options);
}

// The sequence has started (or failed at once): show it and let the timer step it.
void MultiPosePanel::startSequencer() {
  sequencerSamples_ = 0;
  if (sequencer_->finished()) return finishSequence();
  phase_ = sequencer_->phase() == devices::CaptureSequencer::Phase::Moving ? Phase::Moving : Phase::Settling;
  setMessage(driving_ ? tr("Moving to pose %1 of %2...").arg(nextPose_ + 1).arg(plan_->poses.size())
                      : tr("Waiting until the robot and the body are still..."));
  updateScene();
  updateButtons();
  timer_->start();
}

void MultiPosePanel::stop() {
  if (isWorking()) return cancelWork();
  if (!isBusy()) return;
  const bool wasDriving = driving_;
  // The stop goes to the robot from here, not from a later timer tick.
  if (sequencer_) sequencer_->cancel("stopped by the operator", devices::StopKind::Immediate);
  timer_->stop();
  phase_ = Phase::Idle;
  driving_ = false;
  setMessage(wasDriving ? tr("Stopped at once by the operator before pose %1; %n sample(s) kept. Drive resumes.", nullptr,
                             static_cast<int>(samples_.samples.size()))
                              .arg(nextPose_ + 1)
                        : tr("Capture cancelled; nothing was kept from it."),
             Signal::Warning);
  updateScene();
  updateButtons();
  if (wasDriving) emit driveFinished(false);
}

bool MultiPosePanel::captureHere() {
  if (isBusy()) return false;
  if (!checkDevices(false)) return false;
  const std::string body = markerBody().toStdString();
  if (body.empty()) {
    setMessage(tr("Name the marker body first."), Signal::Danger);
    return false;
  }
  if (planBody_ != body) {
    // Samples of another body cannot be mixed with these.
    clearSamples();
    planBody_ = body;
  }
  captureConfig_ = config_();
  try {
    sequencer_ = makeSequencer();
  } catch (const std::exception& e) {
    setMessage(QString::fromUtf8(e.what()), Signal::Danger);
    return false;
  }
  samples_.X_FTc = planBody_ == captureConfig_.crbm_body ? std::optional(captureConfig_.X_FTc) : std::nullopt;
  samples_.X_FTc_tolerance = planBody_ == captureConfig_.crbm_body ? captureConfig_.crbm_tolerance : std::nullopt;
  driving_ = false;
  lastSequence_ = session_->lastSequence();
  sequencer_->startHere(nowS(), *session_->latestRobotState());
  startSequencer();
  return true;
}

void MultiPosePanel::step() {
  if (!isBusy() || isWorking() || !sequencer_) return;
  if (driving_ && busy_) {
    if (const QString why = busy_(); !why.isEmpty()) return fail(tr("The drive ended: %1.").arg(why));
  }
  for (const SequencedFrame& f : session_->framesSince(lastSequence_)) {
    lastSequence_ = f.sequence;
    sequencer_->addFrame(f.frame);
  }
  const auto before = sequencer_->phase();
  const int poseBefore = sequencer_->nextPose();
  sequencer_->step(nowS(), session_->latestRobotState());
  takeSamples();
  if (sequencer_->finished()) return finishSequence();
  const auto now = sequencer_->phase();
  if (now == before && sequencer_->nextPose() == poseBefore) return;
  using SeqPhase = devices::CaptureSequencer::Phase;
  phase_ = now == SeqPhase::Moving ? Phase::Moving : now == SeqPhase::Settling ? Phase::Settling : Phase::Capturing;
  const QString at = driving_ ? tr(" at pose %1 of %2").arg(nextPose_ + 1).arg(plan_->poses.size()) : QString();
  if (now == SeqPhase::Moving) setMessage(tr("Moving to pose %1 of %2...").arg(nextPose_ + 1).arg(plan_->poses.size()));
  else if (now == SeqPhase::Settling)
    setMessage(driving_ ? tr("Pose %1 of %2 reached: waiting until the robot and the body are still...")
                              .arg(nextPose_ + 1)
                              .arg(plan_->poses.size())
                        : tr("Waiting until the robot and the body are still..."));
  else setMessage(tr("Capturing %1 frames%2...").arg(framesPerPose()).arg(at));
  updateScene();
}

// The samples the sequencer has captured since the last look, into the panel's set.
void MultiPosePanel::takeSamples() {
  const auto& captured = sequencer_->samples();
  if (driving_) {
    nextPose_ = sequencer_->nextPose();
    progress_->setValue(nextPose_);
  }
  while (sequencerSamples_ < captured.size()) {
    samples_.samples.push_back(captured[sequencerSamples_++]);
    emit sampleCaptured(static_cast<int>(samples_.samples.size()));
    outcomes_.clear();
    savedPaths_.clear();
    updateTable();
    updateObservability();
  }
}

void MultiPosePanel::finishSequence() {
  if (sequencer_->phase() == devices::CaptureSequencer::Phase::Failed) return fail(QString::fromStdString(sequencer_->failure()));
  timer_->stop();
  phase_ = Phase::Idle;
  if (!driving_) {
    setMessage(tr("Sample %1 captured (%2 of %3 frames kept). Move the robot to a posture rotated about another "
                  "axis and capture again, or Solve.")
                   .arg(samples_.samples.size())
                   .arg(sequencer_->lastKeptFrames())
                   .arg(sequencer_->lastCapturedFrames()));
    updateButtons();
    return;
  }
  driving_ = false;
  setMessage(tr("All %1 poses captured in %2 s.")
                 .arg(plan_->poses.size())
                 .arg(static_cast<double>(nowMs() - driveStartedMs_) / 1000.0, 0, 'f', 1),
             Signal::Good);
  updateScene();
  updateButtons();
  emit driveFinished(true);
  solve();
}

void MultiPosePanel::fail(const QString& why) {
  const bool wasDriving = driving_;
  const bool wasBusy = isBusy();
  // A drive that cannot go on leaves the robot standing, not finishing a move nobody watches.
  if (sequencer_ && sequencer_->running()) sequencer_->cancel(why.toStdString(), devices::StopKind::Immediate);
  timer_->stop();
  phase_ = Phase::Idle;
  driving_ = false;
  setMessage(why, Signal::Danger);
  updateScene();
  updateButtons();
  if (wasBusy && wasDriving) emit driveFinished(false);
}

void MultiPosePanel::clearSamples() {
  if (isBusy()) return;
  samples_ = core::SampleSet{};
  outcomes_.clear();
  savedPaths_.clear();
  nextPose_ = 0;
  progress_->setValue(0);
  updateTable();
  updateObservability();
  updateButtons();
}

void MultiPosePanel::updateObservability() {
  const int n = static_cast<int>(samples_.samples.size());
  if (n < 3) {
    observability_.reset();
    observabilityLabel_->setStyleSheet(QString());
    observabilityLabel_->setText(tr("Observability: %n sample(s); at least 3 postures are needed.", nullptr, n));
    return;
  }
  try {
    observability_ = core::handeye::analyseObservability(samples_.samples);
  } catch (const std::exception& e) {
    observability_.reset();
    observabilityLabel_->setText(tr("Observability not judged: %1").arg(QString::fromUtf8(e.what())));
    return;
  }
  const auto& r = *observability_;
  QString text;
  if (!r.refusal.empty()) {
    observabilityLabel_->setStyleSheet(QStringLiteral("color: %1;").arg(signalColourName(Signal::Danger, palette())));
    text = tr("Not observable yet (%1 samples): %2").arg(n).arg(QString::fromStdString(r.refusal));
  } else {
    observabilityLabel_->setStyleSheet(
        QStringLiteral("color: %1;").arg(signalColourName(r.warnings.empty() ? Signal::Good : Signal::Warning, palette())));
    text = tr("Observable (%1 samples): largest rotation %2°, about a second axis %3° (dominant axis %4 in the flange).")
               .arg(n)
               .arg(r.largest_rotation_rad * kDegPerRad, 0, 'f', 1)
               .arg(r.second_axis_rotation_rad * kDegPerRad, 0, 'f', 1)
               .arg(QString::fromStdString(core::handeye::axisName(r.dominant_axis_flange)));
  }
  for (const std::string& w : r.warnings) text += tr("\nWeak: %1").arg(QString::fromStdString(w));
  observabilityLabel_->setText(text);
}

bool MultiPosePanel::solve() {
  if (isBusy()) return false;
  if (samples_.samples.size() < 3) {
    setMessage(tr("At least 3 samples are needed to solve (%1 so far).").arg(samples_.samples.size()), Signal::Danger);
    return false;
  }
  outcomes_.clear();
  savedPaths_.clear();
  updateTable();
  std::vector<core::Method> methods;
  for (core::Method method : core::allMethods())
    if (method != core::Method::Pamc) methods.push_back(method);  // one posture, a known mount: the PAMC panel
  const std::string created = core::utcTimestampNow();
  const std::optional<double> duration =
      driveStartedMs_ > 0 ? std::optional(static_cast<double>(nowMs() - driveStartedMs_) / 1000.0) : std::nullopt;

  solveWatcher_ = new QFutureWatcher<std::vector<MethodOutcome>>(this);
  // The worker names the method and its place (the value alone may lag behind the text).
  connect(solveWatcher_, &QFutureWatcherBase::progressTextChanged, this, [this, watcher = solveWatcher_](const QString& text) {
    if (watcher != solveWatcher_ || text.isEmpty()) return;
    showWork(tr("Solving: %1").arg(text), watcher->progressValue(), watcher->progressMaximum());
    setMessage(tr("Solving with %1...").arg(text));
  });
  connect(solveWatcher_, &QFutureWatcherBase::finished, this, [this, watcher = solveWatcher_] {
    watcher->deleteLater();
    if (watcher != solveWatcher_ || watcher->isCanceled() || watcher->future().resultCount() == 0) return;
    solveWatcher_ = nullptr;
    finishSolve(watcher->result());
  });
  phase_ = Phase::Solving;
  const int total = static_cast<int>(methods.size());
  auto place = [total](const std::vector<core::Method>& list, int i) {
    return tr("%1 (%2 of %3)").arg(methodText(list[static_cast<std::size_t>(i)])).arg(i + 1).arg(total);
  };
  showWork(tr("Solving: %1").arg(place(methods, 0)), 0, total);
  setMessage(tr("Solving with %1...").arg(place(methods, 0)));
  updateButtons();
  // The worker has its own copy of the samples; a cancel is seen between two methods.
  solveWatcher_->setFuture(QtConcurrent::run(
      [samples = samples_, methods, created, duration, solver = solver_, place](QPromise<std::vector<MethodOutcome>>& promise) {
        promise.setProgressRange(0, static_cast<int>(methods.size()));
        std::vector<MethodOutcome> outcomes;
        for (std::size_t i = 0; i < methods.size(); ++i) {
          if (promise.isCanceled()) return;
          promise.setProgressValueAndText(static_cast<int>(i), place(methods, static_cast<int>(i)));
          MethodOutcome outcome;
          outcome.method = methods[i];
          try {
            core::CalibrationResult result = solver(samples, methods[i]);
            result.created = created;
            result.duration_s = duration;
            outcome.result = std::move(result);
          } catch (const std::exception& e) {
            outcome.refusal = QString::fromUtf8(e.what());
          }
          outcomes.push_back(std::move(outcome));
        }
        promise.setProgressValue(static_cast<int>(methods.size()));
        promise.addResult(std::move(outcomes));
      }));
  return true;
}

void MultiPosePanel::finishSolve(std::vector<MethodOutcome> outcomes) {
  endWork();
  outcomes_ = std::move(outcomes);
  savedPaths_.clear();
  const auto solvedCount = std::count_if(outcomes_.begin(), outcomes_.end(), [](const MethodOutcome& o) {
    return o.result.has_value();
  });
  updateTable();
  if (solvedCount == 0) {
    setMessage(tr("Every method refused these samples; the table says why."), Signal::Danger);
  } else {
    setMessage(tr("%1 of %2 methods solved from %3 samples; ml is recommended. Save keeps the selected one; Apply "
                  "makes it active.")
                   .arg(solvedCount)
                   .arg(outcomes_.size())
                   .arg(samples_.samples.size()),
               Signal::Good);
    selectMethod(core::kDefaultMethod);
  }
  updateButtons();
  emit solved();
}

void MultiPosePanel::updateTable() { table_->setOutcomes(outcomes_); }

std::optional<core::Method> MultiPosePanel::selectedMethod() const {
  const int row = table_->selectedRow();
  if (row < 0 || row >= static_cast<int>(outcomes_.size())) return std::nullopt;
  return outcomes_[static_cast<std::size_t>(row)].method;
}

std::optional<core::CalibrationResult> MultiPosePanel::selectedResult() const {
  const int row = table_->selectedRow();
  if (row < 0 || row >= static_cast<int>(outcomes_.size())) return std::nullopt;
  return outcomes_[static_cast<std::size_t>(row)].result;
}

void MultiPosePanel::selectMethod(core::Method method) { table_->selectMethod(method); }

bool MultiPosePanel::save() {
  const auto result = selectedResult();
  if (!result) return false;
  const int row = table_->selectedRow();
  QString error;
  const QString path = store_->save(*result, &error);
  if (path.isEmpty()) {
    setMessage(tr("Not saved: %1").arg(error), Signal::Danger);
    return false;
  }
  savedPaths_[row] = path;
  setMessage(tr("Saved %1 as %2").arg(QString::fromStdString(result->method), QDir::toNativeSeparators(path)));
  updateButtons();
  return true;
}

bool MultiPosePanel::apply() {
  const auto result = selectedResult();
  if (!result) return false;
  const int row = table_->selectedRow();
  const QString path = savedPaths_.count(row) ? savedPaths_[row] : QString();
  store_->apply(*result, path);
  setMessage(path.isEmpty() ? tr("Applied %1 (not saved yet).").arg(QString::fromStdString(result->method))
                            : tr("Applied %1.").arg(QFileInfo(path).fileName()));
  updateButtons();
  return true;
}

void MultiPosePanel::updateScene() {
  if (!scene_) return;
  std::vector<core::Pose> poses;
  if (plan_)
    for (const auto& p : plan_->poses) poses.push_back(p.X_BF);
  scene_->setPlannedPoses(std::move(poses), driving_ ? nextPose_ : -1);
}

void MultiPosePanel::updateButtons() {
  const bool busy = isBusy();
  const bool devices = session_->hasTracker() && session_->hasRobot();
  plan_button_->setEnabled(!busy && devices);
  drive_->setEnabled(!busy && devices && plan_ && nextPose_ < static_cast<int>(plan_->poses.size()));
  drive_->setText(plan_ && nextPose_ > 0 && nextPose_ < static_cast<int>(plan_->poses.size())
                      ? tr("Resume drive (pose %1)...").arg(nextPose_ + 1)
                      : tr("Drive && capture..."));
  stop_->setEnabled(busy && !isWorking());
  capture_->setEnabled(!busy && devices);
  solve_->setEnabled(!busy && samples_.samples.size() >= 3);
  clear_->setEnabled(!busy && !samples_.samples.empty());
  for (QWidget* w : std::initializer_list<QWidget*>{poses_, frames_, settle_, speed_, body_}) w->setEnabled(!busy);
  const auto result = selectedResult();
  const bool saved = table_->selectedRow() >= 0 && savedPaths_.count(table_->selectedRow());
  save_->setEnabled(!busy && result.has_value() && !saved);
  apply_->setEnabled(!busy && result.has_value());
}

}  // namespace pamc::ui
