#include "pamc/ui/TakesPanel.h"

#include "pamc/core/CalibrationResult.h"
#include "pamc/core/Units.h"
#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/ui/CalibrationStore.h"
#include "pamc/ui/DeadmanHold.h"
#include "pamc/ui/DeviceSession.h"
#include "pamc/ui/NewFile.h"
#include "pamc/ui/TakeTimeline.h"
#include "pamc/ui/Theme.h"

#include <QApplication>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QTimer>
#include <QTreeWidget>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>
#include <exception>

namespace pamc::ui {

namespace {

constexpr double kKeyframeStepS = 2.0;      // the next keyframe's default time: the last + this
constexpr double kMinKeyframeGapS = 0.05;   // two keyframes closer than this are one

QString str(const std::string& s) { return QString::fromStdString(s); }

QString interpolationText(core::TakeInterpolation interpolation) {
  return interpolation == core::TakeInterpolation::Smooth ? QObject::tr("smooth") : QObject::tr("linear");
}

QString takeName(const core::Take& take) { return take.name.empty() ? QObject::tr("(unnamed)") : str(take.name); }

QString jointsText(const core::JointVector& q) {
  QStringList parts;
  for (int j = 0; j < q.size(); ++j) {
    const double deg = q[j] * core::kDegPerRad;
    parts << QStringLiteral("J%1 %2").arg(j + 1).arg(std::abs(deg) < 0.05 ? 0.0 : deg, 0, 'f', 1);
  }
  return parts.join(QStringLiteral(", ")) + QStringLiteral(" deg");
}

QString fastestText(const core::TakeFigures& f) {
  if (f.fastest_speed <= 0.0) return QObject::tr("none fits");
  return QStringLiteral("%1x").arg(f.fastest_speed, 0, 'f', 2);
}

// The figures against this studio, or why the take cannot be played here.
QString studioFigures(const core::Take& take, const core::StudioConfig& config, core::TakeFigures& figures) {
  if (take.robot_model != config.robot_model)
    return QObject::tr("a take for %1; this studio's robot is %2").arg(str(take.robot_model), str(config.robot_model));
  const auto chain = core::robotModelByName(config.robot_model);
  if (!chain) return QObject::tr("unknown robot model %1").arg(str(config.robot_model));
  try {
    figures = core::takeFigures(take, *chain, core::takeCaps(*chain, config.safety), config.X_FT);
  } catch (const std::exception& e) {
    return QString::fromUtf8(e.what());
  }
  return {};
}

std::vector<double> pointTimes(const core::Take& take) {
  std::vector<double> t;
  t.reserve(take.points.size());
  for (const core::TakePoint& p : take.points) t.push_back(p.t_s);
  return t;
}

}  // namespace

QString TakesPanel::takesFolderFor(const QString& historyFolder) {
  return QDir(historyFolder).filePath(QStringLiteral("takes"));
}

QString TakesPanel::takesFolder() const { return takesFolderFor(store_->historyFolder()); }

TakesPanel::TakesPanel(DeviceSession* session, CalibrationStore* store, std::function<core::StudioConfig()> config,
                       QWidget* parent)
    : QDockWidget(tr("Takes"), parent),
      session_(session),
      store_(store),
      config_(std::move(config)),
      recorder_(std::make_shared<devices::TakeRecorder>(config_().robot_model)),
      timer_(new QTimer(this)) {
  setObjectName(QStringLiteral("TakesPanel"));
  auto* body = new QWidget(this);
  auto* layout = new QVBoxLayout(body);
  layout->setSpacing(4);

  // The takes folder's files.
  list_ = new QTreeWidget(body);
  list_->setObjectName(QStringLiteral("takesList"));
  list_->setColumnCount(5);
  list_->setHeaderLabels({tr("Take"), tr("Duration"), tr("Points"), tr("Interp."), tr("Fastest")});
  list_->setRootIsDecorated(false);
  list_->setUniformRowHeights(true);
  list_->setMinimumHeight(72);
  list_->setMaximumHeight(120);
  list_->header()->setStretchLastSection(false);
  list_->header()->setSectionResizeMode(0, QHeaderView::Stretch);
  for (int c = 1; c < 5; ++c) list_->header()->setSectionResizeMode(c, QHeaderView::ResizeToContents);
  list_->setToolTip(tr("Takes saved in the takes folder, newest first"));
  layout->addWidget(list_);

  auto* nameRow = new QHBoxLayout;
  name_ = new QLineEdit(body);
  name_->setObjectName(QStringLiteral("takeName"));
  name_->setPlaceholderText(tr("take name"));
  name_->setText(tr("take"));
  record_ = new QPushButton(tr("Record"), body);
  record_->setObjectName(QStringLiteral("takeRecord"));
  record_->setToolTip(tr("Keep the joint targets teleoperation streams; Stop recording saves them as a take"));
  refresh_ = new QPushButton(tr("Refresh"), body);
  refresh_->setObjectName(QStringLiteral("takesRefresh"));
  nameRow->addWidget(new QLabel(tr("Name"), body));
  nameRow->addWidget(name_, 1);
  nameRow->addWidget(record_);
  nameRow->addWidget(refresh_);
  layout->addLayout(nameRow);

  // Keyframes.
  auto* keyRow = new QHBoxLayout;
  addKey_ = new QPushButton(tr("Add keyframe"), body);
  addKey_->setObjectName(QStringLiteral("takeAddKeyframe"));
  addKey_->setToolTip(tr("The robot's current posture, at this time of the take"));
  keyTime_ = new QDoubleSpinBox(body);
  keyTime_->setObjectName(QStringLiteral("takeKeyframeTime"));
  keyTime_->setRange(0.0, 600.0);
  keyTime_->setDecimals(2);
  keyTime_->setSingleStep(0.5);
  keyTime_->setSuffix(tr(" s"));
  removeKey_ = new QPushButton(tr("Remove"), body);
  removeKey_->setObjectName(QStringLiteral("takeRemoveKeyframe"));
  keyRow->addWidget(addKey_);
  keyRow->addWidget(new QLabel(tr("at"), body));
  keyRow->addWidget(keyTime_);
  keyRow->addWidget(removeKey_);
  layout->addLayout(keyRow);
  keyList_ = new QListWidget(body);
  keyList_->setObjectName(QStringLiteral("takeKeyframes"));
  keyList_->setMinimumHeight(40);
  keyList_->setMaximumHeight(62);
  layout->addWidget(keyList_);

  auto* pathRow = new QHBoxLayout;
  path_ = new QComboBox(body);
  path_->setObjectName(QStringLiteral("takeKeyframePath"));
  // The choice in the box's own words: what moves smoothly between the keyframes.
  path_->addItem(tr("Joint path: joints on a C2 spline"), static_cast<int>(core::KeyframePath::Joint));
  path_->addItem(tr("Camera path: camera on a smooth path"), static_cast<int>(core::KeyframePath::Camera));
  make_ = new QPushButton(tr("Make take"), body);
  make_->setObjectName(QStringLiteral("takeMake"));
  save_ = new QPushButton(tr("Save"), body);
  save_->setObjectName(QStringLiteral("takeSave"));
  pathRow->addWidget(path_, 1);
  pathRow->addWidget(make_);
  pathRow->addWidget(save_);
  layout->addLayout(pathRow);

  // The selected take on its timeline.
  selectedInfo_ = new QLabel(body);
  selectedInfo_->setObjectName(QStringLiteral("takeSelected"));
  selectedInfo_->setWordWrap(true);
  layout->addWidget(selectedInfo_);
  timeline_ = new TakeTimeline(body);
  layout->addWidget(timeline_);

  // Playback.
  auto* playRow = new QHBoxLayout;
  toStart_ = new QPushButton(tr("Go to start"), body);
  toStart_->setObjectName(QStringLiteral("takeGoToStart"));
  play_ = new QPushButton(tr("Play"), body);
  play_->setObjectName(QStringLiteral("takePlay"));
  stop_ = new QPushButton(tr("Stop"), body);
  stop_->setObjectName(QStringLiteral("takeStop"));
  speed_ = new QDoubleSpinBox(body);
  speed_->setObjectName(QStringLiteral("takeSpeed"));
  speed_->setRange(core::kMinTakeSpeed, core::kMaxTakeSpeed);
  speed_->setDecimals(2);
  speed_->setSingleStep(0.1);
  speed_->setValue(1.0);
  speed_->setSuffix(QStringLiteral("x"));
  speed_->setToolTip(tr("Speed factor: take time runs this much faster than real time"));
  loops_ = new QSpinBox(body);
  loops_->setObjectName(QStringLiteral("takeLoops"));
  loops_->setRange(1, 99);
  loops_->setPrefix(tr("loops "));
  for (QPushButton* b : {toStart_, play_, stop_}) playRow->addWidget(b);
  playRow->addWidget(speed_);
  playRow->addWidget(loops_);
  layout->addLayout(playRow);
  holdButton_ = new QPushButton(tr("Hold to play (Space)"), body);
  holdButton_->setObjectName(QStringLiteral("takeHoldToPlay"));
  holdButton_->setMinimumHeight(32);
  holdButton_->setFocusPolicy(Qt::NoFocus);  // Space is the dead-man, never a click on a focused button
  auto* phaseRow = new QHBoxLayout;
  phaseRow->addWidget(holdButton_);
  phase_ = new QLabel(body);
  phase_->setObjectName(QStringLiteral("takePhase"));
  phase_->setWordWrap(true);
  progress_ = new QProgressBar(body);
  progress_->setObjectName(QStringLiteral("takeProgress"));
  progress_->setRange(0, 1000);
  progress_->setTextVisible(false);
  progress_->setMaximumWidth(90);
  phaseRow->addWidget(phase_, 1);
  phaseRow->addWidget(progress_);
  layout->addLayout(phaseRow);
  message_ = new QLabel(body);
  message_->setObjectName(QStringLiteral("takeMessage"));
  message_->setWordWrap(true);
  message_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(message_);
  layout->addStretch(1);
  setWidget(body);

  // Nothing here takes Space from the dead-man: buttons and lists are clicked, not focused by it.
  for (QWidget* w : std::initializer_list<QWidget*>{record_, refresh_, addKey_, removeKey_, make_, save_, toStart_,
                                                    play_, stop_})
    w->setFocusPolicy(Qt::NoFocus);

  hold_ = new DeadmanHold(this, [this] {
    if (player_) player_->heartbeat();
  }, this);
  hold_->setSpaceActive([this] { return player_ && !(started_ && player_->finished()); });
  connect(hold_, &DeadmanHold::pressed, this, &TakesPanel::holdPressed);
  connect(hold_, &DeadmanHold::released, this, &TakesPanel::holdReleased);
  connect(holdButton_, &QPushButton::pressed, hold_, [this] { hold_->press(); });
  connect(holdButton_, &QPushButton::released, hold_, [this] { hold_->release(); });

  connect(list_, &QTreeWidget::currentItemChanged, this, [this](QTreeWidgetItem* item) {
    if (item) selectEntry(item->data(0, Qt::UserRole).toInt());
  });
  connect(refresh_, &QPushButton::clicked, this, &TakesPanel::refreshList);
  connect(record_, &QPushButton::clicked, this, [this] {
    if (recording()) stopRecording();
    else startRecording();
  });
  connect(addKey_, &QPushButton::clicked, this, &TakesPanel::addKeyframe);
  connect(removeKey_, &QPushButton::clicked, this, [this] { removeKeyframe(keyList_->currentRow()); });
  auto showPath = [this] {
    const bool joint = keyframePath() == core::KeyframePath::Joint;
    path_->setToolTip(joint ? tr("Joint path: each joint moves smoothly between the keyframes (C2 spline in joint "
                                  "space); the camera's path between them is what the arm's motion makes it.")
                             : tr("Camera path: the camera moves along a smooth path through the keyframes' camera "
                                  "poses; the joints follow by inverse kinematics."));
  };
  connect(path_, &QComboBox::currentIndexChanged, this, [this, showPath] {
    showPath();
    if (made_) {
      made_.reset();
      setMessage(tr("Path changed: Make take again."));
      updateButtons();
    }
  });
  showPath();
  connect(make_, &QPushButton::clicked, this, &TakesPanel::makeTake);
  connect(save_, &QPushButton::clicked, this, &TakesPanel::saveMadeTake);
  connect(toStart_, &QPushButton::clicked, this, &TakesPanel::goToStart);
  connect(play_, &QPushButton::clicked, this, &TakesPanel::play);
  connect(stop_, &QPushButton::clicked, this, &TakesPanel::stopPlay);
  connect(timeline_, &TakeTimeline::scrubbed, this, [this] { emit ghostChanged(); });
  connect(timeline_, &TakeTimeline::scrubCleared, this, [this] { emit ghostChanged(); });
  connect(session_, &DeviceSession::devicesChanged, this, [this] {
    if (player_ && !session_->hasRobot()) {
      if (started_) player_->stopPlay("the robot was disconnected");
      closePlayer();
      setMessage(tr("The play ended: the robot was disconnected."), true);
    }
  });
  connect(store_, &CalibrationStore::activeChanged, this, [this] {
    if (!player_) return;
    if (started_) player_->stopPlay("the active calibration changed");
    closePlayer();
    setMessage(tr("The play ended: the active calibration changed; press Play again."), true);
  });

  timer_->setInterval(50);
  connect(timer_, &QTimer::timeout, this, &TakesPanel::refresh);
  timer_->start();
  showKeyframes();
  refreshList();
  refresh();
}

TakesPanel::~TakesPanel() {
  if (player_) {
    player_->stop();
    player_.reset();
  }
}

void TakesPanel::setMessage(const QString& text, bool problem) {
  message_->setText(text);
  const QString sheet = problem ? QStringLiteral("color: %1;").arg(signalColourName(Signal::Danger, palette())) : QString();
  if (message_->styleSheet() != sheet) message_->setStyleSheet(sheet);
}

QString TakesPanel::message() const { return message_->text(); }

void TakesPanel::record(const QString& detail) {
  if (events_) events_->record(devices::EventKind::Take, detail.toStdString());
}

void TakesPanel::configChanged() {
  cache_.clear();  // the figures are against the configuration's caps
  refreshList();
}

// ---- the list ---------------------------------------------------------------------------------

void TakesPanel::refreshList() {
  const core::StudioConfig config = config_();
  const QString selectedPath =
      list_->currentItem() ? entries_[list_->currentItem()->data(0, Qt::UserRole).toInt()].path : QString();
  entries_.clear();
  const QDir dir(takesFolder());
  // Newest first: file names start with the creation stamp (to the second); within one second,
  // the later written first.
  QFileInfoList files = dir.entryInfoList({QStringLiteral("*.json")}, QDir::Files);
  std::sort(files.begin(), files.end(), [](const QFileInfo& a, const QFileInfo& b) {
    const QString sa = a.fileName().left(16), sb = b.fileName().left(16);
    if (sa != sb) return sa > sb;
    if (a.lastModified() != b.lastModified()) return a.lastModified() > b.lastModified();
    return a.fileName() > b.fileName();
  });
  std::map<QString, CachedEntry> seen;
  for (const QFileInfo& file : files) {
    const auto cached = cache_.find(file.filePath());
    if (cached != cache_.end() && cached->second.modified == file.lastModified() && cached->second.size == file.size()) {
      entries_.push_back(cached->second.entry);
    } else {
      TakeEntry entry;
      entry.path = file.filePath();
      try {
        entry.take = core::readTake(entry.path.toStdString());
        entry.error = studioFigures(*entry.take, config, entry.figures);
      } catch (const std::exception& e) {
        entry.error = QString::fromUtf8(e.what());
      }
      entries_.push_back(std::move(entry));
    }
    seen[file.filePath()] = CachedEntry{file.lastModified(), file.size(), entries_.back()};
  }
  cache_ = std::move(seen);
  const QSignalBlocker block(list_);
  list_->clear();
  QTreeWidgetItem* reselect = nullptr;
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const TakeEntry& e = entries_[i];
    auto* item = new QTreeWidgetItem(list_);
    item->setData(0, Qt::UserRole, static_cast<int>(i));
    const QString file = QFileInfo(e.path).fileName();
    if (!e.take) {
      item->setText(0, tr("unreadable: %1").arg(e.error));
      item->setFirstColumnSpanned(true);
      item->setForeground(0, signalColour(Signal::Danger, palette()));
      item->setToolTip(0, e.error);
    } else {
      item->setText(0, takeName(*e.take));
      item->setText(1, QStringLiteral("%1 s").arg(e.take->duration(), 0, 'f', 1));
      item->setText(2, QString::number(e.take->points.size()));
      item->setText(3, interpolationText(e.take->interpolation));
      item->setText(4, e.error.isEmpty() ? fastestText(e.figures) : tr("not playable"));
      QString tip = tr("%1\ncreated %2").arg(file, str(e.take->created));
      if (!e.error.isEmpty()) {
        tip += QStringLiteral("\n") + tr("not playable here: %1").arg(e.error);
        for (int c = 0; c < 5; ++c) item->setForeground(c, signalColour(Signal::Warning, palette()));
      } else if (!e.figures.fastest_limit.empty()) {
        tip += QStringLiteral("\n") + tr("fastest %1 (then %2 binds)").arg(fastestText(e.figures), str(e.figures.fastest_limit));
      }
      for (int c = 0; c < 5; ++c) item->setToolTip(c, tip);
    }
    if (e.path == selectedPath) reselect = item;
  }
  if (reselect) list_->setCurrentItem(reselect);
  updateButtons();
}

