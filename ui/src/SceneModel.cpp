#include "pamc/ui/SceneModel.h"

#include <cmath>
#include <stdexcept>

namespace pamc::ui {
namespace {

void requireFinite(const core::Pose& X, const std::string& what) {
  if (!X.matrix().allFinite()) throw std::invalid_argument(what + ": pose has a non-finite entry");
}

void requireBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const std::string& what) {
  if (!lo.allFinite() || !hi.allFinite()) throw std::invalid_argument(what + ": non-finite corner");
  for (int axis = 0; axis < 3; ++axis)
    if (!(lo[axis] < hi[axis]))
      throw std::invalid_argument(what + ": empty on axis " + std::string(1, "xyz"[axis]) + " (" +
                                  std::to_string(lo[axis]) + " to " + std::to_string(hi[axis]) + " mm)");
}

void requireAngle(double angle_rad, const std::string& what) {
  if (!(angle_rad > 0.0 && angle_rad < 3.1)) throw std::invalid_argument(what + ": opening angle outside (0, 3.1) rad");
}

}  // namespace

// Housing: Atracsys, fusionTrack 500 user manual v4.5.2 (2020), Figure 3.2 (front view): 530 mm
// wide and 80 mm high; section 7.2: the origin of the tracker's frame is the optical centre of
// the left camera, x along the bar towards the right camera, z out of the front. The depth
// (100 mm behind the lenses) and where the left camera sits in the bar (15 mm from its end) are
// not given there: assumed.
// Measurement volume: Atracsys publishes it as a pyramid-shaped volume in front of the bar; its
// figures could not be found through this project's reference search (nor are they in
// shared/design/devices.md), so the one drawn here is ASSUMED, not the vendor's: 0.5 m to 2.4 m
// along +z, 75 degrees by 60 degrees, centred between the cameras. Replace these numbers with
// the datasheet's once it is at hand.
CameraBody CameraBody::fromCameraVolume(const core::LocalBox& volume_T) {
  CameraBody camera;
  camera.body_min_T_mm = volume_T.min_mm;
  camera.body_max_T_mm = volume_T.max_mm;
  return camera;
}

TrackerBody TrackerBody::fusionTrack500() {
  TrackerBody t;
  t.housing_min_K_mm = Eigen::Vector3d(-15.0, -40.0, -100.0);
  t.housing_max_K_mm = Eigen::Vector3d(515.0, 40.0, 0.0);
  t.near_mm = 500.0;
  t.far_mm = 2400.0;
  t.horizontalAngle_rad = 75.0 * 3.14159265358979323846 / 180.0;
  t.verticalAngle_rad = 60.0 * 3.14159265358979323846 / 180.0;
  return t;
}

SceneModel::SceneModel(QObject* parent) : QObject(parent) {}

void SceneModel::setFrame(const std::string& name, const core::Pose& X_WFrame) {
  if (name.empty()) throw std::invalid_argument("scene frame: empty name");
  requireFinite(X_WFrame, "scene frame '" + name + "'");
  frames_[name] = X_WFrame;
  emit changed(ScenePart::Frames);
  // Everything in B moves with it.
  if (name == kBaseFrame) {
    emit changed(ScenePart::Robot);
    emit changed(ScenePart::Workspace);
    emit changed(ScenePart::Ghost);
    emit changed(ScenePart::PlannedPoses);
    emit changed(ScenePart::KeepOut);
    emit changed(ScenePart::Floor);
  }
}

void SceneModel::removeFrame(const std::string& name) {
  if (frames_.erase(name) == 0) return;
  emit changed(ScenePart::Frames);
  if (name == kBaseFrame) {
    emit changed(ScenePart::Robot);
    emit changed(ScenePart::Workspace);
    emit changed(ScenePart::Ghost);
    emit changed(ScenePart::PlannedPoses);
    emit changed(ScenePart::KeepOut);
    emit changed(ScenePart::Floor);
  }
}

