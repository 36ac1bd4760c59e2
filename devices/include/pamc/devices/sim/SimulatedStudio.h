#pragma once
// The simulated studio: one ground-truth scene that a simulated tracker and a simulated robot
// both observe, so the whole product runs without hardware and tests know the right answer.
//
// The scene: the reference body W somewhere in front of the tracker camera K, the robot base B at
// a pose the software is not told (X_WB), a CRBM on the flange whose true mount differs from its
// design by a configurable manufacturing error, a camera T on the flange, an optional GRBM M on
// the flange (multi-pose calibration) and the handheld gripper C moved by a GripperScript or set
// from outside. The tracker samples every body at its rate with per-body noise in the body frame,
// latency, occlusions and rare glitches; the robot (a core::SerialChain) follows planned moves
// and streamed targets within its joint speed limits and reports with encoder noise.
//
// The robot's motion is piecewise linear in joint space (constant joint velocity per segment, all
// joints of a segment arriving together; accelerations are not modelled):
//   - a planned move (moveJoints, the controller's movej) goes from where the arm is to the target
//     at the speed fraction of the slowest joint's top speed;
//   - a streamed target (streamJoints, movej_canfd) is interpolated like a servo controller does
//     for a host that sends at a steady period: from where the arm is when the target arrives to
//     the target, over SimulatedRobotConfig::stream_interpolation_s (the nominal stream period,
//     20 ms), longer where a joint would exceed its top speed. The motion is continuous and lags
//     the stream by about one period; a target that comes early takes over from where the arm is
//     on its way (no error for smooth motion), one that comes late finds the arm waiting at the
//     previous target (the arm falls behind by the lateness times its speed, and catches up over
//     the next period) - as on the real controller, whose stream must be steady. With
//     stream_interpolation_s = 0 a target is reached at top speed: a stair-step at the stream rate.
// setMotionObserver() hands out the knots of this piecewise-linear motion: the true trajectory
// exactly, for benchmarks and tests.
//
// Deterministic and single-threaded: nothing happens until step(dt) advances simulated time, and
// every random draw comes from generators seeded by SimulatedStudioConfig::seed. SimulatedStudioRunner
// (SimulatedDevices.h) drives one on a thread behind the Tracker and Robot interfaces.
// Threading: not thread-safe; one thread at a time.

