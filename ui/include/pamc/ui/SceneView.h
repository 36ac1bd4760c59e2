#pragma once
// The 3D view of a SceneModel: VTK through the Qt 6 bridge where the platform has GLX (xcb), and
// a plain-widget fallback that lists the scene's frames and bodies elsewhere (offscreen tests,
// Wayland without XWayland), so the app never crashes for want of OpenGL.
//
// Usage: new SceneView(&model, parent); feed the model; the view redraws by itself, at most once
// per displayed frame however often the model changes (changes only mark it dirty). Camera
// presets and following a frame are view state, as is the SceneStyle. GUI thread only.
// No VTK type appears here: the VTK side lives in the library's private sources.

#include "pamc/ui/CameraPreset.h"
#include "pamc/ui/SceneStyle.h"

#include <Eigen/Core>
#include <QImage>
#include <QPointF>
#include <QWidget>

#include <memory>
#include <optional>
#include <string>

namespace pamc::ui {

class SceneModel;

class SceneView : public QWidget {
  Q_OBJECT

 public:
  // model is not owned; the view shows an empty scene once it is destroyed.
  explicit SceneView(SceneModel* model, QWidget* parent = nullptr);
  ~SceneView() override;

  SceneModel* model() const;

  void setSceneStyle(const SceneStyle& style);
  const SceneStyle& sceneStyle() const;

  void setCameraPreset(CameraPreset preset);
  // Keeps the camera's focal point on the frame's origin as the frame moves.
  void followFrame(const std::string& name);
  void stopFollowing();
  std::optional<std::string> followedFrame() const;

  // True when the view draws with OpenGL (it may switch to the fallback if OpenGL initialisation
  // fails when the widget is first shown).
  bool is3DActive() const;
  // Why the fallback is shown; empty while the 3D view is active.
  QString fallbackReason() const;

  // Marks the view dirty and schedules a repaint; model changes call it for you.
  void requestRender();
  // 3D renders performed so far (0 in the fallback).
  int renderCount() const;
  // How long the renders since the last reset took on the GUI thread (scene sync, VTK's render
  // and the blit into the widget; not Qt's composition of the window afterwards).
  struct RenderTimes {
    int count = 0;
    double total_ms = 0.0, max_ms = 0.0;
  };
  RenderTimes renderTimes() const;
  void resetRenderTimes();

  // Where a point of W appears in this widget (logical pixels, origin top-left) with the camera
  // of the last render; nullopt in the fallback, before the first render, or behind the camera.
  std::optional<QPointF> projectToWidget(const Eigen::Vector3d& p_W) const;

  // The picture as shown: the OpenGL framebuffer in 3D, the widget itself in the fallback.
  QImage grabScene();

  // Whether this platform can host the 3D view; reason says why not.
  static bool platformSupports3D(QString* reason = nullptr);

 signals:
  void rendered();
  void fallbackActivated(const QString& reason);

 private:
  void activateFallback(const QString& reason);

  struct Impl;
  std::unique_ptr<Impl> d;
};

}  // namespace pamc::ui
