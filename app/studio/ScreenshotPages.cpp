#include "ScreenshotPages.h"

#include "pamc/ui/CalibrationPanel.h"
#include "pamc/ui/DeviceSession.h"
#include "pamc/ui/DeviationChart.h"
#include "pamc/ui/MainWindow.h"
#include "pamc/ui/MultiPosePanel.h"
#include "pamc/ui/Studio.h"
#include "pamc/ui/TakeTimeline.h"
#include "pamc/ui/TakesPanel.h"
#include "pamc/ui/TeleopPanel.h"

#include <QDateTime>
#include <QDockWidget>
#include <QObject>
#include <QScrollArea>
#include <QTimer>

#include <algorithm>
#include <array>
#include <memory>
#include <optional>
#include <vector>

namespace pamc::studio {

namespace {

constexpr int kDataTimeoutMs = 15000;

// Calls next() once both devices have delivered data, or fails.
void whenDataArrives(ui::Studio& studio, std::function<void()> next, std::function<void(const QString&)> done) {
  auto* poll = new QTimer(&studio);
  const qint64 started = QDateTime::currentMSecsSinceEpoch();
  poll->setInterval(50);
  QObject::connect(poll, &QTimer::timeout, poll, [poll, &studio, started, next, done] {
    if (studio.session()->latestFrame() && studio.session()->latestRobotState()) {
      poll->deleteLater();
      poll->stop();
      next();
    } else if (QDateTime::currentMSecsSinceEpoch() - started > kDataTimeoutMs) {
      poll->deleteLater();
      poll->stop();
      done(QObject::tr("no data from the tracker and the robot within %1 s").arg(kDataTimeoutMs / 1000));
    }
  });
  poll->start();
}

// A one-click PAMC calibration; next() after it succeeded (and was applied when apply is set).
void calibratePamc(ui::Studio& studio, bool apply, std::function<void()> next,
                   std::function<void(const QString&)> done) {
  ui::CalibrationPanel* panel = studio.calibrationPanel();
  auto once = std::make_shared<QMetaObject::Connection>();
  *once = QObject::connect(panel, &ui::CalibrationPanel::finished, panel, [panel, apply, once, next, done](bool ok) {
    QObject::disconnect(*once);
    if (!ok) return done(QObject::tr("PAMC calibration failed: %1").arg(panel->message()));
    if (apply) panel->apply();
    next();
  });
  if (!panel->startCalibration()) {
    QObject::disconnect(*once);
    done(QObject::tr("PAMC calibration not started: %1").arg(panel->message()));
  }
}

void showMultiPose(ui::Studio& studio, ui::MainWindow& window, std::function<void(const QString&)> done) {
  ui::MultiPosePanel* panel = studio.multiPosePanel();
  panel->raise();
  panel->setPoseCount(8);
  // The simulated robot only (checked above): this run is the operator's confirmation.
  panel->setDriveConfirmation([](const QString&) { return true; });
  auto connections = std::make_shared<std::vector<QMetaObject::Connection>>();
  auto finish = [connections, done](const QString& error) {
    for (const auto& c : *connections) QObject::disconnect(c);
    done(error);
  };
  connections->push_back(QObject::connect(panel, &ui::MultiPosePanel::solved, panel, [panel, &window, finish] {
    // Room for the table's columns, and still for the 3D view on a laptop screen; the panel
    // scrolled down to the results, as the operator would.
    window.resizeDocks({panel}, {std::min(760, window.width() * 45 / 100)}, Qt::Horizontal);
    auto* scroll = qobject_cast<QScrollArea*>(panel->widget());
    auto* table = panel->findChild<QWidget*>(QStringLiteral("multiPoseResults"));
    if (scroll && table) {
      QTimer::singleShot(200, panel, [scroll, table, finish] {
        scroll->ensureWidgetVisible(table, 0, 0);
        finish(QString());
      });
      return;
    }
    finish(QString());
  }));
  connections->push_back(QObject::connect(panel, &ui::MultiPosePanel::driveFinished, panel, [panel, finish](bool ok) {
    if (!ok) finish(QObject::tr("multi-pose drive ended: %1").arg(panel->message()));
  }));
  // The plan is made on the panel's worker: the drive starts when it arrives.
  connections->push_back(QObject::connect(panel, &ui::MultiPosePanel::planned, panel, [panel, finish](bool ok) {
    if (!ok) return finish(QObject::tr("multi-pose plan failed: %1").arg(panel->message()));
    if (!panel->drive()) finish(QObject::tr("multi-pose drive not started: %1").arg(panel->message()));
  }));
  if (!panel->planPoses()) finish(QObject::tr("multi-pose plan not started: %1").arg(panel->message()));
}

// Keyframed takes made on the Takes panel from the robot's posture and others near it (the
// operator would jog the robot between them): one saved before, one saved and on the timeline,
// scrubbed to show its ghost arm in the 3D view.
void showTakes(ui::Studio& studio, ui::MainWindow& window, std::function<void(const QString&)> done) {
  ui::TakesPanel* panel = studio.takesPanel();
  panel->show();
  panel->raise();
  const auto state = studio.session()->latestRobotState();
  if (!state) return done(QObject::tr("no robot state"));
  const core::JointVector q0 =
      Eigen::Map<const core::JointVector>(state->joints_rad.data(), static_cast<Eigen::Index>(state->joints_rad.size()));
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  // Offsets of J1, J2, J3 and J5 from the robot's posture, in degrees, 2 s apart.
  using Moves = std::vector<std::array<double, 4>>;
  auto make = [&](const QString& name, const Moves& moves) {
    panel->setName(name);
    panel->clearKeyframes();
    double t = 0.0;
    for (const auto& m : moves) {
      core::JointVector q = q0;
      q[0] += m[0] * kDeg;
      q[1] += m[1] * kDeg;
      q[2] += m[2] * kDeg;
      if (q.size() > 4) q[4] += m[3] * kDeg;
      if (!panel->addKeyframeAt(t, q)) return false;
      t += 2.0;
    }
    panel->setKeyframePath(core::KeyframePath::Joint);
    return panel->makeTake() && !panel->saveMadeTake().isEmpty();
  };
  if (!make(QStringLiteral("push in"), Moves{{0, 0, 0, 0}, {0, 8, -14, 6}}))
    return done(QObject::tr("take not made: %1").arg(panel->message()));
  // A slow pan to the right with a dip, and back up a little.
  if (!make(QStringLiteral("dolly right"), Moves{{0, 0, 0, 0}, {15, 18, -12, 4}, {30, 36, -26, 8}, {40, 26, -16, -4}}))
    return done(QObject::tr("take not made: %1").arg(panel->message()));
  QTimer::singleShot(300, &studio, [&studio, &window, panel, done] {
    // The right column wider and the bottom row lower: the whole panel in sight on a laptop.
    window.resizeDocks({panel}, {std::min(560, window.width() * 41 / 100)}, Qt::Horizontal);
    window.resizeDocks({studio.teleopPanel()}, {212}, Qt::Vertical);
    panel->timeline()->setScrubTime(panel->selectedTake()->duration() * 0.66);
    studio.updateScene();
    QTimer::singleShot(500, &studio, [done] { done(QString()); });
  });
}

}  // namespace

QStringList screenshotPageNames() {
  return {QStringLiteral("main"), QStringLiteral("pamc"), QStringLiteral("multi-pose"), QStringLiteral("teleop"),
          QStringLiteral("deviation"), QStringLiteral("comparison"), QStringLiteral("takes")};
}

void prepareScreenshotPage(const QString& page, ui::Studio& studio, ui::MainWindow& window,
                           std::function<void(const QString& error)> finished) {
  // Always from the event loop, even when the answer is known at once (before exec() runs).
  auto done = [&studio, finished](const QString& error) {
    QTimer::singleShot(0, &studio, [finished, error] { finished(error); });
  };
  if (page == QLatin1String("main")) return done(QString());
  if (page == QLatin1String("comparison")) {
    auto* comparison = window.findChild<QDockWidget*>(QStringLiteral("ComparisonPanel"));
    if (!comparison) return done(QObject::tr("this build has no comparison page"));
    comparison->show();
    comparison->raise();
    // Wider for its columns, once the tab in front has been laid out.
    QTimer::singleShot(200, &studio, [&window, comparison, done] {
      window.resizeDocks({comparison}, {std::min(760, window.width() * 45 / 100)}, Qt::Horizontal);
      done(QString());
    });
    return;
  }
  if (page == QLatin1String("pamc")) {
    studio.calibrationPanel()->raise();
    return whenDataArrives(studio, [&studio, done] { calibratePamc(studio, false, [done] { done(QString()); }, done); }, done);
  }
  if (page == QLatin1String("multi-pose")) {
    if (!studio.session()->robotUri().startsWith(QStringLiteral("sim://")))
      return done(QObject::tr("the multi-pose page drives the robot without asking: only with the simulated robot (sim://)"));
    return whenDataArrives(studio, [&studio, &window, done] { showMultiPose(studio, window, done); }, done);
  }
  if (page == QLatin1String("teleop")) {
    return whenDataArrives(studio, [&studio, done] {
      calibratePamc(studio, true, [&studio, done] {
        ui::TeleopPanel* teleop = studio.teleopPanel();
        teleop->raise();
        if (!teleop->arm()) {
          const QStringList log = teleop->haltLog();
          return done(QObject::tr("teleoperation not armed: %1").arg(log.isEmpty() ? QString() : log.last()));
        }
        QTimer::singleShot(1000, &studio, [done] { done(QString()); });  // the state and bars settle
      }, done);
    }, done);
  }
  if (page == QLatin1String("takes")) {
    return whenDataArrives(studio, [&studio, &window, done] {
      calibratePamc(studio, true, [&studio, &window, done] { showTakes(studio, window, done); }, done);
    }, done);
  }
  if (page == QLatin1String("deviation")) {
    return whenDataArrives(studio, [&studio, done] {
      calibratePamc(studio, true, [&studio, done] {
        studio.deviationChart()->show();
        studio.deviationChart()->raise();
        QTimer::singleShot(6000, &studio, [done] { done(QString()); });  // six seconds of curve
      }, done);
    }, done);
  }
  done(QObject::tr("unknown screenshot page \"%1\" (known: %2)").arg(page, screenshotPageNames().join(QStringLiteral(", "))));
}

}  // namespace pamc::studio