#include "pamc/core/Units.h"
#include "pamc/core/Geometry.h"
#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/devices/Robot.h"
#include "pamc/devices/Tracker.h"
#include "pamc/devices/sim/GripperScript.h"

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace pamc::devices {

// The names under which the simulated tracker reports its bodies.
inline constexpr const char* kReferenceBody = "reference";
inline constexpr const char* kCrbmBody = "crbm";
inline constexpr const char* kGrbmBody = "grbm";
inline constexpr const char* kGripperBody = "gripper";

struct SimulatedTrackerConfig {
  double rate_hz = 300.0;
  double noise_mm = 0.1;                       // per axis, one sigma, in the body frame
  double noise_rad = 0.05 * core::kRadPerDeg;
  double latency_s = 0.004;                    // acquisition to delivery
  double occlusions_per_s = 0.2;               // per body; 0 disables
  double occlusion_mean_s = 0.15;
  double glitches_per_s = 0.02;                // per body; 0 disables
  double glitch_mm = 4.0;                      // a marker mismatch moves the pose this far
  double glitch_rad = 3.0 * core::kRadPerDeg;
};

struct SimulatedRobotConfig {
  std::string model = "rm65b";                 // core::robotModelByName
  double encoder_noise_rad = 0.002 * core::kRadPerDeg;  // per joint, one sigma
  std::vector<double> initial_joints_rad;      // empty: a comfortable posture
  // A streamed target is reached this long after it arrives (linear from where the arm is), or
  // later where a joint would exceed its top speed. Default: the steady 20 ms period of
  // movej_canfd streaming (50 Hz, what the teleop loop and the take player send). 0: at once, at
  // the joints' top speed (no servo interpolation).
  double stream_interpolation_s = 0.02;
};

// Why the motion observer was called: the arm's motion changes at these instants only.
enum class MotionKnot {
  Command,   // a planned move or a streamed target takes effect (from where the arm is)
  Arrival,   // a planned move or a streamed segment reached its target; the arm holds there
  Stop,      // stopMotion(): the arm holds where it is
  Placed,    // placeRobot(): the arm is put elsewhere at once (the joints jump)
};

struct SimulatedStudioConfig {
  std::uint64_t seed = 1;
  // Scene truth. The base pose and the CRBM error are drawn from the seed around these.
  core::Pose X_KW;                 // reference body in the camera
  core::Pose X_WB;                 // robot base in the reference (nominal)
  double base_jitter_mm = 50.0;    // seeded offset of the true base from the nominal one
  double base_jitter_rad = 0.1;
  core::Pose X_FTc_design;         // the CRBM mount as designed (the paper's (0, 100, -3.5) mm)
  double crbm_error_mm = 0.05;     // manufacturing error of the real mount: size of the offset
  double crbm_error_rad = 0.05 * core::kRadPerDeg;
  core::Pose X_FT;                 // camera on the flange
  core::Pose X_FM;                 // GRBM on the flange (unknown to multi-pose calibration)
  bool grbm_mounted = false;
  core::Pose X_WC_home;            // where the operator holds the gripper at rest
  GripperMotion gripper_motion = GripperMotion::Still;
  SimulatedTrackerConfig tracker;
  SimulatedRobotConfig robot;

  SimulatedStudioConfig();  // the defaults described above
};

// What the software is not supposed to know, for tests and scenario files.
struct StudioTruth {
  core::Pose X_KW, X_WB, X_FTc, X_FTc_design, X_FT, X_FM;
};

class SimulatedStudio {
 public:
  explicit SimulatedStudio(SimulatedStudioConfig config = {});

  const SimulatedStudioConfig& config() const { return config_; }
  const StudioTruth& truth() const { return truth_; }
  const core::SerialChain& robotModel() const { return chain_; }
  double time() const { return t_; }

  // Advance simulated time by dt_s (>= 0): the robot moves, tracker frames are acquired.
  void step(double dt_s);
  // Frames whose latency has elapsed by now, oldest first; each is handed out once.
  std::vector<TrackerFrame> takeFrames();

  // The robot as its controller reports it now: joints with encoder noise, X_BF from them.
  RobotState robotState();
  // True joint angles (no noise), for tests.
  const core::JointVector& trueJoints() const { return q_; }

  // Robot commands with the controller's rules: sizes, finite values, joint limits (error
  // 0x1002, which persists until clearError()), speed fraction in (0, 1]; a streamed target may
  // differ from the previous one by less than 10 degrees per joint. On refusal they return false
  // and say why in *why.
  bool moveJoints(const std::vector<double>& joints_rad, double speed_fraction, std::string* why = nullptr);
  bool streamJoints(const std::vector<double>& joints_rad, std::string* why = nullptr);
  // Ends any move where the arm is. The simulation has no acceleration model, so the immediate
  // and the slow stop of the Robot interface both stop at once.
  void stopMotion();
  void clearError() { error_code_ = 0; }
  // Puts the arm at q at once, ending any move: the arm follows another controller (e.g. the
  // simulated tracker of `pamc-cli fake-tracker --follow-robot` observing a fake Realman's arm).
  // Throws std::invalid_argument when q does not fit the model or is not finite.
  void placeRobot(const core::JointVector& q);
  bool moving() const { return mode_ != Mode::Idle; }
  // Called with the true joints at every instant the robot's motion changes (see MotionKnot), in
  // time order; between two calls the joints move linearly in time, so the calls describe the
  // true trajectory exactly (Placed: the arm jumps; the call gives the new joints, the call just
  // before the old). Called from step() and the robot commands, on their thread; must be quick
  // and must not call back into the studio. Empty: none.
  void setMotionObserver(std::function<void(double t_s, const core::JointVector& q, MotionKnot why)> observer) {
    motion_observer_ = std::move(observer);
  }

  void setGripperMotion(GripperMotion motion);
  // From now on the gripper stays where it is put (a UI drag or a test); setGripperMotion resumes.
  void setGripperPose(const core::Pose& X_WC);
  core::Pose gripperPose() const;
  void mountGrbm(bool mounted) { config_.grbm_mounted = mounted; }

  // X_K* of every body at the current time, noise-free (for tests and the 3D view's ghost).
  std::map<std::string, core::Pose> trueBodiesInCamera() const;

 private:
  enum class Mode { Idle, Planned, Streaming };
  void advanceRobotTo(double t);
  // A segment from where the arm is to target over duration_s (at once when 0).
  void beginSegment(const core::JointVector& target, double duration_s, Mode mode);
  // The time the slowest joint needs to reach target at speed_fraction of its top speed.
  double topSpeedDuration(const core::JointVector& target, double speed_fraction) const;
  void knot(double t, MotionKnot why) {
    if (motion_observer_) motion_observer_(t, q_, why);
  }
  void acquireFrame(double t);
  std::optional<std::string> checkTarget(const std::vector<double>& joints_rad) const;

  SimulatedStudioConfig config_;
  StudioTruth truth_;
  core::SerialChain chain_;
  GripperScript script_;
  std::optional<core::Pose> X_WC_external_;
  std::mt19937_64 tracker_rng_, robot_rng_;

  double t_ = 0.0;
  double next_frame_t_ = 0.0;
  std::deque<std::pair<double, TrackerFrame>> pending_;   // delivery time, frame
  std::map<std::string, double> occluded_until_;

  core::JointVector q_;
  double robot_t_ = 0.0;
  Mode mode_ = Mode::Idle;
  core::JointVector move_from_, move_to_;
  // The current segment (a planned move or a streamed target's interpolation): from, to, when.
  double move_start_t_ = 0.0, move_duration_s_ = 0.0;
  core::JointVector stream_target_;
  int error_code_ = 0;
  std::function<void(double, const core::JointVector&, MotionKnot)> motion_observer_;
};

}  // namespace pamc::devices
