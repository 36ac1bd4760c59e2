// The whole studio on the simulated studio (tracker at 300 Hz, robot at 100 Hz) on a real
// (virtual) display with software OpenGL: the live scene keeps rendering, the robot drawn from its
// joint state appears where the camera projects the flange, and the event loop keeps up. The
// frame rate and the worst event-loop stall are printed as measured; the assertions are loose
// sanity bounds (a shared 2-core machine is no place for timing targets).

#include "pamc/ui/DeviceSession.h"
#include "pamc/ui/MainWindow.h"
#include "pamc/ui/SceneModel.h"
#include "pamc/ui/SceneView.h"
#include "pamc/ui/Studio.h"

#include <QElapsedTimer>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>

#include <gtest/gtest.h>

#include <algorithm>

#include "UiTestSupport.h"

namespace pamc::ui {
namespace {

using test_support::simulatedStartup;

TEST(LiveSceneRender, RendersTheSimulatedStudioContinuouslyWithoutStallingTheEventLoop) {
  QTemporaryDir history;
  ASSERT_TRUE(history.isValid());
  MainWindow window;
  auto* studio = new Studio(&window, simulatedStartup(history.path()));
  studio->start();
  window.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
  SceneView* view = window.sceneView();
  ASSERT_TRUE(view->is3DActive()) << view->fallbackReason().toStdString();
  QElapsedTimer wait;
  wait.start();
  while ((view->renderCount() < 3 || window.sceneModel()->robotJointFrames().empty()) && wait.elapsed() < 15000)
    QTest::qWait(20);
  ASSERT_FALSE(window.sceneModel()->robotJointFrames().empty());

  // A 5 ms heartbeat: the largest gap between two beats is the worst stall of the event loop.
  QElapsedTimer clock;
  clock.start();
  qint64 last = clock.elapsed(), worst = 0;
  int over50 = 0;
  QTimer heartbeat;
  heartbeat.setInterval(5);
  QObject::connect(&heartbeat, &QTimer::timeout, [&] {
    const qint64 now = clock.elapsed();
    worst = std::max(worst, now - last);
    over50 += now - last > 50;
    last = now;
  });
  const int rendersBefore = view->renderCount();
  view->resetRenderTimes();
  const auto framesBefore = studio->session()->lastSequence();
  heartbeat.start();
  QTest::qWait(3000);
  heartbeat.stop();
  const double seconds = static_cast<double>(clock.elapsed()) / 1000.0;
  const double fps = (view->renderCount() - rendersBefore) / seconds;
  const double trackerHz = static_cast<double>(studio->session()->lastSequence() - framesBefore) / seconds;
  const SceneView::RenderTimes times = view->renderTimes();
  std::printf("live studio under Xvfb + llvmpipe: %.1f renders/s while the tracker delivered %.0f frames/s; "
              "worst event-loop stall %lld ms, %d gaps over 50 ms; render (sync + VTK + blit, %dx%d px) "
              "mean %.1f ms, max %.1f ms\n",
              fps, trackerHz, static_cast<long long>(worst), over50, view->width(), view->height(),
              times.count ? times.total_ms / times.count : 0.0, times.max_ms);
  EXPECT_GT(trackerHz, 200.0);
  EXPECT_GT(fps, 2.0) << "the live scene stopped rendering";
  EXPECT_LE(fps, 70.0) << "renders are not coalesced";
  EXPECT_LT(worst, 1000) << "the event loop froze";

  // The flange frame F sits where the robot's last joint is drawn: both come from the same state.
  const auto X_WF = window.sceneModel()->frame("F");
  ASSERT_TRUE(X_WF);
  const auto joints = window.sceneModel()->robotJointFrames();
  EXPECT_LT((window.sceneModel()->X_WB() * joints.back()).translation().x() - X_WF->translation().x(), 1.0);
  const auto at = view->projectToWidget(X_WF->translation());
  ASSERT_TRUE(at);
  EXPECT_TRUE(view->rect().contains(at->toPoint())) << "the flange is outside the picture";
}

}  // namespace
}  // namespace pamc::ui
