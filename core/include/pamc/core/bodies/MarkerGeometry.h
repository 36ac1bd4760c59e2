#pragma once
// A rigid body's marker layout as the tracker's geometry INI file describes it (devices.md):
//
//   [geometry]            ; sections in any order, ';' starts a comment
//   count=4               ; 3 to 6 fiducials
//   id=1100
//   [fiducial0]
//   x=0.0                 ; mm, in the body frame (for a CRBM: its mechanical frame)
//   ...
//
// Unknown sections and keys are ignored (tools add [pivot]); a bad value, a duplicate key, a
// missing fiducial or a layout that cannot define a frame is rejected with an InputError that
// names the source and the line. Writers produce a file the reader, and the vendor's tools, read.

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <vector>

namespace pamc::core {

struct MarkerGeometry {
  int id = 0;
  std::vector<Eigen::Vector3d> fiducials_mm;  // in the body frame
};

MarkerGeometry parseGeometryIni(const std::string& text, const std::string& source);
MarkerGeometry readGeometryIni(const std::filesystem::path& path);
std::string geometryIniText(const MarkerGeometry& geometry);
// Atomic (temporary file, then rename). Throws InputError when the geometry is invalid.
void writeGeometryIni(const std::filesystem::path& path, const MarkerGeometry& geometry);

// Why the layout cannot serve as a tracked body (count outside 3-6, non-finite, two markers closer
// than 1 mm, all markers on one line), or an empty string when it can.
std::string geometryDefect(const MarkerGeometry& geometry);

}  // namespace pamc::core
