#pragma once
// The Takes panel: camera moves kept as takes (pamc-take/1) and played back on the
// robot through the safety governor.
//
//  - The list: the take files in the takes folder, <calibration history folder>/takes (a
//    subfolder, so a history folder given on the command line or in a test keeps its takes with
//    it, and CalibrationStore, which lists only the folder's own files, never sees them), newest
//    first (file names start with the creation stamp: 20261218T140000Z-dolly-left.json), each with
//    its name, duration, points, interpolation and the fastest speed factor against this studio's
//    caps; an unreadable file is listed with its error (file and key) and is not playable. Saving
//    writes a new file, never over an existing one (NewFile.h: writeNewFile).
//  - Record: while teleoperation runs, the targets it streams are kept (devices::TakeRecorder,
//    fed through TeleopPanel::setTargetObserver); Stop recording saves them as a linear take
//    (also when teleoperation ends while recording).
//  - Keyframes: the robot's current posture at a time (the first at 0 s); Make take joins them
//    by the chosen path (core::KeyframePath: Joint, a C2 spline in joint space, or Camera, a smooth
//    path of the camera) timed within the caps (core::keyframedTake), or says why not; Save.
//  - The timeline (TakeTimeline) of the selected take: scrubbing it shows the arm's posture at
//    that take time as a ghost in the 3D view (ghostPosture(), ghostChanged()); the ghost stays
//    at the scrub position until another take is selected or a play starts.
//  - Go to start / Play / Stop at a speed factor (0.1x to 4x) and a loop count, on the session's
//    shared robot with the active calibration's X_WB and the studio configuration
//    (devices::TakePlayer; Go to start plays a still take at the selected take's first point).
//    A take that breaks a cap at the chosen speed is refused before anything moves, with the
//    fastest factor that fits. Play asks the operator to confirm the move to the start
//    (setMoveConfirmation() replaces the dialog), then the robot moves only while the operator
//    holds Space or the Hold-to-play button (DeadmanHold: the player's heartbeat); letting go,
//    losing the focus or a dialog stops the play. The phase (to start, settling, playing loop
//    k/N, done, halted: reason), the progress and the playhead on the timeline are shown.
//  - emergencyStop() (the studio wires TeleopPanel::emergencyStopped to it) stops a play at once.
//    Play is refused while setRobotBusyCheck() names a reason (teleoperation armed); playActive()
//    tells the other panels that a take owns the robot.
//  - Takes recorded, saved, refused and played are in the event log (kind take; the player
//    records its own play, halt and e-stop events).
// GUI thread only.

#include "pamc/core/StudioConfig.h"
#include "pamc/core/takes/Take.h"
#include "pamc/devices/EventLog.h"
#include "pamc/devices/takes/TakePlayer.h"
#include "pamc/devices/takes/TakeRecorder.h"

#include <QDateTime>
#include <QDockWidget>
#include <QString>

#include <map>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QListWidget;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTimer;
class QTreeWidget;

namespace pamc::ui {

class CalibrationStore;
class DeadmanHold;
class DeviceSession;
class TakeTimeline;

// One file of the takes folder.
struct TakeEntry {
  QString path;
  std::optional<core::Take> take;  // nullopt: unreadable, `error` says why (file and key)
  QString error;                   // unreadable, or not playable in this studio
  core::TakeFigures figures;       // against this studio's caps (when readable and playable)
  bool playable() const { return take.has_value() && error.isEmpty(); }
};

class TakesPanel : public QDockWidget {
  Q_OBJECT

 public:
  TakesPanel(DeviceSession* session, CalibrationStore* store, std::function<core::StudioConfig()> config,
             QWidget* parent = nullptr);
  ~TakesPanel() override;

  // <historyFolder>/takes.
  static QString takesFolderFor(const QString& historyFolder);
  QString takesFolder() const;

  void setEventLog(std::shared_ptr<devices::EventLog> log) { events_ = std::move(log); }
  // The recorder teleoperation's targets go to (TeleopPanel::setTargetObserver).
  std::shared_ptr<devices::TakeRecorder> recorder() const { return recorder_; }
  // Whether teleoperation runs (recording needs it).
  void setTeleopRunning(std::function<bool()> running) { teleopRunning_ = std::move(running); }
  // Asked at Play and Go to start: a non-empty reason refuses them.
  void setRobotBusyCheck(std::function<QString()> check) { busyCheck_ = std::move(check); }
  // Replaces the confirmation dialog of the move to the start (tests, the screenshot page).
  void setMoveConfirmation(std::function<bool(const QString& question)> confirm) { confirm_ = std::move(confirm); }
  // The studio configuration changed: the figures are computed again.
  void configChanged();

