#include "pamc/ui/MainWindow.h"

#include "pamc/ui/SceneModel.h"
#include "pamc/ui/SceneView.h"

#include <QAbstractButton>
#include <QAction>
#include <QApplication>
#include <QDockWidget>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QImageWriter>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QScreen>
#include <QScrollArea>
#include <QShowEvent>
#include <QSignalBlocker>
#include <QStatusBar>
#include <QTimer>

#include <algorithm>
#include <functional>

namespace pamc::ui {

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setObjectName(QStringLiteral("MainWindow"));
  setWindowTitle(tr("PAMC Studio"));
  model_ = new SceneModel(this);
  view_ = new SceneView(model_, this);
  setCentralWidget(view_);

  // Panels dock left and right of the 3D view and below it; the bottom area spans the whole
  // width (it owns the bottom corners), so wide panels there fit a laptop screen.
  setDockOptions(QMainWindow::AnimatedDocks | QMainWindow::AllowNestedDocks | QMainWindow::AllowTabbedDocks);
  setCorner(Qt::TopLeftCorner, Qt::LeftDockWidgetArea);
  setCorner(Qt::TopRightCorner, Qt::RightDockWidgetArea);
  setCorner(Qt::BottomLeftCorner, Qt::BottomDockWidgetArea);
  setCorner(Qt::BottomRightCorner, Qt::BottomDockWidgetArea);

  // The safety strip: the menu bar's top-right corner, beside the menus and above every dock.
  // Nothing can close, move or float it, and it costs no row of its own on a small screen. The
  // menu bar stays in the window (a desktop's global menu would take the corner widget away).
  menuBar()->setNativeMenuBar(false);
  safety_ = new QWidget(this);
  safety_->setObjectName(QStringLiteral("SafetyStrip"));
  auto* row = new QHBoxLayout(safety_);
  row->setContentsMargins(4, 2, 4, 2);
  menuBar()->setCornerWidget(safety_, Qt::TopRightCorner);

  calibrationLabel_ = new QLabel(tr("No calibration active"), this);
  calibrationLabel_->setObjectName(QStringLiteral("CalibrationStatus"));
  sceneLabel_ = new QLabel(this);
  sceneLabel_->setObjectName(QStringLiteral("SceneDescription"));
  viewLabel_ = new QLabel(this);
  viewLabel_->setObjectName(QStringLiteral("ViewStatus"));
  statusBar()->addWidget(calibrationLabel_);
  statusBar()->addWidget(sceneLabel_, 1);
  statusBar()->addPermanentWidget(viewLabel_);
  connect(view_, &SceneView::fallbackActivated, this, &MainWindow::updateViewStatus);
  updateViewStatus();

  theme_ = themeOf(QApplication::palette());
  createActions();
  view_->setCameraPreset(CameraPreset::Oblique);
  fitToScreen(true);
}

MainWindow::~MainWindow() = default;

