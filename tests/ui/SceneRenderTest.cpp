// Real pixels from VTK through the Qt 6 bridge (Mesa software OpenGL under Xvfb): the axes, the
// robot, the markers, the workspace and the ghost are drawn where the camera says they are, and
// bursts of model changes cost one render.

#include "pamc/ui/SceneModel.h"
#include "pamc/ui/SceneView.h"

#include <QApplication>
#include <QOpenGLWidget>
#include <QScopeGuard>
#include <QTest>

#include <gtest/gtest.h>

#include "UrdfFixtures.h"

#include <filesystem>
#include <unistd.h>

#include <cmath>

namespace pamc::ui {
namespace {

const QColor kRed(230, 40, 40), kGreen(40, 200, 60), kBlue(50, 110, 255);

core::Pose translation(double x, double y, double z) {
  core::Pose X = core::Pose::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

bool close(const QColor& a, const QColor& b, int tolerance) {
  return std::abs(a.red() - b.red()) <= tolerance && std::abs(a.green() - b.green()) <= tolerance &&
         std::abs(a.blue() - b.blue()) <= tolerance;
}

// Whether a pixel within `radius` of p satisfies the predicate.
template <class Pred>
bool anyPixelNear(const QImage& image, QPointF p, int radius, Pred pred) {
  const int cx = static_cast<int>(std::lround(p.x())), cy = static_cast<int>(std::lround(p.y()));
  for (int y = cy - radius; y <= cy + radius; ++y)
    for (int x = cx - radius; x <= cx + radius; ++x)
      if (image.rect().contains(x, y) && pred(image.pixelColor(x, y))) return true;
  return false;
}

bool colourNear(const QImage& image, QPointF p, const QColor& colour, int radius = 2, int tolerance = 12) {
  return anyPixelNear(image, p, radius, [&](const QColor& c) { return close(c, colour, tolerance); });
}

class SceneRender : public ::testing::Test {
 protected:
  void SetUp() override {
    view_ = std::make_unique<SceneView>(&model_);
    view_->resize(640, 480);
    ASSERT_TRUE(view_->is3DActive()) << view_->fallbackReason().toStdString();
    background_ = view_->sceneStyle().background;
  }

  // Shows the view (once) and waits until a render newer than the current one is on screen.
  void render() {
    if (!view_->isVisible()) {
      view_->show();
      ASSERT_TRUE(QTest::qWaitForWindowExposed(view_.get()));
    }
    const int before = view_->renderCount();
    view_->requestRender();
    ASSERT_TRUE(QTest::qWaitFor([&] { return view_->renderCount() > before; }, 10000))
        << "no render within 10 s";
    ASSERT_TRUE(view_->is3DActive()) << view_->fallbackReason().toStdString();
    image_ = view_->grabScene();
    ASSERT_EQ(image_.size(), view_->size() * view_->devicePixelRatio());
  }

  QPointF at(double x, double y, double z) const {
    const auto p = view_->projectToWidget(Eigen::Vector3d(x, y, z));
    EXPECT_TRUE(p) << "point (" << x << ", " << y << ", " << z << ") not projected";
    return p ? *p * view_->devicePixelRatio() : QPointF(-100, -100);
  }

  SceneModel model_;
  std::unique_ptr<SceneView> view_;
  QImage image_;
  QColor background_;
};

TEST_F(SceneRender, BackgroundAndFrameAxesWhereTheCameraPutsThem) {
  model_.setFrame("W", core::Pose::Identity());
  view_->setCameraPreset(CameraPreset::Top);
  render();
  ASSERT_FALSE(image_.isNull());
  EXPECT_TRUE(close(image_.pixelColor(3, 3), background_, 2)) << image_.pixelColor(3, 3).name().toStdString();
  EXPECT_TRUE(close(image_.pixelColor(image_.width() - 4, image_.height() - 4), background_, 2));

  // Top view: x of W points down the screen, y to the right (CameraPreset.h).
  const QPointF origin = at(0, 0, 0), xMid = at(100, 0, 0), yMid = at(0, 100, 0);
  EXPECT_GT(xMid.y(), origin.y() + 50);
  EXPECT_NEAR(xMid.x(), origin.x(), 2.0);
  EXPECT_GT(yMid.x(), origin.x() + 50);
  EXPECT_TRUE(colourNear(image_, xMid, kRed)) << "no x axis at " << xMid.x() << "," << xMid.y();
  EXPECT_TRUE(colourNear(image_, yMid, kGreen)) << "no y axis at " << yMid.x() << "," << yMid.y();
  // Nothing between the axes, away from the label.
  EXPECT_TRUE(colourNear(image_, at(120, 120, 0), background_, 2, 2));
  EXPECT_FALSE(colourNear(image_, at(120, 120, 0), kRed, 4));
  // The whole frame is in the picture, tips included.
  EXPECT_TRUE(image_.rect().contains(at(200, 0, 0).toPoint()));
  EXPECT_TRUE(image_.rect().contains(at(0, 200, 0).toPoint()));

  // Front view: z up, y to the right.
  view_->setCameraPreset(CameraPreset::Front);
  render();
  const QPointF zMid = at(0, 0, 100);
  EXPECT_LT(zMid.y(), at(0, 0, 0).y() - 50);
  EXPECT_TRUE(colourNear(image_, zMid, kBlue)) << "no z axis at " << zMid.x() << "," << zMid.y();
}

TEST_F(SceneRender, AFrameMovedBetweenRendersIsDrawnAtItsNewPose) {
  model_.setFrame("W", core::Pose::Identity());
  model_.setFrame("F", translation(20, 120, 0));
  view_->setCameraPreset(CameraPreset::Top);
  render();
  EXPECT_TRUE(colourNear(image_, at(60, 120, 0), kRed));  // on F's x axis (100 mm)
  model_.setFrame("F", translation(110, 120, 0));
  render();
  EXPECT_TRUE(colourNear(image_, at(150, 120, 0), kRed));
  EXPECT_TRUE(colourNear(image_, at(60, 120, 0), background_, 2, 2)) << "F still drawn at its old pose";
}

TEST_F(SceneRender, RobotLinksAreDrawnBetweenJointOrigins) {
  model_.setRobotJointFrames({core::Pose::Identity(), translation(0, 0, 300), translation(0, 250, 300)});
  view_->setCameraPreset(CameraPreset::Front);
  render();
  auto grey = [&](const QColor& c) {
    return std::abs(c.red() - c.green()) < 25 && std::abs(c.green() - c.blue()) < 25 && c.value() > 60 &&
           !close(c, background_, 10);
  };
  EXPECT_TRUE(anyPixelNear(image_, at(0, 0, 150), 1, grey)) << "no vertical link";
  EXPECT_TRUE(anyPixelNear(image_, at(0, 125, 300), 1, grey)) << "no horizontal link";
  EXPECT_TRUE(colourNear(image_, at(0, 125, 120), background_, 2, 2)) << "something drawn off the links";
}

TEST_F(SceneRender, MarkersWorkspaceAndGhostAppearAndGo) {
  model_.setFrame("W", core::Pose::Identity());
  model_.setTrackedBody("crbm", TrackedBody{translation(0, 200, 0),
                                            {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 60, 0),
                                             Eigen::Vector3d(0, 0, 60)}, true});
  model_.setWorkspaceBox(WorkspaceBox{Eigen::Vector3d(-150, -150, -150), Eigen::Vector3d(150, 150, 150)});
  model_.setGhostFlange(translation(0, -100, -100));  // inside the box, clear of its edges
  view_->setCameraPreset(CameraPreset::Front);
  render();
  auto bright = [](const QColor& c) { return c.red() > 150 && c.green() > 150 && c.blue() > 150; };
  EXPECT_TRUE(anyPixelNear(image_, at(0, 260, 0), 1, bright)) << "no marker sphere";
  // A vertical edge of the box seen from the front: x = +150 (near side), y = +150, any z.
  EXPECT_TRUE(colourNear(image_, at(150, 150, 75), view_->sceneStyle().workspaceColor, 2, 15)) << "no box edge";
  const QPointF ghost = at(0, -100, -100);
  EXPECT_FALSE(colourNear(image_, ghost, background_, 0, 6)) << "no ghost";

  model_.setGhostFlange(std::nullopt);
  model_.setTrackedBodyVisible("crbm", false);
  render();
  EXPECT_TRUE(colourNear(image_, ghost, background_, 0, 2)) << "ghost still drawn";
  EXPECT_FALSE(anyPixelNear(image_, at(0, 260, 0), 1, bright)) << "a hidden body keeps its bright markers";
}

TEST_F(SceneRender, KeepOutBoxesAreDrawnTranslucentInTheirOwnFrame) {
  model_.setFrame("W", core::Pose::Identity());
  core::KeepOutBox stand, duct;
  stand.name = "stand";
  stand.frame = core::KeepOutBox::Frame::World;
  stand.min_mm = Eigen::Vector3d(-50, -300, -100);
  stand.max_mm = Eigen::Vector3d(50, -100, 100);
  duct.name = "duct";
  duct.frame = core::KeepOutBox::Frame::Base;
  duct.min_mm = Eigen::Vector3d(-50, 100, -100);
  duct.max_mm = Eigen::Vector3d(50, 300, 100);
  model_.setKeepOutBoxes({stand, duct});
  // Boxes are context, never framed: two frames span what the camera must see.
  model_.setFrame("lo", translation(0, -400, -200));
  model_.setFrame("hi", translation(0, 400, 600));
  view_->setCameraPreset(CameraPreset::Front);
  render();
  // The faces tint the background toward the keep-out colour, translucent: neither the one nor the other.
  const QColor face = view_->sceneStyle().keepOutColor;
  auto tinted = [&](const QColor& c) { return c.red() > background_.red() + 20 && !close(c, face, 12); };
  // (Off W's axes, which run along +x, +y and +z from the origin.)
  EXPECT_TRUE(anyPixelNear(image_, at(60, -200, 50), 1, tinted)) << "no translucent face of the box in W";
  EXPECT_TRUE(anyPixelNear(image_, at(60, 200, 50), 1, tinted)) << "no translucent face of the box in B";
  // An edge, opaque.
  EXPECT_TRUE(colourNear(image_, at(50, -100, 50), face, 2, 20)) << "no edge of the box in W";

  // A new base moves the box in B only: where it was is background again, the box in W stays.
  model_.setFrame("B", translation(0, 0, 400));
  render();
  EXPECT_TRUE(colourNear(image_, at(60, 200, 50), background_, 0, 4)) << "the box in B did not move with the base";
  EXPECT_TRUE(anyPixelNear(image_, at(60, 200, 450), 1, tinted)) << "the box in B is not at its new place";
  EXPECT_TRUE(anyPixelNear(image_, at(60, -200, 50), 1, tinted)) << "the box in W moved with the base";

  model_.setKeepOutBoxes({});
  render();
  EXPECT_TRUE(colourNear(image_, at(60, -200, 50), background_, 0, 4)) << "a removed box is still drawn";
}

TEST_F(SceneRender, TheArmIsShadedSolidsOfItsLinksRadii) {
  model_.setRobotJointFrames({core::Pose::Identity(), translation(0, 0, 300), translation(0, 250, 300)});
  model_.setRobotLinks({{"column", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 300), 50.0},
                        {"arm", Eigen::Vector3d(0, 0, 300), Eigen::Vector3d(0, 250, 300), 30.0}});
  model_.setFrame("lo", translation(0, -300, -100));  // room around the arm
  model_.setFrame("hi", translation(0, 400, 450));
  view_->setCameraPreset(CameraPreset::Front);
  render();
  auto lit = [&](const QColor& c) { return !close(c, background_, 10); };
  // As wide as the column's radius (50 mm), not as the style's thin default: drawn 35 mm off the
  // axis, and nothing 70 mm off it.
  EXPECT_TRUE(anyPixelNear(image_, at(0, 35, 150), 0, lit)) << "the column is thinner than its radius";
  EXPECT_TRUE(anyPixelNear(image_, at(0, -35, 150), 0, lit));
  EXPECT_TRUE(colourNear(image_, at(0, 70, 150), background_, 1, 4)) << "the column is wider than its radius";
  EXPECT_TRUE(anyPixelNear(image_, at(0, 125, 320), 0, lit)) << "the arm is thinner than its radius";
  EXPECT_TRUE(colourNear(image_, at(0, 125, 350), background_, 1, 4));
  // Shaded: across the column the brightness changes (lit solids, not flat ribbons).
  const QColor middle = image_.pixelColor(at(0, 0, 150).toPoint()), rim = image_.pixelColor(at(0, 45, 150).toPoint());
  EXPECT_GT(std::abs(middle.value() - rim.value()), 12) << middle.name().toStdString() << " vs " << rim.name().toStdString();
  // A joint housing about joint 1's axis (z of its frame) at (0, 0, 300): wider than the arm.
  EXPECT_TRUE(anyPixelNear(image_, at(0, 0, 300 + 30 + 12), 0, lit)) << "no housing about the joint";

