#pragma once
// The Qt 6 / VTK 9.1 bridge: a QOpenGLWidget hosting a vtkGenericOpenGLRenderWindow. Debian 12's
// VTK has its Qt widget for Qt 5 only, so the app owns this small adapter; the call sequence and
// its traps are in ../shared/design/vtk-in-qt6.md and are followed step by step in the .cpp.
//
// Usage: add renderers to renderWindow(), call requestRender() whenever the scene changed. A
// request only marks the view dirty and calls update(): any number of requests before the next
// frame cost one render, done in paintGL on the GUI thread. Connect aboutToRender() to bring the
// VTK pipeline up to date lazily, right before that render. Only for platforms with GLX (xcb):
// SceneView checks the platform before creating one.
//
// Private to pamc_ui (VTK types are forward-declared here so this header stays cheap).

#include <QOpenGLWidget>

#include <memory>

class vtkGenericOpenGLRenderWindow;
class vtkGenericRenderWindowInteractor;
class vtkRenderer;

namespace pamc::ui {

class VtkBridgeWidget final : public QOpenGLWidget {
  Q_OBJECT

 public:
  explicit VtkBridgeWidget(QWidget* parent = nullptr);
  ~VtkBridgeWidget() override;

  vtkGenericOpenGLRenderWindow* renderWindow() const;
  vtkGenericRenderWindowInteractor* interactor() const;
  void addRenderer(vtkRenderer* renderer);

  void requestRender();
  // True once VTK has initialised its OpenGL state on this widget's context.
  bool isVtkInitialized() const;
  // VTK renders performed so far (one per displayed frame with pending changes).
  int renderCount() const;

 signals:
  void aboutToRender();
  void rendered();
  // OpenGL or VTK could not be initialised on this context (e.g. no OpenGL 3.2).
  void initializationFailed(const QString& reason);

 protected:
  void initializeGL() override;
  void paintGL() override;

  void mousePressEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;
  void keyReleaseEvent(QKeyEvent* event) override;
  void enterEvent(QEnterEvent* event) override;
  void leaveEvent(QEvent* event) override;

 private:
  void updateSize();
  void cleanupVtk();

  struct Impl;
  std::unique_ptr<Impl> d;
};

}  // namespace pamc::ui