bool TakesPanel::selectEntry(int index) {
  if (index < 0 || index >= static_cast<int>(entries_.size())) return false;
  const TakeEntry& e = entries_[static_cast<std::size_t>(index)];
  for (int i = 0; i < list_->topLevelItemCount(); ++i)
    if (list_->topLevelItem(i)->data(0, Qt::UserRole).toInt() == index && list_->currentItem() != list_->topLevelItem(i)) {
      const QSignalBlocker block(list_);
      list_->setCurrentItem(list_->topLevelItem(i));
    }
  if (!e.playable()) {
    select(std::nullopt, {});
    setMessage(e.take ? tr("Not playable here: %1").arg(e.error) : tr("Unreadable take: %1").arg(e.error), true);
    return false;
  }
  select(e.take, pointTimes(*e.take));
  selectedInfo_->setText(tr("<b>%1</b>: %2 s, %3 points, %4, fastest %5")
                             .arg(takeName(*e.take).toHtmlEscaped())
                             .arg(e.take->duration(), 0, 'f', 2)
                             .arg(e.take->points.size())
                             .arg(interpolationText(e.take->interpolation), fastestText(e.figures)));
  setMessage(QString());
  return true;
}

void TakesPanel::select(std::optional<core::Take> take, std::vector<double> ticks) {
  selected_ = std::move(take);
  selectedPath_.reset();
  if (selected_) {
    try {
      selectedPath_.emplace(*selected_);
    } catch (const std::exception& e) {
      setMessage(QString::fromUtf8(e.what()), true);
      selected_.reset();
    }
  }
  if (!selected_) selectedInfo_->setText(tr("No take selected."));
  timeline_->setTake(selected_ ? selected_->duration() : 0.0, std::move(ticks));
  emit ghostChanged();
  updateButtons();
}