  // A new posture moves the same solids.
  model_.setRobotLinks({{"column", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 300), 50.0},
                        {"arm", Eigen::Vector3d(0, 0, 300), Eigen::Vector3d(0, -250, 300), 30.0}});
  render();
  EXPECT_TRUE(colourNear(image_, at(0, 125, 320), background_, 1, 4)) << "the arm is still drawn at its old place";
  EXPECT_TRUE(anyPixelNear(image_, at(0, -125, 320), 0, lit));
}

TEST_F(SceneRender, TheArmFromUrdfVisualsReplacesTheProceduralLinks) {
  // A 100 mm tetrahedron as an ASCII STL (0.01 mesh units, scale 10: 0.1 m).
  const std::filesystem::path stl =
      std::filesystem::temp_directory_path() / ("pamc-render-urdf-" + std::to_string(::getpid()) + ".stl");
  test::writeText(stl, test::tinyAsciiStl());
  const auto cleanup = qScopeGuard([&] { std::filesystem::remove(stl); });
  model_.setRobotJointFrames({core::Pose::Identity(), translation(0, 0, 300), translation(0, 250, 300)});
  devices::UrdfVisual box;
  box.link = "column";
  box.kind = devices::UrdfVisual::Kind::Box;
  box.size_mm = {60, 60, 300};
  devices::UrdfVisual mesh;
  mesh.link = "arm";
  mesh.kind = devices::UrdfVisual::Kind::Mesh;
  mesh.mesh = stl;
  mesh.mesh_scale = Eigen::Vector3d::Constant(10.0);
  model_.setRobotVisuals({{box, translation(0, 0, 150)}, {mesh, translation(0, 200, 300)}});
  model_.setFrame("lo", translation(0, -300, -100));  // room around the arm
  model_.setFrame("hi", translation(0, 400, 450));
  view_->setCameraPreset(CameraPreset::Front);
  render();
  auto lit = [&](const QColor& c) { return !close(c, background_, 10); };
  EXPECT_TRUE(anyPixelNear(image_, at(0, 20, 150), 0, lit)) << "no box";
  EXPECT_TRUE(colourNear(image_, at(0, 45, 150), background_, 1, 4)) << "the box is wider than 60 mm";
  EXPECT_TRUE(anyPixelNear(image_, at(0, 225, 325), 0, lit)) << "no STL mesh";
  EXPECT_TRUE(colourNear(image_, at(0, 290, 390), background_, 1, 4)) << "the mesh is larger than its scale";
  EXPECT_TRUE(colourNear(image_, at(0, 125, 300), background_, 1, 4)) << "the procedural link is drawn too";

  // Without visuals, the procedural link between the joint origins again.
  model_.setRobotVisuals({});
  render();
  EXPECT_TRUE(anyPixelNear(image_, at(0, 125, 300), 1, lit)) << "no procedural link";
  EXPECT_TRUE(colourNear(image_, at(0, 225, 325), background_, 1, 4)) << "the mesh is still drawn";
}

