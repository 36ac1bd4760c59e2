#include "pamc/ui/MainWindow.h"

#include "pamc/ui/SceneModel.h"
#include "pamc/ui/SceneView.h"

#include <QAction>
#include <QApplication>
#include <QDockWidget>
#include <QFileDialog>
#include <QImageWriter>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QStatusBar>

namespace pamc::ui {

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setObjectName(QStringLiteral("MainWindow"));
  setWindowTitle(tr("PAMC Studio"));
  model_ = new SceneModel(this);
  view_ = new SceneView(model_, this);
  setCentralWidget(view_);

  // Panels dock left (devices), right (calibration) and bottom (teleoperation); the left and
  // right columns own the bottom corners so the 3D view keeps its width.
  setDockOptions(QMainWindow::AnimatedDocks | QMainWindow::AllowNestedDocks | QMainWindow::AllowTabbedDocks);
  setCorner(Qt::BottomLeftCorner, Qt::LeftDockWidgetArea);
  setCorner(Qt::BottomRightCorner, Qt::RightDockWidgetArea);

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

  createActions();
  view_->setCameraPreset(CameraPreset::Oblique);
  resize(1280, 800);
}

MainWindow::~MainWindow() = default;

void MainWindow::createActions() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QAction* screenshot = file->addAction(tr("Save &Screenshot..."));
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

  view->addSeparator();
  panelsMenu_ = view->addMenu(tr("&Panels"));
  panelsMenu_->setObjectName(QStringLiteral("menuPanels"));
  panelsMenu_->setEnabled(false);  // until a panel registers
}

void MainWindow::addPanel(QDockWidget* panel, Qt::DockWidgetArea area) {
  addDockWidget(area, panel);
  panelsMenu_->addAction(panel->toggleViewAction());
  panelsMenu_->setEnabled(true);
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
