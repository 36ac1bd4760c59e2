// The whole-arm collision model: capsules sized from the DH table and Realman's diameters, exact
// distances where the geometry gives them in closed form (keep-out boxes in W and in B, the
// floor, self-collision), the straight joint path check and its first blocked fraction.
#include "pamc/core/safety/CollisionModel.h"

#include "pamc/core/Errors.h"
#include "pamc/core/StudioConfig.h"
#include "pamc/core/Units.h"

#include <gtest/gtest.h>

#include "JointSamples.h"

#include <cmath>
#include <map>
#include <random>

using namespace pamc::core;

namespace {

using pamc::testing::degrees;

const Capsule& capsuleNamed(const std::vector<Capsule>& capsules, const std::string& name) {
  for (const Capsule& c : capsules)
    if (c.name == name) return c;
  throw std::runtime_error("no capsule " + name);
}

// The studio configuration's camera mount (the lens 60 mm off the flange axis).
Pose cameraMount() { return StudioConfig{}.X_FT; }

// A posture with the upper arm rising to the elbow and the forearm level behind it: the elbow
// (-88, 0, 481) is the arm's highest point, 55 mm (the upper arm's radius) below its top.
const JointVector kElbowUp = degrees({0, 20, 70, 0, 60, 0});

SafetyLimits withBox(const KeepOutBox& box) {
  SafetyLimits limits;
  limits.keep_out.push_back(box);
  return limits;
}

// A shelf above the elbow: its underside `gap_mm` above the top of the upper arm.
KeepOutBox shelfAboveTheElbow(double gap_mm) {
  const Eigen::Vector3d elbow = rm65b().linkFrames(kElbowUp)[2].translation();
  return {"shelf", KeepOutBox::Frame::Base, {elbow.x() - 60, -100, elbow.z() + 55 + gap_mm}, {elbow.x() + 60, 100, 900}};
}

}  // namespace

TEST(CollisionModel, CapsulesFollowTheDhTableAndRealmansDiameters) {
  for (const SerialChain& chain : {rm65b(), rm75b()}) {
    const CollisionModel model(chain, SafetyLimits{}, Pose::Identity(), cameraMount());
    JointVector q = JointVector::Constant(chain.dof(), 0.0);
    for (Eigen::Index i = 0; i < q.size(); ++i) q[i] = (0.3 + 0.1 * static_cast<double>(i)) * (i % 2 ? -1.0 : 1.0);
    const std::vector<Capsule> capsules = model.linkCapsules(q);
    ASSERT_EQ(capsules.size(), 5u) << chain.name();
    const std::vector<Pose> frames = chain.linkFrames(q);
    // The RM65-B's elbow and wrist centre are the origins of frames 3 and 4; the RM75-B's
    // (an extra roll joint in each of upper arm and forearm) those of frames 3 and 5.
    const Eigen::Vector3d elbow = frames[2].translation();
    const Eigen::Vector3d wrist_centre = frames[chain.dof() == 6 ? 3 : 4].translation();
    const Pose X_BF = frames.back();

    const Capsule& base = capsuleNamed(capsules, "base");
    EXPECT_TRUE(base.a_mm.isZero(1e-9));
    EXPECT_NEAR(base.b_mm.z(), 240.5, 1e-9);
    EXPECT_DOUBLE_EQ(base.radius_mm, 53.5);  // Realman: base diameter 107 mm
    const Capsule& upper = capsuleNamed(capsules, "upper arm");
    EXPECT_TRUE(upper.a_mm.isApprox(base.b_mm, 1e-9));
    EXPECT_TRUE(upper.b_mm.isApprox(elbow, 1e-9));
    EXPECT_NEAR((upper.b_mm - upper.a_mm).norm(), 256.0, 1e-9);
    EXPECT_DOUBLE_EQ(upper.radius_mm, 55.0);
    // The forearm runs from the elbow to the J5 housing about the wrist centre, which is the
    // wrist's: its round end reaches the wrist centre.
    const Capsule& forearm = capsuleNamed(capsules, "forearm");
    EXPECT_NEAR((wrist_centre - elbow).norm(), 210.0, 1e-9);
    EXPECT_TRUE(forearm.a_mm.isApprox(elbow, 1e-9));
    EXPECT_TRUE((forearm.b_mm + forearm.radius_mm * (wrist_centre - elbow).normalized()).isApprox(wrist_centre, 1e-9));
    EXPECT_DOUBLE_EQ(forearm.radius_mm, 40.0);
    // Wrist and flange share the 144 mm from the wrist centre to the flange face, where the
    // flange's round end stops.
    const Capsule& wrist = capsuleNamed(capsules, "wrist");
    const Capsule& flange = capsuleNamed(capsules, "flange");
    EXPECT_TRUE(wrist.a_mm.isApprox(wrist_centre, 1e-9));
    EXPECT_TRUE(flange.a_mm.isApprox(wrist.b_mm, 1e-9));
    const Eigen::Vector3d flange_axis = X_BF.linear().col(2);
    EXPECT_TRUE((flange.b_mm + flange.radius_mm * flange_axis).isApprox(X_BF.translation(), 1e-9));
    EXPECT_DOUBLE_EQ(wrist.radius_mm, 40.0);
    EXPECT_DOUBLE_EQ(flange.radius_mm, 40.0);

    const PlacedBox camera = model.cameraVolume(q);
    EXPECT_TRUE(camera.X_BBox.isApprox(X_BF * cameraMount(), 1e-12));
    EXPECT_EQ(camera.min_mm, SafetyLimits{}.camera_volume_mm.min_mm);
  }
}