TEST_F(SceneRender, FloorGridUnderTheBase) {
  model_.setFrame("W", core::Pose::Identity());
  model_.setFloor(-20.0);
  view_->setCameraPreset(CameraPreset::Top);
  render();
  const SceneStyle& style = view_->sceneStyle();
  // A line every 100 mm (Top: x of W runs down the screen), nothing between them.
  EXPECT_TRUE(colourNear(image_, at(100, 150, -20), style.floorMinorColor, 2, 12)) << "no grid line at x = 100 mm";
  EXPECT_TRUE(colourNear(image_, at(150, 150, -20), background_, 1, 2)) << "something between the grid lines";
  model_.setFloor(std::nullopt);
  render();
  EXPECT_FALSE(colourNear(image_, at(100, 150, -20), style.floorMinorColor, 2, 12)) << "the floor stayed";
}

TEST_F(SceneRender, CameraFrustumRunsAlongTsPlusZAndTheTrackerShowsItsVolume) {
  model_.setFrame("T", core::Pose::Identity());
  const CameraBody camera = CameraBody::fromCameraVolume({{-60, -60, -40}, {60, 60, 160}});
  model_.setCameraBody(camera);
  model_.setFrame("lo", translation(0, -500, -500));
  model_.setFrame("hi", translation(0, 500, 500));
  view_->setCameraPreset(CameraPreset::Front);  // from +x: z up, y to the right
  render();
  const SceneStyle& style = view_->sceneStyle();
  // An edge of the frustum from the optical centre along +z (the contract's optical axis), at
  // 0.9 of its depth; its mirror image along -z is not drawn.
  const double th = std::tan(0.5 * camera.horizontalFov_rad), tv = std::tan(0.5 * camera.verticalFov_rad);
  const double z = 0.9 * camera.frustumDepth_mm;
  EXPECT_TRUE(colourNear(image_, at(z * th, z * tv, z), style.frustumColor, 2, 20)) << "no frustum edge along +z";
  EXPECT_FALSE(colourNear(image_, at(z * th, z * tv, -z), style.frustumColor, 2, 20)) << "a frustum along -z";
  // The body: solid at the back of the optical centre, off T's axes.
  EXPECT_FALSE(colourNear(image_, at(0, -30, -20), background_, 0, 3)) << "no camera body";

  model_.setCameraBody(std::nullopt);
  const TrackerBody tracker = TrackerBody::fusionTrack500();
  model_.setTrackerBody(tracker);
  model_.setFrame("K", translation(0, 0, -1000));
  model_.setFrame("lo", translation(0, -1500, -1200));
  model_.setFrame("hi", translation(0, 1500, 1500));
  view_->setCameraPreset(CameraPreset::Front);
  render();
  const double cx = 0.5 * (tracker.housing_min_K_mm.x() + tracker.housing_max_K_mm.x());
  const double ht = std::tan(0.5 * tracker.horizontalAngle_rad), vt = std::tan(0.5 * tracker.verticalAngle_rad);
  // A side edge of the measurement volume halfway between near and far, in front of the bar
  // (K's +z); the bar itself, dark, where K is.
  const double zk = 0.5 * (tracker.near_mm + tracker.far_mm);
  const QPointF edge = at(cx - zk * ht, zk * vt, -1000 + zk);
  EXPECT_TRUE(colourNear(image_, edge, style.trackerVolumeColor, 2, 20)) << "no measurement volume";
  EXPECT_FALSE(colourNear(image_, at(cx, 0, -1000 - 50), background_, 0, 2)) << "no tracker bar";
  model_.removeFrame("K");
  render();
  EXPECT_FALSE(colourNear(image_, edge, style.trackerVolumeColor, 2, 20)) << "drawn without its frame K";
}

