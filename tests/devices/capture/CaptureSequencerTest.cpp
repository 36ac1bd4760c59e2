// The capture sequence on the simulated studio, stepped in simulated time (deterministic): in
// place and through planned postures, calibrated against the truth; refused when the robot moves,
// when the controller's pose comes from another model or a tool frame nobody configured (naming
// both poses), accepted when robot_tool_in_flange explains the tool; a state without a pose and a
// body never seen are errors; bodies that arrive apart, each with its own time, are used once and
// judged by their own age; a cancel or a failure mid-drive stops the robot.
#include "pamc/devices/capture/CaptureSequencer.h"

#include "pamc/core/Calibration.h"
#include "pamc/core/Deviation.h"
#include "pamc/core/Units.h"
#include "pamc/devices/sim/Scenarios.h"
#include "pamc/devices/sim/SimulatedStudio.h"

#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <random>

using namespace pamc;
using namespace pamc::devices;
using core::kDegPerRad;
using core::kRadPerDeg;

namespace {

// A controller over a SimulatedStudio that the test steps: commands go to the studio; the pose it
// reports is the studio's model flange pose, optionally times a tool frame set on "the
// controller", or from an independent model of its own, or missing.
class StudioController final : public Robot {
 public:
  explicit StudioController(SimulatedStudio& studio) : studio_(studio) {}
  std::string describe() const override { return "test controller"; }
  void start(StateHandler) override {}
  void stop() override {}
  DeviceStatus status() const override { return {}; }
  std::optional<RobotState> latestState() const override {
    RobotState s = studio_.robotState();
    const Eigen::Map<const core::JointVector> q(s.joints_rad.data(), static_cast<Eigen::Index>(s.joints_rad.size()));
    if (no_pose_) s.X_BF.reset();
    else if (own_model_) s.X_BF = own_model_->forward(q) * tool_;
    else s.X_BF = *s.X_BF * tool_;
    return s;
  }
  bool moveJoints(const std::vector<double>& q, double f) override {
    ++moves_;
    return studio_.moveJoints(q, f);
  }
  bool streamJoints(const std::vector<double>&) override { return false; }
  bool stopMotion(StopKind) override {
    ++stops_;
    studio_.stopMotion();
    return true;
  }
  void enableStreaming() override {}
  bool clearError() override { return true; }

  void reportTool(const core::Pose& X_F_tool) { tool_ = X_F_tool; }
  void reportFromModel(core::SerialChain chain) { own_model_ = std::move(chain); }
  void reportNoPose() { no_pose_ = true; }
  int moves() const { return moves_; }
  int stops() const { return stops_; }

 private:
  SimulatedStudio& studio_;
  core::Pose tool_ = core::Pose::Identity();
  std::optional<core::SerialChain> own_model_;
  bool no_pose_ = false;
  int moves_ = 0, stops_ = 0;
};

SimulatedStudioConfig quietStudio(std::uint64_t seed = 3) {
  SimulatedStudioConfig scene;
  scene.seed = seed;
  scene.tracker.occlusions_per_s = 0.0;
  scene.tracker.glitches_per_s = 0.0;
  return scene;
}

// The rm65b as another vendor's model of it: the upper arm 3 mm longer.
core::SerialChain otherModel() {
  std::vector<core::DhJoint> joints = core::robotModelByName("rm65b")->joints();
  for (core::DhJoint& j : joints)
    if (std::abs(j.a_mm) > 100.0) {
      j.a_mm += 3.0;
      break;
    }
  return core::SerialChain("rm65b (controller's own)", joints);
}

struct Rig {
  SimulatedStudio studio{quietStudio()};
  std::shared_ptr<StudioController> robot = std::make_shared<StudioController>(studio);
  core::StudioConfig config;