QString TakesPanel::saveTake(const core::Take& take, QString* error) {
  const QString stem = fileStamp(str(take.created)) + QLatin1Char('-') + fileSlug(str(take.name));
  QString why;
  const QString path = writeNewFile(takesFolder(), stem, QStringLiteral(".json"),
                                    [&](const std::filesystem::path& tmp) { core::writeTake(tmp, take); }, &why);
  if (path.isEmpty()) {
    record(tr("take \"%1\" not saved: %2").arg(str(take.name), why));
    if (error) *error = why;
    return {};
  }
  record(tr("saved take \"%1\" (%2, %3 s, %4 points): %5")
             .arg(str(take.name), interpolationText(take.interpolation))
             .arg(take.duration(), 0, 'f', 2)
             .arg(take.points.size())
             .arg(QDir::toNativeSeparators(path)));
  refreshList();
  return path;
}

// ---- recording --------------------------------------------------------------------------------

bool TakesPanel::recording() const { return recorder_->recording(); }

bool TakesPanel::startRecording() {
  if (recording()) return true;
  if (!teleopRunning_ || !teleopRunning_()) {
    setMessage(tr("Record refused: arm teleoperation first (a recording keeps the targets it streams)."), true);
    return false;
  }
  recorder_->start();
  record(tr("recording take \"%1\" from teleoperation").arg(name()));
  setMessage(tr("Recording: engage teleoperation and move; Stop recording saves the take."));
  updateButtons();
  return true;
}

