#pragma once
// An arm described by a URDF file (the studio configuration's robot_urdf), reduced to what the
// 3D view draws: every link's visual geometry (meshes and box/cylinder/sphere primitives) with
// its pose in the robot base for given joint angles. Qt- and VTK-free; liburdfdom stays private
// to this file's implementation.
//
// The URDF's root link is the robot base B. Its revolute (and continuous) joints on the path
// from the root to the flange, in chain order, are our joints 1..n; joints off that path and
// prismatic joints stay at zero. The flange is the last link of that path (the chain follows
// the branch holding the most revolute joints, then fixed joints to its end). URDF metres become
// millimetres here.

#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/devices/UrdfVisual.h"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace pamc::devices {

class UrdfArm {
 public:
  // Throws core::InputError naming the file: unreadable, not a URDF, or no revolute joint.
  // Mesh paths: relative ones against the URDF's folder, file:// as given, package://NAME/REST
  // as REST beside the URDF or in its parent folder (whichever exists; no ROS package lookup).
  static UrdfArm load(const std::filesystem::path& file);
  // The same from a URDF document; `file` names it in errors and anchors relative mesh paths.
  static UrdfArm parse(const std::string& xml, const std::filesystem::path& file);

  const std::filesystem::path& file() const { return file_; }
  int dof() const { return static_cast<int>(chainJoints_.size()); }
  const std::vector<std::string>& jointNames() const { return jointNames_; }
  const std::string& flangeLink() const { return flangeLink_; }
  const std::vector<UrdfVisual>& visuals() const { return visuals_; }

  // X_BLink for every link at joint angles q (dof() entries, rad), by link name order of
  // visuals: the pose of each visual, X_B_Visual = X_BLink X_LinkVisual. Throws
  // core::InputError naming the file when q has the wrong size.
  std::vector<core::Pose> visualPoses(const core::JointVector& q) const;
  core::Pose linkPose(const std::string& link, const core::JointVector& q) const;
  core::Pose flange(const core::JointVector& q) const { return linkPose(flangeLink_, q); }

 private:
  struct Joint {
    std::string name, parent, child;
    core::Pose X_ParentJoint = core::Pose::Identity();  // the joint origin, mm
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();  // unit for a revolute joint, else zero
    int index = -1;  // our joint (0-based) for a chain revolute joint, else -1
  };
  std::vector<core::Pose> linkPoses(const core::JointVector& q) const;  // by links_ order

  std::filesystem::path file_;
  std::vector<std::string> links_;     // root first, every parent before its children
  std::vector<int> parentJoint_;       // per link: index in joints_, -1 for the root
  std::vector<Joint> joints_;
  std::vector<int> chainJoints_;       // joints_ indices of our joints 1..n
  std::vector<std::string> jointNames_;
  std::string flangeLink_;
  std::vector<UrdfVisual> visuals_;
};

// Whether the URDF's flange follows the model's: the largest flange position difference over a
// few postures within the joint limits, and a warning naming the file when it exceeds
// tolerance_mm (the arm drawn would not be the one controlled), or nullopt. Throws
// core::InputError naming the file when the joint counts differ.
std::optional<std::string> urdfMismatch(const UrdfArm& arm, const core::SerialChain& chain,
                                        double tolerance_mm = 5.0, double* largest_mm = nullptr);

// Which mesh files the 3D view can read (STL); other formats fall back to the procedural link.
bool urdfMeshSupported(const std::filesystem::path& mesh);

}  // namespace pamc::devices