std::optional<core::Pose> SceneModel::frame(const std::string& name) const {
  const auto it = frames_.find(name);
  if (it == frames_.end()) return std::nullopt;
  return it->second;
}

void SceneModel::setRobotJointFrames(std::vector<core::Pose> X_BJ) {
  for (std::size_t i = 0; i < X_BJ.size(); ++i)
    requireFinite(X_BJ[i], "robot joint frame " + std::to_string(i));
  robotJointFrames_ = std::move(X_BJ);
  emit changed(ScenePart::Robot);
}

void SceneModel::clearRobot() {
  if (robotJointFrames_.empty() && robotLinks_.empty() && robotVisuals_.empty()) return;
  robotJointFrames_.clear();
  robotLinks_.clear();
  robotVisuals_.clear();
  emit changed(ScenePart::Robot);
}

namespace {

void requireDrawable(const std::vector<core::Capsule>& links, const char* whose) {
  for (const core::Capsule& link : links) {
    const std::string what = std::string(whose) + " link \"" + link.name + "\"";
    if (!link.a_mm.allFinite() || !link.b_mm.allFinite()) throw std::invalid_argument(what + ": non-finite end");
    if (!(link.radius_mm > 0.0) || !std::isfinite(link.radius_mm))
      throw std::invalid_argument(what + ": radius " + std::to_string(link.radius_mm) + " mm is not positive");
  }
}

}  // namespace

void SceneModel::setRobotLinks(std::vector<core::Capsule> links_B) {
  requireDrawable(links_B, "robot");
  robotLinks_ = std::move(links_B);
  emit changed(ScenePart::Robot);
}

void SceneModel::setGhostArm(std::vector<core::Capsule> links_B) {
  requireDrawable(links_B, "ghost");
  if (links_B.empty() && ghostArm_.empty()) return;
  ghostArm_ = std::move(links_B);
  emit changed(ScenePart::Ghost);
}

void SceneModel::setRobotVisuals(std::vector<RobotVisual> visuals_B) {
  for (const RobotVisual& v : visuals_B)
    if (!v.X_BVisual.matrix().allFinite())
      throw std::invalid_argument("robot visual of link \"" + v.visual.link + "\": non-finite pose");
  if (visuals_B.empty() && robotVisuals_.empty()) return;
  robotVisuals_ = std::move(visuals_B);
  emit changed(ScenePart::Robot);
}

void SceneModel::setFloor(std::optional<double> floor_z_B_mm) {
  if (floor_z_B_mm && !std::isfinite(*floor_z_B_mm)) throw std::invalid_argument("floor: non-finite height");
  if (floor_z_B_mm == floor_) return;
  floor_ = floor_z_B_mm;
  emit changed(ScenePart::Floor);
}

void SceneModel::setCameraBody(std::optional<CameraBody> camera) {
  if (camera) {
    requireBox(camera->body_min_T_mm, camera->body_max_T_mm, "camera body");
    requireAngle(camera->horizontalFov_rad, "camera horizontal field of view");
    requireAngle(camera->verticalFov_rad, "camera vertical field of view");
    if (!(camera->frustumDepth_mm > 0.0) || !std::isfinite(camera->frustumDepth_mm))
      throw std::invalid_argument("camera frustum: depth must be a positive distance");
  }
  camera_ = camera;
  emit changed(ScenePart::Devices);
}

void SceneModel::setTrackerBody(std::optional<TrackerBody> tracker) {
  if (tracker) {
    requireBox(tracker->housing_min_K_mm, tracker->housing_max_K_mm, "tracker housing");
    requireAngle(tracker->horizontalAngle_rad, "tracker volume horizontal angle");
    requireAngle(tracker->verticalAngle_rad, "tracker volume vertical angle");
    if (!(tracker->near_mm >= 0.0 && tracker->far_mm > tracker->near_mm) || !std::isfinite(tracker->far_mm))
      throw std::invalid_argument("tracker volume: expected 0 <= near < far, got " + std::to_string(tracker->near_mm) +
                                  " to " + std::to_string(tracker->far_mm) + " mm");
  }
  tracker_ = tracker;
  emit changed(ScenePart::Devices);
}

