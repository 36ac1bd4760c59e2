// pamc-studio: the operator application. Wiring only: options, the surface format VTK needs,
// the main window and, until devices are connected, the static example scene.

#include "StudioOptions.h"

#include "pamc/core/Errors.h"
#include "pamc/ui/DemoScene.h"
#include "pamc/ui/MainWindow.h"
#include "pamc/ui/SceneView.h"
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
  try {
    const pamc::ui::DemoSceneInfo demo = pamc::ui::loadDemoScene(*window.sceneModel());
    window.setSceneDescription(QObject::tr("%1; robot model %2").arg(demo.description, demo.robotModel));
  } catch (const std::exception& e) {
    // A broken resource must not keep the operator out of the app: say so and start empty.
    std::fprintf(stderr, "pamc-studio: %s\n", e.what());
    window.setSceneDescription(QObject::tr("Example scene not loaded: %1").arg(QString::fromUtf8(e.what())));
  }
  window.show();

  if (options->screenshotPath) scheduleScreenshot(app, window, *options->screenshotPath, options->screenshotTimeoutMs);
  return app.exec();
}