QString TakesPanel::stopRecording() {
  if (!recording()) return {};
  core::Take take = recorder_->finish(name().toStdString());
  take.robot_model = config_().robot_model;
  take.interpolation = core::TakeInterpolation::Linear;
  if (take.points.size() < 2) {
    record(tr("recording of take \"%1\" discarded: %2 targets streamed").arg(name()).arg(take.points.size()));
    setMessage(tr("Nothing recorded (%1 targets): engage teleoperation while recording.").arg(take.points.size()), true);
    updateButtons();
    return {};
  }
  record(tr("recorded take \"%1\": %2 targets over %3 s")
             .arg(name())
             .arg(take.points.size())
             .arg(take.duration(), 0, 'f', 2));
  QString error;
  const QString path = saveTake(take, &error);
  if (path.isEmpty()) setMessage(tr("Recorded take not saved: %1").arg(error), true);
  else setMessage(tr("Recorded %1 targets (%2 s), saved as %3")
                      .arg(take.points.size())
                      .arg(take.duration(), 0, 'f', 1)
                      .arg(QFileInfo(path).fileName()));
  updateButtons();
  return path;
}

// ---- keyframes --------------------------------------------------------------------------------

bool TakesPanel::addKeyframe() {
  const auto state = session_->latestRobotState();
  if (!state) {
    setMessage(tr("Keyframe not added: no robot state (connect a robot)."), true);
    return false;
  }
  const core::JointVector q = Eigen::Map<const core::JointVector>(state->joints_rad.data(),
                                                                  static_cast<Eigen::Index>(state->joints_rad.size()));
  return addKeyframeAt(keyframes_.empty() ? 0.0 : keyTime_->value(), q);
}

