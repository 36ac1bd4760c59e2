// The 3D view on the offscreen platform: no OpenGL widget, a fallback that shows the scene.

#include "pamc/ui/SceneModel.h"
#include "pamc/ui/SceneView.h"

#include <QLabel>
#include <QOpenGLWidget>
#include <QTableWidget>
#include <QTest>

#include "UiTestSupport.h"

#include <gtest/gtest.h>

namespace pamc::ui {
namespace {

using test_support::translation;

QString cell(const QTableWidget* table, int row, int column) {
  const QTableWidgetItem* item = table->item(row, column);
  return item ? item->text() : QString();
}

int rowOf(const QTableWidget* table, const QString& name) {
  for (int row = 0; row < table->rowCount(); ++row)
    if (cell(table, row, 0) == name) return row;
  return -1;
}

TEST(SceneViewOffscreen, PlatformIsDetectedByName) {
  QString reason;
  EXPECT_FALSE(SceneView::platformSupports3D(&reason));
  EXPECT_NE(reason.indexOf(QStringLiteral("offscreen")), -1) << reason.toStdString();
}

TEST(SceneViewOffscreen, ShowsTheFallbackInsteadOfAnOpenGLWidget) {
  SceneModel model;
  SceneView view(&model);
  view.resize(640, 480);
  view.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&view));
  EXPECT_FALSE(view.is3DActive());
  EXPECT_FALSE(view.fallbackReason().isEmpty());
  EXPECT_EQ(view.findChild<QOpenGLWidget*>(), nullptr);
  auto* fallback = view.findChild<QWidget*>(QStringLiteral("SceneViewFallback"));
  ASSERT_NE(fallback, nullptr);
  EXPECT_TRUE(fallback->isVisible());
  auto* reason = view.findChild<QLabel*>(QStringLiteral("SceneViewFallbackReason"));
  ASSERT_NE(reason, nullptr);
  EXPECT_NE(reason->text().indexOf(QStringLiteral("offscreen")), -1);
  EXPECT_EQ(view.renderCount(), 0);
  EXPECT_FALSE(view.projectToWidget(Eigen::Vector3d::Zero()));
  const QImage picture = view.grabScene();
  EXPECT_EQ(picture.size(), QSize(640, 480));
}

TEST(SceneViewOffscreen, FallbackTableFollowsTheModelCoalescingBursts) {
  SceneModel model;
  SceneView view(&model);
  view.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&view));
  auto* table = view.findChild<QTableWidget*>(QStringLiteral("SceneViewFallbackTable"));
  ASSERT_NE(table, nullptr);
  EXPECT_EQ(table->rowCount(), 0);

  model.setFrame("W", core::Pose::Identity());
  for (int i = 1; i <= 300; ++i) model.setFrame("F", translation(i, 2.0 * i, -i));
  model.setTrackedBody("crbm", TrackedBody{translation(10, 20, 30), {Eigen::Vector3d::Zero(),
                                                                     Eigen::Vector3d(50, 0, 0),
                                                                     Eigen::Vector3d(0, 50, 0)}, false});
  // The burst is not applied synchronously: it is coalesced into one refresh.
  EXPECT_EQ(table->rowCount(), 0);
  ASSERT_TRUE(QTest::qWaitFor([&] { return table->rowCount() == 3; }, 2000));
  const int f = rowOf(table, QStringLiteral("F"));
  ASSERT_GE(f, 0);
  EXPECT_EQ(cell(table, f, 1), QStringLiteral("300.0"));
  EXPECT_EQ(cell(table, f, 2), QStringLiteral("600.0"));
  EXPECT_EQ(cell(table, f, 3), QStringLiteral("-300.0"));
  const int crbm = rowOf(table, QStringLiteral("crbm"));
  ASSERT_GE(crbm, 0);
  EXPECT_NE(cell(table, crbm, 4).indexOf(QStringLiteral("not visible")), -1);
}

TEST(SceneViewOffscreen, SurvivesItsModelBeingDestroyed) {
  auto model = std::make_unique<SceneModel>();
  model->setFrame("W", core::Pose::Identity());
  SceneView view(model.get());
  view.show();
  model.reset();
  view.requestRender();
  QTest::qWait(150);
  EXPECT_EQ(view.model(), nullptr);
  auto* table = view.findChild<QTableWidget*>(QStringLiteral("SceneViewFallbackTable"));
  ASSERT_NE(table, nullptr);
  EXPECT_EQ(table->rowCount(), 0);
}

}  // namespace
}  // namespace pamc::ui