TEST_F(SceneRender, BurstsOfChangesAreCoalescedIntoOneRender) {
  model_.setFrame("W", core::Pose::Identity());
  render();
  const int before = view_->renderCount();
  for (int i = 0; i < 500; ++i) model_.setFrame("F", translation(i * 0.2, 0, 0));
  EXPECT_EQ(view_->renderCount(), before) << "a model change rendered synchronously";
  ASSERT_TRUE(QTest::qWaitFor([&] { return view_->renderCount() > before; }, 10000));
  QTest::qWait(200);  // let any straggling frame through
  EXPECT_LE(view_->renderCount() - before, 2) << "500 changes cost " << view_->renderCount() - before << " renders";
}

TEST_F(SceneRender, FollowingAFrameKeepsItOnTheSameSpot) {
  model_.setFrame("W", core::Pose::Identity());
  model_.setFrame("T", translation(100, 50, 0));
  view_->setCameraPreset(CameraPreset::Top);
  view_->followFrame("T");
  render();
  const QPointF before = at(100, 50, 0);
  // Centred on the followed frame.
  EXPECT_NEAR(before.x(), image_.width() / 2.0, 2.0);
  EXPECT_NEAR(before.y(), image_.height() / 2.0, 2.0);
  model_.setFrame("T", translation(180, -20, 10));
  render();
  const QPointF after = at(180, -20, 10);
  EXPECT_NEAR(after.x(), before.x(), 1.0);
  EXPECT_NEAR(after.y(), before.y(), 1.0);
  EXPECT_TRUE(colourNear(image_, at(180 + 35, -20, 10), kRed)) << "T's x axis not drawn";
  view_->stopFollowing();
  model_.setFrame("T", translation(100, 50, 0));
  render();
  EXPECT_NEAR(at(180, -20, 10).x(), after.x(), 1.0) << "the camera kept following";
}

