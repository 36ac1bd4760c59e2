#pragma once
// Camera tracking output: the FreeD D1 message that virtual-production render engines read over
// UDP (Unreal's LiveLink FreeD source, Disguise, Aximmetry), and the camera pose it carries
// (frames-and-formats.md, "Camera tracking output: FreeD D1").
//
//   X_ST = X_WS^-1 * X_WB * X_BF * X_FT      (S the studio frame, z up; T the camera, optical)
//   const FreedPacket packet = encodeFreedD1(camera_id, X_ST);
//
// The camera frame T follows the optical convention: +z is where it looks, +x is right and +y
// down in the image. Angles from R_ST with f = R_ST e_z (forward) and r = R_ST e_x (right):
//   pan  = atan2(f_x, f_y)   0 looking along +Y, positive turning toward +X (clockwise from above)
//   tilt = asin(f_z)         positive looking up
//   roll = atan2(-r.u0, r.r0) with r0 = (cos pan, -sin pan, 0), u0 = r0 x f (positive clockwise
//                            as seen from behind the camera)
// Looking straight up or down, pan is not defined by f: it is then taken from the image's right
// vector (r = r0), so that roll is 0 and the three angles still give R_ST.
//
// Packet (29 bytes, big-endian): 0xD1, camera id, pan, tilt, roll (signed 24-bit, degrees x
// 32768), X, Y, Z (signed 24-bit, mm x 64: the origin of T in S), zoom, focus (unsigned 24-bit;
// 0 without a lens source), two spare bytes (0), checksum = (0x40 - sum of bytes 0..27) mod 256.
//
// Threading: none; pure functions.

#include "pamc/core/Geometry.h"

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace pamc::core {

inline constexpr std::size_t kFreedD1Size = 29;
inline constexpr std::uint8_t kFreedD1Type = 0xD1;
inline constexpr double kFreedAngleScale = 32768.0;  // per degree
inline constexpr double kFreedPositionScale = 64.0;  // per millimetre
// The largest |X|, |Y|, |Z| a signed 24-bit field holds: (2^23 - 1) / 64 mm, about 131 m.
inline constexpr double kFreedMaxPositionMm = 8388607.0 / kFreedPositionScale;

using FreedPacket = std::array<std::uint8_t, kFreedD1Size>;

struct CameraAngles {
  double pan_rad = 0.0;   // (-pi, pi]
  double tilt_rad = 0.0;  // [-pi/2, pi/2]
  double roll_rad = 0.0;  // (-pi, pi]
};

// The FreeD angles of a camera attitude R_ST (a rotation).
CameraAngles freedAnglesOf(const Eigen::Matrix3d& R_ST);

// X_ST = X_WS^-1 * X_WB * X_BF * X_FT.
Pose cameraInStudio(const Pose& X_WS, const Pose& X_WB, const Pose& X_BF, const Pose& X_FT);

// The D1 message of the camera pose X_ST. Throws InputError when the position is outside the
// +-131 m the 24-bit fields hold (a studio frame far from the camera is a configuration error).
FreedPacket encodeFreedD1(std::uint8_t camera_id, const Pose& X_ST, std::uint32_t zoom = 0, std::uint32_t focus = 0);

// The checksum of the first 28 bytes, as the D1 message carries it in byte 28.
std::uint8_t freedChecksum(const std::uint8_t* bytes28);

// outputs.freed of the studio configuration (pamc-studio/1).
struct FreedOutputConfig {
  std::string host = "127.0.0.1";
  int port = 40000;         // 1..65535
  int camera_id = 1;        // 0..255
  double rate_hz = 50.0;    // 25..100
  Pose X_WS = Pose::Identity();  // studio_in_world: the studio frame S in the tracker reference W
  double delay_ms = 0.0;    // 0..1000: the pose sent at t is the camera's at t - delay (video latency)
};

}  // namespace pamc::core
