#include "pamc/devices/UrdfArm.h"

#include "pamc/core/Errors.h"

#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

namespace pamc::devices {
namespace {

constexpr double kMmPerM = 1000.0;

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& what) {
  throw core::InputError(file.string() + ": " + what);
}

core::Pose toPose(const urdf::Pose& p) {
  double x = 0, y = 0, z = 0, w = 1;
  p.rotation.getQuaternion(x, y, z, w);
  const Eigen::Quaterniond quat(w, x, y, z);
  return core::makePose(quat.normalized().toRotationMatrix(),
                        Eigen::Vector3d(p.position.x, p.position.y, p.position.z) * kMmPerM);
}

bool finitePose(const core::Pose& X) { return X.matrix().allFinite(); }

std::filesystem::path resolveMesh(const std::string& uri, const std::filesystem::path& urdf) {
  const std::filesystem::path folder = urdf.parent_path();
  const std::string filePrefix = "file://", packagePrefix = "package://";
  if (uri.rfind(filePrefix, 0) == 0) return uri.substr(filePrefix.size());
  if (uri.rfind(packagePrefix, 0) == 0) {
    const std::string rest = uri.substr(packagePrefix.size());
    const auto slash = rest.find('/');
    const std::filesystem::path inPackage = slash == std::string::npos ? rest : rest.substr(slash + 1);
    for (const auto& candidate : {folder / inPackage, folder.parent_path() / inPackage})
      if (std::filesystem::exists(candidate)) return candidate.lexically_normal();
    return (folder / inPackage).lexically_normal();
  }
  const std::filesystem::path path(uri);
  return path.is_absolute() ? path : (folder / path).lexically_normal();
}

bool isRevolute(int type) { return type == urdf::Joint::REVOLUTE || type == urdf::Joint::CONTINUOUS; }

}  // namespace

UrdfArm UrdfArm::load(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file, "cannot read the URDF file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), file);
}

UrdfArm UrdfArm::parse(const std::string& xml, const std::filesystem::path& file) {
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    fail(file, std::string("not a valid URDF: ") + e.what());
  }
  if (!model || !model->getRoot()) fail(file, "not a valid URDF (liburdfdom could not parse it)");

  UrdfArm arm;
  arm.file_ = file;
  // Links root first (breadth-first), each with the joint from its parent.
  std::map<std::string, int> revoluteBelow;  // per link: revolute joints in its subtree
  std::function<int(const urdf::Link&)> countBelow = [&](const urdf::Link& link) {
    int n = 0;
    for (const auto& joint : link.child_joints) {
      const auto child = model->getLink(joint->child_link_name);
      if (!child) continue;
      n += (isRevolute(joint->type) ? 1 : 0) + countBelow(*child);
    }
    revoluteBelow[link.name] = n;
    return n;
  };
  countBelow(*model->getRoot());

  std::vector<urdf::LinkConstSharedPtr> order{model->getRoot()};
  arm.parentJoint_.push_back(-1);
  for (std::size_t i = 0; i < order.size(); ++i) {
    for (const auto& joint : order[i]->child_joints) {
      const auto child = model->getLink(joint->child_link_name);
      if (!child) continue;
      Joint j;
      j.name = joint->name;
      j.parent = order[i]->name;
      j.child = child->name;
      j.X_ParentJoint = toPose(joint->parent_to_joint_origin_transform);
      if (!finitePose(j.X_ParentJoint)) fail(file, "joint \"" + joint->name + "\": origin is not finite");
      if (isRevolute(joint->type)) {
        const Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
        if (!axis.allFinite() || axis.norm() < 1e-9)
          fail(file, "joint \"" + joint->name + "\": axis is zero or not finite");
        j.axis = axis.normalized();
      } else {
        j.axis = Eigen::Vector3d::Zero();  // fixed, prismatic (at zero), floating, planar
      }
      arm.joints_.push_back(j);
      order.push_back(child);
      arm.parentJoint_.push_back(static_cast<int>(arm.joints_.size()) - 1);
    }
  }
  for (const auto& link : order) arm.links_.push_back(link->name);

  // The chain: from the root along the branch with the most revolute joints, to its end.
  std::string at = model->getRoot()->name;
  while (true) {
    int best = -1, bestCount = -1;
    for (std::size_t k = 0; k < arm.joints_.size(); ++k) {
      const Joint& joint = arm.joints_[k];
      if (joint.parent != at) continue;
      const int count = (joint.axis.squaredNorm() > 0.0 ? 1 : 0) + revoluteBelow[joint.child];
      if (count > bestCount) best = static_cast<int>(k), bestCount = count;
    }
    if (best < 0) break;
    Joint& joint = arm.joints_[static_cast<std::size_t>(best)];
    if (joint.axis.squaredNorm() > 0.0) {
      joint.index = static_cast<int>(arm.chainJoints_.size());
      arm.chainJoints_.push_back(best);
      arm.jointNames_.push_back(joint.name);
    }
    at = joint.child;
  }
  arm.flangeLink_ = at;
  if (arm.chainJoints_.empty()) fail(file, "no revolute joint from the root link \"" + model->getRoot()->name + "\"");

  for (const auto& link : order) {
    for (const auto& visual : link->visual_array) {
      if (!visual || !visual->geometry) continue;
      UrdfVisual v;
      v.link = link->name;
      v.X_LinkVisual = toPose(visual->origin);
      if (!finitePose(v.X_LinkVisual)) fail(file, "link \"" + link->name + "\": visual origin is not finite");
      const std::string where = "link \"" + link->name + "\": visual ";
      switch (visual->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto& box = static_cast<const urdf::Box&>(*visual->geometry);
          v.kind = UrdfVisual::Kind::Box;
          v.size_mm = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z) * kMmPerM;
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& cylinder = static_cast<const urdf::Cylinder&>(*visual->geometry);
          v.kind = UrdfVisual::Kind::Cylinder;
          v.size_mm = Eigen::Vector3d(cylinder.radius, cylinder.radius, cylinder.length) * kMmPerM;
          break;
        }
        case urdf::Geometry::SPHERE: {
          const auto& sphere = static_cast<const urdf::Sphere&>(*visual->geometry);
          v.kind = UrdfVisual::Kind::Sphere;
          v.size_mm = Eigen::Vector3d::Constant(sphere.radius * kMmPerM);
          break;
        }
        case urdf::Geometry::MESH: {
          const auto& mesh = static_cast<const urdf::Mesh&>(*visual->geometry);
          v.kind = UrdfVisual::Kind::Mesh;
          if (mesh.filename.empty()) fail(file, where + "mesh without a filename");
          v.mesh = resolveMesh(mesh.filename, file);
          v.mesh_scale = Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z);
          if (!v.mesh_scale.allFinite() || v.mesh_scale.minCoeff() <= 0.0)
            fail(file, where + "mesh \"" + mesh.filename + "\": scale must be positive");
          break;
        }
        default:
          continue;
      }
      if (v.kind != UrdfVisual::Kind::Mesh && (!v.size_mm.allFinite() || v.size_mm.minCoeff() <= 0.0))
        fail(file, where + "size must be positive");
      if (visual->material)
        v.rgba = Eigen::Vector4d(visual->material->color.r, visual->material->color.g, visual->material->color.b,
                                 visual->material->color.a);
      arm.visuals_.push_back(std::move(v));
    }
  }
  return arm;
}

