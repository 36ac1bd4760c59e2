#pragma once
// The one place that turns device state into scene updates: the newest tracker frame (bodies
// relative to the reference W, and where the tracker K itself stands in W), the newest robot
// state (joint frames by forward kinematics, the link capsules of the collision model, the
// flange F, the camera T and the CRBM Tc; the smallest clearance while the arm moves) and the
// commanded joints of teleoperation (the ghost). The configuration's parts (workspace, keep-out
// boxes, floor, camera body, tracker body) are set with setConfig(), which also reads the
// marker layouts of body_geometry: those bodies are drawn with their INI's markers.
//
// Why it exists: the studio fed the scene from a handler that looked the robot model up by name
// (building a SerialChain) on every update and rebuilt the arm's drawing for every state. Here
// the chain is built once per configuration, postures within a display deadband are not
// redrawn, and the scene is fed on its own steady cadence (kFeedIntervalMs, a precise timer that
// pulls the session's newest data, and does nothing when nothing new arrived), so the view's
// render rate no longer depends on the session's 33 ms poll and its jitter.
//
// Usage (Studio): SceneModelUpdater feed(session, model, parent); feed.setConfig(config);
// feed.setCollisionModel(collision); connect liveSceneReady to a camera preset. GUI thread only.

#include "pamc/core/StudioConfig.h"
#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/core/safety/CollisionModel.h"

#include "pamc/devices/UrdfArm.h"

#include <QObject>
#include <QTimer>

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace pamc::ui {

class DeviceSession;
class SceneModel;
struct TrackedBody;

class SceneModelUpdater : public QObject {
  Q_OBJECT

 public:
  static constexpr int kFeedIntervalMs = 25;  // at most 40 scene updates (and renders) a second

  SceneModelUpdater(DeviceSession* session, SceneModel* model, QObject* parent = nullptr);

  // Caches the robot model (robotModelByName once, not per update) and sets the configuration's
  // parts of the scene. Redraws the robot at its next state. Reads the geometry INIs of
  // body_geometry: a configured body is drawn with its INI's markers (replacing any other
  // layout); one whose INI is missing or bad is drawn without markers, its error in
  // bodyGeometryErrors().
  void setConfig(const core::StudioConfig& config);
  // Gives the bodies already in the model the configured markers (after an example scene was
  // loaded; setConfig and the tracker feed do it themselves).
  void applyConfiguredMarkers();
  // Why body_geometry entries of the last configuration were not read (key and file named).
  const std::vector<std::string>& bodyGeometryErrors() const { return geometryErrors_; }
  const std::optional<core::SerialChain>& chain() const { return chain_; }
  // The configuration's robot_urdf, when it loaded and fits the model: the arm is drawn from its
  // visuals. A URDF that does not load, whose revolute joints do not match the model's count, or
  // that names a mesh the view cannot read (only STL) is not used: the procedural arm is drawn
  // and robotGeometryMessage() says why. A URDF whose flange strays from the model's by more
  // than a few mm is drawn with a warning there.
  const std::optional<devices::UrdfArm>& urdf() const { return urdf_; }
  const QString& robotGeometryMessage() const { return robotGeometryMessage_; }
  // The collision model the drawn links and the clearance come from (not owned; nullptr: links
  // between the joint origins, no clearance). Redraws the robot at its next state.
  void setCollisionModel(const core::CollisionModel* collision);
  // Whether the arm is being driven by the operator (teleoperation engaged or aligning): the
  // clearance is shown while it is, or while the robot reports a planned move.
  void setTeleopDriving(std::function<bool()> driving) { teleopDriving_ = std::move(driving); }
  // The commanded joints of teleoperation, drawn as the ghost flange; nullopt (or joints that do
  // not fit the model) hides it.
  void setCommandedJoints(const std::optional<core::JointVector>& q);
  // A posture to show as the ghost arm (the Takes panel's scrub): the whole arm translucent (the
  // collision model's capsules) and its flange; while it is set it takes the ghost flange's
  // place. nullopt (or joints that do not fit the model) hides it and gives the ghost back to
  // the commanded joints.
  void setGhostPosture(const std::optional<core::JointVector>& q);
  const std::optional<core::JointVector>& ghostPosture() const { return ghostPosture_; }

  // Feeds the newest device data into the model now (the feed timer does it when data is new).
  void update();
  // After devices came or went: a robot that is gone is no longer drawn, the bodies of a tracker
  // that is gone are shown as not seen.
  void devicesChanged();
  // Asks for liveSceneReady() again (the robot moved to a new calibrated place).
  void reframe() { framedLive_ = false; }

  bool liveBodies() const { return liveBodies_; }
  bool liveRobot() const { return liveRobot_; }

 signals:
  // Both devices have delivered for the first time (since the last reframe()): the example's
  // camera framing no longer fits.
  void liveSceneReady();
  // setConfig() loaded the configuration's URDF with an error or a warning (the message).
  void robotGeometryProblem(const QString& message);

 private:
  void tick();
  void loadUrdf();
  void updateTracker(std::optional<core::Pose>& X_WTc);
  void updateRobot(std::optional<core::Pose>& X_WTc);
  // A body's markers as the configuration wants them drawn (unchanged for a body it does not name).
  void configureMarkers(const std::string& name, TrackedBody& body) const;

  DeviceSession* session_;
  SceneModel* model_;
  QTimer timer_;
  core::StudioConfig config_;
  std::optional<core::SerialChain> chain_;
  std::optional<devices::UrdfArm> urdf_;
  QString robotGeometryMessage_;
  const core::CollisionModel* collision_ = nullptr;
  std::function<bool()> teleopDriving_;
  std::optional<core::JointVector> commanded_;     // teleoperation's, for the ghost flange
  std::optional<core::JointVector> ghostPosture_;  // the scrubbed take's, over it
  std::map<std::string, std::vector<Eigen::Vector3d>> configuredMarkers_;  // body_geometry's layouts (empty: unreadable)
  std::vector<std::string> geometryErrors_;

  std::uint64_t fedSequence_ = 0;   // the tracker frame last fed
  double fedStateTime_ = -1.0;      // the robot state last fed
  bool liveBodies_ = false;         // the example's bodies were replaced by the tracker's
  bool liveRobot_ = false;
  bool framedLive_ = false;
  // The robot as last drawn (joints, base, flange), for the display deadband.
  core::JointVector drawnJoints_;
  core::Pose drawnX_WB_ = core::Pose::Identity();
  core::Pose drawnX_BF_ = core::Pose::Identity();
};

}  // namespace pamc::ui
