#pragma once
// Takes: a camera move kept as joint targets over time, to be played back exactly
// (frames-and-formats.md, "pamc-take/1").
//
//   Take take = readTake("dolly-left.json");         // validated, radians inside
//   const TakePath path(take);                        // the motion it stands for
//   JointVector q = path.at(1.25);                    // posture at 1.25 s of take time
//   const TakeFigures f = takeFigures(take, chain, limits, X_FT);
//   if (!f.fitsAt(2.0)) ... f.fastest_speed ...
//
// A recorded take (`linear`) is the streamed joint targets, joined by straight lines in joint
// space. A keyframed take (`smooth`) is a C2 cubic spline through its points that starts and
// ends at rest with zero acceleration (smoothTake: two extra free knots, in the first and the
// last interval, give the two extra conditions; Biagiotti & Melchiorri, "Trajectory Planning for
// Automatic Machines and Robots", 2008, section 4.4.4). Its times are stretched, all by one
// factor, until no joint speed or acceleration cap is exceeded.

#include "pamc/core/Geometry.h"
#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/core/teleop/SafetyLimits.h"

#include <nlohmann/json_fwd.hpp>

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace pamc::core {

inline constexpr const char* kTakeFormat = "pamc-take/1";

enum class TakeInterpolation { Linear, Smooth };

struct TakePoint {
  double t_s = 0.0;         // from 0, strictly increasing
  JointVector joints_rad;   // one per joint of the robot model
};

struct Take {
  std::string robot_model = "rm65b";
  std::string name;
  std::string created;      // ISO 8601 UTC
  TakeInterpolation interpolation = TakeInterpolation::Linear;
  std::vector<TakePoint> points;

  double duration() const { return points.empty() ? 0.0 : points.back().t_s; }
};

// Throws InputError naming where, the point index and the key: an unknown robot model, fewer than
// two points, the first t not 0, t not strictly increasing, a joint count other than the
// model's, a non-finite number, a posture outside the model's joint limits.
void validateTake(const Take& take, const std::string& where);

Take takeFromJson(const nlohmann::json& doc, const std::string& source);
nlohmann::json takeToJson(const Take& take);
// Reads and validates (errors name the file); writes atomically after validating.
Take readTake(const std::filesystem::path& path);
void writeTake(const std::filesystem::path& path, const Take& take);

// The motion of a validated take, as a function of take time (clamped to [0, duration]).
class TakePath {
 public:
  explicit TakePath(const Take& take);
  double duration() const { return times_.back(); }
  int dof() const { return static_cast<int>(start_.size()); }
  JointVector at(double t_s) const;
  JointVector velocity(double t_s) const;      // rad/s (one-sided at a linear take's points)
  JointVector acceleration(double t_s) const;  // rad/s^2 (zero within a linear take's segments)
  // The peaks over the whole take, per joint: exact (the extrema of each cubic piece; a linear
  // take's segment slopes, and no acceleration).
  JointVector peakSpeed() const;
  JointVector peakAcceleration() const;
  // The knot times (a smooth take's include its two extra knots).
  const std::vector<double>& knots() const { return times_; }
  bool linear() const { return linear_; }

 private:
  int segmentAt(double t_s) const;
  std::vector<double> times_;
  // Per segment, per joint: the coefficients of c0 + c1 u + c2 u^2 + c3 u^3 with u = t - knot.
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, 4>> pieces_;
  JointVector start_;
  bool linear_ = false;
};

// The governor's caps for a take (SafetyGovernor::caps at full speed, reduced speed off).
struct TakeCaps {
  JointVector joint_speed_rad_s;
  double joint_acceleration_rad_s2 = 0.0;
  double linear_mm_s = 0.0;
  double angular_rad_s = 0.0;
  // The governor slows every step toward a posture whose condition number passes this
  // (safety.singularity_slowdown_condition): a keyframed camera path must stay below it, or its
  // playback would lag its timing.
  double singular_condition = SafetyLimits{}.singularity_slowdown_condition;
};
TakeCaps takeCaps(const SerialChain& chain, const SafetyLimits& limits, bool reduced_speed = false);

// The figures of `take info`, and the fit that `take play` checks before any motion.
struct TakeFigures {
  double duration_s = 0.0;
  int points = 0;
  JointVector peak_speed_rad_s;          // per joint, at speed factor 1
  // Per joint, at speed factor 1; a linear take's at its points (from rest, to rest), the change
  // of velocity over the mean of the two intervals.
  JointVector peak_acceleration_rad_s2;
  // The largest factor in [kMinSpeed, kMaxSpeed], in steps of 0.01, at which the take streamed
  // at the given period stays within every cap; 0 when none does. fastest_limit says which cap
  // binds just above it ("J2 speed", "joint acceleration", "camera speed", "camera turn rate").
  double fastest_speed = 0.0;
  std::string fastest_limit;
};
inline constexpr double kMinTakeSpeed = 0.1;
inline constexpr double kMaxTakeSpeed = 4.0;
inline constexpr double kTakeStreamPeriodS = 0.02;  // the robot's cadence (TeleopLoop, 50 Hz)

// The first cap the take breaks at speed factor `speed`, or empty when it fits; from rest at the
// first point to rest at the last, each step judged as the governor's verify() judges it:
//  - a smooth take streamed at `period_s` (take time advancing speed * period_s per target);
//  - a linear (recorded) take at its own points, their intervals scaled by 1/speed: its targets
//    are the ones the governor streamed, and resampling a polyline at other instants would read
//    velocity jumps at its corners that the motion does not have. Its acceleration at a point is
//    the change of velocity over the shorter of the stream period and the mean of the two
//    intervals (slower than recorded, the stream crosses a corner within one period).
// A linear take's joint acceleration is allowed kRecordedAccelerationSlack over its cap: its
// targets kept the cap over the intervals they were streamed at, 20 ms give or take one tracker
// period (3.3 ms), and the same change of velocity over exactly one period reads up to 17 %
// higher. While playing, the governor's step limiter holds the cap itself (such a step is
// scaled down, lagging the take by a fraction of a millimetre), so the slack never lets the arm
// exceed it. A smooth take gets none (sampling a C2 curve never reads above its peak).
inline constexpr double kRecordedAccelerationSlack = 0.2;
std::string takeLimitBreak(const TakePath& path, const SerialChain& chain, const TakeCaps& caps, const Pose& X_FT,
                           double speed, double period_s = kTakeStreamPeriodS);
TakeFigures takeFigures(const Take& take, const SerialChain& chain, const TakeCaps& caps, const Pose& X_FT,
                        double period_s = kTakeStreamPeriodS);

// A keyframed take through the postures at the operator's times (t_s[0] = 0, increasing; they
// set the rhythm), interpolation smooth, its times stretched by one factor so that its peak
// joint speeds and accelerations stay within `headroom` of the caps, and then (in steps of 2 %)
// until, streamed at 1x, it keeps `headroom` of every cap including the camera's (X_FT, the
// camera on the flange). Never shortened. The headroom leaves the governor room for the
// stream's timing jitter.
Take smoothTake(const std::vector<TakePoint>& keyframes, const SerialChain& chain, const TakeCaps& caps,
                const Pose& X_FT, double headroom = 0.9);

// How a keyframed take joins its keyframes (the operator's choice, shown in the Takes panel):
//  - Joint: smoothTake, a C2 spline through the postures in joint space (each joint moves
//    smoothly; the camera's path between keyframes is whatever the arm's motion makes it);
//  - Camera: the camera T moves along a C2 path through the keyframes' camera poses
//    X_BT_k = FK(q_k) * X_FT, at rest (zero velocity and acceleration) at both ends: positions on
//    the cubic spline of TakePath (smooth), orientations R_0 exp(r(t)) with r(t) the same spline
//    through the rotation vectors r_k = log(R_0^T R_k) relative to the first keyframe, each taken
//    at the 2*pi equivalent nearest the previous one. Colinear keyframe positions keep the camera
//    on their line, and keyframes turning about one axis keep it turning about that axis. Its
//    postures come from the continuous inverse kinematics (ContinuousIk, as teleoperation's),
//    seeded from the previous sample so the arm stays in the first keyframe's configuration,
//    sampled densely (every kTakeStreamPeriodS of keyframe time at least, and every 5 mm, 1 deg
//    of camera turn and 1 deg of joint motion between keyframes), each keyframe's own posture at
//    its time; they are joined by smoothTake, so the same timing rules and caps hold, and the
//    take passes through every keyframe's posture exactly.
//    Throws InputError, naming the keyframe (numbered from 1, as the Takes panel shows them) or
//    the time on the keyframes' clock (before stretching): a keyframe in another arm
//    configuration than the first (or another turn of a joint), a sample whose condition number
//    reaches caps.singular_condition (the governor's slow-down: "passes near a singular
//    posture"), a stretch the arm cannot follow in that configuration within its joint limits.
enum class KeyframePath { Joint, Camera };
std::string_view keyframePathName(KeyframePath path);  // "joint", "camera"
Take keyframedTake(const std::vector<TakePoint>& keyframes, KeyframePath path, const SerialChain& chain,
                   const TakeCaps& caps, const Pose& X_FT, double headroom = 0.9);

}  // namespace pamc::core
