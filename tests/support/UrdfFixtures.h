#pragma once
// Test URDFs written from a SerialChain's modified DH table, so their flange follows the model's
// (or, with a d1 error, does not), and a tiny ASCII STL. Header-only, for the devices and UI tests.

#include "pamc/core/kinematics/SerialChain.h"

#include <Eigen/Geometry>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace pamc::test {

// Link i on link i-1 is RotX(alpha) TransX(a) RotZ(offset) TransZ(d), then RotZ(q) about z: the
// URDF origin is xyz = (a, -sin(alpha) d, cos(alpha) d) m and rpy of RotX(alpha) RotZ(offset).
// link1_visual is the first link's visual element (a mesh for the tests that need one).
inline std::string urdfFromChain(const core::SerialChain& chain, double d1ErrorMm = 0.0,
                                 const std::string& link1Visual = "") {
  std::ostringstream x;
  x.precision(12);
  x << "<?xml version=\"1.0\"?>\n<robot name=\"" << chain.name() << "\">\n";
  x << "  <link name=\"base_link\"><visual><origin xyz=\"0 0 0.05\"/><geometry><cylinder radius=\"0.08\" "
       "length=\"0.1\"/></geometry></visual></link>\n";
  for (int i = 0; i < chain.dof(); ++i) {
    const core::DhJoint& j = chain.joints()[static_cast<std::size_t>(i)];
    const double d = j.d_mm + (i == 0 ? d1ErrorMm : 0.0);
    const Eigen::Matrix3d R =
        (Eigen::AngleAxisd(j.alpha_rad, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(j.offset_rad, Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    const Eigen::Vector3d ypr = R.eulerAngles(2, 1, 0);  // R = Rz(yaw) Ry(pitch) Rx(roll)
    const Eigen::Vector3d xyz(j.a_mm, -std::sin(j.alpha_rad) * d, std::cos(j.alpha_rad) * d);
    const std::string parent = i == 0 ? "base_link" : "link" + std::to_string(i);
    const std::string child = "link" + std::to_string(i + 1);
    x << "  <link name=\"" << child << "\">";
    if (i == 0 && !link1Visual.empty()) x << link1Visual;
    else if (i == chain.dof() - 1) x << "<visual><geometry><sphere radius=\"0.03\"/></geometry></visual>";
    else x << "<visual><origin xyz=\"0.01 0 0\"/><geometry><box size=\"0.06 0.05 0.04\"/></geometry></visual>";
    x << "</link>\n";
    x << "  <joint name=\"joint" << i + 1 << "\" type=\"revolute\"><parent link=\"" << parent << "\"/><child link=\""
      << child << "\"/><origin xyz=\"" << xyz.x() / 1000.0 << " " << xyz.y() / 1000.0 << " " << xyz.z() / 1000.0
      << "\" rpy=\"" << ypr[2] << " " << ypr[1] << " " << ypr[0] << "\"/><axis xyz=\"0 0 1\"/><limit lower=\""
      << j.min_rad << "\" upper=\"" << j.max_rad << "\" effort=\"10\" velocity=\"3\"/></joint>\n";
  }
  x << "</robot>\n";
  return x.str();
}

// A tetrahedron, 10 mm (0.01 in STL units read as metres with scale 1) on a side's legs.
inline std::string tinyAsciiStl() {
  return "solid tiny\n"
         " facet normal 0 0 -1\n  outer loop\n   vertex 0 0 0\n   vertex 0.01 0 0\n   vertex 0 0.01 0\n  endloop\n endfacet\n"
         " facet normal 0 -1 0\n  outer loop\n   vertex 0 0 0\n   vertex 0 0 0.01\n   vertex 0.01 0 0\n  endloop\n endfacet\n"
         " facet normal -1 0 0\n  outer loop\n   vertex 0 0 0\n   vertex 0 0.01 0\n   vertex 0 0 0.01\n  endloop\n endfacet\n"
         " facet normal 1 1 1\n  outer loop\n   vertex 0.01 0 0\n   vertex 0 0 0.01\n   vertex 0 0.01 0\n  endloop\n endfacet\n"
         "endsolid tiny\n";
}

inline void writeText(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

}  // namespace pamc::test