  // Steps the studio by 10 ms and the sequencer after it until it finishes or max_s pass;
  // `during` runs before every step (to disturb the scene).
  void run(CaptureSequencer& seq, double max_s = 60.0, const std::function<void(double)>& during = {}) {
    const double end = studio.time() + max_s;
    while (seq.running() && studio.time() < end) {
      if (during) during(studio.time());
      studio.step(0.01);
      for (const TrackerFrame& f : studio.takeFrames()) seq.addFrame(f);
      seq.step(studio.time(), robot->latestState());
    }
  }
  void settle(double s) { studio.step(s); studio.takeFrames(); }
  core::Pose truthX_WB() const { return studio.truth().X_WB; }
};

CaptureOptions inPlace(int frames = 30) {
  CaptureOptions o;
  o.body = "crbm";
  o.frames = frames;
  o.settle_s.reset();
  return o;
}

core::SampleSet crbmSet(const std::vector<core::Sample>& samples, const core::StudioConfig& config) {
  core::SampleSet set;
  set.X_FTc = config.X_FTc;
  set.samples = samples;
  return set;
}

TEST(CaptureSequencer, CapturesInPlaceAndPamcFindsTheTrueBase) {
  Rig rig;
  rig.settle(0.2);
  CaptureSequencer seq(rig.config, inPlace(30));
  seq.startHere(rig.studio.time(), *rig.robot->latestState());
  rig.run(seq);
  ASSERT_EQ(seq.phase(), CaptureSequencer::Phase::Done) << seq.failure();
  ASSERT_EQ(seq.samples().size(), 30u);
  EXPECT_EQ(rig.robot->moves(), 0);
  EXPECT_EQ(rig.robot->stops(), 0);
  const core::CalibrationResult r = core::calibrate(crbmSet(seq.samples(), rig.config), core::Method::Pamc);
  const core::Deviation d = core::deviationBetween(r.X_WB, rig.truthX_WB());
  std::printf("in place: 30 frames, PAMC base vs truth %.3f mm, %.4f deg\n", d.position_mm, d.rotation_rad * kDegPerRad);
  EXPECT_LT(d.position_mm, 1.0);
  EXPECT_LT(d.rotation_rad * kDegPerRad, 0.1);
}

TEST(CaptureSequencer, DrivesThroughPosturesSettlesCapturesAndMultiPoseFindsTheTrueBase) {
  Rig rig;
  rig.settle(0.2);
  std::mt19937_64 rng(5);
  const core::JointVector home = rig.studio.trueJoints();
  const std::vector<core::JointVector> postures = spreadPostures(rig.studio.robotModel(), home, 6, rng);
  CaptureOptions o;
  o.body = "crbm";
  o.frames = 10;
  o.average_per_pose = true;
  o.settle_s = 0.3;
  o.speed_fraction = 0.5;
  CaptureSequencer seq(rig.config, o);
  seq.startDrive(rig.robot, postures, 0, nullptr, rig.studio.time(), *rig.robot->latestState());
  EXPECT_TRUE(seq.driving());
  EXPECT_EQ(seq.phase(), CaptureSequencer::Phase::Moving);
  rig.run(seq, 120.0);
  ASSERT_EQ(seq.phase(), CaptureSequencer::Phase::Done) << seq.failure();
  ASSERT_EQ(seq.samples().size(), postures.size());
  EXPECT_EQ(rig.robot->moves(), static_cast<int>(postures.size()));
  for (std::size_t i = 0; i < postures.size(); ++i) {
    const core::Deviation d = core::deviationBetween(seq.samples()[i].X_BF, rig.studio.robotModel().forward(postures[i]));
    EXPECT_LT(d.position_mm, 0.5) << "sample " << i << " was not taken at its posture";
  }
  const core::CalibrationResult r = core::calibrate(crbmSet(seq.samples(), rig.config), core::Method::Ml);
  const core::Deviation d = core::deviationBetween(r.X_WB, rig.truthX_WB());
  std::printf("6 postures: ml base vs truth %.3f mm, %.4f deg\n", d.position_mm, d.rotation_rad * kDegPerRad);
  EXPECT_LT(d.position_mm, 2.0);
  EXPECT_LT(d.rotation_rad * kDegPerRad, 0.2);
}

TEST(CaptureSequencer, ARobotThatMovesIsRefusedInPlace) {
  Rig rig;
  rig.settle(0.2);
  std::vector<double> q(rig.studio.trueJoints().data(), rig.studio.trueJoints().data() + 6);
  q[0] += 20.0 * kRadPerDeg;
  {  // moving at the start
    ASSERT_TRUE(rig.studio.moveJoints(q, 0.2));
    rig.studio.step(0.05);
    CaptureSequencer seq(rig.config, inPlace());
    seq.startHere(rig.studio.time(), *rig.robot->latestState());
    EXPECT_EQ(seq.phase(), CaptureSequencer::Phase::Failed);
    EXPECT_NE(seq.failure().find("moving"), std::string::npos) << seq.failure();
    rig.studio.stopMotion();
  }
  {  // moved during the capture: nothing kept
    rig.settle(0.2);
    CaptureSequencer seq(rig.config, inPlace(60));
    seq.startHere(rig.studio.time(), *rig.robot->latestState());
    const double start = rig.studio.time();
    q[0] -= 10.0 * kRadPerDeg;
    bool moved = false;
    rig.run(seq, 10.0, [&](double t) {
      if (!moved && t > start + 0.05) moved = rig.studio.moveJoints(q, 0.2);
    });
    EXPECT_EQ(seq.phase(), CaptureSequencer::Phase::Failed);
    EXPECT_NE(seq.failure().find("moved during the capture"), std::string::npos) << seq.failure();
    EXPECT_TRUE(seq.samples().empty());
  }
}

TEST(CaptureSequencer, AControllerWithItsOwnModelIsRefusedNamingBothPoses) {
  Rig rig;
  rig.settle(0.2);
  rig.robot->reportFromModel(otherModel());
  CaptureSequencer seq(rig.config, inPlace());
  seq.startHere(rig.studio.time(), *rig.robot->latestState());
  rig.run(seq);
  ASSERT_EQ(seq.phase(), CaptureSequencer::Phase::Failed);
  const std::string& why = seq.failure();
  std::printf("refused: %s\n", why.c_str());
  EXPECT_NE(why.find("controller's flange pose ("), std::string::npos) << why;
  EXPECT_NE(why.find("the model's ("), std::string::npos) << why;
  EXPECT_NE(why.find(" mm"), std::string::npos) << why;
  EXPECT_NE(why.find(" deg"), std::string::npos) << why;
  EXPECT_TRUE(seq.samples().empty());
}

TEST(CaptureSequencer, AToolFrameOnTheControllerIsRefusedUnlessConfiguredThenAccepted) {
  const core::Pose X_F_tool = core::makePose(core::expSO3({0.0, 0.0, 10.0 * kRadPerDeg}), {0.0, 0.0, 35.0});
  {
    Rig rig;
    rig.settle(0.2);
    rig.robot->reportTool(X_F_tool);
    CaptureSequencer seq(rig.config, inPlace());
    seq.startHere(rig.studio.time(), *rig.robot->latestState());
    rig.run(seq);
    ASSERT_EQ(seq.phase(), CaptureSequencer::Phase::Failed);
    EXPECT_NE(seq.failure().find("robot_tool_in_flange"), std::string::npos) << seq.failure();
    EXPECT_NE(seq.failure().find("controller's flange pose"), std::string::npos) << seq.failure();
  }
  Rig rig;
  rig.settle(0.2);
  rig.robot->reportTool(X_F_tool);
  rig.config.X_F_tool = X_F_tool;
  CaptureSequencer seq(rig.config, inPlace());
  seq.startHere(rig.studio.time(), *rig.robot->latestState());
  rig.run(seq);
  ASSERT_EQ(seq.phase(), CaptureSequencer::Phase::Done) << seq.failure();
  // The samples carry the flange, not the tool: the calibration comes out right.
  const core::Deviation flange =
      core::deviationBetween(seq.samples().front().X_BF, rig.studio.robotModel().forward(rig.studio.trueJoints()));
  EXPECT_LT(flange.position_mm, 0.1);
  const core::CalibrationResult r = core::calibrate(crbmSet(seq.samples(), rig.config), core::Method::Pamc);
  EXPECT_LT(core::deviationBetween(r.X_WB, rig.truthX_WB()).position_mm, 1.0);
}

TEST(CaptureSequencer, AStateWithoutAPoseIsAnError) {
  Rig rig;
  rig.settle(0.2);
  rig.robot->reportNoPose();
  CaptureSequencer seq(rig.config, inPlace());
  seq.startHere(rig.studio.time(), *rig.robot->latestState());
  rig.run(seq);
  ASSERT_EQ(seq.phase(), CaptureSequencer::Phase::Failed);
  EXPECT_NE(seq.failure().find("no flange pose"), std::string::npos) << seq.failure();
  EXPECT_TRUE(seq.samples().empty());
}

TEST(CaptureSequencer, ABodyNotSeenWithinTheTimeoutIsAnError) {
  for (const bool settle : {false, true}) {
    Rig rig;  // no GRBM mounted: the tracker never reports it
    rig.settle(0.2);
    CaptureOptions o = inPlace();
    o.body = "grbm";
    o.body_timeout_s = 1.5;
    if (settle) o.settle_s = 0.3;
    CaptureSequencer seq(rig.config, o);
    const double start = rig.studio.time();
    seq.startHere(start, *rig.robot->latestState());
    rig.run(seq, 10.0);
    ASSERT_EQ(seq.phase(), CaptureSequencer::Phase::Failed) << settle;
    EXPECT_NE(seq.failure().find("\"grbm\""), std::string::npos) << seq.failure();
    EXPECT_NEAR(rig.studio.time() - start, 1.5, 0.05) << seq.failure();
  }
}

// What IgtlTracker makes of a tracker that sends every body in its own message: one frame per
// body, that body fresh, the others carried with their own (older) times.
std::vector<TrackerFrame> apart(const TrackerFrame& frame, std::map<std::string, BodyObservation>& carried, double dt) {
  std::vector<TrackerFrame> out;
  double t = frame.t_s;
  for (const auto& [name, observation] : frame.bodies) {
    if (!observation) continue;
    TrackerFrame one;
    one.t_s = t;
    for (const auto& [other, o] : carried) one.bodies[other] = o;
    one.bodies[name] = *observation;
    one.bodies[name]->t_s.reset();
    BodyObservation keep = *observation;
    keep.t_s = t;
    carried[name] = keep;
    out.push_back(one);
    t += dt;
  }
  return out;
}

TEST(CaptureSequencer, BodiesArrivingApartAreUsedOnceAndJudgedByTheirOwnAge) {
  Rig rig;
  rig.settle(0.2);
  CaptureSequencer seq(rig.config, inPlace(20));
  seq.startHere(rig.studio.time(), *rig.robot->latestState());
  std::map<std::string, BodyObservation> carried;
  int frames_in = 0;
  while (seq.running() && rig.studio.time() < 30.0) {
    rig.studio.step(0.01);
    for (const TrackerFrame& f : rig.studio.takeFrames())
      for (const TrackerFrame& one : apart(f, carried, 0.0005)) {
        seq.addFrame(one);
        ++frames_in;
      }
    seq.step(rig.studio.time(), rig.robot->latestState());
  }
  ASSERT_EQ(seq.phase(), CaptureSequencer::Phase::Done) << seq.failure();
  ASSERT_EQ(seq.samples().size(), 20u);
  // Every sample a new observation of the body: none counted twice from the carried copies.
  for (std::size_t i = 1; i < seq.samples().size(); ++i)
    EXPECT_GT(*seq.samples()[i].time_s, *seq.samples()[i - 1].time_s) << i;
  EXPECT_GT(frames_in, 40);

  // The reference's newest observation too old for its frame: the body is never paired with it.
  CaptureOptions o = inPlace(20);
  o.body_timeout_s = 1.0;
  CaptureSequencer stale(rig.config, o);
  stale.startHere(rig.studio.time(), *rig.robot->latestState());
  std::optional<BodyObservation> old_reference;
  double old_t = 0.0;
  const double end = rig.studio.time() + 5.0;
  while (stale.running() && rig.studio.time() < end) {
    rig.studio.step(0.01);
    for (TrackerFrame f : rig.studio.takeFrames()) {
      if (!old_reference) {
        old_reference = f.bodies.at("reference");
        old_t = f.t_s;
      }
      old_reference->t_s = old_t;  // carried over from 0.15 s ago or more
      if (f.t_s - old_t < 0.15) continue;
      f.bodies["reference"] = old_reference;
      stale.addFrame(f);
    }
    stale.step(rig.studio.time(), rig.robot->latestState());
  }
  ASSERT_EQ(stale.phase(), CaptureSequencer::Phase::Failed);
  EXPECT_NE(stale.failure().find("older than 100 ms"), std::string::npos) << stale.failure();
}

TEST(CaptureSequencer, CancelAndFailureMidDriveStopTheRobot) {
  Rig rig;
  rig.settle(0.2);
  std::mt19937_64 rng(9);
  const auto postures = spreadPostures(rig.studio.robotModel(), rig.studio.trueJoints(), 3, rng);
  CaptureOptions o;
  o.body = "crbm";
  o.frames = 5;
  o.average_per_pose = true;
  o.speed_fraction = 0.1;
  {
    CaptureSequencer seq(rig.config, o);
    seq.startDrive(rig.robot, postures, 0, nullptr, rig.studio.time(), *rig.robot->latestState());
    rig.run(seq, 0.3);
    ASSERT_TRUE(rig.studio.moving());
    seq.cancel("operator");
    EXPECT_FALSE(rig.studio.moving());
    EXPECT_EQ(rig.robot->stops(), 1);
    EXPECT_EQ(seq.phase(), CaptureSequencer::Phase::Failed);
  }
  {  // the controller starts reporting another model's pose while driving: failed, stopped
    CaptureSequencer seq(rig.config, o);
    seq.startDrive(rig.robot, postures, 0, nullptr, rig.studio.time(), *rig.robot->latestState());
    const int moves = rig.robot->moves();
    rig.run(seq, 120.0, [&](double) {
      if (seq.phase() == CaptureSequencer::Phase::Settling) rig.robot->reportFromModel(otherModel());
    });
    EXPECT_EQ(seq.phase(), CaptureSequencer::Phase::Failed);
    EXPECT_NE(seq.failure().find("controller's flange pose"), std::string::npos) << seq.failure();
    EXPECT_EQ(rig.robot->stops(), 2);
    EXPECT_EQ(rig.robot->moves(), moves) << "no further move after the refusal";
  }
}

TEST(CaptureSequencer, ADriveIsNeverCommandedThroughACollision) {
  Rig rig;
  rig.settle(0.2);
  const core::JointVector here = rig.studio.trueJoints();
  std::mt19937_64 rng(2);
  const auto postures = spreadPostures(rig.studio.robotModel(), here, 2, rng);
  // A keep-out box (in the base frame) around the first posture's flange.
  core::StudioConfig config = rig.config;
  core::KeepOutBox box;
  box.name = "light stand";
  box.frame = core::KeepOutBox::Frame::Base;
  const Eigen::Vector3d p = rig.studio.robotModel().forward(postures[0]).translation();
  box.min_mm = p - Eigen::Vector3d::Constant(40.0);
  box.max_mm = p + Eigen::Vector3d::Constant(40.0);
  config.safety.keep_out = {box};
  auto collision = std::make_shared<const core::CollisionModel>(rig.studio.robotModel(), config.safety,
                                                                core::Pose::Identity(), config.X_FT);
  const auto problem = drivePathProblem(*collision, here, postures, 0);
  ASSERT_TRUE(problem);
  EXPECT_NE(problem->find("the move from the current posture to pose 1"), std::string::npos) << *problem;
  EXPECT_NE(problem->find("light stand"), std::string::npos) << *problem;
  CaptureOptions o;
  o.body = "crbm";
  CaptureSequencer seq(config, o);
  seq.startDrive(rig.robot, postures, 0, collision, rig.studio.time(), *rig.robot->latestState());
  EXPECT_EQ(seq.phase(), CaptureSequencer::Phase::Failed);
  EXPECT_EQ(rig.robot->moves(), 0);
  EXPECT_NE(seq.failure().find("light stand"), std::string::npos) << seq.failure();
}

}  // namespace