TEST(CollisionModel, AComfortablePostureIsClearWithTheExactDistance) {
  const StudioConfig config;
  const CollisionModel model(rm65b(), config.safety, Pose::Identity(), config.X_FT);
  // The simulated studio's resting posture. Closest: the forearm's round end (radius 40, its
  // centre 40 mm back from the wrist centre along the forearm, which J5 = 70 deg turns away from
  // the flange axis) and the camera volume's back face, 20 mm behind the flange face, itself
  // 144 mm beyond the wrist centre: 144 + 40 cos 70 - 40 - 20 mm.
  const JointVector rest = degrees({0, -20, 100, 0, 70, 0});
  const Clearance c = model.clearance(rest);
  EXPECT_NEAR(c.distance_mm, 84.0 + 40.0 * std::cos(70.0 * kRadPerDeg), 1e-4);
  EXPECT_EQ(c.between, "camera volume and forearm");
  EXPECT_GT(c.distance_mm, model.minClearanceMm());
  EXPECT_FALSE(model.checkJointPath(rest, degrees({10, -30, 90, 5, 60, -20})).has_value());
}

TEST(CollisionModel, TheElbowAgainstAKeepOutBoxInTheBaseFrame) {
  for (double gap : {60.0, 30.0, 5.0}) {
    const CollisionModel model(rm65b(), withBox(shelfAboveTheElbow(gap)), Pose::Identity(), cameraMount());
    const Clearance c = model.clearance(kElbowUp);
    EXPECT_NEAR(c.distance_mm, gap, 1e-4);
    EXPECT_EQ(c.between, "upper arm and keep-out \"shelf\"");
  }
  // Driven 30 mm into the box: the distance goes negative by the depth.
  const CollisionModel model(rm65b(), withBox(shelfAboveTheElbow(-30.0)), Pose::Identity(), cameraMount());
  const Clearance inside = model.clearance(kElbowUp);
  EXPECT_NEAR(inside.distance_mm, -30.0, 0.5);
  EXPECT_EQ(inside.between, "upper arm and keep-out \"shelf\"");
}