TEST_F(SceneRender, LetterKeysLeaveTheCameraAloneAndTheMouseRotatesIt) {
  model_.setFrame("W", core::Pose::Identity());
  view_->setCameraPreset(CameraPreset::Top);
  render();
  const QPointF tip = at(200, 0, 0);
  auto* gl = view_->findChild<QOpenGLWidget*>();
  ASSERT_NE(gl, nullptr);
  // Default VTK style: r resets the camera, f flies to a point, w/s wireframe/surface, 3 stereo,
  // e/q quit. None of them may act here.
  for (char key : {'r', 'f', 'w', 's', '3', 'j', 't', 'e', 'q'}) QTest::keyClick(gl, key);
  render();
  EXPECT_NEAR(at(200, 0, 0).x(), tip.x(), 0.5);
  EXPECT_NEAR(at(200, 0, 0).y(), tip.y(), 0.5);
  EXPECT_TRUE(view_->isVisible());

  const QPoint centre(gl->width() / 2, gl->height() / 2);
  QTest::mousePress(gl, Qt::LeftButton, Qt::NoModifier, centre);
  for (int dx = 10; dx <= 120; dx += 10) QTest::mouseMove(gl, centre + QPoint(dx, 0));
  QTest::mouseRelease(gl, Qt::LeftButton, Qt::NoModifier, centre + QPoint(120, 0));
  render();
  const QPointF moved = at(200, 0, 0);
  EXPECT_GT(std::hypot(moved.x() - tip.x(), moved.y() - tip.y()), 20.0) << "the drag did not rotate the camera";
}