std::vector<core::Pose> UrdfArm::linkPoses(const core::JointVector& q) const {
  if (q.size() != dof())
    fail(file_, "the URDF has " + std::to_string(dof()) + " revolute joints, got " + std::to_string(q.size()) +
                    " joint angles");
  std::vector<core::Pose> X_BLink(links_.size(), core::Pose::Identity());
  std::map<std::string, std::size_t> indexOf;
  for (std::size_t i = 0; i < links_.size(); ++i) {
    indexOf[links_[i]] = i;
    if (parentJoint_[i] < 0) continue;
    const Joint& joint = joints_[static_cast<std::size_t>(parentJoint_[i])];
    core::Pose X = X_BLink[indexOf.at(joint.parent)] * joint.X_ParentJoint;
    if (joint.index >= 0) X = X * core::Pose(Eigen::AngleAxisd(q[joint.index], joint.axis));
    X_BLink[i] = X;
  }
  return X_BLink;
}

core::Pose UrdfArm::linkPose(const std::string& link, const core::JointVector& q) const {
  const auto it = std::find(links_.begin(), links_.end(), link);
  if (it == links_.end()) fail(file_, "no link \"" + link + "\"");
  return linkPoses(q)[static_cast<std::size_t>(it - links_.begin())];
}

std::vector<core::Pose> UrdfArm::visualPoses(const core::JointVector& q) const {
  const std::vector<core::Pose> X_BLink = linkPoses(q);
  std::vector<core::Pose> poses;
  poses.reserve(visuals_.size());
  for (const UrdfVisual& v : visuals_) {
    const auto at = static_cast<std::size_t>(std::find(links_.begin(), links_.end(), v.link) - links_.begin());
    poses.push_back(X_BLink[at] * v.X_LinkVisual);
  }
  return poses;
}

std::optional<std::string> urdfMismatch(const UrdfArm& arm, const core::SerialChain& chain, double tolerance_mm,
                                        double* largest_mm) {
  if (arm.dof() != chain.dof())
    fail(arm.file(), "the URDF has " + std::to_string(arm.dof()) + " revolute joints from base to flange, the robot model " +
                         chain.name() + " has " + std::to_string(chain.dof()));
  // The zero posture and three spread within the joint limits.
  double largest = 0.0;
  for (const double fraction : {0.0, 0.4, -0.3, 0.6}) {
    core::JointVector q(chain.dof());
    for (int i = 0; i < chain.dof(); ++i) {
      const core::DhJoint& j = chain.joints()[static_cast<std::size_t>(i)];
      const double sign = i % 2 == 0 ? 1.0 : -1.0;
      q[i] = std::clamp(sign * fraction * std::min(std::abs(j.min_rad), std::abs(j.max_rad)), j.min_rad, j.max_rad);
    }
    largest = std::max(largest, (arm.flange(q).translation() - chain.forward(q).translation()).norm());
  }
  if (largest_mm) *largest_mm = largest;
  if (largest <= tolerance_mm) return std::nullopt;
  char figure[32];
  std::snprintf(figure, sizeof figure, "%.1f", largest);
  return arm.file().string() + ": the URDF's flange (link \"" + arm.flangeLink() + "\") is up to " + figure +
         " mm from the robot model " + chain.name() + "'s: the arm drawn is not the one controlled";
}

bool urdfMeshSupported(const std::filesystem::path& mesh) {
  std::string ext = mesh.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".stl";
}

}  // namespace pamc::devices
