#pragma once
// A FreeD D1 reader written from the published layout (frames-and-formats.md, "Camera tracking
// output: FreeD D1"), independent of core/output/FreeD: the tests check the encoder and the
// output against it, and the camera attitude it rebuilds from pan, tilt and roll.
//
//   byte 0 0xD1 | 1 camera id | 2-4 pan | 5-7 tilt | 8-10 roll   (signed 24-bit, deg x 32768)
//   11-13 X | 14-16 Y | 17-19 Z (signed 24-bit, mm x 64) | 20-22 zoom | 23-25 focus (unsigned)
//   26-27 spare (0) | 28 checksum = (0x40 - sum of bytes 0..27) mod 256; big-endian throughout.

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <span>
#include <string>

namespace pamc::testing {

struct DecodedD1 {
  int camera_id = 0;
  double pan_deg = 0.0, tilt_deg = 0.0, roll_deg = 0.0;
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();
  std::uint32_t zoom = 0, focus = 0;
  std::uint8_t spare0 = 0, spare1 = 0;
};

inline std::int32_t signed24(std::span<const std::uint8_t> b, std::size_t at) {
  std::int32_t v = (std::int32_t{b[at]} << 16) | (std::int32_t{b[at + 1]} << 8) | std::int32_t{b[at + 2]};
  if (v & 0x800000) v -= 0x1000000;
  return v;
}

inline std::uint32_t unsigned24(std::span<const std::uint8_t> b, std::size_t at) {
  return (std::uint32_t{b[at]} << 16) | (std::uint32_t{b[at + 1]} << 8) | std::uint32_t{b[at + 2]};
}

// nullopt with the reason in *why for anything but a well-formed D1 message.
inline std::optional<DecodedD1> decodeD1(std::span<const std::uint8_t> b, std::string* why = nullptr) {
  auto fail = [&](const std::string& reason) {
    if (why) *why = reason;
    return std::optional<DecodedD1>{};
  };
  if (b.size() != 29) return fail("size " + std::to_string(b.size()) + ", expected 29");
  if (b[0] != 0xD1) return fail("type byte " + std::to_string(b[0]));
  unsigned sum = 0;
  for (std::size_t i = 0; i < 28; ++i) sum += b[i];
  if (b[28] != static_cast<std::uint8_t>((0x40 - static_cast<int>(sum % 256) + 256) % 256)) return fail("checksum");
  DecodedD1 d;
  d.camera_id = b[1];
  d.pan_deg = signed24(b, 2) / 32768.0;
  d.tilt_deg = signed24(b, 5) / 32768.0;
  d.roll_deg = signed24(b, 8) / 32768.0;
  for (int i = 0; i < 3; ++i) d.position_mm[i] = signed24(b, 11 + 3 * static_cast<std::size_t>(i)) / 64.0;
  d.zoom = unsigned24(b, 20);
  d.focus = unsigned24(b, 23);
  d.spare0 = b[26];
  d.spare1 = b[27];
  return d;
}

// The camera attitude R_ST (columns: right, image down, forward) that pan, tilt and roll
// describe: forward f from pan (0 along +Y, toward +X positive) and tilt (up positive); level
// right r0 = (cos pan, -sin pan, 0) and up u0 = r0 x f; roll turns the right vector clockwise
// as seen from behind, r = cos(roll) r0 - sin(roll) u0; image down = f x r (T is right-handed).
inline Eigen::Matrix3d attitudeFromAngles(double pan_deg, double tilt_deg, double roll_deg) {
  const double k = std::numbers::pi / 180.0;
  const double p = pan_deg * k, t = tilt_deg * k, r = roll_deg * k;
  const Eigen::Vector3d f(std::cos(t) * std::sin(p), std::cos(t) * std::cos(p), std::sin(t));
  const Eigen::Vector3d r0(std::cos(p), -std::sin(p), 0.0);
  const Eigen::Vector3d u0 = r0.cross(f);
  const Eigen::Vector3d right = std::cos(r) * r0 - std::sin(r) * u0;
  Eigen::Matrix3d R;
  R.col(0) = right;
  R.col(1) = f.cross(right);
  R.col(2) = f;
  return R;
}

// Angle between two attitudes, radians.
inline double attitudeError(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle();
}

}  // namespace pamc::testing
