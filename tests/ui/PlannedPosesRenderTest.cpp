// Real pixels of the multi-pose plan in the 3D view (Mesa software OpenGL under Xvfb): each
// planned flange pose is drawn as ghost axes where the camera says it is, placed through the base
// frame B, and disappears when the plan is cleared.

#include "pamc/ui/SceneModel.h"
#include "pamc/ui/SceneView.h"

#include <QTest>

#include "UiTestSupport.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

namespace pamc::ui {
namespace {

using test_support::translation;

bool nearColour(const QImage& image, QPointF p, const QColor& colour, int radius, int tolerance) {
  const int cx = static_cast<int>(std::lround(p.x())), cy = static_cast<int>(std::lround(p.y()));
  for (int y = cy - radius; y <= cy + radius; ++y)
    for (int x = cx - radius; x <= cx + radius; ++x) {
      if (!image.rect().contains(x, y)) continue;
      const QColor c = image.pixelColor(x, y);
      if (std::abs(c.red() - colour.red()) <= tolerance && std::abs(c.green() - colour.green()) <= tolerance &&
          std::abs(c.blue() - colour.blue()) <= tolerance)
        return true;
    }
  return false;
}

TEST(PlannedPosesRender, PlannedFlangesAreDrawnThroughTheBaseAndCleared) {
  SceneModel model;
  auto view = std::make_unique<SceneView>(&model);
  view->resize(640, 480);
  ASSERT_TRUE(view->is3DActive()) << view->fallbackReason().toStdString();
  const QColor background = view->sceneStyle().background;
  view->show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(view.get()));
  QImage image;
  auto render = [&] {
    const int before = view->renderCount();
    view->requestRender();
    ASSERT_TRUE(QTest::qWaitFor([&] { return view->renderCount() > before; }, 10000));
    image = view->grabScene();
  };
  auto at = [&](const Eigen::Vector3d& p_W) {
    const auto p = view->projectToWidget(p_W);
    EXPECT_TRUE(p);
    return p ? *p * view->devicePixelRatio() : QPointF(-100, -100);
  };

  const core::Pose X_WB = translation(100, 0, 0);
  model.setFrame("B", X_WB);
  model.setWorkspaceBox(WorkspaceBox{Eigen::Vector3d(-300, -300, -300), Eigen::Vector3d(300, 300, 300)});
  const std::vector<core::Pose> plan{translation(0, -150, 80), translation(0, 90, 150), translation(0, 150, -100)};
  model.setPlannedPoses(plan, 1);
  ASSERT_EQ(model.currentPlannedPose(), 1);
  view->setCameraPreset(CameraPreset::Front);
  render();
  for (const core::Pose& X_BF : plan) {
    const QPointF p = at(X_WB * X_BF.translation());
    EXPECT_FALSE(nearColour(image, p, background, 0, 6)) << "no planned pose at (" << p.x() << ", " << p.y() << ")";
  }
  // The current pose carries a marker in the ghost colour (lit, so within a wide tolerance).
  EXPECT_TRUE(nearColour(image, at(X_WB * plan[1].translation()), view->sceneStyle().ghostColor, 3, 70));

  model.setPlannedPoses({});
  render();
  for (const core::Pose& X_BF : plan)
    EXPECT_TRUE(nearColour(image, at(X_WB * X_BF.translation()), background, 0, 2)) << "a cleared plan is still drawn";
}

}  // namespace
}  // namespace pamc::ui