void MainWindow::createActions() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  fileMenu_ = file;
  QAction* screenshot = file->addAction(tr("Save &Screenshot..."));
  firstFileAction_ = screenshot;
  screenshot->setObjectName(QStringLiteral("actionSaveScreenshot"));
  connect(screenshot, &QAction::triggered, this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, tr("Save Screenshot"), QStringLiteral("pamc-studio.png"),
                                                      tr("PNG images (*.png)"));
    if (path.isEmpty()) return;
    QString error;
    if (!saveScreenshot(path, &error)) QMessageBox::warning(this, tr("Save Screenshot"), error);
  });
  file->addSeparator();
  QAction* quit = file->addAction(tr("&Quit"));
  quit->setShortcut(QKeySequence::Quit);
  connect(quit, &QAction::triggered, this, &QWidget::close);

  QMenu* view = menuBar()->addMenu(tr("&View"));
  QAction* front = view->addAction(tr("&Front View"));
  front->setObjectName(QStringLiteral("actionFrontView"));
  front->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_1));
  QAction* top = view->addAction(tr("&Top View"));
  top->setObjectName(QStringLiteral("actionTopView"));
  top->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_2));
  QAction* oblique = view->addAction(tr("&Oblique View"));
  oblique->setObjectName(QStringLiteral("actionObliqueView"));
  oblique->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_3));
  QAction* follow = view->addAction(tr("Follow the &Camera (T)"));
  follow->setObjectName(QStringLiteral("actionFollowCamera"));
  follow->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_4));
  follow->setCheckable(true);
  connect(front, &QAction::triggered, this, [this] { view_->setCameraPreset(CameraPreset::Front); });
  connect(top, &QAction::triggered, this, [this] { view_->setCameraPreset(CameraPreset::Top); });
  connect(oblique, &QAction::triggered, this, [this] { view_->setCameraPreset(CameraPreset::Oblique); });
  connect(follow, &QAction::toggled, this, [this](bool on) {
    if (on) view_->followFrame("T");
    else view_->stopFollowing();
  });
  for (QAction* a : {front, top, oblique, follow}) a->setEnabled(view_->is3DActive());
  connect(view_, &SceneView::fallbackActivated, this, [front, top, oblique, follow] {
    for (QAction* a : {front, top, oblique, follow}) a->setEnabled(false);
  });

  // What is drawn is view state (SceneStyle), never a change to the scene's data.
  view->addSeparator();
  QMenu* shown = view->addMenu(tr("&Show"));
  shown->setObjectName(QStringLiteral("menuShow"));
  auto addToggle = [this, shown](const QString& text, const QString& objectName, bool checked,
                                 std::function<void(SceneStyle&, bool)> apply) {
    QAction* action = shown->addAction(text);
    action->setObjectName(objectName);
    action->setCheckable(true);
    action->setChecked(checked);
    connect(action, &QAction::toggled, this, [this, apply](bool on) {
      SceneStyle style = view_->sceneStyle();
      apply(style, on);
      view_->setSceneStyle(style);
    });
  };
  for (const char* name : {"W", "B", "F", "Tc", "T", "C"}) {
    const std::string frame = name;
    addToggle(tr("Frame %1").arg(QString::fromLatin1(name)), QStringLiteral("actionShowFrame") + QString::fromLatin1(name),
              view_->sceneStyle().frameStyle(frame).visible, [frame](SceneStyle& style, bool on) {
                FrameStyle fs = style.frameStyle(frame);
                fs.visible = on;
                style.frames[frame] = fs;
              });
  }
  shown->addSeparator();
  addToggle(tr("Robot"), QStringLiteral("actionShowRobot"), view_->sceneStyle().robotVisible,
            [](SceneStyle& style, bool on) { style.robotVisible = on; });
  addToggle(tr("Tracked Bodies"), QStringLiteral("actionShowBodies"), view_->sceneStyle().bodiesVisible,
            [](SceneStyle& style, bool on) { style.bodiesVisible = on; });
  addToggle(tr("Workspace Box"), QStringLiteral("actionShowWorkspace"), view_->sceneStyle().workspaceVisible,
            [](SceneStyle& style, bool on) { style.workspaceVisible = on; });
  addToggle(tr("Keep-out Boxes"), QStringLiteral("actionShowKeepOut"), view_->sceneStyle().keepOutVisible,
            [](SceneStyle& style, bool on) { style.keepOutVisible = on; });
  addToggle(tr("Commanded Pose (Ghost)"), QStringLiteral("actionShowGhost"), view_->sceneStyle().ghostVisible,
            [](SceneStyle& style, bool on) { style.ghostVisible = on; });
  shown->setEnabled(view_->is3DActive());
  connect(view_, &SceneView::fallbackActivated, shown, [shown] { shown->setEnabled(false); });

  view->addSeparator();
  panelsMenu_ = view->addMenu(tr("&Panels"));
  panelsMenu_->setObjectName(QStringLiteral("menuPanels"));
  panelsMenu_->setEnabled(false);  // until a panel registers
  QAction* reset = view->addAction(tr("&Reset Layout"));
  reset->setObjectName(QStringLiteral("actionResetLayout"));
  reset->setToolTip(tr("Every panel docked, shown and back in its first place"));
  connect(reset, &QAction::triggered, this, &MainWindow::resetLayout);
  view->addSeparator();
  darkTheme_ = view->addAction(tr("&Dark Theme"));
  darkTheme_->setObjectName(QStringLiteral("actionDarkTheme"));
  darkTheme_->setCheckable(true);
  darkTheme_->setChecked(theme_ == Theme::Dark);
  connect(darkTheme_, &QAction::toggled, this, [this](bool dark) { setTheme(dark ? Theme::Dark : Theme::Light); });
}