void SceneModel::setTrackedBody(const std::string& name, TrackedBody body) {
  if (name.empty()) throw std::invalid_argument("tracked body: empty name");
  requireFinite(body.X_WBody, "tracked body '" + name + "'");
  for (std::size_t i = 0; i < body.markers_mm.size(); ++i) {
    if (!body.markers_mm[i].allFinite())
      throw std::invalid_argument("tracked body '" + name + "': marker " + std::to_string(i) +
                                  " has a non-finite coordinate");
  }
  bodies_[name] = std::move(body);
  emit changed(ScenePart::Bodies);
}

void SceneModel::setTrackedBodyVisible(const std::string& name, bool visible) {
  const auto it = bodies_.find(name);
  if (it == bodies_.end() || it->second.visible == visible) return;
  it->second.visible = visible;
  emit changed(ScenePart::Bodies);
}

void SceneModel::removeTrackedBody(const std::string& name) {
  if (bodies_.erase(name) != 0) emit changed(ScenePart::Bodies);
}

void SceneModel::setWorkspaceBox(std::optional<WorkspaceBox> box) {
  if (box) {
    if (!box->min_B_mm.allFinite() || !box->max_B_mm.allFinite())
      throw std::invalid_argument("workspace box: non-finite corner");
    for (int axis = 0; axis < 3; ++axis) {
      if (box->min_B_mm[axis] > box->max_B_mm[axis])
        throw std::invalid_argument("workspace box: min exceeds max on axis " +
                                    std::string(1, "xyz"[axis]) + " (" +
                                    std::to_string(box->min_B_mm[axis]) + " > " +
                                    std::to_string(box->max_B_mm[axis]) + " mm)");
    }
  }
  workspace_ = box;
  emit changed(ScenePart::Workspace);
}

void SceneModel::setKeepOutBoxes(std::vector<core::KeepOutBox> boxes) {
  for (const core::KeepOutBox& box : boxes) {
    const std::string what = "keep-out box \"" + box.name + "\"";
    if (!box.min_mm.allFinite() || !box.max_mm.allFinite()) throw std::invalid_argument(what + ": non-finite corner");
    for (int axis = 0; axis < 3; ++axis) {
      if (box.min_mm[axis] > box.max_mm[axis])
        throw std::invalid_argument(what + ": min exceeds max on axis " + std::string(1, "xyz"[axis]) + " (" +
                                    std::to_string(box.min_mm[axis]) + " > " + std::to_string(box.max_mm[axis]) +
                                    " mm)");
    }
  }
  keepOut_ = std::move(boxes);
  emit changed(ScenePart::KeepOut);
}

std::vector<Eigen::Vector3d> SceneModel::keepOutCornersInWorld(const core::KeepOutBox& box) const {
  const core::Pose X_WBox = box.frame == core::KeepOutBox::Frame::Base ? X_WB() : core::Pose::Identity();
  std::vector<Eigen::Vector3d> corners;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p((corner & 1) ? box.max_mm.x() : box.min_mm.x(), (corner & 2) ? box.max_mm.y() : box.min_mm.y(),
                            (corner & 4) ? box.max_mm.z() : box.min_mm.z());
    corners.push_back(X_WBox * p);
  }
  return corners;
}

void SceneModel::setClearance(std::optional<core::ClearancePoints> clearance) {
  const auto equal = [](const core::ClearancePoints& a, const core::ClearancePoints& b) {
    return a.clearance.distance_mm == b.clearance.distance_mm && a.clearance.between == b.clearance.between &&
           a.first_mm == b.first_mm && a.second_mm == b.second_mm;
  };
  const bool same = clearance.has_value() == clearance_.has_value() && (!clearance || equal(*clearance, *clearance_));
  if (same) return;
  clearance_ = std::move(clearance);
  emit changed(ScenePart::Clearance);
}

