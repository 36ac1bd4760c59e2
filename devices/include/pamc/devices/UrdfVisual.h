#pragma once
// One visual of a URDF link (UrdfArm.h): a primitive or a mesh with its origin in the link, mm.

#include "pamc/core/Geometry.h"

#include <filesystem>
#include <optional>
#include <string>

namespace pamc::devices {

struct UrdfVisual {
  enum class Kind { Box, Cylinder, Sphere, Mesh };
  std::string link;               // the URDF link it belongs to
  Kind kind = Kind::Box;
  // Box: full extents (x, y, z). Cylinder: (radius, radius, length) about its z axis, centred.
  // Sphere: (radius, radius, radius). Mesh: zero. All mm.
  Eigen::Vector3d size_mm = Eigen::Vector3d::Zero();
  std::filesystem::path mesh;     // Mesh: the file, resolved against the URDF's folder
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();  // the URDF's scale (mesh units -> m)
  core::Pose X_LinkVisual = core::Pose::Identity();      // the visual's origin in its link, mm
  std::optional<Eigen::Vector4d> rgba;                  // the URDF material colour, when given
};

}  // namespace pamc::devices