  // The list.
  void refreshList();
  const std::vector<TakeEntry>& entries() const { return entries_; }
  // Selects a listed take by its index in entries() (false when unreadable: the error is shown).
  bool selectEntry(int index);
  // The take on the timeline (a selected file, or the one just made from keyframes).
  const std::optional<core::Take>& selectedTake() const { return selected_; }
  // Writes a new take file (never over another); its path, or empty with the reason in *error.
  QString saveTake(const core::Take& take, QString* error = nullptr);

  // Recording from teleoperation.
  bool startRecording();
  QString stopRecording();  // the saved file, or empty (the reason in message())
  bool recording() const;

  // Keyframes.
  bool addKeyframe();  // the robot's current posture at the time in the spin box
  bool addKeyframeAt(double t_s, const core::JointVector& joints);
  void removeKeyframe(int index);
  void clearKeyframes();
  const std::vector<core::TakePoint>& keyframes() const { return keyframes_; }
  void setKeyframePath(core::KeyframePath path);
  core::KeyframePath keyframePath() const;
  bool makeTake();                                       // the result or the refusal in message()
  const std::optional<core::Take>& madeTake() const { return made_; }
  QString saveMadeTake();                                // the saved file, or empty

  // Playback.
  void setName(const QString& name);
  QString name() const;
  void setSpeed(double factor);
  double speed() const;
  void setLoops(int loops);
  int loops() const;
  bool play();        // false with the refusal in message(); then the robot moves while held
  bool goToStart();   // likewise, to the selected take's first point
  void stopPlay();    // the operator's Stop
  void emergencyStop();
  bool playActive() const { return static_cast<bool>(player_); }  // prepared or playing
  bool playStarted() const { return player_ && started_; }
  // The play's status (the last one when it has ended).
  const devices::TakePlayStatus& playStatus() const { return status_; }
  QString phaseText() const;
  DeadmanHold* deadman() const { return hold_; }
  TakeTimeline* timeline() const { return timeline_; }

  // The posture to show as the ghost: the selected take at the scrub time (nullopt: none).
  std::optional<core::JointVector> ghostPosture() const;
  QString message() const;
  void refresh();

 signals:
  void ghostChanged();
  void playFinished(devices::TakePhase phase);

 private:
  bool prepare(const core::Take& take, double speed, int loops, bool toStartOnly);
  void holdPressed();
  void holdReleased(const QString& why);
  void closePlayer();
  void select(std::optional<core::Take> take, std::vector<double> ticks);
  void showKeyframes();
  void setMessage(const QString& text, bool problem = false);
  void record(const QString& detail);
  void updateButtons();

  DeviceSession* session_;
  CalibrationStore* store_;
  std::function<core::StudioConfig()> config_;
  std::shared_ptr<devices::EventLog> events_;
  std::shared_ptr<devices::TakeRecorder> recorder_;
  std::function<bool()> teleopRunning_;
  std::function<QString()> busyCheck_;
  std::function<bool(const QString&)> confirm_;

  std::vector<TakeEntry> entries_;
  // What the list read, by file: read again when its size or time changes, or the configuration.
  struct CachedEntry {
    QDateTime modified;
    qint64 size = -1;
    TakeEntry entry;
  };
  std::map<QString, CachedEntry> cache_;
  std::optional<core::Take> selected_;
  std::optional<core::TakePath> selectedPath_;
  std::vector<core::TakePoint> keyframes_;
  std::optional<core::Take> made_;

  std::unique_ptr<devices::TakePlayer> player_;
  devices::TakePlayOptions options_;
  bool started_ = false;
  bool toStartOnly_ = false;
  QString playName_;
  QString stopReason_;
  devices::TakePlayStatus status_;

  QTreeWidget* list_;
  QPushButton* refresh_;
  QLineEdit* name_;
  QPushButton* record_;
  QDoubleSpinBox* keyTime_;
  QPushButton* addKey_;
  QPushButton* removeKey_;
  QListWidget* keyList_;
  QComboBox* path_;
  QPushButton* make_;
  QPushButton* save_;
  TakeTimeline* timeline_;
  QLabel* selectedInfo_;
  QDoubleSpinBox* speed_;
  QSpinBox* loops_;
  QPushButton* toStart_;
  QPushButton* play_;
  QPushButton* stop_;
  QPushButton* holdButton_;
  QLabel* phase_;
  QProgressBar* progress_;
  QLabel* message_;
  DeadmanHold* hold_;
  QTimer* timer_;
};

}  // namespace pamc::ui