TEST(CollisionModel, AKeepOutBoxInTheWorldIsPlacedThroughTheBasePose) {
  // The base stands at (1000, 500, 0) in W, turned by 90 degrees about z: the same shelf as in
  // the base frame, written in W, is at the same distance.
  const Pose X_WB = makePose(Eigen::AngleAxisd(90.0 * kRadPerDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                             {1000.0, 500.0, 0.0});
  for (double gap : {30.0, 5.0}) {
    const KeepOutBox in_base = shelfAboveTheElbow(gap);
    const Eigen::Vector3d a = X_WB * in_base.min_mm, b = X_WB * in_base.max_mm;
    const KeepOutBox in_world{"shelf", KeepOutBox::Frame::World, a.cwiseMin(b), a.cwiseMax(b)};
    const CollisionModel model(rm65b(), withBox(in_world), X_WB, cameraMount());
    const Clearance c = model.clearance(kElbowUp);
    EXPECT_NEAR(c.distance_mm, gap, 1e-4);
    EXPECT_EQ(c.between, "upper arm and keep-out \"shelf\"");
    const std::vector<PlacedBox> boxes = model.keepOutBoxes();
    ASSERT_EQ(boxes.size(), 1u);
    EXPECT_TRUE(boxes[0].X_BBox.isApprox(X_WB.inverse(), 1e-12));
  }
  // The same coordinates read as a base-frame box are somewhere else entirely.
  const Eigen::Vector3d a = X_WB * shelfAboveTheElbow(5.0).min_mm, b = X_WB * shelfAboveTheElbow(5.0).max_mm;
  const KeepOutBox misread{"shelf", KeepOutBox::Frame::Base, a.cwiseMin(b), a.cwiseMax(b)};
  EXPECT_GT(CollisionModel(rm65b(), withBox(misread), X_WB, cameraMount()).clearance(kElbowUp).distance_mm, 80.0);
}

TEST(CollisionModel, TheCameraVolumeAgainstTheFloor) {
  // A posture that brings the camera volume low; find how low it reaches with the floor far
  // away, and check that no link comes as low.
  const JointVector down = degrees({0, 60, 60, 0, 60, 0});
  SafetyLimits far;
  far.floor_z_mm = -2000.0;
  const CollisionModel probe(rm65b(), far, Pose::Identity(), cameraMount());
  const PlacedBox camera = probe.cameraVolume(down);
  double camera_bottom = 1e9;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner((c & 1) ? camera.max_mm.x() : camera.min_mm.x(), (c & 2) ? camera.max_mm.y() : camera.min_mm.y(),
                                 (c & 4) ? camera.max_mm.z() : camera.min_mm.z());
    camera_bottom = std::min(camera_bottom, (camera.X_BBox * corner).z());
  }
  for (const Capsule& link : probe.linkCapsules(down)) {
    if (link.name == "base") continue;  // it stands on the floor, exempt
    ASSERT_GT(std::min(link.a_mm.z(), link.b_mm.z()) - link.radius_mm, camera_bottom + 30.0) << link.name;
  }

  for (double gap : {40.0, 15.0, -10.0}) {
    SafetyLimits limits;
    limits.floor_z_mm = camera_bottom - gap;
    const Clearance c = CollisionModel(rm65b(), limits, Pose::Identity(), cameraMount()).clearance(down);
    EXPECT_NEAR(c.distance_mm, gap, 1e-9);
    EXPECT_EQ(c.between, "camera volume and floor");
  }
}

