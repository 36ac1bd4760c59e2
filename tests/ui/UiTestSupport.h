#pragma once
// What the studio's widget and command-line tests share: waiting on the event loop for a
// condition, finding a named child widget, and running pamc-studio (PAMC_STUDIO_EXE) as a
// process with its settings, history and event logs in a temporary folder, never the user's; and a pure
// translation pose for scene tests.

#include "pamc/core/Geometry.h"
#include "pamc/ui/DeviceSession.h"
#include "pamc/ui/Studio.h"

#include <QElapsedTimer>
#include <QObject>
#include <QProcess>
#include <QProcessEnvironment>
#include <QStringList>
#include <QTemporaryDir>
#include <QTest>

#include <gtest/gtest.h>

#include <functional>
#include <string>

namespace pamc::ui::test_support {

// The studio on the simulated studio (sim:// tracker and robot), its calibrations in
// `historyFolder`, the user's settings neither read nor written.
inline StudioStartup simulatedStartup(const QString& historyFolder) {
  StudioStartup startup;
  startup.simulated = true;
  startup.useSettings = false;
  startup.historyFolder = historyFolder;
  return startup;
}

// Runs the event loop until the condition holds (true) or the time is up (false).
inline bool waitFor(const std::function<bool()>& condition, int timeoutMs = 10000) {
  QElapsedTimer timer;
  timer.start();
  while (!condition()) {
    if (timer.elapsed() > timeoutMs) return false;
    QTest::qWait(10);
  }
  return true;
}

// Shows the studio's window, makes it the active one (the dead-man keys need the focus) and waits
// until the studio has a tracker frame and a robot state; call with ASSERT_NO_FATAL_FAILURE.
inline void showActiveWithData(QWidget& window, Studio& studio) {
  window.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
  window.activateWindow();
  ASSERT_TRUE(QTest::qWaitForWindowActive(&window));
  ASSERT_TRUE(waitFor([&] { return studio.session()->latestFrame() && studio.session()->latestRobotState(); }))
      << "no data from the simulated studio";
}

// The child named `name` (a test failure when there is none).
template <typename T>
T* child(QObject* parent, const char* name) {
  T* found = parent->findChild<T*>(QString::fromLatin1(name));
  EXPECT_NE(found, nullptr) << name;
  return found;
}

// X with the identity rotation at (x, y, z) mm.
inline core::Pose translation(double x, double y, double z) {
  return core::makePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(x, y, z));
}

struct StudioRun {
  int exitCode = -1;
  std::string output;  // stdout and stderr
};

// pamc-studio with these arguments; a test failure when it does not exit within timeoutMs
// (it is then killed) or crashes.
inline StudioRun runStudio(const QStringList& arguments, int timeoutMs = 60000) {
  static QTemporaryDir home;
  QProcess studio;
  studio.setProcessChannelMode(QProcess::MergedChannels);
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert(QStringLiteral("XDG_CONFIG_HOME"), home.filePath(QStringLiteral("config")));
  env.insert(QStringLiteral("XDG_DATA_HOME"), home.filePath(QStringLiteral("data")));
  env.insert(QStringLiteral("XDG_STATE_HOME"), home.filePath(QStringLiteral("state")));
  studio.setProcessEnvironment(env);
  studio.start(QStringLiteral(PAMC_STUDIO_EXE), arguments);
  EXPECT_TRUE(studio.waitForStarted(10000)) << studio.errorString().toStdString();
  if (!studio.waitForFinished(timeoutMs)) {
    studio.kill();
    studio.waitForFinished(5000);
    ADD_FAILURE() << "pamc-studio did not exit within " << timeoutMs << " ms";
  }
  EXPECT_EQ(studio.exitStatus(), QProcess::NormalExit);
  return {studio.exitCode(), studio.readAll().toStdString()};
}

}  // namespace pamc::ui::test_support
