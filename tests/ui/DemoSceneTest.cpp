#include "pamc/ui/DemoScene.h"

#include "pamc/core/Errors.h"
#include "pamc/core/Formats.h"
#include "pamc/core/kinematics/SerialChain.h"

#include <QFile>
#include <QTemporaryDir>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <numbers>
#include "pamc/core/Units.h"

using pamc::core::kRadPerDeg;

namespace pamc::ui {
namespace {

nlohmann::json resourceJson() {
  QFile in(QString::fromLatin1(kDemoSceneResource));
  EXPECT_TRUE(in.open(QIODevice::ReadOnly));
  const QByteArray bytes = in.readAll();
  return nlohmann::json::parse(bytes.begin(), bytes.end());
}

TEST(DemoScene, FramesAreConsistentWithTheRobotModelAndTheCrbmMount) {
  SceneModel model;
  const core::StudioConfig config;
  const DemoSceneInfo info = loadDemoScene(model, config);
  EXPECT_EQ(info.robotModel, QStringLiteral("rm65b"));
  EXPECT_FALSE(info.description.isEmpty());

  const nlohmann::json doc = resourceJson();
  const core::SerialChain chain = core::rm65b();
  core::JointVector q(chain.dof());
  for (int i = 0; i < chain.dof(); ++i) q[i] = doc["joints_deg"][i].get<double>() * kRadPerDeg;

  const core::Pose X_WB = *model.frame("B");
  const core::Pose X_WF = *model.frame("F");
  EXPECT_TRUE(X_WF.isApprox(X_WB * chain.forward(q), 1e-12));
  // The configured mounts: the paper's CRBM (identity rotation, (0, 100, -3.5) mm) and the camera.
  const core::Pose X_FTc = X_WF.inverse() * *model.frame("Tc");
  EXPECT_TRUE(X_FTc.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_NEAR((X_FTc.translation() - Eigen::Vector3d(0, 100, -3.5)).norm(), 0.0, 1e-9);
  EXPECT_TRUE((X_WF.inverse() * *model.frame("T")).isApprox(config.X_FT, 1e-12));
  EXPECT_TRUE(model.frame("W")->isApprox(core::Pose::Identity()));

  // Base, six links; the last is the flange.
  ASSERT_EQ(model.robotJointFrames().size(), 7u);
  EXPECT_TRUE((X_WB * model.robotJointFrames().back()).isApprox(X_WF, 1e-12));
  ASSERT_TRUE(model.workspaceBox());
  EXPECT_EQ(model.workspaceBox()->min_B_mm, config.safety.workspace_min_mm);
  EXPECT_EQ(model.workspaceBox()->max_B_mm, config.safety.workspace_max_mm);
  ASSERT_TRUE(model.trackedBodies().count(config.crbm_body));
  EXPECT_TRUE(model.trackedBodies().at(config.crbm_body).X_WBody.isApprox(*model.frame("Tc")));
  EXPECT_EQ(model.trackedBodies().at(config.crbm_body).markers_mm.size(), 4u);
  EXPECT_TRUE(model.trackedBodies().count(config.reference_body));

  // The arm as the collision model sizes it (five capsules from the base column to the flange),
  // the floor, the camera on T and the tracker where the file puts it.
  ASSERT_EQ(model.robotLinks().size(), 5u);
  EXPECT_EQ(model.robotLinks().front().name, "base");
  EXPECT_NEAR(model.robotLinks().front().radius_mm, 53.5, 1e-9);
  ASSERT_TRUE(model.floor());
  EXPECT_EQ(*model.floor(), config.safety.floor_z_mm);
  ASSERT_TRUE(model.cameraBody());
  EXPECT_EQ(model.cameraBody()->body_max_T_mm, config.safety.camera_volume_mm.max_mm);
  EXPECT_TRUE(model.trackerBody());
  ASSERT_TRUE(model.frame("K"));
  EXPECT_TRUE(model.frame("K")->isApprox(core::poseFromJson(doc["tracker_in_world"], "tracker_in_world"), 1e-9));
}

class DemoSceneRejects : public ::testing::Test {
 protected:
  std::string loadError(const nlohmann::json& doc) {
    const QString path = dir_.filePath(QStringLiteral("scene.json"));
    QFile out(path);
    EXPECT_TRUE(out.open(QIODevice::WriteOnly | QIODevice::Truncate));
    out.write(QByteArray::fromStdString(doc.dump()));
    out.close();
    SceneModel model;
    try {
      loadDemoScene(model, config_, path);
    } catch (const core::InputError& e) {
      EXPECT_TRUE(model.frames().empty()) << "a rejected file must leave the model untouched";
      const std::string message = e.what();
      EXPECT_NE(message.find(path.toStdString()), std::string::npos) << message;
      return message;
    }
    ADD_FAILURE() << "expected core::InputError";
    return {};
  }
  QTemporaryDir dir_;
  core::StudioConfig config_;
};

TEST_F(DemoSceneRejects, AMissingKey) {
  nlohmann::json doc = resourceJson();
  doc.erase("crbm_markers");
  EXPECT_NE(loadError(doc).find("crbm_markers"), std::string::npos);
}

TEST_F(DemoSceneRejects, TheWrongNumberOfJoints) {
  nlohmann::json doc = resourceJson();
  doc["joints_deg"] = {0, 10, 20};
  EXPECT_NE(loadError(doc).find("expected 6 angles"), std::string::npos);
}

TEST_F(DemoSceneRejects, AJointBeyondItsLimit) {
  nlohmann::json doc = resourceJson();
  doc["joints_deg"][2] = 170.0;
  EXPECT_NE(loadError(doc).find("J3"), std::string::npos);
}

TEST_F(DemoSceneRejects, ABadPoseAndTwoMarkers) {
  nlohmann::json doc = resourceJson();
  doc["base_in_world"][3] = {0, 0, 1, 1};
  EXPECT_NE(loadError(doc).find("base_in_world"), std::string::npos);
  doc = resourceJson();
  doc["reference_markers"] = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_NE(loadError(doc).find("reference_markers"), std::string::npos);
}

TEST_F(DemoSceneRejects, ABadTrackerPose) {
  nlohmann::json doc = resourceJson();
  doc["tracker_in_world"][0][0] = 2.0;
  EXPECT_NE(loadError(doc).find("tracker_in_world"), std::string::npos);
}

TEST(DemoScene, PostureMustMatchTheConfiguredRobot) {
  core::StudioConfig config;
  config.robot_model = "rm75b";  // seven joints, the resource has six angles
  SceneModel model;
  try {
    loadDemoScene(model, config);
    FAIL() << "expected core::InputError";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected 7 angles"), std::string::npos) << e.what();
  }
}

TEST_F(DemoSceneRejects, AFileThatIsNotJson) {
  const QString path = dir_.filePath(QStringLiteral("broken.json"));
  QFile out(path);
  ASSERT_TRUE(out.open(QIODevice::WriteOnly));
  out.write("{ \"format\": ");
  out.close();
  SceneModel model;
  EXPECT_THROW(loadDemoScene(model, config_, path), core::InputError);
  EXPECT_THROW(loadDemoScene(model, config_, dir_.filePath(QStringLiteral("missing.json"))), core::InputError);
}

}  // namespace
}  // namespace pamc::ui
