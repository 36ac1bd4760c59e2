#include "pamc/devices/net/RealmanCodec.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>

namespace pamc::devices::realman {

namespace {

constexpr double kRadToMilliDeg = 180000.0 / std::numbers::pi;

std::string hex(int code) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%04X", static_cast<unsigned>(code));
  return buf;
}

bool numberArray(const nlohmann::json& v, const std::string& where, std::vector<double>& out, std::string& error) {
  if (!v.is_array()) {
    error = where + ": expected an array of numbers";
    return false;
  }
  out.clear();
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>())) {
      error = where + "[" + std::to_string(i) + "]: expected a finite number, got " + v[i].dump();
      return false;
    }
    out.push_back(v[i].get<double>());
  }
  return true;
}

bool intField(const nlohmann::json& obj, const char* key, int& out, std::string& error, const std::string& where) {
  const auto it = obj.find(key);
  if (it == obj.end()) return true;
  if (!it->is_number_integer() || it->get<long long>() < 0 || it->get<long long>() > 0xFFFFFF) {
    error = where + "." + key + ": expected an error code, got " + it->dump();
    return false;
  }
  out = static_cast<int>(it->get<long long>());
  return true;
}

std::string line(const nlohmann::json& j) { return j.dump() + "\r\n"; }

nlohmann::json jointsToWire(const std::vector<double>& joints_rad) {
  nlohmann::json a = nlohmann::json::array();
  for (const double q : joints_rad) a.push_back(toMilliDegrees(q));
  return a;
}

}  // namespace

std::string describeError(int code) {
  switch (code) {
    case 0: return "no error";
    case kTargetOverLimit: return hex(code) + " target over limit";
    case kUnreachableOrSingular: return hex(code) + " target unreachable or singular";
    case kJointOverspeed: return hex(code) + " joint overspeed";
    case kCollision: return hex(code) + " collision detected";
    default: return hex(code) + " controller error";
  }
}

JsonFramer::JsonFramer(std::size_t max_object_bytes) : max_(max_object_bytes) {}

void JsonFramer::reset() {
  current_.clear();
  depth_ = 0;
  in_string_ = escaped_ = discarding_ = false;
}

void JsonFramer::feed(std::string_view bytes, std::vector<std::string>& out) {
  for (const char c : bytes) {
    if (depth_ == 0) {
      if (c != '{') {
        ++skipped_;
        continue;
      }
      depth_ = 1;
      in_string_ = escaped_ = discarding_ = false;
      current_.assign(1, c);
      continue;
    }
    if (!discarding_) {
      current_.push_back(c);
      if (current_.size() > max_) {
        ++overflows_;
        discarding_ = true;
        current_.clear();
      }
    }
    if (in_string_) {
      if (escaped_) escaped_ = false;
      else if (c == '\\') escaped_ = true;
      else if (c == '"') in_string_ = false;
      continue;
    }
    if (c == '"') in_string_ = true;
    else if (c == '{' || c == '[') ++depth_;
    else if (c == '}' || c == ']') --depth_;
    if (depth_ == 0) {
      if (!discarding_) out.push_back(std::move(current_));
      current_.clear();
      discarding_ = false;
    }
  }
}