void MainWindow::addPanel(QDockWidget* panel, Qt::DockWidgetArea area, QDockWidget* tabWith, int share) {
  // A tab only behind a panel placed before; else the panel goes into the area.
  const bool known = std::any_of(placements_.begin(), placements_.end(),
                                 [tabWith](const Placement& p) { return p.panel == tabWith; });
  if (!known) tabWith = nullptr;
  QWidget* content = panel->widget();
  if (content && !qobject_cast<QAbstractScrollArea*>(content)) {
    // Below its minimum size the panel scrolls, instead of making the window larger than the
    // screen or laying docks over each other.
    auto* scroll = new QScrollArea(panel);
    scroll->setObjectName(panel->objectName() + QStringLiteral("Scroll"));
    scroll->setFrameShape(QFrame::NoFrame);
    scroll->setWidgetResizable(true);
    scroll->setWidget(content);
    panel->setWidget(scroll);
  }
  placements_.push_back(Placement{panel, area, tabWith, std::max(1, share)});
  place(placements_.back());
  panelsMenu_->addAction(panel->toggleViewAction());
  panelsMenu_->setEnabled(true);
}

void MainWindow::place(const Placement& p) {
  if (p.tabWith) {
    tabifyDockWidget(p.tabWith, p.panel);
  } else {
    const bool column = p.area == Qt::LeftDockWidgetArea || p.area == Qt::RightDockWidgetArea;
    addDockWidget(p.area, p.panel, column ? Qt::Vertical : Qt::Horizontal);
  }
}

void MainWindow::setEmergencyStop(QAbstractButton* button) {
  safety_->layout()->addWidget(button);
  button->show();
  keepSafetyStrip();
}

void MainWindow::keepSafetyStrip() {
  if (menuBar()->cornerWidget(Qt::TopRightCorner) != safety_) menuBar()->setCornerWidget(safety_, Qt::TopRightCorner);
  menuBar()->show();
  safety_->show();
}

void MainWindow::resetLayout() {
  for (const Placement& p : placements_) {
    p.panel->setFloating(false);
    removeDockWidget(p.panel);
  }
  for (const Placement& p : placements_) {
    place(p);
    p.panel->show();
  }
  // The first panel of each tab group in front.
  for (const Placement& p : placements_)
    if (!p.tabWith) p.panel->raise();
  keepSafetyStrip();
  if (isVisible()) sizeDocks();
  else sizeDocksWhenShown_ = true;
}

void MainWindow::sizeDocks() {
  // Side columns about a fifth and a third of the width, the bottom a third of the height; the
  // panels along an area by their shares.
  const int w = width(), h = height();
  auto across = [](int length, double fraction, int low, int high) {
    return std::clamp(static_cast<int>(length * fraction), std::min(low, length / 4), high);
  };
  for (Qt::DockWidgetArea area : {Qt::LeftDockWidgetArea, Qt::RightDockWidgetArea, Qt::TopDockWidgetArea,
                                  Qt::BottomDockWidgetArea}) {
    QList<QDockWidget*> docks;
    QList<int> shares;
    for (const Placement& p : placements_) {
      if (p.tabWith || p.area != area) continue;
      docks << p.panel;
      shares << p.share * 1000;
    }
    if (docks.isEmpty()) continue;
    const bool column = area == Qt::LeftDockWidgetArea || area == Qt::RightDockWidgetArea;
    if (column) {
      const int width = area == Qt::LeftDockWidgetArea ? across(w, 0.21, 250, 360) : across(w, 0.31, 340, 520);
      resizeDocks({docks.first()}, {width}, Qt::Horizontal);
      if (docks.size() > 1) resizeDocks(docks, shares, Qt::Vertical);
    } else {
      resizeDocks({docks.first()}, {across(h, 0.36, 230, 360)}, Qt::Vertical);
      if (docks.size() > 1) resizeDocks(docks, shares, Qt::Horizontal);
    }
  }
}

QByteArray MainWindow::saveLayoutState() const { return saveState(kLayoutVersion); }