void SceneModel::setGhostFlange(std::optional<core::Pose> X_BF_cmd) {
  if (X_BF_cmd) requireFinite(*X_BF_cmd, "ghost flange");
  ghost_ = X_BF_cmd;
  emit changed(ScenePart::Ghost);
}

void SceneModel::setPlannedPoses(std::vector<core::Pose> X_BF, int current) {
  for (std::size_t i = 0; i < X_BF.size(); ++i) requireFinite(X_BF[i], "planned pose " + std::to_string(i + 1));
  planned_ = std::move(X_BF);
  plannedCurrent_ = current >= 0 && current < static_cast<int>(planned_.size()) ? current : -1;
  emit changed(ScenePart::PlannedPoses);
}

core::Pose SceneModel::X_WB() const {
  return frame(kBaseFrame).value_or(core::Pose::Identity());
}

std::vector<Eigen::Vector3d> SceneModel::pointsInWorld(bool includeWorkspace) const {
  std::vector<Eigen::Vector3d> points;
  for (const auto& [name, X_WFrame] : frames_)
    if (includeWorkspace || name != kTrackerFrame) points.push_back(X_WFrame.translation());
  const core::Pose X_WB = this->X_WB();
  for (const auto& X_BJ : robotJointFrames_) points.push_back(X_WB * X_BJ.translation());
  for (const core::Capsule& link : robotLinks_) {
    points.push_back(X_WB * link.a_mm);
    points.push_back(X_WB * link.b_mm);
  }
  for (const RobotVisual& v : robotVisuals_) points.push_back(X_WB * v.X_BVisual.translation());
  const auto boxCorners = [&points](const core::Pose& X_WBox, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    for (int corner = 0; corner < 8; ++corner)
      points.push_back(X_WBox * Eigen::Vector3d((corner & 1) ? hi.x() : lo.x(), (corner & 2) ? hi.y() : lo.y(),
                                                (corner & 4) ? hi.z() : lo.z()));
  };
  if (const auto X_WT = frame("T"); X_WT && camera_) boxCorners(*X_WT, camera_->body_min_T_mm, camera_->body_max_T_mm);
  // The tracker usually stands two metres off: context, like the workspace box.
  if (const auto X_WK = frame(kTrackerFrame); X_WK && tracker_ && includeWorkspace)
    boxCorners(*X_WK, tracker_->housing_min_K_mm, tracker_->housing_max_K_mm);
  for (const auto& [name, body] : bodies_) {
    points.push_back(body.X_WBody.translation());
    for (const auto& m : body.markers_mm) points.push_back(body.X_WBody * m);
  }
  if (workspace_ && includeWorkspace) {
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d p_B((corner & 1) ? workspace_->max_B_mm.x() : workspace_->min_B_mm.x(),
                                (corner & 2) ? workspace_->max_B_mm.y() : workspace_->min_B_mm.y(),
                                (corner & 4) ? workspace_->max_B_mm.z() : workspace_->min_B_mm.z());
      points.push_back(X_WB * p_B);
    }
  }
  if (includeWorkspace)
    for (const core::KeepOutBox& box : keepOut_)
      for (const Eigen::Vector3d& corner : keepOutCornersInWorld(box)) points.push_back(corner);
  if (ghost_) points.push_back(X_WB * ghost_->translation());
  for (const core::Capsule& link : ghostArm_) {
    points.push_back(X_WB * link.a_mm);
    points.push_back(X_WB * link.b_mm);
  }
  for (const auto& X_BF : planned_) points.push_back(X_WB * X_BF.translation());
  return points;
}

}  // namespace pamc::ui
