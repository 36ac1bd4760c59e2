#pragma once
// The operator's main window: the 3D scene in the centre, dock areas around it for the device,
// calibration and teleoperation panels (each panel adds itself with addPanel(), which also lists
// it under View > Panels), camera actions, and a status bar that always shows the active
// calibration and the state of the 3D view.
//
// Thin by design: it owns the scene model and view and lays things out; what a panel does lives
// in the panel. GUI thread only.

#include <QMainWindow>

class QAction;
class QDockWidget;
class QLabel;
class QMenu;

namespace pamc::ui {

class SceneModel;
class SceneView;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  SceneModel* sceneModel() const { return model_; }
  SceneView* sceneView() const { return view_; }

  // Docks the panel in the area and adds its show/hide action to View > Panels.
  void addPanel(QDockWidget* panel, Qt::DockWidgetArea area);

  // Puts the actions at the top of the File menu, above the screenshot and quit actions.
  void addFileActions(const QList<QAction*>& actions);

  // One line about what the scene shows ("Static example layout ..."), in the status bar.
  void setSceneDescription(const QString& text);
  // The active calibration as the operator should read it, e.g. "X_WB from pamc, 3 min ago".
  void setCalibrationStatus(const QString& text);

  // The whole window as shown, 3D view included, written as PNG. False with the reason.
  bool saveScreenshot(const QString& path, QString* error = nullptr);

 private:
  void createActions();
  void updateViewStatus();

  SceneModel* model_;
  SceneView* view_;
  QMenu* fileMenu_ = nullptr;
  QAction* firstFileAction_ = nullptr;
  QMenu* panelsMenu_ = nullptr;
  QLabel* sceneLabel_;
  QLabel* calibrationLabel_;
  QLabel* viewLabel_;
};

}  // namespace pamc::ui