bool MainWindow::restoreLayout(const QByteArray& geometry, const QByteArray& layoutState) {
  if (layoutState.isEmpty()) return false;
  const QRect before = geometry.isEmpty() ? QRect() : this->geometry();
  if (!geometry.isEmpty() && !restoreGeometry(geometry)) return false;
  if (!restoreState(layoutState, kLayoutVersion)) {
    if (before.isValid()) setGeometry(before);
    return false;
  }
  sizeDocksWhenShown_ = false;
  keepSafetyStrip();
  fitToScreen(false);
  return true;
}

QRect MainWindow::defaultGeometry(const QRect& available) {
  const QSize size = available.size().boundedTo(QSize(1600, 1000));
  QRect rect(QPoint(0, 0), size);
  rect.moveCenter(available.center());
  return rect;
}

void MainWindow::fitToScreen(bool useDefault) {
  const QScreen* where = screen() ? screen() : QGuiApplication::primaryScreen();
  if (!where) return;
  if (useDefault) {
    setGeometry(defaultGeometry(where->availableGeometry()));
  }
  if (shown_) clampFrameToScreen();
  else if (!useDefault) {
    const QRect available = where->availableGeometry();
    QRect rect = geometry();
    rect.setSize(rect.size().boundedTo(available.size()));
    rect.moveLeft(std::clamp(rect.left(), available.left(), available.right() + 1 - rect.width()));
    rect.moveTop(std::clamp(rect.top(), available.top(), available.bottom() + 1 - rect.height()));
    if (rect != geometry() && !isMaximized() && !isFullScreen()) setGeometry(rect);
  }
}

void MainWindow::clampFrameToScreen() {
  const QScreen* where = screen();
  if (!where || isMaximized() || isFullScreen()) return;
  const QRect available = where->availableGeometry();
  const QRect frame = frameGeometry();
  if (available.contains(frame)) return;
  // The window manager's frame comes on top of the window's own size.
  const QSize margins = frame.size() - size();
  const QSize fitted = size().boundedTo(available.size() - margins);
  if (fitted != size()) resize(fitted);
  const QSize outer = fitted + margins;
  move(std::clamp(frame.left(), available.left(), available.right() + 1 - outer.width()),
       std::clamp(frame.top(), available.top(), available.bottom() + 1 - outer.height()));
}

void MainWindow::showEvent(QShowEvent* event) {
  QMainWindow::showEvent(event);
  if (shown_ || event->spontaneous()) return;
  shown_ = true;
  // Once the frame is known (the window manager adds it after the first show).
  QTimer::singleShot(0, this, [this] {
    clampFrameToScreen();
    if (sizeDocksWhenShown_) {
      sizeDocksWhenShown_ = false;
      sizeDocks();
    }
  });
}

void MainWindow::setTheme(Theme theme) {
  applyTheme(theme);
  const bool changed = theme != theme_;
  theme_ = theme;
  const QSignalBlocker quiet(darkTheme_);
  darkTheme_->setChecked(theme == Theme::Dark);
  if (changed) emit themeChanged(theme);
}

void MainWindow::addFileActions(const QList<QAction*>& actions) {
  fileMenu_->insertActions(firstFileAction_, actions);
  fileMenu_->insertSeparator(firstFileAction_);
}

void MainWindow::setSceneDescription(const QString& text) { sceneLabel_->setText(text); }

void MainWindow::setCalibrationStatus(const QString& text) { calibrationLabel_->setText(text); }

void MainWindow::updateViewStatus() {
  if (view_->is3DActive()) {
    viewLabel_->setText(tr("3D view: OpenGL"));
    viewLabel_->setToolTip(QString());
  } else {
    viewLabel_->setText(tr("3D view off"));
    viewLabel_->setToolTip(view_->fallbackReason());
  }
}

bool MainWindow::saveScreenshot(const QString& path, QString* error) {
  // grab() renders the QOpenGLWidget's framebuffer into the picture as well.
  const QImage image = grab().toImage();
  if (image.isNull()) {
    if (error) *error = tr("%1: the window could not be grabbed").arg(path);
    return false;
  }
  QImageWriter writer(path, "png");
  if (!writer.write(image)) {
    if (error) *error = tr("%1: %2").arg(path, writer.errorString());
    return false;
  }
  return true;
}

}  // namespace pamc::ui
