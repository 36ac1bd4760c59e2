#pragma once
// The dead-man as a heartbeat, for a panel that moves the robot only while the operator holds a
// key or a button (TeleopPanel's hold-to-engage, the Takes panel's hold-to-play). While held, a precise timer calls the beat function
// every kHeartbeatMs (25 Hz, above the 20 Hz the robot side needs); the robot side lets go by
// itself after its timeout without one, so a stalled GUI thread lets go of the robot.
//
// The hold ends (released(why), why empty for the operator's own release):
//  - the Space key released anywhere, or the hold button released (the panel calls release());
//  - at once, when our window loses the focus or is deactivated, the application becomes
//    inactive, a modal dialog or a popup opens (it would swallow the key release), or a beat
//    finds the GUI thread stalled past the timeout (the robot side has let go by then).
// Space pressed in our windows (the main window, or the panel floating) starts a hold while
// spaceActive() says so, and is swallowed there (no click on a focused button, no auto-repeat
// second hold). A hold never starts under a modal dialog or a popup.
//
//   DeadmanHold hold(panel, [player] { player->heartbeat(); });
//   hold.setSpaceActive([this] { return playReady(); });
//   connect(&hold, &DeadmanHold::pressed, ...);  connect(&hold, &DeadmanHold::released, ...);
// GUI thread only.

#include <QElapsedTimer>
#include <QObject>
#include <QString>

#include <functional>

class QTimer;
class QWidget;

namespace pamc::ui {

class DeadmanHold : public QObject {
  Q_OBJECT

 public:
  static constexpr int kHeartbeatMs = 40;

  // `home`: the panel whose windows count as ours (its own, floating, and its parent's window).
  DeadmanHold(QWidget* home, std::function<void()> beat, QObject* parent = nullptr);
  ~DeadmanHold() override;

  // The robot side's dead-man timeout (safety.deadman_timeout_ms): a gap between beats longer
  // than this lets go.
  void setTimeoutMs(double ms) { timeoutMs_ = ms; }
  void setSpaceActive(std::function<bool()> active) { spaceActive_ = std::move(active); }

  // The operator presses (the hold button, or Space): false, and no hold, under a modal dialog
  // or a popup. Emits pressed() and beats at once.
  bool press();
  // The operator lets go.
  void release() { end(QString()); }
  // Lets go for another reason than the operator's release, and says why in released(why).
  void releaseBecause(const QString& why) { end(why); }
  // Ends the hold without released() (the owner stops the robot another way: an e-stop).
  void cancel();
  bool held() const { return held_; }

 signals:
  void pressed();
  void released(const QString& why);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  void end(const QString& why);
  void tick();
  bool ours(const QWidget* window) const;

  QWidget* home_;
  std::function<void()> beat_;
  std::function<bool()> spaceActive_;
  double timeoutMs_ = 150.0;
  bool held_ = false;
  QElapsedTimer sinceBeat_;
  QTimer* timer_;
};

}  // namespace pamc::ui
