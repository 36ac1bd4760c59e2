#pragma once
// The scripted operator of the simulated studio: where the handheld gripper frame C is, in the
// reference W, at any simulated time. Motions range from holding still to fast sweeps and jerky
// jumps (the cases that break naive teleoperation filters). Pure function of (motion, seed, t),
// so a trajectory can be sampled at any time, in any order, with the same result.

#include "pamc/core/Geometry.h"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace pamc::devices {

enum class GripperMotion {
  Still,      // held at the home pose
  Circle,     // 40 mm circle in the horizontal plane, 0.2 Hz, slight wrist roll
  Figure8,    // 80 x 40 mm figure eight, 0.15 Hz, +-10 deg tilt
  FastSweep,  // +-150 mm at 1.5 Hz (peaks near 1.4 m/s), +-20 deg
  Jerky,      // holds, then jumps 20-50 mm and 5-15 deg every 0.25 s
};

std::string_view gripperMotionName(GripperMotion motion);
std::optional<GripperMotion> gripperMotionFromName(std::string_view name);

class GripperScript {
 public:
  GripperScript(const core::Pose& X_WC_home, GripperMotion motion, std::uint64_t seed)
      : X_WC_home_(X_WC_home), motion_(motion), seed_(seed) {}

  core::Pose X_WC(double t_s) const;
  GripperMotion motion() const { return motion_; }

 private:
  core::Pose X_WC_home_;
  GripperMotion motion_;
  std::uint64_t seed_;
};

}  // namespace pamc::devices
