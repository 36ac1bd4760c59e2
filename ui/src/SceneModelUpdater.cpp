#include "pamc/ui/SceneModelUpdater.h"

#include "pamc/core/Errors.h"
#include "pamc/devices/Robot.h"
#include "pamc/devices/Tracker.h"
#include "pamc/ui/DeviceSession.h"
#include "pamc/ui/SceneModel.h"

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace pamc::ui {
namespace {

// Encoder noise changes every state by a few thousandths of a degree; redrawing the arm for that
// shows nothing.
constexpr double kDeadbandRad = 0.01 * 3.14159265358979323846 / 180.0;

}  // namespace

SceneModelUpdater::SceneModelUpdater(DeviceSession* session, SceneModel* model, QObject* parent)
    : QObject(parent), session_(session), model_(model) {
  timer_.setTimerType(Qt::PreciseTimer);
  timer_.setInterval(kFeedIntervalMs);
  connect(&timer_, &QTimer::timeout, this, &SceneModelUpdater::tick);
  timer_.start();
}

void SceneModelUpdater::setConfig(const core::StudioConfig& config) {
  config_ = config;
  chain_ = core::robotModelByName(config_.robot_model);
  drawnJoints_.resize(0);  // redraw with the new model and mounts
  loadUrdf();
  model_->setWorkspaceBox(WorkspaceBox{config_.safety.workspace_min_mm, config_.safety.workspace_max_mm});
  model_->setKeepOutBoxes(config_.safety.keep_out);
  model_->setFloor(config_.safety.floor_z_mm);
  try {
    model_->setCameraBody(CameraBody::fromCameraVolume(config_.safety.camera_volume_mm));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pamc-studio: camera not drawn: %s\n", e.what());
    model_->setCameraBody(std::nullopt);
  }
  model_->setTrackerBody(TrackerBody::fusionTrack500());
  // The bodies' marker layouts from their geometry INIs; a body whose INI cannot be read is drawn
  // without markers rather than with a layout that is not its own.
  configuredMarkers_.clear();
  core::BodyGeometries geometries = core::readBodyGeometries(config_);
  geometryErrors_ = std::move(geometries.errors);
  for (const auto& error : geometryErrors_) std::fprintf(stderr, "pamc-studio: body markers not drawn: %s\n", error.c_str());
  for (const auto& entry : config_.body_geometry) {
    const std::string& name = entry.first;
    const auto it = geometries.bodies.find(name);
    configuredMarkers_[name] = it != geometries.bodies.end() ? it->second.fiducials_mm : std::vector<Eigen::Vector3d>{};
  }
  applyConfiguredMarkers();
}

void SceneModelUpdater::applyConfiguredMarkers() {
  for (const auto& [name, markers] : configuredMarkers_)
    if (const auto it = model_->trackedBodies().find(name); it != model_->trackedBodies().end()) {
      TrackedBody body = it->second;
      body.markers_mm = markers;
      model_->setTrackedBody(name, std::move(body));
    }
}

void SceneModelUpdater::configureMarkers(const std::string& name, TrackedBody& body) const {
  if (const auto it = configuredMarkers_.find(name); it != configuredMarkers_.end()) body.markers_mm = it->second;
}

void SceneModelUpdater::loadUrdf() {
  urdf_.reset();
  robotGeometryMessage_.clear();
  model_->setRobotVisuals({});
  if (!config_.robot_urdf || !chain_) return;
  try {
    devices::UrdfArm arm = devices::UrdfArm::load(core::configFilePath(config_, *config_.robot_urdf));
    std::vector<std::string> unreadable;
    for (const devices::UrdfVisual& v : arm.visuals()) {
      if (v.kind != devices::UrdfVisual::Kind::Mesh) continue;
      if (!devices::urdfMeshSupported(v.mesh))
        unreadable.push_back(v.mesh.string() + " (" + v.mesh.extension().string() + " meshes are not supported, only STL)");
      else if (!std::filesystem::is_regular_file(v.mesh))
        unreadable.push_back(v.mesh.string() + " (no such file)");
    }
    if (!unreadable.empty()) {
      std::string list;
      for (const std::string& u : unreadable) list += (list.empty() ? "" : ", ") + u;
      throw core::InputError(arm.file().string() + ": link mesh not drawn: " + list);
    }
    const auto warning = devices::urdfMismatch(arm, *chain_);  // throws on a joint count mismatch
    urdf_ = std::move(arm);
    if (warning) robotGeometryMessage_ = QString::fromStdString(*warning);
  } catch (const std::exception& e) {
    robotGeometryMessage_ = QString::fromUtf8(e.what()) + QStringLiteral("; the procedural arm is drawn");
  }
  if (!robotGeometryMessage_.isEmpty()) {
    std::fprintf(stderr, "pamc-studio: %s\n", robotGeometryMessage_.toUtf8().constData());
    emit robotGeometryProblem(robotGeometryMessage_);
  }
}

void SceneModelUpdater::setCollisionModel(const core::CollisionModel* collision) {
  collision_ = collision;
  drawnJoints_.resize(0);
  model_->setClearance(std::nullopt);
  if (ghostPosture_) setGhostPosture(ghostPosture_);
}

void SceneModelUpdater::setCommandedJoints(const std::optional<core::JointVector>& q) {
  commanded_ = q;
  if (ghostPosture_) return;  // the scrubbed posture has the ghost
  if (q && chain_ && q->size() == chain_->dof()) model_->setGhostFlange(chain_->forward(*q));
  else model_->setGhostFlange(std::nullopt);
}

void SceneModelUpdater::setGhostPosture(const std::optional<core::JointVector>& q) {
  const bool fits = q && chain_ && q->size() == chain_->dof() && q->allFinite();
  if (!fits) {
    ghostPosture_.reset();
    model_->setGhostArm({});
    setCommandedJoints(commanded_);
    return;
  }
  ghostPosture_ = q;
  model_->setGhostArm(collision_ ? collision_->linkCapsules(*q) : std::vector<core::Capsule>{});
  model_->setGhostFlange(chain_->forward(*q));
}

void SceneModelUpdater::tick() {
  const std::uint64_t sequence = session_->lastSequence();
  const auto state = session_->latestRobotState();
  const double stateTime = state ? state->t_s : -1.0;
  if (sequence == fedSequence_ && stateTime == fedStateTime_) return;
  update();
}

void SceneModelUpdater::update() {
  fedSequence_ = session_->lastSequence();
  std::optional<core::Pose> X_WTc;
  updateTracker(X_WTc);
  updateRobot(X_WTc);
  if (X_WTc) model_->setFrame("Tc", *X_WTc);
  if (liveBodies_ && liveRobot_ && !framedLive_) {
    framedLive_ = true;
    emit liveSceneReady();
  }
}

void SceneModelUpdater::updateTracker(std::optional<core::Pose>& X_WTc) {
  const auto frame = session_->latestFrame();
  if (!frame) return;
  SceneModel& model = *model_;
  if (!liveBodies_) {
    // The tracker's bodies replace the example's; their marker layouts stay when names match.
    std::vector<std::string> stale;
    for (const auto& [name, body] : model.trackedBodies())
      if (!frame->bodies.count(name)) stale.push_back(name);
    for (const auto& name : stale) model.removeTrackedBody(name);
    model.removeFrame("C");
    liveBodies_ = true;
  }
  const std::string& reference = config_.reference_body;
  for (const auto& [name, observation] : frame->bodies) {
    std::optional<core::Pose> X_WBody = name == reference ? (observation ? std::optional(core::Pose::Identity()) : std::nullopt)
                                                          : devices::bodyInReference(*frame, name, reference);
    if (!X_WBody) {
      model.setTrackedBodyVisible(name, false);
      continue;
    }
    const auto it = model.trackedBodies().find(name);
    TrackedBody body = it != model.trackedBodies().end() ? it->second : TrackedBody{};
    body.X_WBody = *X_WBody;
    body.visible = true;
    configureMarkers(name, body);
    model.setTrackedBody(name, std::move(body));
    if (name == config_.gripper_body) model.setFrame("C", *X_WBody);
    if (name == config_.crbm_body) X_WTc = *X_WBody;
  }
  model.setFrame("W", core::Pose::Identity());
  // The tracker itself, where the reference says it is: X_WK = X_KW^-1.
  if (const auto it = frame->bodies.find(reference); it != frame->bodies.end() && it->second)
    model.setFrame(SceneModel::kTrackerFrame, it->second->X_KBody.inverse());
}

void SceneModelUpdater::updateRobot(std::optional<core::Pose>& X_WTc) {
  const auto state = session_->latestRobotState();
  fedStateTime_ = state ? state->t_s : -1.0;
  if (!state || !chain_ || static_cast<int>(state->joints_rad.size()) != chain_->dof()) return;
  SceneModel& model = *model_;
  const core::JointVector q = Eigen::Map<const core::JointVector>(state->joints_rad.data(), chain_->dof());
  const bool moved = drawnJoints_.size() != q.size() || (q - drawnJoints_).cwiseAbs().maxCoeff() > kDeadbandRad ||
                     !(drawnX_WB_.matrix() == model.X_WB().matrix());
  if (!moved) {
    if (!X_WTc) X_WTc = model.X_WB() * drawnX_BF_ * config_.X_FTc;
  } else {
    drawnJoints_ = q;
    drawnX_WB_ = model.X_WB();
    // The controller's flange pose when it reports one, else the model's.
    drawnX_BF_ = state->X_BF.value_or(chain_->forward(q));
    std::vector<core::Pose> X_BJ{core::Pose::Identity()};
    for (const core::Pose& X_BLink : chain_->linkFrames(q)) X_BJ.push_back(X_BLink);
    model.setRobotJointFrames(std::move(X_BJ));
    model.setRobotLinks(collision_ ? collision_->linkCapsules(q) : std::vector<core::Capsule>{});
    if (urdf_) {
      const std::vector<core::Pose> X_BVisual = urdf_->visualPoses(q);
      std::vector<RobotVisual> visuals;
      visuals.reserve(X_BVisual.size());
      for (std::size_t i = 0; i < X_BVisual.size(); ++i) visuals.push_back({urdf_->visuals()[i], X_BVisual[i]});
      model.setRobotVisuals(std::move(visuals));
    }
    const core::Pose X_WF = model.X_WB() * drawnX_BF_;
    model.setFrame("F", X_WF);
    model.setFrame("T", X_WF * config_.X_FT);
    if (!X_WTc) X_WTc = X_WF * config_.X_FTc;  // predicted while the tracker does not see it
  }
  // The smallest clearance of the arm as it stands, while it moves (a planned move or
  // teleoperation driving it).
  const bool moving = state->moving || (teleopDriving_ && teleopDriving_());
  if (!moving || !collision_) model.setClearance(std::nullopt);
  else if (moved || !model.clearance()) model.setClearance(collision_->clearancePoints(q));
  liveRobot_ = true;
}

void SceneModelUpdater::devicesChanged() {
  SceneModel& model = *model_;
  if (!session_->hasRobot() && liveRobot_) {
    drawnJoints_.resize(0);
    model.clearRobot();
    model.removeFrame("F");
    model.removeFrame("T");
    model.setClearance(std::nullopt);
    liveRobot_ = false;
  }
  if (!session_->hasTracker() && liveBodies_) {
    for (const auto& [name, body] : model.trackedBodies()) model.setTrackedBodyVisible(name, false);
  }
}

}  // namespace pamc::ui