Eigen::Matrix3d rotationFromEulerZyx(double rx, double ry, double rz) {
  return (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d eulerZyxFromRotation(const Eigen::Matrix3d& R) {
  const double ry = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  if (std::hypot(R(0, 0), R(1, 0)) < 1e-12) {  // gimbal lock: put the whole yaw into rz
    return {0.0, ry, std::atan2(-R(0, 1), R(1, 1))};
  }
  return {std::atan2(R(2, 1), R(2, 2)), ry, std::atan2(R(1, 0), R(0, 0))};
}

bool parseReply(std::string_view text, Reply& out, std::string* error) {
  std::string why;
  auto fail = [&](const std::string& reason) {
    if (error) *error = reason;
    return false;
  };
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return fail("reply is not valid JSON");
  if (!j.is_object()) return fail("reply is not a JSON object");
  out = Reply{};
  for (const char* key : {"command", "state"}) {
    const auto it = j.find(key);
    if (it != j.end() && it->is_string()) {
      out.command = it->get<std::string>();
      break;
    }
  }
  for (const char* key : {"err", "error", "arm_err"})
    if (!intField(j, key, out.error_code, why, "reply")) return fail(why);
  auto flag = [&](const char* key) -> std::optional<bool> {
    const auto it = j.find(key);
    if (it == j.end()) return std::nullopt;
    if (it->is_boolean()) return it->get<bool>();
    if (it->is_number_integer()) return it->get<long long>() != 0;
    return false;
  };

  if (out.command == "current_arm_state") {
    const auto state = j.find("arm_state");
    if (state == j.end() || !state->is_object()) return fail("current_arm_state: missing object \"arm_state\"");
    out.kind = ReplyKind::ArmState;
    const auto joint = state->find("joint");
    if (joint == state->end()) return fail("arm_state.joint: missing");
    std::vector<double> mdeg;
    if (!numberArray(*joint, "arm_state.joint", mdeg, why)) return fail(why);
    if (mdeg.empty() || mdeg.size() > 7)
      return fail("arm_state.joint: expected 1 to 7 joints, got " + std::to_string(mdeg.size()));
    for (const double v : mdeg) out.arm.joints_rad.push_back(fromMilliDegrees(v));
    const auto pose = state->find("pose");
    if (pose != state->end()) {
      std::vector<double> p;
      if (!numberArray(*pose, "arm_state.pose", p, why)) return fail(why);
      if (p.size() != 6) return fail("arm_state.pose: expected 6 numbers [x,y,z,rx,ry,rz], got " + std::to_string(p.size()));
      out.arm.X_BF = poseFromWire(p);
    }
    if (!intField(*state, "arm_err", out.arm.arm_err, why, "arm_state")) return fail(why);
    if (!intField(*state, "sys_err", out.arm.sys_err, why, "arm_state")) return fail(why);
    out.error_code = out.arm.arm_err != 0 ? out.arm.arm_err : out.arm.sys_err;
    return true;
  }
  if (out.command == "current_trajectory_state") {
    out.kind = ReplyKind::TrajectoryState;
    out.ok = flag("trajectory_state").value_or(false);
    return true;
  }
  if (const auto v = flag("receive_state")) {
    out.kind = ReplyKind::CommandAck;
    out.ok = *v;
    return true;
  }
  for (const char* key : {"arm_stop", "arm_slow_stop"})
    if (const auto v = flag(key)) {
      out.kind = ReplyKind::Stop;
      out.ok = *v;
      return true;
    }
  if (const auto v = flag("clear_state")) {
    out.kind = ReplyKind::ClearError;
    out.ok = *v;
    return true;
  }
  out.kind = ReplyKind::Other;
  return true;
}

long long toMilliDegrees(double rad) { return std::llround(rad * kRadToMilliDeg); }
double fromMilliDegrees(double mdeg) { return mdeg / kRadToMilliDeg; }

std::vector<long long> poseToWire(const core::Pose& X) {
  const Eigen::Vector3d e = eulerZyxFromRotation(X.linear());
  return {std::llround(X.translation().x() * 1000.0), std::llround(X.translation().y() * 1000.0),
          std::llround(X.translation().z() * 1000.0), std::llround(e.x() * 1000.0),
          std::llround(e.y() * 1000.0), std::llround(e.z() * 1000.0)};
}

core::Pose poseFromWire(const std::vector<double>& v) {
  return core::makePose(rotationFromEulerZyx(v[3] / 1000.0, v[4] / 1000.0, v[5] / 1000.0),
                        Eigen::Vector3d(v[0], v[1], v[2]) / 1000.0);
}

std::string encodeGetState() { return line({{"command", "get_current_arm_state"}}); }

std::string encodeMoveJ(const std::vector<double>& joints_rad, int speed_percent) {
  return line({{"command", "movej"},
               {"joint", jointsToWire(joints_rad)},
               {"v", speed_percent},
               {"r", 0},
               {"trajectory_connect", 0}});
}

std::string encodeMoveJCanfd(const std::vector<double>& joints_rad, bool follow) {
  return line({{"command", "movej_canfd"}, {"joint", jointsToWire(joints_rad)}, {"follow", follow}});
}

std::string encodeStop() { return line({{"command", "set_arm_stop"}}); }
std::string encodeSlowStop() { return line({{"command", "set_arm_slow_stop"}}); }
std::string encodeClearError() { return line({{"command", "clear_system_err"}}); }

}  // namespace pamc::devices::realman
