#include "ScreenshotPages.h"

#include "pamc/ui/CalibrationPanel.h"
#include "pamc/ui/DeviceSession.h"
#include "pamc/ui/DeviationChart.h"
#include "pamc/ui/MainWindow.h"
#include "pamc/ui/MultiPosePanel.h"
#include "pamc/ui/Studio.h"
#include "pamc/ui/TeleopPanel.h"

#include <QDateTime>
#include <QDockWidget>
#include <QObject>
#include <QScrollArea>
#include <QTimer>

#include <algorithm>
#include <memory>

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

}  // namespace

QStringList screenshotPageNames() {
  return {QStringLiteral("main"), QStringLiteral("pamc"), QStringLiteral("multi-pose"), QStringLiteral("teleop"),
          QStringLiteral("deviation"), QStringLiteral("comparison")};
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
