#include "pamc/core/output/FreeD.h"

#include "pamc/core/Errors.h"
#include "pamc/core/Units.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace pamc::core {
namespace {

// Below this horizontal length of the forward vector the camera looks straight up or down.
constexpr double kVerticalLimit = 1e-9;

void put24(FreedPacket& packet, std::size_t at, std::int64_t value) {
  const auto bits = static_cast<std::uint32_t>(value) & 0xFFFFFFu;  // two's complement, 24 bits
  packet[at] = static_cast<std::uint8_t>(bits >> 16);
  packet[at + 1] = static_cast<std::uint8_t>(bits >> 8);
  packet[at + 2] = static_cast<std::uint8_t>(bits);
}

std::int64_t angleField(double rad) { return std::llround(rad * kDegPerRad * kFreedAngleScale); }

}  // namespace

CameraAngles freedAnglesOf(const Eigen::Matrix3d& R_ST) {
  const Eigen::Vector3d f = R_ST.col(2), r = R_ST.col(0);
  CameraAngles a;
  a.tilt_rad = std::asin(std::clamp(f.z(), -1.0, 1.0));
  if (std::hypot(f.x(), f.y()) < kVerticalLimit) {
    a.pan_rad = std::atan2(-r.y(), r.x());  // r = r0: roll 0
    a.roll_rad = 0.0;
  } else {
    a.pan_rad = std::atan2(f.x(), f.y());
    const Eigen::Vector3d r0(std::cos(a.pan_rad), -std::sin(a.pan_rad), 0.0);
    const Eigen::Vector3d u0 = r0.cross(f);
    a.roll_rad = std::atan2(-r.dot(u0), r.dot(r0));
  }
  // atan2 gives [-pi, pi]: -pi and pi are the same heading, sent as +180 deg.
  if (a.pan_rad <= -std::numbers::pi) a.pan_rad = std::numbers::pi;
  if (a.roll_rad <= -std::numbers::pi) a.roll_rad = std::numbers::pi;
  return a;
}

Pose cameraInStudio(const Pose& X_WS, const Pose& X_WB, const Pose& X_BF, const Pose& X_FT) {
  return X_WS.inverse() * X_WB * X_BF * X_FT;
}

std::uint8_t freedChecksum(const std::uint8_t* bytes28) {
  unsigned sum = 0;
  for (std::size_t i = 0; i < kFreedD1Size - 1; ++i) sum += bytes28[i];
  return static_cast<std::uint8_t>((0x40u - sum) & 0xFFu);
}

FreedPacket encodeFreedD1(std::uint8_t camera_id, const Pose& X_ST, std::uint32_t zoom, std::uint32_t focus) {
  const Eigen::Vector3d p = X_ST.translation();
  if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kFreedMaxPositionMm) {
    std::ostringstream what;
    what << "FreeD D1: camera position (" << p.x() << ", " << p.y() << ", " << p.z()
         << ") mm in the studio frame is outside the +-" << kFreedMaxPositionMm
         << " mm a 24-bit field holds (check outputs.freed.studio_in_world)";
    throw InputError(what.str());
  }
  const CameraAngles a = freedAnglesOf(X_ST.linear());
  FreedPacket packet{};
  packet[0] = kFreedD1Type;
  packet[1] = camera_id;
  put24(packet, 2, angleField(a.pan_rad));
  put24(packet, 5, angleField(a.tilt_rad));
  put24(packet, 8, angleField(a.roll_rad));
  for (int i = 0; i < 3; ++i) put24(packet, 11 + 3 * static_cast<std::size_t>(i), std::llround(p[i] * kFreedPositionScale));
  put24(packet, 20, static_cast<std::int64_t>(zoom & 0xFFFFFFu));
  put24(packet, 23, static_cast<std::int64_t>(focus & 0xFFFFFFu));
  packet[26] = 0;
  packet[27] = 0;
  packet[28] = freedChecksum(packet.data());
  return packet;
}

}  // namespace pamc::core
