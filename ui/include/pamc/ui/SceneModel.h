#pragma once
// What the 3D scene shows, as core data only: frames posed in the tracker reference W, the
// robot's joint frames, tracked bodies with their markers, the workspace box, the keep-out boxes
// of the configuration, the arm's smallest clearance, the ghost of a commanded flange pose, the
// floor, the camera with its frustum and the tracker with its measurement volume. How it looks (colours, labels, visibility) is SceneStyle's business, and
// drawing it is SceneView's: the model knows nothing of VTK or of widgets.
//
// Usage: fill it from devices or files with the setters (millimetres, X_AB naming), give it to a
// SceneView. Every setter emits changed(part); views coalesce those into one redraw per frame,
// so feeding it at tracker rate is fine. Lives on the GUI thread: device threads hand their data
// over (queued signal) before it reaches the model.
//
// Robot, workspace and ghost are expressed in the robot base B and placed in W through the frame
// named "B" (identity while B is unknown), so a new calibration X_WB moves them all at once.
// Keep-out boxes stay in the frame they were given in: a box in W stays put, a box in B moves
// with the base.

#include "pamc/core/Geometry.h"
#include "pamc/core/safety/CollisionModel.h"
#include "pamc/core/teleop/SafetyLimits.h"
#include "pamc/devices/UrdfVisual.h"

#include <QObject>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace pamc::ui {

enum class ScenePart { Frames, Robot, Bodies, Workspace, Ghost, PlannedPoses, KeepOut, Clearance, Floor, Devices };

struct TrackedBody {
  core::Pose X_WBody = core::Pose::Identity();
  std::vector<Eigen::Vector3d> markers_mm;  // marker centres in the body's own frame
  bool visible = true;                      // false: known to the tracker, not seen just now
};

// The camera drawn at frame "T" (frames-and-formats.md: +z the optical axis, +x right, +y down):
// its body, a box in T (the collision model's camera volume, safety.camera_volume_mm, so what is
// drawn is what the arm keeps clear), and its view frustum from T's origin along +z.
struct CameraBody {
  Eigen::Vector3d body_min_T_mm{-60.0, -60.0, -40.0};
  Eigen::Vector3d body_max_T_mm{60.0, 60.0, 160.0};
  double horizontalFov_rad = 1.0;  // full angles
  double verticalFov_rad = 0.8;
  double frustumDepth_mm = 250.0;  // how far the frustum is drawn

  // The body as the collision model's camera volume (safety.camera_volume_mm, in T).
  static CameraBody fromCameraVolume(const core::LocalBox& volume_T);
};

// The tracker drawn at frame "K" (the tracker camera frame, frames-and-formats.md): its housing,
// a box in K, and its measurement volume, a truncated pyramid along K's +z from near to far
// with the given full opening angles.
struct TrackerBody {
  Eigen::Vector3d housing_min_K_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d housing_max_K_mm = Eigen::Vector3d::Zero();
  double near_mm = 0.0, far_mm = 0.0;
  double horizontalAngle_rad = 0.0, verticalAngle_rad = 0.0;

  static TrackerBody fusionTrack500();
};

// An axis-aligned box in the robot base B.
struct WorkspaceBox {
  Eigen::Vector3d min_B_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_B_mm = Eigen::Vector3d::Zero();
};

// One visual of the arm's URDF (robot_urdf) posed in the robot base B.
struct RobotVisual {
  devices::UrdfVisual visual;
  core::Pose X_BVisual = core::Pose::Identity();
};

class SceneModel : public QObject {
  Q_OBJECT

 public:
  // The frame that places the robot, the workspace and the ghost in W.
  static constexpr const char* kBaseFrame = "B";
  // The frame of the tracker camera, where the tracker body is drawn.
  static constexpr const char* kTrackerFrame = "K";

  explicit SceneModel(QObject* parent = nullptr);

  // A named frame (W, B, F, Tc, T, C or any other) posed in W. Throws std::invalid_argument
  // naming the frame for an empty name or a pose with a non-finite entry.
  void setFrame(const std::string& name, const core::Pose& X_WFrame);
  void removeFrame(const std::string& name);
  std::optional<core::Pose> frame(const std::string& name) const;
  const std::map<std::string, core::Pose>& frames() const { return frames_; }

  // The robot's joint frames X_BJ in base, from the base to the flange (forward kinematics).
  // It is drawn as links between consecutive joint origins. Throws on a non-finite pose.
  void setRobotJointFrames(std::vector<core::Pose> X_BJ);
  void clearRobot();
  const std::vector<core::Pose>& robotJointFrames() const { return robotJointFrames_; }
  // The arm's links as solid capsules in B (core::CollisionModel::linkCapsules, so the drawn arm
  // is the collision model's). Empty: the view draws links of its style's radius between the
  // joint origins. Throws on a non-finite end or a radius that is not positive. clearRobot()
  // clears them too.
  void setRobotLinks(std::vector<core::Capsule> links_B);
  const std::vector<core::Capsule>& robotLinks() const { return robotLinks_; }
  // The arm drawn from its URDF's visuals instead (meshes and primitives posed in B). Empty: the
  // procedural links above. Throws std::invalid_argument naming the link on a non-finite pose.
  // clearRobot() clears them too.
  void setRobotVisuals(std::vector<RobotVisual> visuals_B);
  const std::vector<RobotVisual>& robotVisuals() const { return robotVisuals_; }