bool TakesPanel::addKeyframeAt(double t_s, const core::JointVector& joints) {
  if (keyframes_.empty()) t_s = 0.0;  // a take starts at its first keyframe
  if (!std::isfinite(t_s) || t_s < 0.0 || !joints.allFinite()) {
    setMessage(tr("Keyframe not added: not a finite time and posture."), true);
    return false;
  }
  for (const core::TakePoint& k : keyframes_)
    if (std::abs(k.t_s - t_s) < kMinKeyframeGapS) {
      setMessage(tr("Keyframe not added: there is one at %1 s already.").arg(k.t_s, 0, 'f', 2), true);
      return false;
    }
  keyframes_.push_back({t_s, joints});
  std::sort(keyframes_.begin(), keyframes_.end(), [](const auto& a, const auto& b) { return a.t_s < b.t_s; });
  made_.reset();
  keyTime_->setValue(keyframes_.back().t_s + kKeyframeStepS);
  setMessage(tr("Keyframe %1 at %2 s.").arg(keyframes_.size()).arg(t_s, 0, 'f', 2));
  showKeyframes();
  return true;
}

void TakesPanel::removeKeyframe(int index) {
  if (index < 0 || index >= static_cast<int>(keyframes_.size())) return;
  keyframes_.erase(keyframes_.begin() + index);
  // The take starts at its first keyframe: the others keep their spacing.
  if (!keyframes_.empty()) {
    const double t0 = keyframes_.front().t_s;
    for (core::TakePoint& k : keyframes_) k.t_s -= t0;
  }
  made_.reset();
  keyTime_->setValue(keyframes_.empty() ? 0.0 : keyframes_.back().t_s + kKeyframeStepS);
  showKeyframes();
}

