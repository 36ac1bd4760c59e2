#include "pamc/ui/SceneModel.h"
#include "pamc/core/safety/CollisionModel.h"
#include "pamc/devices/sim/SimulatedDevices.h"
#include "pamc/ui/DeviceSession.h"
#include "pamc/ui/SceneModelUpdater.h"
#include "pamc/ui/SceneStyle.h"

#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>

#include "UiTestSupport.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>

namespace pamc::ui {
namespace {

using test_support::translation;

std::vector<ScenePart> partsOf(const QSignalSpy& spy) {
  std::vector<ScenePart> parts;
  for (const auto& args : spy) parts.push_back(args.at(0).value<ScenePart>());
  return parts;
}

TEST(SceneModel, SetFrameStoresThePoseAndSignalsFrames) {
  SceneModel model;
  QSignalSpy spy(&model, &SceneModel::changed);
  model.setFrame("F", translation(1, 2, 3));
  ASSERT_TRUE(model.frame("F"));
  EXPECT_TRUE(model.frame("F")->translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_EQ(partsOf(spy), std::vector<ScenePart>{ScenePart::Frames});
  EXPECT_FALSE(model.frame("T"));
}

TEST(SceneModel, MovingTheBaseMovesEverythingExpressedInIt) {
  SceneModel model;
  QSignalSpy spy(&model, &SceneModel::changed);
  model.setFrame("B", translation(1000, 0, 0));
  const auto parts = partsOf(spy);
  for (ScenePart p : {ScenePart::Frames, ScenePart::Robot, ScenePart::Workspace, ScenePart::Ghost})
    EXPECT_NE(std::find(parts.begin(), parts.end(), p), parts.end()) << static_cast<int>(p);
}

TEST(SceneModel, PointsInWorldPlaceRobotWorkspaceAndGhostThroughB) {
  SceneModel model;
  model.setFrame("B", translation(1000, 0, 0));
  model.setRobotJointFrames({core::Pose::Identity(), translation(0, 0, 300)});
  model.setGhostFlange(translation(0, 50, 0));
  const auto points = model.pointsInWorld();
  // B's origin, two joints, the ghost.
  ASSERT_EQ(points.size(), 4u);
  EXPECT_TRUE(points[1].isApprox(Eigen::Vector3d(1000, 0, 0)));
  EXPECT_TRUE(points[2].isApprox(Eigen::Vector3d(1000, 0, 300)));
  EXPECT_TRUE(points[3].isApprox(Eigen::Vector3d(1000, 50, 0)));
  EXPECT_TRUE(model.X_WB().translation().isApprox(Eigen::Vector3d(1000, 0, 0)));
}

TEST(SceneModel, WithoutBTheRobotIsDrawnInW) {
  SceneModel model;
  EXPECT_TRUE(model.X_WB().isApprox(core::Pose::Identity()));
  EXPECT_TRUE(model.pointsInWorld().empty());
}

TEST(SceneModel, RejectsNonFinitePosesNamingTheItem) {
  SceneModel model;
  core::Pose bad = core::Pose::Identity();
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  try {
    model.setFrame("Tc", bad);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'Tc'"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(model.frame("Tc"));
  EXPECT_THROW(model.setRobotJointFrames({core::Pose::Identity(), bad}), std::invalid_argument);
  EXPECT_TRUE(model.robotJointFrames().empty());
  EXPECT_THROW(model.setGhostFlange(bad), std::invalid_argument);
  EXPECT_THROW(model.setFrame("", core::Pose::Identity()), std::invalid_argument);
  TrackedBody body;
  body.markers_mm = {Eigen::Vector3d(0, 0, std::numeric_limits<double>::infinity())};
  EXPECT_THROW(model.setTrackedBody("crbm", body), std::invalid_argument);
  EXPECT_TRUE(model.trackedBodies().empty());
}

TEST(SceneModel, RejectsAnInvertedWorkspaceBoxNamingTheAxis) {
  SceneModel model;
  try {
    model.setWorkspaceBox(WorkspaceBox{Eigen::Vector3d(0, 10, 0), Eigen::Vector3d(100, 5, 100)});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("axis y"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(model.workspaceBox());
}

core::KeepOutBox keepOut(const std::string& name, core::KeepOutBox::Frame frame, Eigen::Vector3d lo, Eigen::Vector3d hi) {
  core::KeepOutBox box;
  box.name = name;
  box.frame = frame;
  box.min_mm = lo;
  box.max_mm = hi;
  return box;
}

TEST(SceneModel, KeepOutBoxesStayInTheFrameTheyWereGivenIn) {
  SceneModel model;
  QSignalSpy spy(&model, &SceneModel::changed);
  model.setKeepOutBoxes({keepOut("tracker stand", core::KeepOutBox::Frame::World, {0, 0, 0}, {100, 200, 300}),
                         keepOut("cable duct", core::KeepOutBox::Frame::Base, {-10, -10, 0}, {10, 10, 50})});
  EXPECT_EQ(partsOf(spy), std::vector<ScenePart>{ScenePart::KeepOut});
  ASSERT_EQ(model.keepOutBoxes().size(), 2u);
  EXPECT_EQ(model.keepOutBoxes()[0].name, "tracker stand");

  // A new base moves the box given in B, never the one given in W.
  spy.clear();
  model.setFrame("B", translation(1000, 0, 0));
  const auto parts = partsOf(spy);
  EXPECT_NE(std::find(parts.begin(), parts.end(), ScenePart::KeepOut), parts.end());
  const auto stand = model.keepOutCornersInWorld(model.keepOutBoxes()[0]);
  const auto duct = model.keepOutCornersInWorld(model.keepOutBoxes()[1]);
  ASSERT_EQ(stand.size(), 8u);
  EXPECT_TRUE(stand[0].isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(stand[7].isApprox(Eigen::Vector3d(100, 200, 300)));
  EXPECT_TRUE(duct[0].isApprox(Eigen::Vector3d(990, -10, 0)));
  EXPECT_TRUE(duct[7].isApprox(Eigen::Vector3d(1010, 10, 50)));
  // Context, like the workspace: framed only when asked for.
  EXPECT_EQ(model.pointsInWorld(true).size(), model.pointsInWorld(false).size() + 16u);
}

TEST(SceneModel, RejectsAnInvertedKeepOutBoxNamingIt) {
  SceneModel model;
  try {
    model.setKeepOutBoxes({keepOut("lamp", core::KeepOutBox::Frame::World, {0, 0, 10}, {100, 100, 5})});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("\"lamp\""), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("axis z"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(model.keepOutBoxes().empty());
}

TEST(SceneModel, ClearanceSignalsOnlyWhenItChanges) {
  SceneModel model;
  QSignalSpy spy(&model, &SceneModel::changed);
  const core::ClearancePoints lamp{{84.0, "forearm and keep-out \"lamp\""}, {300, 0, 400}, {300, 0, 484}};
  model.setClearance(lamp);
  model.setClearance(lamp);
  EXPECT_EQ(spy.count(), 1);
  ASSERT_TRUE(model.clearance());
  EXPECT_EQ(model.clearance()->clearance.between, "forearm and keep-out \"lamp\"");
  // The same distance between other points (the arm slid along the lamp) is a change.
  core::ClearancePoints slid = lamp;
  slid.first_mm.x() += 10.0;
  slid.second_mm.x() += 10.0;
  model.setClearance(slid);
  EXPECT_EQ(spy.count(), 2);
  model.setClearance(std::nullopt);
  EXPECT_EQ(spy.count(), 3);
}

TEST(SceneModel, BodyVisibilityChangesSignalOnlyWhenItChanges) {
  SceneModel model;
  model.setTrackedBody("C", TrackedBody{translation(0, 0, 0), {Eigen::Vector3d::Zero()}, true});
  QSignalSpy spy(&model, &SceneModel::changed);
  model.setTrackedBodyVisible("C", true);
  model.setTrackedBodyVisible("unknown", false);
  EXPECT_EQ(spy.count(), 0);
  model.setTrackedBodyVisible("C", false);
  EXPECT_EQ(spy.count(), 1);
  EXPECT_FALSE(model.trackedBodies().at("C").visible);
}

TEST(SceneModel, RobotLinksAreValidatedFramedAndClearedWithTheRobot) {
  SceneModel model;
  QSignalSpy spy(&model, &SceneModel::changed);
  const core::Capsule upper{"upper arm", Eigen::Vector3d(0, 0, 240), Eigen::Vector3d(0, 256, 240), 55.0};
  model.setRobotJointFrames({core::Pose::Identity(), translation(0, 0, 240)});
  model.setRobotLinks({upper});
  ASSERT_EQ(model.robotLinks().size(), 1u);
  EXPECT_EQ(partsOf(spy), (std::vector<ScenePart>{ScenePart::Robot, ScenePart::Robot}));
  // Both ends are part of what the camera frames.
  const auto points = model.pointsInWorld();
  EXPECT_NE(std::find_if(points.begin(), points.end(), [](const Eigen::Vector3d& p) { return p.isApprox(Eigen::Vector3d(0, 256, 240)); }),
            points.end());

  core::Capsule flat = upper;
  flat.radius_mm = 0.0;
  EXPECT_THROW(model.setRobotLinks({flat}), std::invalid_argument);
  core::Capsule broken = upper;
  broken.b_mm.x() = std::numeric_limits<double>::quiet_NaN();
  try {
    model.setRobotLinks({broken});
    ADD_FAILURE() << "a non-finite link was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("upper arm"), std::string::npos) << e.what();
  }
  EXPECT_EQ(model.robotLinks().size(), 1u) << "a rejected link replaced the good one";

  model.clearRobot();
  EXPECT_TRUE(model.robotLinks().empty());
  EXPECT_TRUE(model.robotJointFrames().empty());
}

TEST(SceneModel, FloorSignalsOnlyWhenItChangesAndMovesWithTheBase) {
  SceneModel model;
  QSignalSpy spy(&model, &SceneModel::changed);
  model.setFloor(-50.0);
  model.setFloor(-50.0);
  EXPECT_EQ(partsOf(spy), std::vector<ScenePart>{ScenePart::Floor});
  ASSERT_TRUE(model.floor());
  EXPECT_EQ(*model.floor(), -50.0);
  EXPECT_THROW(model.setFloor(std::numeric_limits<double>::infinity()), std::invalid_argument);
  spy.clear();
  model.setFrame("B", translation(0, 0, 400));
  const auto parts = partsOf(spy);
  EXPECT_NE(std::find(parts.begin(), parts.end(), ScenePart::Floor), parts.end());
  model.setFloor(std::nullopt);
  EXPECT_FALSE(model.floor());
}

TEST(SceneModel, CameraAndTrackerBodiesAreValidatedAndFramedWhereTheirFramesAre) {
  SceneModel model;
  QSignalSpy spy(&model, &SceneModel::changed);
  core::LocalBox volume{{-60, -60, -40}, {60, 60, 160}};
  model.setCameraBody(CameraBody::fromCameraVolume(volume));
  model.setTrackerBody(TrackerBody::fusionTrack500());
  EXPECT_EQ(partsOf(spy), (std::vector<ScenePart>{ScenePart::Devices, ScenePart::Devices}));
  ASSERT_TRUE(model.cameraBody());
  EXPECT_EQ(model.cameraBody()->body_max_T_mm, Eigen::Vector3d(60, 60, 160));
  // Nothing to frame while neither T nor K is known.
  EXPECT_TRUE(model.pointsInWorld().empty());
  model.setFrame("K", translation(0, -2000, 0));
  const auto points = model.pointsInWorld();
  // K's origin and the housing's eight corners, in W.
  ASSERT_EQ(points.size(), 9u);
  const TrackerBody ft = TrackerBody::fusionTrack500();
  EXPECT_TRUE(points.back().isApprox(Eigen::Vector3d(ft.housing_max_K_mm.x(), -2000 + ft.housing_max_K_mm.y(), ft.housing_max_K_mm.z())));
  // The tracker is context: not framed by the camera presets.
  EXPECT_TRUE(model.pointsInWorld(false).empty());
  // fusionTrack 500's bar, as the manual draws it: 530 mm wide, 80 mm high.
  EXPECT_NEAR(ft.housing_max_K_mm.x() - ft.housing_min_K_mm.x(), 530.0, 1e-9);
  EXPECT_NEAR(ft.housing_max_K_mm.y() - ft.housing_min_K_mm.y(), 80.0, 1e-9);

  core::LocalBox empty{{0, 0, 0}, {10, 0, 10}};
  try {
    model.setCameraBody(CameraBody::fromCameraVolume(empty));
    ADD_FAILURE() << "an empty camera body was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("axis y"), std::string::npos) << e.what();
  }
  TrackerBody inverted = ft;
  inverted.far_mm = inverted.near_mm;
  EXPECT_THROW(model.setTrackerBody(inverted), std::invalid_argument);
  CameraBody wide = CameraBody::fromCameraVolume(volume);
  wide.horizontalFov_rad = 3.5;
  EXPECT_THROW(model.setCameraBody(wide), std::invalid_argument);
  EXPECT_TRUE(model.cameraBody() && model.trackerBody()) << "a rejected body replaced the good one";
}

// The one feed from devices to the scene, on the simulated studio: the arm as the collision
// model's capsules, the tracker K where the reference W says it is, the flange and camera frames
// by forward kinematics of the cached model, and nothing new fed while no new data arrives.
TEST(SceneModelUpdater, FeedsTheArmTheTrackerAndTheFlangeFromTheSimulatedStudio) {
  DeviceSession session;
  QString error;
  ASSERT_TRUE(session.connectTracker(QStringLiteral("sim://"), &error)) << error.toStdString();
  ASSERT_TRUE(session.connectRobot(QStringLiteral("sim://"), &error)) << error.toStdString();
  SceneModel model;
  SceneModelUpdater feed(&session, &model);
  const core::StudioConfig config;
  feed.setConfig(config);
  ASSERT_TRUE(feed.chain());
  EXPECT_EQ(feed.chain()->name(), "rm65b");
  EXPECT_TRUE(model.floor() && model.cameraBody() && model.trackerBody());
  const core::CollisionModel collision(*feed.chain(), config.safety, core::Pose::Identity(), config.X_FT);
  feed.setCollisionModel(&collision);
  QSignalSpy ready(&feed, &SceneModelUpdater::liveSceneReady);

  ASSERT_TRUE(QTest::qWaitFor([&] { return model.robotLinks().size() == 5 && model.frame("K").has_value(); }, 10000))
      << "the feed did not deliver the arm and the tracker";
  EXPECT_EQ(ready.count(), 1);
  EXPECT_TRUE(feed.liveBodies() && feed.liveRobot());

  // The tracker where W says it is: X_WK = X_KW^-1 of the simulated truth (the reference is static).
  const core::Pose X_KW = session.simulatedStudio()->withStudio([](devices::SimulatedStudio& s) { return s.truth().X_KW; });
  // (Within the tracker's noise: a few hundredths of a degree at the reference's 1.9 m.)
  EXPECT_LT((model.frame("K")->translation() - X_KW.inverse().translation()).norm(), 5.0);

  // The drawn links are the collision model's at the drawn posture, and F ends the chain.
  const auto state = session.latestRobotState();
  ASSERT_TRUE(state);
  const std::vector<core::Capsule>& links = model.robotLinks();
  EXPECT_EQ(links.front().name, "base");
  EXPECT_NEAR(links.front().radius_mm, 53.5, 1e-9);
  EXPECT_NEAR((links.front().b_mm - links.front().a_mm).norm(), 240.5, 1e-6);
  const auto X_WF = model.frame("F");
  ASSERT_TRUE(X_WF);
  EXPECT_TRUE((model.X_WB() * model.robotJointFrames().back()).translation().isApprox(X_WF->translation(), 1e-3) ||
              state->X_BF.has_value());
  EXPECT_TRUE((*X_WF * config.X_FT).isApprox(*model.frame("T"), 1e-9));

  // A robot that is gone is no longer drawn.
  session.disconnectRobot();
  feed.devicesChanged();
  EXPECT_TRUE(model.robotLinks().empty());
  EXPECT_FALSE(model.frame("F"));
}

// body_geometry: a configured body is drawn with its geometry INI's markers (in its own frame),
// replacing the layout it had; one whose INI is bad is drawn without markers, the error naming
// the key and the file.
TEST(SceneModelUpdater, DrawsAConfiguredBodyWithItsGeometryIniMarkers) {
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  const std::filesystem::path folder = dir.path().toStdString();
  std::ofstream(folder / "crbm.ini") << "[geometry]\ncount=3\nid=7\n"
                                        "[fiducial0]\nx=0\ny=0\nz=0\n"
                                        "[fiducial1]\nx=45.5\ny=0\nz=1\n"
                                        "[fiducial2]\nx=0\ny=-30\nz=2\n";
  std::ofstream(folder / "gripper.ini") << "[geometry]\ncount=3\nid=8\n";  // no fiducial sections
  core::StudioConfig written;
  written.body_geometry = {{"crbm", "crbm.ini"}, {"gripper", "gripper.ini"}};
  core::writeStudioConfig(folder / "studio.json", written);
  const core::StudioConfig config = core::readStudioConfig(folder / "studio.json");

  DeviceSession session;
  QString error;
  ASSERT_TRUE(session.connectTracker(QStringLiteral("sim://"), &error)) << error.toStdString();
  SceneModel model;
  TrackedBody example;
  example.markers_mm = {Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(2, 2, 2), Eigen::Vector3d(3, 3, 9), Eigen::Vector3d(4, 0, 0)};
  model.setTrackedBody("crbm", example);
  model.setTrackedBody("gripper", example);
  SceneModelUpdater feed(&session, &model);
  feed.setConfig(config);
  const std::vector<Eigen::Vector3d> expected{{0, 0, 0}, {45.5, 0, 1}, {0, -30, 2}};
  // At once for the bodies already drawn (an example scene's)...
  EXPECT_EQ(model.trackedBodies().at("crbm").markers_mm, expected);
  EXPECT_TRUE(model.trackedBodies().at("gripper").markers_mm.empty());
  ASSERT_EQ(feed.bodyGeometryErrors().size(), 1u);
  EXPECT_EQ(feed.bodyGeometryErrors()[0].rfind("body_geometry.gripper: " + (folder / "gripper.ini").string() + ": ", 0), 0u)
      << feed.bodyGeometryErrors()[0];

  // ...and for the tracker's bodies once live data replaces them (the CRBM new to the scene).
  model.removeTrackedBody("crbm");
  ASSERT_TRUE(QTest::qWaitFor(
      [&] { return feed.liveBodies() && model.trackedBodies().count("crbm") && model.trackedBodies().at("crbm").visible; }, 10000))
      << "the feed did not deliver the tracker's bodies";
  EXPECT_EQ(model.trackedBodies().at("crbm").markers_mm, expected);
  ASSERT_TRUE(model.trackedBodies().count("gripper"));
  EXPECT_TRUE(model.trackedBodies().at("gripper").markers_mm.empty());
  // A body the configuration does not name keeps what it had (the tracker's reference: none here).
  ASSERT_TRUE(model.trackedBodies().count("reference"));
  EXPECT_TRUE(model.trackedBodies().at("reference").markers_mm.empty());
  // The markers are drawn where the body is: in W through the body's pose.
  const std::vector<Eigen::Vector3d> points = model.pointsInWorld(false);
  const Eigen::Vector3d tip = model.trackedBodies().at("crbm").X_WBody * expected[1];
  EXPECT_TRUE(std::any_of(points.begin(), points.end(), [&](const Eigen::Vector3d& p) { return p.isApprox(tip, 1e-9); }));
}

TEST(SceneStyle, StudioDefaultsLabelTheProjectFramesAndDefaultOthersToTheirName) {
  const SceneStyle style = SceneStyle::studioDefaults();
  for (const char* name : {"W", "B", "F", "Tc", "T", "C", "K"}) {
    EXPECT_EQ(style.frameStyle(name).label, QString::fromLatin1(name));
    EXPECT_TRUE(style.frameStyle(name).visible);
  }
  EXPECT_GT(style.frameStyle("W").axisLength_mm, style.frameStyle("Tc").axisLength_mm);
  EXPECT_EQ(style.frameStyle("J3").label, QStringLiteral("J3"));
}

}  // namespace
}  // namespace pamc::ui
