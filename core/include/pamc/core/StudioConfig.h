#pragma once
// The studio configuration, pamc-studio/1: which robot, which tracker bodies, the mechanical
// mounts, and every safety limit. One JSON file, edited in the app or by hand; unknown keys and
// out-of-range values are rejected with their name, so a typo never silently falls back to a
// default. Units are in the key names (mm, deg, ms).

#include "pamc/core/Geometry.h"
#include "pamc/core/output/FreeD.h"
#include "pamc/core/bodies/MarkerGeometry.h"
#include "pamc/core/teleop/SafetyLimits.h"
#include "pamc/core/teleop/TeleopMapping.h"

#include <nlohmann/json_fwd.hpp>

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace pamc::core {

inline constexpr const char* kStudioFormat = "pamc-studio/1";

struct StudioConfig {
  std::string robot_model = "rm65b";       // a name robotModelByName() knows
  std::string reference_body = "reference";  // tracker body names (the simulated studio's)
  std::string gripper_body = "gripper";
  std::string crbm_body = "crbm";
  // The machined CRBM mount X_FTc (the paper's value) and the camera mount X_FT (the simulated
  // studio's: the lens 60 mm off the flange axis, looking along the flange's -y). T is optical:
  // +z looks, +x right and +y down in the image (here the image's down is the flange's +z).
  Pose X_FTc = makePose(Eigen::Matrix3d::Identity(), {0.0, 100.0, -3.5});
  Pose X_FT = makePose(expSO3({1.5707963267948966, 0.0, 0.0}), {0.0, -60.0, 40.0});
  // The body tracked on the robot for the drift watchdog, and its mount (defaults: the CRBM).
  std::optional<std::string> drift_body = std::string("crbm");
  std::optional<Pose> X_F_drift;           // nullopt: X_FTc
  TeleopMode teleop_mode = TeleopMode::Relative;
  double translation_scale = 1.0;
  SafetyLimits safety;
  // The tool frame set on the controller (robot_tool_in_flange): the pose the controller reports
  // is the model's flange pose times this, within robot_pose_tolerance (Euler angles travel in
  // 0.001 rad, and a controller may run its own calibrated model).
  Pose X_F_tool = Pose::Identity();
  PoseTolerance robot_pose_tolerance{2.0, 0.5};
  // One standard deviation of the machined CRBM mount's error (crbm_tolerance), when known.
  std::optional<PoseTolerance> crbm_tolerance;
  // outputs.freed: where and how the camera pose goes out as FreeD D1.
  FreedOutputConfig freed;
  // Paths in the file (body_geometry, robot_urdf) are kept as written, so that writing the
  // configuration back keeps them; configFilePath() resolves one against `folder` when relative.
  // body_geometry: tracker body name (any body, not only the three above) -> the path of its
  // marker geometry INI. The 3D view draws those bodies with the INI's markers.
  std::map<std::string, std::string> body_geometry;
  // A URDF the 3D view draws the arm from (robot_urdf), when given.
  std::optional<std::filesystem::path> robot_urdf;
  // The folder of the file the configuration was read from (readStudioConfig); not written.
  // Empty: relative paths resolve against the working directory.
  std::filesystem::path folder;
};

StudioConfig studioConfigFromJson(const nlohmann::json& doc, const std::string& source);
nlohmann::json studioConfigToJson(const StudioConfig& config);
StudioConfig readStudioConfig(const std::filesystem::path& path);
void writeStudioConfig(const std::filesystem::path& path, const StudioConfig& config);

// Where a file the configuration names is: the path as written, against config.folder when
// relative.
std::filesystem::path configFilePath(const StudioConfig& config, const std::filesystem::path& written);

// The marker layouts body_geometry names, read from their INI files. A file that is missing or
// bad leaves its body out and adds an error naming the key and the file
// ("body_geometry.crbm: crbm.ini: line 3: ..."), so a caller can show it and go on.
struct BodyGeometries {
  std::map<std::string, MarkerGeometry> bodies;
  std::vector<std::string> errors;
};
BodyGeometries readBodyGeometries(const StudioConfig& config);

}  // namespace pamc::core