void TakesPanel::clearKeyframes() {
  keyframes_.clear();
  made_.reset();
  keyTime_->setValue(0.0);
  showKeyframes();
}

void TakesPanel::showKeyframes() {
  keyList_->clear();
  for (std::size_t i = 0; i < keyframes_.size(); ++i) {
    auto* item = new QListWidgetItem(tr("#%1  %2 s   %3").arg(i + 1).arg(keyframes_[i].t_s, 0, 'f', 2)
                                         .arg(jointsText(keyframes_[i].joints_rad)),
                                     keyList_);
    item->setToolTip(item->text());
  }
  keyTime_->setEnabled(!keyframes_.empty());
  updateButtons();
}

void TakesPanel::setKeyframePath(core::KeyframePath path) {
  path_->setCurrentIndex(path == core::KeyframePath::Joint ? 0 : 1);
}

core::KeyframePath TakesPanel::keyframePath() const {
  return static_cast<core::KeyframePath>(path_->currentData().toInt());
}

bool TakesPanel::makeTake() {
  made_.reset();
  const QString pathName = keyframePath() == core::KeyframePath::Joint ? tr("Joint path") : tr("Camera path");
  auto refuse = [&](const QString& why) {
    setMessage(tr("No take made (%1): %2").arg(pathName, why), true);
    updateButtons();
    return false;
  };
  if (keyframes_.size() < 2) return refuse(tr("add at least two keyframes"));
  const core::StudioConfig config = config_();
  const auto chain = core::robotModelByName(config.robot_model);
  if (!chain) return refuse(tr("unknown robot model %1").arg(str(config.robot_model)));
  core::Take take;
  core::TakeFigures figures;
  try {
    const core::TakeCaps caps = core::takeCaps(*chain, config.safety);
    take = core::keyframedTake(keyframes_, keyframePath(), *chain, caps, config.X_FT);
    take.robot_model = config.robot_model;
    take.name = name().toStdString();
    take.created = core::utcTimestampNow();
    figures = core::takeFigures(take, *chain, caps, config.X_FT);
  } catch (const std::exception& e) {
    return refuse(QString::fromUtf8(e.what()));
  }
  made_ = take;
  // The keyframes on the timeline, at their times in the take (stretched by one factor).
  const double stretch = take.duration() / keyframes_.back().t_s;
  std::vector<double> ticks;
  for (const core::TakePoint& k : keyframes_) ticks.push_back(k.t_s * stretch);
  {
    const QSignalBlocker block(list_);
    list_->setCurrentItem(nullptr);
  }
  select(made_, std::move(ticks));
  const QString summary = tr("%1 take: %2 s (keyframes over %3 s), %4 points, fastest %5")
                              .arg(pathName)
                              .arg(take.duration(), 0, 'f', 2)
                              .arg(keyframes_.back().t_s, 0, 'f', 2)
                              .arg(take.points.size())
                              .arg(fastestText(figures));
  selectedInfo_->setText(tr("<b>%1</b> (not saved): %2").arg(takeName(take).toHtmlEscaped(), summary.toHtmlEscaped()));
  setMessage(summary + (figures.fastest_limit.empty() ? QString() : tr(" (then %1 binds)").arg(str(figures.fastest_limit))));
  updateButtons();
  return true;
}

QString TakesPanel::saveMadeTake() {
  if (!made_) {
    setMessage(tr("Nothing to save: Make take first."), true);
    return {};
  }
  QString error;
  const core::Take take = *made_;
  const QString path = saveTake(take, &error);
  if (path.isEmpty()) {
    setMessage(tr("Take not saved: %1").arg(error), true);
    return {};
  }
  setMessage(tr("Saved as %1").arg(QFileInfo(path).fileName()));
  // The saved file stays on the timeline, now from the list.
  for (std::size_t i = 0; i < entries_.size(); ++i)
    if (entries_[i].path == path) {
      const std::vector<double> ticks = timeline_->ticks();
      const std::optional<double> scrub = timeline_->scrubTime();
      selectEntry(static_cast<int>(i));
      timeline_->setTake(take.duration(), ticks);
      timeline_->setScrubTime(scrub);
      setMessage(tr("Saved as %1").arg(QFileInfo(path).fileName()));
    }
  return path;
}

// ---- playback ---------------------------------------------------------------------------------