  void setTrackedBody(const std::string& name, TrackedBody body);
  void setTrackedBodyVisible(const std::string& name, bool visible);  // no-op for unknown names
  void removeTrackedBody(const std::string& name);
  const std::map<std::string, TrackedBody>& trackedBodies() const { return bodies_; }

  // Throws std::invalid_argument when a corner is non-finite or min exceeds max on an axis.
  void setWorkspaceBox(std::optional<WorkspaceBox> box);
  const std::optional<WorkspaceBox>& workspaceBox() const { return workspace_; }

  // The configuration's keep-out boxes (safety.keep_out), each in W or B as given. Throws
  // std::invalid_argument naming the box when a corner is non-finite or min exceeds max.
  void setKeepOutBoxes(std::vector<core::KeepOutBox> boxes);
  const std::vector<core::KeepOutBox>& keepOutBoxes() const { return keepOut_; }
  // Where a keep-out box's corners are in W (a box in B through frame "B").
  std::vector<Eigen::Vector3d> keepOutCornersInWorld(const core::KeepOutBox& box) const;

  // The floor, the plane z = floor_z_B_mm in B (safety.floor_z_mm), drawn as a metric grid;
  // nullopt hides it. Throws on a non-finite height.
  void setFloor(std::optional<double> floor_z_B_mm);
  const std::optional<double>& floor() const { return floor_; }

  // The camera at frame "T" and the tracker at frame "K" (each drawn only while its frame is
  // known); nullopt hides them. Throw on a non-finite or empty geometry.
  void setCameraBody(std::optional<CameraBody> camera);
  const std::optional<CameraBody>& cameraBody() const { return camera_; }
  void setTrackerBody(std::optional<TrackerBody> tracker);
  const std::optional<TrackerBody>& trackerBody() const { return tracker_; }

  // The arm's smallest clearance while it moves, its two closest points in B (drawn as a line
  // between them with the distance and the pair named); nullopt hides it.
  void setClearance(std::optional<core::ClearancePoints> clearance);
  const std::optional<core::ClearancePoints>& clearance() const { return clearance_; }

  // The commanded flange pose X_BF_cmd, shown as a translucent ghost; nullopt hides it.
  void setGhostFlange(std::optional<core::Pose> X_BF_cmd);
  const std::optional<core::Pose>& ghostFlange() const { return ghost_; }
  // The whole arm at another posture than the robot's (a take's, scrubbed on the Takes panel's
  // timeline): the collision model's link capsules in B, drawn translucent in the ghost's
  // colour; empty hides it. Throws like setRobotLinks().
  void setGhostArm(std::vector<core::Capsule> links_B);
  const std::vector<core::Capsule>& ghostArm() const { return ghostArm_; }

  // The flange poses X_BF planned for a multi-pose calibration, drawn as small ghost axes; the
  // pose at index `current` (the one being driven to or captured, -1 none) is highlighted.
  void setPlannedPoses(std::vector<core::Pose> X_BF, int current = -1);
  const std::vector<core::Pose>& plannedPoses() const { return planned_; }
  int currentPlannedPose() const { return plannedCurrent_; }

  // frame("B"), or identity while the robot base is not placed.
  core::Pose X_WB() const;

  // Everything the scene contains, in W: frame origins, joints, link ends, the camera body,
  // markers, the ghost and, unless excluded as context, the workspace and keep-out box corners
  // and the tracker (frame K and its housing, usually metres off). Empty when the model is
  // empty. Used to frame the camera.
  std::vector<Eigen::Vector3d> pointsInWorld(bool includeWorkspace = true) const;

 signals:
  void changed(pamc::ui::ScenePart part);

 private:
  std::map<std::string, core::Pose> frames_;
  std::vector<core::Pose> robotJointFrames_;
  std::vector<core::Capsule> robotLinks_;
  std::vector<RobotVisual> robotVisuals_;
  std::optional<double> floor_;
  std::optional<CameraBody> camera_;
  std::optional<TrackerBody> tracker_;
  std::map<std::string, TrackedBody> bodies_;
  std::optional<WorkspaceBox> workspace_;
  std::vector<core::KeepOutBox> keepOut_;
  std::optional<core::ClearancePoints> clearance_;
  std::optional<core::Pose> ghost_;
  std::vector<core::Capsule> ghostArm_;
  std::vector<core::Pose> planned_;
  int plannedCurrent_ = -1;
};

}  // namespace pamc::ui
