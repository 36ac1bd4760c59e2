// The 3D view's arm from the configuration's robot_urdf: the feed poses the URDF's visuals at the
// robot's joints, and a URDF that cannot be used leaves the procedural arm with a message that
// names the file (a bad URDF never takes the studio down).

#include "pamc/ui/DeviceSession.h"
#include "pamc/ui/SceneModel.h"
#include "pamc/ui/SceneModelUpdater.h"

#include "UrdfFixtures.h"

#include <QSignalSpy>
#include <QTest>

#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

namespace pamc::ui {
namespace {

const std::string kStlVisual = "<visual><geometry><mesh filename=\"meshes/link1.stl\"/></geometry></visual>";

class UrdfScene : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::temp_directory_path() / ("pamc-urdf-scene-" + std::to_string(::getpid()));
    test::writeText(folder_ / "meshes/link1.stl", test::tinyAsciiStl());
    QString error;
    ASSERT_TRUE(session_.connectTracker(QStringLiteral("sim://"), &error)) << error.toStdString();
    ASSERT_TRUE(session_.connectRobot(QStringLiteral("sim://"), &error)) << error.toStdString();
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }

  // Configures the feed with a URDF of this text and waits for the arm to be drawn.
  void configure(const std::string& name, const std::string& urdf) {
    test::writeText(folder_ / name, urdf);
    core::StudioConfig config;
    config.robot_urdf = folder_ / name;
    feed_.setConfig(config);
    feed_.update();
    ASSERT_TRUE(QTest::qWaitFor([&] { return !model_.robotJointFrames().empty(); }, 10000)) << "no arm drawn";
  }

  std::filesystem::path folder_;
  DeviceSession session_;
  SceneModel model_;
  SceneModelUpdater feed_{&session_, &model_};
};

TEST_F(UrdfScene, TheArmIsDrawnFromTheUrdfsVisualsAtTheRobotsJoints) {
  QSignalSpy problems(&feed_, &SceneModelUpdater::robotGeometryProblem);
  configure("rm65.urdf", test::urdfFromChain(core::rm65b(), 0.0, kStlVisual));
  EXPECT_TRUE(feed_.robotGeometryMessage().isEmpty()) << feed_.robotGeometryMessage().toStdString();
  EXPECT_EQ(problems.count(), 0);
  ASSERT_TRUE(feed_.urdf());
  // Base cylinder, link 1's STL, boxes on links 2-5, link 6's sphere.
  const std::vector<RobotVisual>& visuals = model_.robotVisuals();
  ASSERT_EQ(visuals.size(), 7u);
  EXPECT_EQ(visuals[0].visual.kind, devices::UrdfVisual::Kind::Cylinder);
  EXPECT_EQ(visuals[1].visual.kind, devices::UrdfVisual::Kind::Mesh);
  EXPECT_EQ(visuals[1].visual.mesh, folder_ / "meshes/link1.stl");
  EXPECT_NEAR(visuals[0].X_BVisual.translation().z(), 50.0, 1e-9);  // 0.05 m
  // Link 6's sphere is on the flange the model puts at the robot's joints: the URDF matches.
  EXPECT_TRUE(visuals.back().X_BVisual.isApprox(model_.robotJointFrames().back(), 1e-6));
  EXPECT_LT((visuals[1].X_BVisual.translation() - Eigen::Vector3d(0, 0, 240.5)).norm(), 1e-6);

  // A posture later the visuals follow.
  const core::JointVector before = Eigen::Map<const core::JointVector>(session_.latestRobotState()->joints_rad.data(), 6);
  EXPECT_TRUE(feed_.urdf()->flange(before).isApprox(core::rm65b().forward(before), 1e-6));
}

TEST_F(UrdfScene, AUrdfThatStraysFromTheModelIsDrawnWithAWarning) {
  QSignalSpy problems(&feed_, &SceneModelUpdater::robotGeometryProblem);
  configure("wrong.urdf", test::urdfFromChain(core::rm65b(), 30.0));
  EXPECT_EQ(model_.robotVisuals().size(), 7u);
  ASSERT_EQ(problems.count(), 1);
  const std::string message = feed_.robotGeometryMessage().toStdString();
  EXPECT_EQ(message.rfind((folder_ / "wrong.urdf").string() + ": the URDF's flange (link \"link6\") is up to 30.0 mm", 0), 0u)
      << message;
}

TEST_F(UrdfScene, ABadUrdfFallsBackToTheProceduralArmWithAnErrorNamingTheFile) {
  QSignalSpy problems(&feed_, &SceneModelUpdater::robotGeometryProblem);
  const struct {
    const char* name;
    std::string text;
    std::string error;
  } cases[] = {
      {"garbage.urdf", "<robot name=\"x\"><link name=\"a\"></robot", ": not a valid URDF"},
      {"seven.urdf", test::urdfFromChain(core::rm75b()),
       ": the URDF has 7 revolute joints from base to flange, the robot model rm65b has 6; the procedural arm is drawn"},
      {"dae.urdf",
       test::urdfFromChain(core::rm65b(), 0.0, "<visual><geometry><mesh filename=\"meshes/link1.dae\"/></geometry></visual>"),
       ": link mesh not drawn: " + (folder_ / "meshes/link1.dae").string() +
           " (.dae meshes are not supported, only STL); the procedural arm is drawn"},
      {"nomesh.urdf",
       test::urdfFromChain(core::rm65b(), 0.0, "<visual><geometry><mesh filename=\"meshes/gone.stl\"/></geometry></visual>"),
       ": link mesh not drawn: " + (folder_ / "meshes/gone.stl").string() + " (no such file); the procedural arm is drawn"},
  };
  int expectedProblems = 0;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    configure(c.name, c.text);
    EXPECT_FALSE(feed_.urdf());
    EXPECT_TRUE(model_.robotVisuals().empty());
    EXPECT_EQ(model_.robotJointFrames().size(), 7u);  // the procedural arm: base and six links
    const std::string message = feed_.robotGeometryMessage().toStdString();
    EXPECT_EQ(message.rfind((folder_ / c.name).string() + c.error, 0), 0u) << message;
    EXPECT_EQ(problems.count(), ++expectedProblems);
  }
  // A missing file likewise; and a good one afterwards is used again.
  core::StudioConfig config;
  config.robot_urdf = folder_ / "absent.urdf";
  feed_.setConfig(config);
  EXPECT_EQ(feed_.robotGeometryMessage().toStdString(),
            (folder_ / "absent.urdf").string() + ": cannot read the URDF file; the procedural arm is drawn");
  configure("rm65.urdf", test::urdfFromChain(core::rm65b()));
  ASSERT_TRUE(QTest::qWaitFor([&] { return model_.robotVisuals().size() == 7u; }, 10000));
  EXPECT_TRUE(feed_.robotGeometryMessage().isEmpty());
}

}  // namespace
}  // namespace pamc::ui