void TakesPanel::setName(const QString& name) { name_->setText(name); }
QString TakesPanel::name() const {
  const QString n = name_->text().trimmed();
  return n.isEmpty() ? tr("take") : n;
}
void TakesPanel::setSpeed(double factor) { speed_->setValue(factor); }
double TakesPanel::speed() const { return speed_->value(); }
void TakesPanel::setLoops(int loops) { loops_->setValue(loops); }
int TakesPanel::loops() const { return loops_->value(); }

std::optional<core::JointVector> TakesPanel::ghostPosture() const {
  if (!selectedPath_ || !timeline_->scrubTime() || playStarted()) return std::nullopt;
  return selectedPath_->at(*timeline_->scrubTime());
}

bool TakesPanel::play() {
  if (!selected_) {
    setMessage(tr("Play refused: select a take (or make one from keyframes)."), true);
    return false;
  }
  return prepare(*selected_, speed(), loops(), false);
}

bool TakesPanel::goToStart() {
  if (!selected_) {
    setMessage(tr("Go to start refused: select a take first."), true);
    return false;
  }
  // A take that stands still at the selected one's first point: the player's move to the start,
  // its settling, and nothing more.
  core::Take still;
  still.robot_model = selected_->robot_model;
  still.name = selected_->name + " (start)";
  still.created = core::utcTimestampNow();
  still.interpolation = core::TakeInterpolation::Linear;
  still.points = {selected_->points.front(), {0.1, selected_->points.front().joints_rad}};
  return prepare(still, 1.0, 1, true);
}

bool TakesPanel::prepare(const core::Take& take, double speed, int loops, bool toStartOnly) {
  const QString what = toStartOnly ? tr("Go to start") : tr("Play");
  auto refuse = [&](const QString& why) {
    setMessage(tr("%1 refused: %2").arg(what, why), true);
    updateButtons();
    return false;
  };
  if (player_) return refuse(tr("a play is under way (Stop it first)"));
  if (const QString busy = busyCheck_ ? busyCheck_() : QString(); !busy.isEmpty()) return refuse(busy);
  if (!session_->hasRobot()) return refuse(tr("connect a robot first"));
  if (!session_->latestRobotState()) return refuse(tr("no robot state yet"));
  const core::StudioConfig config = config_();
  const std::optional<core::Pose> X_WB =
      store_->active() ? std::optional<core::Pose>(store_->active()->result.X_WB) : std::nullopt;
  std::unique_ptr<devices::TakePlayer> player;
  try {
    player = std::make_unique<devices::TakePlayer>(session_->sharedRobot(), config, take, X_WB);
  } catch (const std::exception& e) {
    return refuse(QString::fromUtf8(e.what()));
  }
  player->setEventLog(events_);
  // A cap broken at this speed is said before anything moves, with the fastest factor that fits.
  if (const std::string why = player->refusal(speed); !why.empty()) {
    record(tr("refused take \"%1\" at %2x: %3").arg(str(take.name)).arg(speed, 0, 'f', 2).arg(str(why)));
    return refuse(str(why));
  }
  const QString question =
      toStartOnly
          ? tr("Move the robot to the start of take \"%1\" at reduced speed (camera at most %2 mm/s)?\n\nIt moves "
               "only while you hold Space or the Hold-to-play button.")
                .arg(str(selected_ ? selected_->name : take.name))
                .arg(config.safety.reduced_speed_mm_s, 0, 'f', 0)
          : tr("Move the robot to the start of take \"%1\" at reduced speed (camera at most %2 mm/s), then play it at "
               "%3x, %4 loop(s)?\n\nIt moves only while you hold Space or the Hold-to-play button; letting go stops it.")
                .arg(str(take.name))
                .arg(config.safety.reduced_speed_mm_s, 0, 'f', 0)
                .arg(speed, 0, 'f', 2)
                .arg(loops);
  const bool confirmed =
      confirm_ ? confirm_(question)
               : QMessageBox::question(this, what, question, QMessageBox::Yes | QMessageBox::Cancel,
                                       QMessageBox::Cancel) == QMessageBox::Yes;
  if (!confirmed) {
    setMessage(tr("%1 not confirmed: nothing moved.").arg(what));
    return false;
  }
  player->start();
  player_ = std::move(player);
  options_ = {speed, loops};
  started_ = false;
  toStartOnly_ = toStartOnly;
  playName_ = str(take.name);
  stopReason_.clear();
  status_ = devices::TakePlayStatus{};
  hold_->setTimeoutMs(config.safety.deadman_timeout_ms);
  setMessage(tr("Ready: hold Space or the Hold-to-play button to move the robot; letting go stops it."));
  refresh();
  return true;
}

void TakesPanel::holdPressed() {
  if (!player_ || started_) return;
  if (const std::string why = player_->play(options_); !why.empty()) {
    setMessage(tr("Play refused: %1").arg(str(why)), true);
    hold_->release();
    closePlayer();
    return;
  }
  started_ = true;
  emit ghostChanged();  // the robot itself shows the posture now
  refresh();
}

