// pamc-studio: the operator application. Wiring only: options, the surface format VTK needs,
// the main window and the studio (devices, panels, settings) on it.

#include "ScreenshotPages.h"
#include "StudioOptions.h"

#include "pamc/core/Errors.h"
#include "pamc/ui/MainWindow.h"
#include "pamc/ui/SceneView.h"
#include "pamc/ui/Studio.h"
#include "pamc/ui/SurfaceFormat.h"

#include <QApplication>
#include <QTimer>

#include <cstdio>
#include <cstdlib>

namespace {

// VTK loads OpenGL through GLEW, which needs GLX: on a Wayland session use XWayland (xcb)
// unless the user chose a platform.
void preferXcbOnWayland() {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM") && !qEnvironmentVariableIsEmpty("WAYLAND_DISPLAY") &&
      !qEnvironmentVariableIsEmpty("DISPLAY")) {
    qputenv("QT_QPA_PLATFORM", "xcb");
  }
}

// Once the first 3D frame is on screen (or at once in the fallback), let the layout settle,
// write the PNG and quit with 0, or 1 naming what went wrong.
void scheduleScreenshot(QApplication& app, pamc::ui::MainWindow& window, const QString& path, int timeoutMs) {
  auto shoot = [&app, &window, path] {
    QString error;
    if (window.saveScreenshot(path, &error)) {
      std::printf("pamc-studio: wrote %s\n", qPrintable(path));
      app.exit(0);
    } else {
      std::fprintf(stderr, "pamc-studio: %s\n", qPrintable(error));
      app.exit(1);
    }
  };
  pamc::ui::SceneView* view = window.sceneView();
  if (view->is3DActive()) {
    auto* once = new QObject(&window);
    QObject::connect(view, &pamc::ui::SceneView::rendered, once, [once, shoot] {
      once->deleteLater();
      QTimer::singleShot(300, shoot);
    });
    // The fallback may replace the 3D view if OpenGL fails at first show.
    QObject::connect(view, &pamc::ui::SceneView::fallbackActivated, once, [once, shoot] {
      once->deleteLater();
      QTimer::singleShot(300, shoot);
    });
    QTimer::singleShot(timeoutMs, &app, [&app, timeoutMs] {
      std::fprintf(stderr, "pamc-studio: no 3D frame was rendered within %d ms; no screenshot written\n", timeoutMs);
      app.exit(1);
    });
  } else {
    QTimer::singleShot(500, shoot);
  }
}

}  // namespace

int main(int argc, char** argv) {
  preferXcbOnWayland();
  pamc::ui::installDefaultSurfaceFormat();  // before the QApplication, as VTK needs it
  QApplication app(argc, argv);
  QApplication::setApplicationName(QStringLiteral("pamc-studio"));
  QApplication::setOrganizationName(QStringLiteral("PAMC Studio"));
  QApplication::setApplicationVersion(QStringLiteral(PAMC_VERSION));

  int exitCode = 0;
  const auto options = pamc::studio::parseStudioOptions(QApplication::arguments(), exitCode);
  if (!options) return exitCode;

  pamc::ui::MainWindow window;
  pamc::ui::StudioStartup startup;
  startup.simulated = options->simulated;
  startup.trackerUri = options->trackerUri;
  startup.robotUri = options->robotUri;
  startup.studioConfigPath = options->configPath;
  startup.historyFolder = options->historyFolder;
  startup.theme = options->theme;
  pamc::ui::Studio studio(&window, startup);
  studio.start();
  window.show();

  if (options->screenshotPath && options->screenshotPage) {
    constexpr int kPageTimeoutMs = 180000;
    QTimer::singleShot(kPageTimeoutMs, &app, [&app, page = *options->screenshotPage] {
      std::fprintf(stderr, "pamc-studio: the %s page was not ready within %d s; no screenshot written\n",
                   qPrintable(page), kPageTimeoutMs / 1000);
      app.exit(1);
    });
    pamc::studio::prepareScreenshotPage(*options->screenshotPage, studio, window,
                                        [&app, &window, &options](const QString& error) {
                                          if (!error.isEmpty()) {
                                            std::fprintf(stderr, "pamc-studio: --screenshot-page %s: %s\n",
                                                         qPrintable(*options->screenshotPage), qPrintable(error));
                                            app.exit(1);
                                            return;
                                          }
                                          scheduleScreenshot(app, window, *options->screenshotPath,
                                                             options->screenshotTimeoutMs);
                                        });
  } else if (options->screenshotPath) {
    scheduleScreenshot(app, window, *options->screenshotPath, options->screenshotTimeoutMs);
  }
  return app.exec();
}
