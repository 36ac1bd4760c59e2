#pragma once
// Puts pamc-studio on one of its screens for a documentation screenshot (--screenshot-page), by
// doing what an operator would to fill it: "pamc" runs a one-click PAMC calibration, "multi-pose"
// plans, drives and solves a multi-pose calibration (on the simulated robot only: the app moves
// the robot without asking), "teleop" calibrates, applies and arms teleoperation, "deviation"
// calibrates, applies and lets the live deviation chart fill, "comparison" shows the comparison
// page, "main" is the window as it starts. GUI thread only.

#include <QString>
#include <QStringList>

#include <functional>

namespace pamc::ui {
class MainWindow;
class Studio;
}  // namespace pamc::ui

namespace pamc::studio {

QStringList screenshotPageNames();

// Starts preparing the page; done(error) is called once on the GUI thread when it is ready (an
// empty error) or cannot be made (why).
void prepareScreenshotPage(const QString& page, ui::Studio& studio, ui::MainWindow& window,
                           std::function<void(const QString& error)> done);

}  // namespace pamc::studio