void TakesPanel::holdReleased(const QString& why) {
  if (!player_ || !started_ || player_->finished()) return;
  stopReason_ = why.isEmpty() ? tr("the dead-man was released") : tr("the dead-man let go: %1").arg(why);
  player_->stopPlay(stopReason_.toStdString());
}

void TakesPanel::stopPlay() {
  if (!player_) return;
  if (started_ && !player_->finished()) {
    stopReason_ = tr("stopped by the operator");
    player_->stopPlay(stopReason_.toStdString());
    return;  // the timer sees the stop and closes the player
  }
  closePlayer();
  setMessage(tr("Play cancelled: nothing moved."));
}

void TakesPanel::emergencyStop() {
  if (!player_) return;
  if (started_) {
    player_->emergencyStop();
    stopReason_ = tr("emergency stop");
  }
  hold_->release();
  if (!started_) closePlayer();
  refresh();
}

void TakesPanel::closePlayer() {
  if (!player_) return;
  if (started_) status_ = player_->status();
  player_->stop();
  player_.reset();
  started_ = false;
  timeline_->setPlayhead(std::nullopt);
  emit ghostChanged();
  updateButtons();
}

QString TakesPanel::phaseText() const {
  if (player_ && !started_) return tr("READY: hold Space or Hold to play");
  if (!player_ && status_.phase == devices::TakePhase::Idle) return tr("IDLE");
  switch (status_.phase) {
    case devices::TakePhase::Idle: return tr("STARTING");
    case devices::TakePhase::ToStart: return tr("TO START (reduced speed)");
    case devices::TakePhase::Settling: return tr("SETTLING at the start");
    case devices::TakePhase::Playing:
      return tr("PLAYING loop %1/%2, %3 s").arg(status_.loop).arg(options_.loops).arg(status_.take_t_s, 0, 'f', 2);
    case devices::TakePhase::Done: return toStartOnly_ ? tr("AT THE START") : tr("DONE");
    case devices::TakePhase::Halted: return tr("HALTED: %1").arg(str(status_.halt_reason));
    case devices::TakePhase::Stopped:
      return stopReason_.isEmpty() ? tr("STOPPED") : tr("STOPPED: %1").arg(stopReason_);
  }
  return {};
}

void TakesPanel::refresh() {
  if (recording() && (!teleopRunning_ || !teleopRunning_())) {
    stopRecording();  // teleoperation ended: the take so far is kept
  }
  bool ended = false;
  if (player_ && started_) {
    status_ = player_->status();
    if (status_.phase == devices::TakePhase::Playing && !toStartOnly_) timeline_->setPlayhead(status_.take_t_s);
    if (player_->finished()) ended = true;
  }
  Signal signal = Signal::Neutral;
  switch (player_ || status_.phase != devices::TakePhase::Idle ? status_.phase : devices::TakePhase::Idle) {
    case devices::TakePhase::ToStart:
    case devices::TakePhase::Settling: signal = Signal::Info; break;
    case devices::TakePhase::Playing:
    case devices::TakePhase::Done: signal = Signal::Good; break;
    case devices::TakePhase::Halted: signal = Signal::Danger; break;
    case devices::TakePhase::Stopped: signal = Signal::Warning; break;
    case devices::TakePhase::Idle: signal = player_ ? Signal::Warning : Signal::Neutral; break;
  }
  phase_->setText(QStringLiteral("<span style='font-weight:bold; color:%1'>%2</span>")
                      .arg(signalColourName(signal, palette()), phaseText().toHtmlEscaped()));
  progress_->setValue(static_cast<int>(std::lround(std::clamp(status_.progress, 0.0, 1.0) * 1000)));
  if (ended) {
    const devices::TakePhase phase = status_.phase;
    closePlayer();
    if (phase == devices::TakePhase::Done) setMessage(toStartOnly_ ? tr("At the start.") : tr("Played to the end."));
    else if (phase == devices::TakePhase::Halted) setMessage(tr("Halted: %1").arg(str(status_.halt_reason)), true);
    emit playFinished(phase);
  }
  updateButtons();
}

void TakesPanel::updateButtons() {
  const bool rec = recording();
  record_->setText(rec ? tr("Stop recording (%1)").arg(recorder_->points()) : tr("Record"));
  const bool busy = static_cast<bool>(player_);
  removeKey_->setEnabled(!keyframes_.empty());
  make_->setEnabled(keyframes_.size() >= 2);
  save_->setEnabled(made_.has_value());
  toStart_->setEnabled(selected_.has_value() && !busy);
  play_->setEnabled(selected_.has_value() && !busy);
  stop_->setEnabled(busy);
  holdButton_->setEnabled(busy && !(started_ && player_->finished()));
  speed_->setEnabled(!busy);
  loops_->setEnabled(!busy);
}

}  // namespace pamc::ui
