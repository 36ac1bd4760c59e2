#include "pamc/ui/SceneView.h"

#include "SceneFallbackWidget.h"
#include "VtkBridgeWidget.h"
#include "VtkSceneRenderer.h"
#include "pamc/ui/SceneModel.h"

#include <QElapsedTimer>
#include <QGuiApplication>
#include <QPointer>
#include <QStackedLayout>

#include <algorithm>

namespace pamc::ui {

struct SceneView::Impl {
  QPointer<SceneModel> model;
  SceneModel emptyModel;  // shown once the real model is gone
  SceneStyle style = SceneStyle::studioDefaults();
  QStackedLayout* stack = nullptr;
  VtkBridgeWidget* bridge = nullptr;
  std::unique_ptr<VtkSceneRenderer> scene;
  SceneFallbackWidget* fallback = nullptr;
  QString fallbackReason;
  std::optional<std::string> followed;
  QElapsedTimer renderClock;
  RenderTimes times;

  const SceneModel& currentModel() const { return model ? *model : emptyModel; }
};

bool SceneView::platformSupports3D(QString* reason) {
  const QString platform = QGuiApplication::platformName();
  // VTK 9.1 loads OpenGL through GLEW, which needs GLX: only the xcb platform provides it.
  if (platform == QLatin1String("xcb")) return true;
  if (reason) {
    *reason = QObject::tr("the Qt platform is \"%1\"; the OpenGL view needs X11 with GLX "
                          "(QT_QPA_PLATFORM=xcb)")
                  .arg(platform);
  }
  return false;
}

SceneView::SceneView(SceneModel* model, QWidget* parent) : QWidget(parent), d(std::make_unique<Impl>()) {
  setObjectName(QStringLiteral("SceneView"));
  d->model = model;
  d->stack = new QStackedLayout(this);
  d->stack->setContentsMargins(0, 0, 0, 0);

  QString reason;
  if (platformSupports3D(&reason)) {
    d->scene = std::make_unique<VtkSceneRenderer>();
    d->scene->setStyle(d->style);
    d->bridge = new VtkBridgeWidget(this);
    d->bridge->setObjectName(QStringLiteral("SceneView3D"));
    d->bridge->addRenderer(d->scene->renderer());
    d->scene->prepareRenderWindow();
    connect(d->bridge, &VtkBridgeWidget::aboutToRender, this, [this] {
      d->renderClock.start();
      d->scene->sync(d->currentModel());
    });
    connect(d->bridge, &VtkBridgeWidget::rendered, this, [this] {
      if (d->renderClock.isValid()) {
        const double ms = static_cast<double>(d->renderClock.nsecsElapsed()) / 1e6;
        d->renderClock.invalidate();
        ++d->times.count;
        d->times.total_ms += ms;
        d->times.max_ms = std::max(d->times.max_ms, ms);
      }
      emit rendered();
    });
    connect(d->bridge, &VtkBridgeWidget::initializationFailed, this, &SceneView::activateFallback);
    d->stack->addWidget(d->bridge);
  } else {
    activateFallback(reason);
  }

  if (model) {
    connect(model, &SceneModel::changed, this, [this](ScenePart part) {
      if (d->scene) d->scene->markDirty(part);
      requestRender();
    });
    connect(model, &QObject::destroyed, this, [this] {
      if (d->scene) d->scene->setStyle(d->style);
      requestRender();
    });
  }
}

SceneView::~SceneView() {
  // The bridge releases VTK's OpenGL resources while the renderer and its actors still exist.
  delete d->bridge;
  d->bridge = nullptr;
}

void SceneView::activateFallback(const QString& reason) {
  if (d->fallback) return;
  d->fallbackReason = reason;
  d->fallback = new SceneFallbackWidget(d->model, reason, this);
  d->stack->addWidget(d->fallback);
  d->stack->setCurrentWidget(d->fallback);
  if (d->bridge) {
    d->bridge->hide();
    d->bridge->deleteLater();
    d->bridge = nullptr;
  }
  emit fallbackActivated(reason);
}

SceneModel* SceneView::model() const { return d->model; }

void SceneView::setSceneStyle(const SceneStyle& style) {
  d->style = style;
  if (d->scene) d->scene->setStyle(style);
  requestRender();
}

const SceneStyle& SceneView::sceneStyle() const { return d->style; }

void SceneView::setCameraPreset(CameraPreset preset) {
  if (d->scene) d->scene->requestCameraPreset(preset);
  requestRender();
}

void SceneView::followFrame(const std::string& name) {
  d->followed = name;
  if (d->scene) d->scene->followFrame(name);
  requestRender();
}

void SceneView::stopFollowing() {
  d->followed.reset();
  if (d->scene) d->scene->followFrame(std::nullopt);
}

std::optional<std::string> SceneView::followedFrame() const { return d->followed; }

bool SceneView::is3DActive() const { return d->bridge != nullptr; }

QString SceneView::fallbackReason() const { return d->fallbackReason; }

void SceneView::requestRender() {
  if (d->bridge) d->bridge->requestRender();
  else if (d->fallback) d->fallback->scheduleRefresh();
}

int SceneView::renderCount() const { return d->bridge ? d->bridge->renderCount() : 0; }

SceneView::RenderTimes SceneView::renderTimes() const { return d->times; }

void SceneView::resetRenderTimes() { d->times = {}; }

std::optional<QPointF> SceneView::projectToWidget(const Eigen::Vector3d& p_W) const {
  if (!d->bridge || !d->bridge->isVtkInitialized() || d->bridge->renderCount() == 0) return std::nullopt;
  const std::optional<Eigen::Vector2d> display = d->scene->worldToDisplay(p_W);
  if (!display) return std::nullopt;
  const double dpr = d->bridge->devicePixelRatioF();
  const double heightDevice = d->bridge->height() * dpr;
  const QPointF inBridge(display->x() / dpr, (heightDevice - display->y()) / dpr);
  return d->bridge->mapTo(this, inBridge);
}

QImage SceneView::grabScene() {
  if (d->bridge) return d->bridge->grabFramebuffer();
  return grab().toImage();
}

}  // namespace pamc::ui
