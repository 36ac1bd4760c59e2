#pragma once
// The operator's main window: the 3D scene in the centre, dock areas around it for the device,
// calibration and teleoperation panels (each panel adds itself with addPanel(), which also lists
// it under View > Panels and gives it its place in the default layout), the emergency stop in the
// safety strip at the top right (the menu bar's corner), camera actions, and a status bar that always shows the
// active calibration and the state of the 3D view.
//
// Made for small screens too (a 1366x768 or 1280x720 laptop): the window opens inside the
// screen's available area; every panel's content sits in a scroll area, so a tall or wide panel
// scrolls inside its dock instead of pushing the window past the screen or the docks over each
// other; the emergency stop is never in a dock (which could be closed, floated or scrolled away)
// but in the safety strip, which cannot be hidden, moved or floated. View > Reset Layout puts
// every panel back where addPanel() placed it; the layout is saved and restored by
// saveLayoutState()/restoreLayout() (Studio keeps it in the settings). View > Dark Theme
// switches between the dark palette (the default) and the light one.
//
// Thin by design: it owns the scene model and view and lays things out; what a panel does lives
// in the panel. GUI thread only.

#include "pamc/ui/Theme.h"

#include <QMainWindow>

#include <vector>

class QAbstractButton;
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
  // The version saveLayoutState() writes; a layout saved by another version is not restored.
  static constexpr int kLayoutVersion = 2;

  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  SceneModel* sceneModel() const { return model_; }
  SceneView* sceneView() const { return view_; }

  // Docks the panel, its content wrapped in a scroll area, and adds its show/hide action to
  // View > Panels. Its place in the default layout: a tab behind `tabWith` (a panel added
  // before), else in `area` after the panels already there (stacked in the left and right
  // columns, side by side at the top and the bottom), `share` weighting its part of the area's
  // length. A new panel is one line, e.g.
  //   window->addPanel(takesPanel, Qt::BottomDockWidgetArea, teleopPanel);
  void addPanel(QDockWidget* panel, Qt::DockWidgetArea area, QDockWidget* tabWith = nullptr, int share = 1);

  // Puts the emergency stop into the safety strip (the window's top right, in the menu bar's
  // corner: outside every dock, always shown at its full size) and reparents it there.
  void setEmergencyStop(QAbstractButton* button);
  QWidget* safetyStrip() const { return safety_; }

  // Every panel docked, shown and where addPanel() placed it, sized for the window as it is
  // (View > Reset Layout).
  void resetLayout();
  // The dock layout as restoreLayout() takes it (QMainWindow::saveState of kLayoutVersion).
  QByteArray saveLayoutState() const;
  // The window's geometry (saveGeometry()) and dock layout (saveLayoutState()), kept inside the
  // screen's available area. False, and nothing changed, when the layout is empty, of another
  // version or unreadable; the geometry alone is then not restored either.
  bool restoreLayout(const QByteArray& geometry, const QByteArray& layoutState);

  // Where the window opens on a screen whose available area is `available`: all of it up to
  // 1600x1000, centred.
  static QRect defaultGeometry(const QRect& available);
  // The window moved and resized into its screen's available area, frame included once shown;
  // to its default geometry there when `useDefault`.
  void fitToScreen(bool useDefault);

  Theme theme() const { return theme_; }
  // Applies the theme to the whole application (Fusion style and palette).
  void setTheme(Theme theme);

  // Puts the actions at the top of the File menu, above the screenshot and quit actions.
  void addFileActions(const QList<QAction*>& actions);

  // One line about what the scene shows ("Static example layout ..."), in the status bar.
  void setSceneDescription(const QString& text);
  // The active calibration as the operator should read it, e.g. "X_WB from pamc, 3 min ago".
  void setCalibrationStatus(const QString& text);

  // The whole window as shown, 3D view included, written as PNG. False with the reason.
  bool saveScreenshot(const QString& path, QString* error = nullptr);

 signals:
  void themeChanged(pamc::ui::Theme theme);

 protected:
  void showEvent(QShowEvent* event) override;

 private:
  struct Placement {
    QDockWidget* panel;
    Qt::DockWidgetArea area;
    QDockWidget* tabWith;
    int share;
  };
  void createActions();
  void updateViewStatus();
  void place(const Placement& placement);
  void sizeDocks();
  void keepSafetyStrip();
  void clampFrameToScreen();

  SceneModel* model_;
  SceneView* view_;
  QWidget* safety_;
  QMenu* fileMenu_ = nullptr;
  QAction* firstFileAction_ = nullptr;
  QMenu* panelsMenu_ = nullptr;
  QAction* darkTheme_ = nullptr;
  QLabel* sceneLabel_;
  QLabel* calibrationLabel_;
  QLabel* viewLabel_;
  std::vector<Placement> placements_;
  Theme theme_ = Theme::Light;  // until setTheme()
  bool shown_ = false;
  bool sizeDocksWhenShown_ = false;
};

}  // namespace pamc::ui
