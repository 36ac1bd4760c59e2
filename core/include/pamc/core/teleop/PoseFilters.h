#pragma once
// Filters between the tracker and the teleoperation mapping.
//
// ReferenceFilter: the reference body W is static, so its per-frame noise need not reach every
// command. Each X_KW observation is averaged into a latched estimate (a running mean, then an
// exponential average over time_constant_s, so slow creep is followed); a frame further from the
// estimate than move_mm / move_deg is left out (a marker glitch), and move_frames such frames in
// a row mean the reference (or the camera) really moved: the estimate is re-latched on the new
// pose at once and update() says so.
//
// GripperFilter: two stages. A weighted least-squares straight line through the gripper poses
// of the last window_s (translation, and rotation in the tangent space of the newest sample;
// weights tapering to zero at the window's edge) gives the pose and velocity at the newest
// sample; the output then follows that line as a critically damped second-order system of
// natural frequency follow_hz, driven by the fitted pose and velocity. Constant-velocity motion
// passes without steady lag, and no frame's noise reaches the output directly: it only bends
// its acceleration, by about (2 pi follow_hz)^2 times the fit's noise, so a tracker's
// per-frame jitter does not turn into joint accelerations at the governor's cap. Only accepted
// frames are fed to it (the governor judges glitches and staleness on the raw frames); a gap
// longer than the window restarts it on the new frame.
//
//   ReferenceFilter w;  const Pose X_KW_used = w.update(frame.t_s, X_KW).X_KW;
//   GripperFilter c;    const Pose X_WC_used = c.update(t_s, X_WC);

#include "pamc/core/Geometry.h"

#include <deque>
#include <optional>

namespace pamc::core {

struct ReferenceFilterSettings {
  double time_constant_s = 1.0;
  double move_mm = 0.6;
  double move_deg = 0.3;
  int move_frames = 5;
};

class ReferenceFilter {
 public:
  explicit ReferenceFilter(const ReferenceFilterSettings& settings = {}) : settings_(settings) {}

  struct Result {
    Pose X_KW;             // the estimate to use for this frame
    bool moved = false;    // this observation re-latched the estimate
    bool outlier = false;  // this observation was left out of the average
    double moved_mm = 0.0, moved_deg = 0.0;  // the re-latch's size
  };
  Result update(double t_s, const Pose& X_KW);
  void reset();
  const std::optional<Pose>& estimate() const { return estimate_; }
  const ReferenceFilterSettings& settings() const { return settings_; }

 private:
  ReferenceFilterSettings settings_;
  std::optional<Pose> estimate_;
  double t_last_ = 0.0;
  int count_ = 0;         // observations averaged since the last latch
  int disagreeing_ = 0;   // consecutive observations far from the estimate
};

class GripperFilter {
 public:
  // window_s 0: every sample passes as it is.
  explicit GripperFilter(double window_s = 0.2, double follow_hz = 3.0) : window_s_(window_s), follow_hz_(follow_hz) {}

  // A newer sample (times must increase; an older or equal one restarts the filter).
  Pose update(double t_s, const Pose& X_WC);
  void reset() { samples_.clear(); }
  double windowSeconds() const { return window_s_; }

 private:
  double window_s_, follow_hz_;
  std::deque<std::pair<double, Pose>> samples_;
  Pose output_ = Pose::Identity();
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero();          // mm/s, in W
  Eigen::Vector3d angular_velocity_ = Eigen::Vector3d::Zero();  // rad/s, in W
};

}  // namespace pamc::core