TEST_F(SceneRender, StyleHidesAFrameWithoutTouchingTheModel) {
  model_.setFrame("W", core::Pose::Identity());
  model_.setFrame("F", translation(0, 120, 0));
  view_->setCameraPreset(CameraPreset::Top);
  render();
  ASSERT_TRUE(colourNear(image_, at(100, 0, 0), kRed));
  SceneStyle style = view_->sceneStyle();
  FrameStyle w = style.frameStyle("W");
  w.visible = false;
  style.frames["W"] = w;
  view_->setSceneStyle(style);
  render();
  EXPECT_TRUE(colourNear(image_, at(100, 0, 0), background_, 2, 2)) << "W still drawn";
  EXPECT_TRUE(colourNear(image_, at(50, 120, 0), kRed)) << "F disappeared too";
  EXPECT_TRUE(model_.frame("W"));
}

TEST_F(SceneRender, SurvivesBeingMovedIntoAnotherWindow) {
  model_.setFrame("W", core::Pose::Identity());
  view_->setCameraPreset(CameraPreset::Top);
  render();
  // A new top-level window means a new OpenGL context: VTK must let go of the old one and
  // initialise again on the new one.
  QWidget other;
  other.resize(640, 480);
  const auto giveBack = qScopeGuard([this] { view_->setParent(nullptr); });  // the fixture deletes it
  view_->setParent(&other);
  view_->resize(640, 480);
  other.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&other));
  const int before = view_->renderCount();
  view_->requestRender();
  ASSERT_TRUE(QTest::qWaitFor([&] { return view_->renderCount() > before; }, 10000));
  image_ = view_->grabScene();
  EXPECT_TRUE(colourNear(image_, at(100, 0, 0), kRed)) << "nothing drawn after re-parenting";
  EXPECT_TRUE(close(image_.pixelColor(3, 3), background_, 2));
}

TEST_F(SceneRender, TheClearanceIsALineBetweenItsClosestPointsPlacedThroughTheBase) {
  // Seen from the front (W's y to the right, z up): the base 200 mm up W's z; the closest
  // points 300 mm apart along B's y, at z = 100 mm in B.
  model_.setFrame("W", core::Pose::Identity());
  model_.setFrame(SceneModel::kBaseFrame, translation(0, 0, 200));
  model_.setClearance(core::ClearancePoints{{300.0, "flange and keep-out \"lamp\""}, {0, -150, 100}, {0, 150, 100}});
  view_->setCameraPreset(CameraPreset::Front);
  render();
  const QColor line = view_->sceneStyle().clearanceColor;
  // Halfway between the middle (where the label is) and an end.
  EXPECT_TRUE(colourNear(image_, at(0, -90, 300), line, 2, 20)) << "no clearance line in W at B's offset";
  EXPECT_FALSE(colourNear(image_, at(0, -90, 100), line, 2, 20)) << "the line ignores the base pose";

  model_.setClearance(std::nullopt);
  render();
  EXPECT_FALSE(colourNear(image_, at(0, -90, 300), line, 2, 20)) << "the line stayed";
}

}  // namespace
}  // namespace pamc::ui