TEST(CollisionModel, SelfCollisionWhenTheArmFoldsBackOnItself) {
  // A small camera and a low floor, so that only the links can be closest.
  SafetyLimits limits;
  limits.camera_volume_mm = {{-10, -10, 0}, {10, 10, 20}};
  limits.floor_z_mm = -1000.0;
  const CollisionModel model(rm65b(), limits, Pose::Identity(), cameraMount());
  // Elbow folded to its limit: the forearm 45 degrees off the upper arm, the wrist centre
  // 210 sin 45 from the upper arm's axis, less the two radii.
  const Clearance folded = model.clearance(degrees({0, 0, 135, 0, 0, 0}));
  EXPECT_NEAR(folded.distance_mm, 210.0 * std::sin(45.0 * kRadPerDeg) - 55.0 - 40.0, 1e-9);
  EXPECT_EQ(folded.between, "wrist and upper arm");
  // Bending the wrist back as well drives the flange into the upper arm.
  const Clearance flange = model.clearance(degrees({0, 0, 135, 0, 90, 0}));
  EXPECT_LT(flange.distance_mm, 0.0);
  EXPECT_EQ(flange.between, "flange and upper arm");
  // The shoulder bent right down with the elbow folded: the flange reaches back into the base.
  const Clearance base = model.clearance(degrees({0, 90, 135, 0, 0, 0}));
  EXPECT_LT(base.distance_mm, 0.0);
  EXPECT_EQ(base.between, "flange and base");
}

TEST(CollisionModel, PathCheckFindsTheFirstBlockedFraction) {
  // J1 turns the arm a quarter turn; a pillar stands in the way.
  const JointVector from = kElbowUp;
  JointVector to = from;
  to[0] += 90.0 * kRadPerDeg;
  const KeepOutBox pillar{"pillar", KeepOutBox::Frame::Base, {-260, -420, -50}, {-180, -340, 1000}};
  const CollisionModel model(rm65b(), withBox(pillar), Pose::Identity(), cameraMount());
  EXPECT_GT(model.clearance(from).distance_mm, 50.0);

  // Where the clearance first drops below 20 mm, by brute force.
  const int samples = 4000;
  double first = -1.0;
  for (int k = 0; k <= samples && first < 0.0; ++k) {
    const double s = static_cast<double>(k) / samples;
    if (model.clearance(from + s * (to - from)).distance_mm < model.minClearanceMm()) first = s;
  }
  ASSERT_GT(first, 0.05);
  ASSERT_LT(first, 0.95);

  const std::optional<PathBlock> block = model.checkJointPath(from, to);
  ASSERT_TRUE(block.has_value());
  EXPECT_NEAR(block->fraction, first, 1.0 / samples);
  EXPECT_TRUE(block->joints.isApprox(from + block->fraction * (to - from), 1e-12));
  EXPECT_LT(block->clearance.distance_mm, 20.0);
  EXPECT_GT(block->clearance.distance_mm, 19.7);
  EXPECT_NE(block->clearance.between.find("keep-out \"pillar\""), std::string::npos);
  EXPECT_NE(block->reason.find("keep-out \"pillar\""), std::string::npos) << block->reason;
  EXPECT_NE(block->reason.find(std::to_string(static_cast<int>(std::lround(100.0 * block->fraction))) + "% of the move"),
            std::string::npos)
      << block->reason;

  // Back the other way, and without the pillar, the move is clear.
  EXPECT_FALSE(model.checkJointPath(from, from - (to - from)).has_value());
  EXPECT_FALSE(CollisionModel(rm65b(), SafetyLimits{}, Pose::Identity(), cameraMount()).checkJointPath(from, to));

  // Starting already inside the minimum clearance: moving away is allowed, moving closer is not.
  const JointVector close = from + (first + 0.02) * (to - from);
  const double close_mm = model.clearance(close).distance_mm;
  ASSERT_LT(close_mm, 20.0);
  ASSERT_GT(close_mm, 0.0);
  EXPECT_FALSE(model.checkJointPath(close, from).has_value());
  const std::optional<PathBlock> closer = model.checkJointPath(close, to);
  ASSERT_TRUE(closer.has_value());
  EXPECT_LT(closer->fraction, 0.05);
  EXPECT_LT(closer->clearance.distance_mm, close_mm);
  EXPECT_NE(closer->reason.find("closer than"), std::string::npos) << closer->reason;
}

