#pragma once
// The device panel: choose the tracker and robot sources (simulated studio, OpenIGTLink,
// Realman, recorded replay) as URIs, connect and disconnect them, and see each link's state,
// rate, latency and last error as DeviceStatus reports them, refreshed by a timer (reading a
// status only takes the device's lock, it never waits for the device).
//
// Usage: new DevicePanel(&session, parent); window->addPanel(panel, Qt::LeftDockWidgetArea).
// Connecting with a bad URI shows the reason in the panel and leaves the rest of the app alone.
// GUI thread only.

#include <QDockWidget>

class QComboBox;
class QLabel;
class QPushButton;
class QTimer;

namespace pamc::ui {

class DeviceSession;

class DevicePanel : public QDockWidget {
  Q_OBJECT

 public:
  explicit DevicePanel(DeviceSession* session, QWidget* parent = nullptr);

  void setTrackerUri(const QString& uri);
  void setRobotUri(const QString& uri);
  QString trackerUri() const;
  QString robotUri() const;

  // What the connect buttons do, for the app's start-up and tests.
  bool connectTracker();
  bool connectRobot();
  // Reads the devices' status now (the timer does it four times a second).
  void refresh();

 private:
  struct Row {
    QComboBox* uri = nullptr;
    QPushButton* button = nullptr;
    QLabel* link = nullptr;
    QLabel* rate = nullptr;
    QLabel* latency = nullptr;
    QLabel* error = nullptr;
    QLabel* description = nullptr;
    QString openError;  // why the last connect failed before the device existed
  };
  QWidget* makeRow(Row& row, const QString& title, const QString& objectPrefix, const QStringList& presets);

  DeviceSession* session_;
  Row tracker_, robot_;
  QTimer* timer_;
};

}  // namespace pamc::ui
