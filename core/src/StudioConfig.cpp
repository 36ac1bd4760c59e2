#include "pamc/core/StudioConfig.h"

#include "JsonReading.h"
#include "pamc/core/Formats.h"
#include "pamc/core/kinematics/SerialChain.h"

#include <array>
#include <cmath>
#include <set>

namespace pamc::core {
namespace {

using namespace json_reading;

struct LimitKey {
  const char* key;
  double SafetyLimits::*member;
  double min, max;  // accepted range, inclusive
};

// Every scalar safety limit, with the range a sane studio could want.
constexpr std::array kLimitKeys{
    LimitKey{"max_data_age_ms", &SafetyLimits::max_data_age_ms, 1.0, 500.0},
    LimitKey{"max_frame_jump_mm", &SafetyLimits::max_frame_jump_mm, 1.0, 500.0},
    LimitKey{"max_frame_jump_deg", &SafetyLimits::max_frame_jump_deg, 0.5, 90.0},
    LimitKey{"max_linear_speed_mm_s", &SafetyLimits::max_linear_speed_mm_s, 1.0, 2000.0},
    LimitKey{"max_angular_speed_deg_s", &SafetyLimits::max_angular_speed_deg_s, 1.0, 360.0},
    LimitKey{"joint_speed_fraction", &SafetyLimits::joint_speed_fraction, 0.01, 1.0},
    LimitKey{"max_joint_acceleration_deg_s2", &SafetyLimits::max_joint_acceleration_deg_s2, 1.0, 5000.0},
    LimitKey{"joint_limit_margin_deg", &SafetyLimits::joint_limit_margin_deg, 0.0, 45.0},
    LimitKey{"floor_z_mm", &SafetyLimits::floor_z_mm, -5000.0, 5000.0},
    LimitKey{"floor_clearance_mm", &SafetyLimits::floor_clearance_mm, 0.0, 1000.0},
    LimitKey{"singularity_slowdown_condition", &SafetyLimits::singularity_slowdown_condition, 1.0, 1e6},
    LimitKey{"singularity_stop_condition", &SafetyLimits::singularity_stop_condition, 1.0, 1e6},
    LimitKey{"drift_position_mm", &SafetyLimits::drift_position_mm, 0.1, 100.0},
    LimitKey{"drift_rotation_deg", &SafetyLimits::drift_rotation_deg, 0.01, 45.0},
    LimitKey{"drift_filter_ms", &SafetyLimits::drift_filter_ms, 1.0, 5000.0},
    LimitKey{"drift_timing_ms", &SafetyLimits::drift_timing_ms, 0.0, 500.0},
    LimitKey{"alignment_tolerance_deg", &SafetyLimits::alignment_tolerance_deg, 0.1, 90.0},
    LimitKey{"alignment_done_deg", &SafetyLimits::alignment_done_deg, 0.01, 10.0},
    LimitKey{"alignment_speed_fraction", &SafetyLimits::alignment_speed_fraction, 0.01, 1.0},
    LimitKey{"robot_ack_timeout_ms", &SafetyLimits::robot_ack_timeout_ms, 5.0, 2000.0},
    // The GUI refreshes the hold at 20 Hz or more: a shorter timeout would lapse between refreshes.
    LimitKey{"deadman_timeout_ms", &SafetyLimits::deadman_timeout_ms, 50.0, 1000.0},
    LimitKey{"reduced_speed_mm_s", &SafetyLimits::reduced_speed_mm_s, 1.0, 2000.0},
    LimitKey{"min_clearance_mm", &SafetyLimits::min_clearance_mm, 0.0, 500.0},
    LimitKey{"clearance_slowdown_mm", &SafetyLimits::clearance_slowdown_mm, 1.0, 1000.0},
};

// Accepted ranges of the pose tolerances. The controller's Euler angles travel in 0.001 rad
// (0.057 deg), so a tighter robot_pose_tolerance than 0.1 deg would fail on rounding alone.
constexpr double kRobotPoseMinMm = 0.01, kRobotPoseMaxMm = 100.0;
constexpr double kRobotPoseMinDeg = 0.1, kRobotPoseMaxDeg = 45.0;
constexpr double kCrbmMaxMm = 10.0, kCrbmMaxDeg = 10.0;

double inRange(const json& value, const std::string& where, double min, double max) {
  const double x = finiteNumber(value, where);
  if (x < min || x > max)
    reject(where, shown(value) + " is out of range [" + shown(json(min)) + ", " + shown(json(max)) + "]");
  return x;
}

Eigen::Vector3d vector3(const json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 3) reject(where, "expected [x, y, z], got " + shown(value));
  return {finiteNumber(value[0], where + "[0]"), finiteNumber(value[1], where + "[1]"),
          finiteNumber(value[2], where + "[2]")};
}

json vector3Json(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

// safety.keep_out: [{"name", "frame": "world"|"base", "min_mm", "max_mm"}, ...], names unique.
std::vector<KeepOutBox> keepOutFromJson(const json& list, const std::string& where) {
  if (!list.is_array()) reject(where, "expected a list of boxes, got " + shown(list));
  std::vector<KeepOutBox> boxes;
  std::set<std::string> names;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string at = where + "[" + std::to_string(i) + "]";
    const json& entry = list[i];
    if (!entry.is_object()) reject(at, "expected {\"name\", \"frame\", \"min_mm\", \"max_mm\"}, got " + shown(entry));
    rejectUnknownKeys(entry, {"name", "frame", "min_mm", "max_mm"}, at);
    KeepOutBox box;
    box.name = text(member(entry, "name", at), child(at, "name"));
    if (box.name.empty()) reject(child(at, "name"), "empty box name");
    if (!names.insert(box.name).second) reject(child(at, "name"), "a second keep-out box named \"" + box.name + "\"");
    const std::string frame = text(member(entry, "frame", at), child(at, "frame"));
    if (frame == "world") box.frame = KeepOutBox::Frame::World;
    else if (frame == "base") box.frame = KeepOutBox::Frame::Base;
    else reject(child(at, "frame"), "expected \"world\" or \"base\", got \"" + frame + "\"");
    box.min_mm = vector3(member(entry, "min_mm", at), child(at, "min_mm"));
    box.max_mm = vector3(member(entry, "max_mm", at), child(at, "max_mm"));
    if ((box.max_mm - box.min_mm).minCoeff() <= 0.0)
      reject(child(at, "max_mm"), shown(entry["max_mm"]) + " must exceed min_mm " + shown(entry["min_mm"]) + " on every axis");
    boxes.push_back(std::move(box));
  }
  return boxes;
}

// safety.camera_volume_mm: {"min": [x, y, z], "max": [x, y, z]} in the camera frame T.
LocalBox cameraVolumeFromJson(const json& object, const std::string& where) {
  if (!object.is_object()) reject(where, "expected {\"min\": [x, y, z], \"max\": [x, y, z]}, got " + shown(object));
  rejectUnknownKeys(object, {"min", "max"}, where);
  const LocalBox box{vector3(member(object, "min", where), child(where, "min")),
                     vector3(member(object, "max", where), child(where, "max"))};
  if ((box.max_mm - box.min_mm).minCoeff() <= 0.0)
    reject(child(where, "max"), shown(object["max"]) + " must exceed min " + shown(object["min"]) + " on every axis");
  return box;
}

// {"position_mm": x, "rotation_deg": y}, both keys required, each within its range.
PoseTolerance toleranceFromJson(const json& object, const std::string& where, double min_mm, double max_mm,
                                double min_deg, double max_deg) {
  if (!object.is_object()) reject(where, "expected {\"position_mm\": x, \"rotation_deg\": y}, got " + shown(object));
  rejectUnknownKeys(object, {"position_mm", "rotation_deg"}, where);
  return {inRange(member(object, "position_mm", where), child(where, "position_mm"), min_mm, max_mm),
          inRange(member(object, "rotation_deg", where), child(where, "rotation_deg"), min_deg, max_deg)};
}

json toleranceJson(const PoseTolerance& tolerance) {
  return {{"position_mm", tolerance.position_mm}, {"rotation_deg", tolerance.rotation_deg}};
}

int integerInRange(const json& value, const std::string& where, int min, int max) {
  if (!value.is_number_integer() && !(value.is_number_float() && std::isfinite(value.get<double>()) &&
                                      value.get<double>() == std::floor(value.get<double>())))
    reject(where, "expected a whole number, got " + shown(value));
  const double x = value.get<double>();
  if (x < min || x > max)
    reject(where, shown(value) + " is out of range [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  return static_cast<int>(x);
}

// outputs: {"freed": {"host", "port", "camera_id", "rate_hz", "studio_in_world", "delay_ms"}}.
FreedOutputConfig freedFromJson(const json& outputs, const std::string& where) {
  if (!outputs.is_object()) reject(where, "expected {\"freed\": {...}}, got " + shown(outputs));
  rejectUnknownKeys(outputs, {"freed"}, where);
  FreedOutputConfig freed;
  const auto it = outputs.find("freed");
  if (it == outputs.end()) return freed;
  const std::string at = child(where, "freed");
  if (!it->is_object()) reject(at, "expected an object, got " + shown(*it));
  rejectUnknownKeys(*it, {"host", "port", "camera_id", "rate_hz", "studio_in_world", "delay_ms"}, at);
  if (const auto h = it->find("host"); h != it->end()) {
    freed.host = text(*h, child(at, "host"));
    if (freed.host.empty()) reject(child(at, "host"), "empty host name");
  }
  if (const auto v = it->find("port"); v != it->end()) freed.port = integerInRange(*v, child(at, "port"), 1, 65535);
  if (const auto v = it->find("camera_id"); v != it->end())
    freed.camera_id = integerInRange(*v, child(at, "camera_id"), 0, 255);
  if (const auto v = it->find("rate_hz"); v != it->end()) freed.rate_hz = inRange(*v, child(at, "rate_hz"), 25.0, 100.0);
  if (const auto v = it->find("studio_in_world"); v != it->end())
    freed.X_WS = poseFromJson(*v, child(at, "studio_in_world"));
  if (const auto v = it->find("delay_ms"); v != it->end()) freed.delay_ms = inRange(*v, child(at, "delay_ms"), 0.0, 1000.0);
  return freed;
}

SafetyLimits safetyFromJson(const json& object, const std::string& where) {
  if (!object.is_object()) reject(where, "expected an object, got " + shown(object));
  std::set<std::string> known{"workspace_min_mm", "workspace_max_mm", "keep_out", "camera_volume_mm"};
  for (const LimitKey& k : kLimitKeys) known.insert(k.key);
  rejectUnknownKeys(object, known, where);
  SafetyLimits limits;
  for (const LimitKey& k : kLimitKeys)
    if (const auto it = object.find(k.key); it != object.end())
      limits.*k.member = inRange(*it, child(where, k.key), k.min, k.max);
  if (const auto it = object.find("workspace_min_mm"); it != object.end())
    limits.workspace_min_mm = vector3(*it, child(where, "workspace_min_mm"));
  if (const auto it = object.find("workspace_max_mm"); it != object.end())
    limits.workspace_max_mm = vector3(*it, child(where, "workspace_max_mm"));
  if (const auto it = object.find("keep_out"); it != object.end())
    limits.keep_out = keepOutFromJson(*it, child(where, "keep_out"));
  if (const auto it = object.find("camera_volume_mm"); it != object.end())
    limits.camera_volume_mm = cameraVolumeFromJson(*it, child(where, "camera_volume_mm"));
  if ((limits.workspace_max_mm - limits.workspace_min_mm).minCoeff() <= 0.0)
    reject(child(where, "workspace_max_mm"), "must exceed workspace_min_mm on every axis");
  if (limits.singularity_stop_condition <= limits.singularity_slowdown_condition)
    reject(child(where, "singularity_stop_condition"), "must exceed singularity_slowdown_condition");
  if (limits.alignment_done_deg >= limits.alignment_tolerance_deg)
    reject(child(where, "alignment_done_deg"), "must be below alignment_tolerance_deg");
  return limits;
}

}  // namespace

StudioConfig studioConfigFromJson(const json& doc, const std::string& source) {
  const std::string top = expectFormat(doc, kStudioFormat, source);
  rejectUnknownKeys(doc,
                    {"format", "robot_model", "bodies", "crbm_in_flange", "camera_in_flange", "drift_watch", "teleop",
                     "safety", "robot_tool_in_flange", "robot_pose_tolerance", "crbm_tolerance", "outputs",
                     "body_geometry", "robot_urdf"},
                    top);
  StudioConfig config;
  if (const auto it = doc.find("robot_model"); it != doc.end()) {
    config.robot_model = text(*it, child(top, "robot_model"));
    if (!robotModelByName(config.robot_model))
      reject(child(top, "robot_model"), "unknown robot model \"" + config.robot_model + "\" (known: rm65b, rm75b)");
  }
  if (const auto it = doc.find("bodies"); it != doc.end()) {
    const std::string where = child(top, "bodies");
    rejectUnknownKeys(*it, {"reference", "gripper", "crbm"}, where);
    for (auto [key, field] : {std::pair{"reference", &config.reference_body}, std::pair{"gripper", &config.gripper_body},
                              std::pair{"crbm", &config.crbm_body}})
      if (const auto b = it->find(key); b != it->end()) {
        *field = text(*b, child(where, key));
        if (field->empty()) reject(child(where, key), "empty body name");
      }
  }
  if (const auto it = doc.find("crbm_in_flange"); it != doc.end())
    config.X_FTc = poseFromJson(*it, child(top, "crbm_in_flange"));
  if (const auto it = doc.find("camera_in_flange"); it != doc.end())
    config.X_FT = poseFromJson(*it, child(top, "camera_in_flange"));
  if (const auto it = doc.find("drift_watch"); it != doc.end()) {
    const std::string where = child(top, "drift_watch");
    if (it->is_null()) {
      config.drift_body.reset();
    } else {
      rejectUnknownKeys(*it, {"body", "body_in_flange"}, where);
      config.drift_body = text(member(*it, "body", where), child(where, "body"));
      if (const auto m = it->find("body_in_flange"); m != it->end())
        config.X_F_drift = poseFromJson(*m, child(where, "body_in_flange"));
    }
  }
  if (const auto it = doc.find("teleop"); it != doc.end()) {
    const std::string where = child(top, "teleop");
    rejectUnknownKeys(*it, {"mode", "translation_scale"}, where);
    if (const auto m = it->find("mode"); m != it->end()) {
      const std::string mode = text(*m, child(where, "mode"));
      if (mode == "aligned") config.teleop_mode = TeleopMode::Aligned;
      else if (mode == "relative") config.teleop_mode = TeleopMode::Relative;
      else reject(child(where, "mode"), "expected \"aligned\" or \"relative\", got \"" + mode + "\"");
    }
    if (const auto s = it->find("translation_scale"); s != it->end())
      config.translation_scale = inRange(*s, child(where, "translation_scale"), 0.01, 10.0);
  }
  if (const auto it = doc.find("safety"); it != doc.end()) config.safety = safetyFromJson(*it, child(top, "safety"));
  if (const auto it = doc.find("robot_tool_in_flange"); it != doc.end())
    config.X_F_tool = poseFromJson(*it, child(top, "robot_tool_in_flange"));
  if (const auto it = doc.find("robot_pose_tolerance"); it != doc.end())
    config.robot_pose_tolerance = toleranceFromJson(*it, child(top, "robot_pose_tolerance"), kRobotPoseMinMm,
                                                    kRobotPoseMaxMm, kRobotPoseMinDeg, kRobotPoseMaxDeg);
  if (const auto it = doc.find("crbm_tolerance"); it != doc.end())
    config.crbm_tolerance = toleranceFromJson(*it, child(top, "crbm_tolerance"), 0.0, kCrbmMaxMm, 0.0, kCrbmMaxDeg);
  if (const auto it = doc.find("outputs"); it != doc.end()) config.freed = freedFromJson(*it, child(top, "outputs"));
  if (const auto it = doc.find("body_geometry"); it != doc.end()) {
    const std::string where = child(top, "body_geometry");
    if (!it->is_object()) reject(where, "expected {\"<body name>\": \"<geometry INI path>\", ...}, got " + shown(*it));
    for (const auto& [body, value] : it->items()) {
      if (body.empty()) reject(where, "empty body name");
      const std::string path = text(value, child(where, body));
      if (path.empty()) reject(child(where, body), "empty geometry INI path");
      config.body_geometry[body] = path;
    }
  }
  if (const auto it = doc.find("robot_urdf"); it != doc.end()) {
    const std::string path = text(*it, child(top, "robot_urdf"));
    if (path.empty()) reject(child(top, "robot_urdf"), "empty path");
    config.robot_urdf = path;
  }
  return config;
}

json studioConfigToJson(const StudioConfig& config) {
  json safety = json::object();
  for (const LimitKey& k : kLimitKeys) safety[k.key] = config.safety.*k.member;
  safety["workspace_min_mm"] = vector3Json(config.safety.workspace_min_mm);
  safety["workspace_max_mm"] = vector3Json(config.safety.workspace_max_mm);
  json keep_out = json::array();
  for (const KeepOutBox& box : config.safety.keep_out)
    keep_out.push_back({{"name", box.name},
                        {"frame", box.frame == KeepOutBox::Frame::World ? "world" : "base"},
                        {"min_mm", vector3Json(box.min_mm)},
                        {"max_mm", vector3Json(box.max_mm)}});
  safety["keep_out"] = keep_out;
  safety["camera_volume_mm"] = {{"min", vector3Json(config.safety.camera_volume_mm.min_mm)},
                                {"max", vector3Json(config.safety.camera_volume_mm.max_mm)}};
  json doc = {
      {"format", kStudioFormat},
      {"robot_model", config.robot_model},
      {"bodies", {{"reference", config.reference_body}, {"gripper", config.gripper_body}, {"crbm", config.crbm_body}}},
      {"crbm_in_flange", poseToJson(config.X_FTc)},
      {"camera_in_flange", poseToJson(config.X_FT)},
      {"teleop",
       {{"mode", config.teleop_mode == TeleopMode::Aligned ? "aligned" : "relative"},
        {"translation_scale", config.translation_scale}}},
      {"safety", safety},
      {"robot_tool_in_flange", poseToJson(config.X_F_tool)},
      {"robot_pose_tolerance", toleranceJson(config.robot_pose_tolerance)},
      {"outputs",
       {{"freed",
         {{"host", config.freed.host},
          {"port", config.freed.port},
          {"camera_id", config.freed.camera_id},
          {"rate_hz", config.freed.rate_hz},
          {"studio_in_world", poseToJson(config.freed.X_WS)},
          {"delay_ms", config.freed.delay_ms}}}}},
  };
  if (config.robot_urdf) doc["robot_urdf"] = config.robot_urdf->string();
  if (config.crbm_tolerance) doc["crbm_tolerance"] = toleranceJson(*config.crbm_tolerance);
  if (!config.body_geometry.empty()) doc["body_geometry"] = config.body_geometry;
  if (config.drift_body) {
    json watch = {{"body", *config.drift_body}};
    if (config.X_F_drift) watch["body_in_flange"] = poseToJson(*config.X_F_drift);
    doc["drift_watch"] = watch;
  } else {
    doc["drift_watch"] = nullptr;
  }
  return doc;
}

StudioConfig readStudioConfig(const std::filesystem::path& path) {
  StudioConfig config = studioConfigFromJson(readJsonFile(path), path.string());
  config.folder = path.parent_path();
  return config;
}

void writeStudioConfig(const std::filesystem::path& path, const StudioConfig& config) {
  writeFileAtomically(path, studioConfigToJson(config).dump(1) + "\n");
}

std::filesystem::path configFilePath(const StudioConfig& config, const std::filesystem::path& written) {
  return written.is_relative() ? (config.folder / written).lexically_normal() : written;
}

BodyGeometries readBodyGeometries(const StudioConfig& config) {
  BodyGeometries result;
  for (const auto& [body, path] : config.body_geometry) {
    try {
      result.bodies.emplace(body, readGeometryIni(configFilePath(config, path)));
    } catch (const std::exception& e) {
      result.errors.push_back("body_geometry." + body + ": " + e.what());
    }
  }
  return result;
}

}  // namespace pamc::core