TEST(CollisionModel, PathCheckCatchesAThinPlateBetweenTheEnds) {
  // A 2 mm plate across the sweep: both ends are well clear of it, only the postures in between
  // come near.
  JointVector from = kElbowUp, to = kElbowUp;
  from[0] = -60.0 * kRadPerDeg;
  to[0] = 60.0 * kRadPerDeg;
  const KeepOutBox plate{"plate", KeepOutBox::Frame::Base, {-800, -1, 250}, {-150, 1, 350}};
  const CollisionModel model(rm65b(), withBox(plate), Pose::Identity(), cameraMount());
  ASSERT_GT(model.clearance(from).distance_mm, 50.0);
  ASSERT_GT(model.clearance(to).distance_mm, 50.0);
  const std::optional<PathBlock> block = model.checkJointPath(from, to);
  ASSERT_TRUE(block.has_value());
  EXPECT_NE(block->clearance.between.find("plate"), std::string::npos);
  EXPECT_GT(block->fraction, 0.2);
  EXPECT_LT(block->fraction, 0.5);
}

TEST(CollisionModel, DistanceGrowsMovingAway) {
  const KeepOutBox pillar{"pillar", KeepOutBox::Frame::Base, {-260, -420, -50}, {-180, -340, 1000}};
  const CollisionModel model(rm65b(), withBox(pillar), Pose::Identity(), cameraMount());
  // Turning J1 back from 40 degrees (the camera 7 mm into the pillar) while the pillar is the
  // closest obstacle: every step gains distance.
  JointVector q = kElbowUp;
  q[0] = 40.0 * kRadPerDeg;
  Clearance previous = model.clearance(q);
  ASSERT_LT(previous.distance_mm, 0.0);
  int steps = 0;
  while (true) {
    q[0] -= 1.0 * kRadPerDeg;
    const Clearance c = model.clearance(q);
    if (c.between.find("pillar") == std::string::npos) break;
    EXPECT_GT(c.distance_mm, previous.distance_mm) << "at J1 = " << q[0] * kDegPerRad << " deg";
    previous = c;
    ++steps;
  }
  EXPECT_GE(steps, 8);
  // Moving the pillar itself away by (-10, -10, 0) mm: more distance, but no more than it moved.
  q[0] = 35.0 * kRadPerDeg;
  const Clearance near = model.clearance(q);
  ASSERT_NE(near.between.find("pillar"), std::string::npos);
  KeepOutBox moved = pillar;
  moved.min_mm += Eigen::Vector3d(-10, -10, 0);
  moved.max_mm += Eigen::Vector3d(-10, -10, 0);
  const double further = CollisionModel(rm65b(), withBox(moved), Pose::Identity(), cameraMount()).clearance(q).distance_mm;
  EXPECT_GT(further, near.distance_mm + 1.0);
  EXPECT_LE(further, near.distance_mm + std::sqrt(200.0) + 1e-6);
}

TEST(CollisionModel, TheBaseIsExemptFromWhatItStandsOnButTheArmIsNot) {
  const JointVector q = degrees({0, -20, 100, 0, 70, 0});
  const double free_mm = CollisionModel(rm65b(), SafetyLimits{}, Pose::Identity(), cameraMount()).clearance(q).distance_mm;
  // A plinth around the base's foot, and the floor at the base's own bottom: nothing changes.
  SafetyLimits plinth = withBox({"plinth", KeepOutBox::Frame::Base, {-150, -150, -50}, {150, 150, 60}});
  plinth.floor_z_mm = 0.0;
  EXPECT_NEAR(CollisionModel(rm65b(), plinth, Pose::Identity(), cameraMount()).clearance(q).distance_mm, free_mm, 1e-9);
  // A housing up to the shoulder: the upper arm, which turns there, is inside it.
  const Clearance housing = CollisionModel(rm65b(), withBox({"housing", KeepOutBox::Frame::Base, {-150, -150, -50}, {150, 150, 260}}),
                                           Pose::Identity(), cameraMount())
                                .clearance(q);
  EXPECT_LT(housing.distance_mm, 0.0);
  EXPECT_EQ(housing.between, "upper arm and keep-out \"housing\"");
}

