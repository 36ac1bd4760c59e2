#include "pamc/core/StudioConfig.h"

#include "JsonReading.h"
#include "pamc/core/Formats.h"
#include "pamc/core/kinematics/SerialChain.h"

#include <array>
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
};

void rejectUnknownKeys(const json& object, const std::set<std::string>& known, const std::string& where) {
  for (const auto& [key, value] : object.items())
    if (!known.contains(key)) reject(child(where, key), "unknown key");
}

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

SafetyLimits safetyFromJson(const json& object, const std::string& where) {
  if (!object.is_object()) reject(where, "expected an object, got " + shown(object));
  std::set<std::string> known{"workspace_min_mm", "workspace_max_mm"};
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
                     "safety"},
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
  return config;
}

json studioConfigToJson(const StudioConfig& config) {
  json safety = json::object();
  for (const LimitKey& k : kLimitKeys) safety[k.key] = config.safety.*k.member;
  const auto v3 = [](const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
  safety["workspace_min_mm"] = v3(config.safety.workspace_min_mm);
  safety["workspace_max_mm"] = v3(config.safety.workspace_max_mm);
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
  };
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
  return studioConfigFromJson(readJsonFile(path), path.string());
}

void writeStudioConfig(const std::filesystem::path& path, const StudioConfig& config) {
  writeFileAtomically(path, studioConfigToJson(config).dump(1) + "\n");
}

}  // namespace pamc::core