TEST(CollisionModel, RefusesWhatItCannotModel) {
  const CollisionModel model(rm65b(), SafetyLimits{}, Pose::Identity(), cameraMount());
  EXPECT_THROW(model.clearance(degrees({0, 0, 0})), InputError);
  EXPECT_THROW(model.checkJointPath(degrees({0, 0, 0, 0, 0, 0}), degrees({0, 0, 0, 0, 0, NAN})), InputError);
  EXPECT_THROW(CollisionModel(rm65b(), withBox({"flat", KeepOutBox::Frame::Base, {0, 0, 0}, {100, 100, 0}}),
                              Pose::Identity(), cameraMount()),
               InputError);
  const SerialChain other("scara", {DhJoint{0, 0, 100, 0, -1, 1, 1}, DhJoint{200, 0, 0, 0, -1, 1, 1}});
  EXPECT_THROW(CollisionModel(other, SafetyLimits{}, Pose::Identity(), cameraMount()), InputError);
}

TEST(CollisionModel, TheClearancePointsSpanTheDistanceOnTheNamedBodies) {
  // The shelf over the elbow: the upper arm's top and the shelf's underside, straight above.
  const CollisionModel shelf(rm65b(), withBox(shelfAboveTheElbow(30.0)), Pose::Identity(), cameraMount());
  const ClearancePoints above = shelf.clearancePoints(kElbowUp);
  EXPECT_EQ(above.clearance.between, "upper arm and keep-out \"shelf\"");
  EXPECT_NEAR((above.second_mm - above.first_mm).norm(), 30.0, 1e-3);
  EXPECT_NEAR(above.second_mm.z() - above.first_mm.z(), 30.0, 1e-3);
  EXPECT_NEAR(above.second_mm.z(), shelfAboveTheElbow(30.0).min_mm.z(), 1e-3);

  // Every kind of pair over random postures (a pillar, the floor, the arm itself, the camera):
  // where the bodies are apart, the points are the clearance apart, the floor's on the floor.
  SafetyLimits limits;
  limits.keep_out.push_back({"pillar", KeepOutBox::Frame::Base, {250, -400, -300}, {450, -200, 900}});
  limits.floor_z_mm = -150.0;
  const CollisionModel model(rm65b(), limits, Pose::Identity(), cameraMount());
  std::mt19937_64 rng(11);
  std::map<std::string, int> kinds;
  for (int n = 0; n < 3000; ++n) {
    const JointVector q = pamc::testing::randomJoints(rm65b(), rng);
    const ClearancePoints p = model.clearancePoints(q);
    const Clearance c = model.clearance(q);
    ASSERT_EQ(p.clearance.between, c.between);
    ASSERT_DOUBLE_EQ(p.clearance.distance_mm, c.distance_mm);
    if (c.distance_mm <= 0.0) continue;
    const std::string kind = c.between.find("keep-out") != std::string::npos ? "box"
                             : c.between.find("floor") != std::string::npos  ? "floor"
                             : c.between.find("camera") != std::string::npos ? "camera"
                                                                              : "links";
    ++kinds[kind];
    ASSERT_NEAR((p.second_mm - p.first_mm).norm(), c.distance_mm, 1e-3) << c.between << " at n = " << n;
    if (kind == "floor") {
      ASSERT_NEAR(p.second_mm.z(), limits.floor_z_mm, 1e-9) << c.between;
    }
  }
  for (const char* kind : {"box", "floor", "camera", "links"}) EXPECT_GT(kinds[kind], 0) << kind << " never closest";
}
