#include "pamc/devices/sim/SimulatedStudio.h"

#include "pamc/core/Errors.h"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include "pamc/core/Units.h"

using pamc::core::kRadPerDeg;

namespace pamc::devices {

namespace {


core::Pose poseOf(const Eigen::Vector3d& rotation_vector, const Eigen::Vector3d& t_mm) {
  return core::makePose(core::expSO3(rotation_vector), t_mm);
}

Eigen::Vector3d randomDirection(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v(n(rng), n(rng), n(rng));
  while (v.norm() < 1e-9) v = {n(rng), n(rng), n(rng)};
  return v.normalized();
}

core::SerialChain modelNamed(const std::string& name) {
  auto chain = core::robotModelByName(name);
  if (!chain) throw core::InputError("simulated studio: unknown robot model \"" + name + "\"");
  return *chain;
}

}  // namespace

SimulatedStudioConfig::SimulatedStudioConfig()
    : X_KW(poseOf({1.9, 0.3, -0.2}, {100.0, -50.0, 1900.0})),
      X_WB(poseOf({1.5 * kRadPerDeg, 0.0, 35.0 * kRadPerDeg}, {650.0, 420.0, -300.0})),
      X_FTc_design(core::makePose(Eigen::Matrix3d::Identity(), {0.0, 100.0, -3.5})),
      X_FT(poseOf({90.0 * kRadPerDeg, 0.0, 0.0}, {0.0, -60.0, 40.0})),  // optical T: looks along the flange's -y
      X_FM(poseOf({0.3, -0.2, 0.9}, {30.0, -80.0, 45.0})),
      X_WC_home(X_WB * poseOf({0.0, 0.0, 0.0}, {400.0, -300.0, 200.0})) {}

SimulatedStudio::SimulatedStudio(SimulatedStudioConfig config)
    : config_(std::move(config)),
      chain_(modelNamed(config_.robot.model)),
      script_(config_.X_WC_home, config_.gripper_motion, config_.seed),
      tracker_rng_(config_.seed * 3 + 1),
      robot_rng_(config_.seed * 3 + 2) {
  const auto& tc = config_.tracker;
  if (!(tc.rate_hz > 0.0) || !std::isfinite(tc.rate_hz))
    throw core::InputError("simulated studio: tracker rate must be positive");
  for (double v : {tc.noise_mm, tc.noise_rad, tc.latency_s, tc.occlusions_per_s, tc.occlusion_mean_s,
                   tc.glitches_per_s, config_.robot.encoder_noise_rad, config_.robot.stream_interpolation_s})
    if (!(v >= 0.0) || !std::isfinite(v))
      throw core::InputError(
          "simulated studio: noise, latency, event rates and the stream interpolation time must be finite and >= 0");

  std::mt19937_64 truth_rng(config_.seed * 3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  truth_.X_KW = config_.X_KW;
  const Eigen::Vector3d base_axis = randomDirection(truth_rng), base_dir = randomDirection(truth_rng);
  truth_.X_WB = config_.X_WB * poseOf(base_axis * config_.base_jitter_rad * u(truth_rng),
                                      base_dir * config_.base_jitter_mm * u(truth_rng));
  truth_.X_FTc_design = config_.X_FTc_design;
  const Eigen::Vector3d crbm_axis = randomDirection(truth_rng), crbm_dir = randomDirection(truth_rng);
  truth_.X_FTc = config_.X_FTc_design * poseOf(crbm_axis * config_.crbm_error_rad, crbm_dir * config_.crbm_error_mm);
  truth_.X_FT = config_.X_FT;
  truth_.X_FM = config_.X_FM;

  if (config_.robot.initial_joints_rad.empty()) {
    q_ = core::JointVector::Zero(chain_.dof());
    const double comfortable[] = {0.0, -20.0, 100.0, 0.0, 70.0, 0.0, 0.0};
    for (int i = 0; i < chain_.dof(); ++i) q_[i] = comfortable[std::min(i, 6)] * kRadPerDeg;
    q_ = chain_.clampToLimits(q_);
  } else {
    if (static_cast<int>(config_.robot.initial_joints_rad.size()) != chain_.dof())
      throw core::InputError("simulated studio: initial joints must have " + std::to_string(chain_.dof()) + " values");
    q_ = Eigen::Map<const core::JointVector>(config_.robot.initial_joints_rad.data(), chain_.dof());
    if (const auto why = chain_.limitViolation(q_)) throw core::InputError("simulated studio: initial joints: " + *why);
  }
}

core::Pose SimulatedStudio::gripperPose() const { return X_WC_external_ ? *X_WC_external_ : script_.X_WC(t_); }

void SimulatedStudio::setGripperMotion(GripperMotion motion) {
  X_WC_external_.reset();
  script_ = GripperScript(config_.X_WC_home, motion, config_.seed);
  config_.gripper_motion = motion;
}

void SimulatedStudio::setGripperPose(const core::Pose& X_WC) { X_WC_external_ = X_WC; }

std::map<std::string, core::Pose> SimulatedStudio::trueBodiesInCamera() const {
  std::map<std::string, core::Pose> bodies;
  const core::Pose X_KB = truth_.X_KW * truth_.X_WB;
  const core::Pose X_BF = chain_.forward(q_);
  bodies[kReferenceBody] = truth_.X_KW;
  bodies[kCrbmBody] = X_KB * X_BF * truth_.X_FTc;
  if (config_.grbm_mounted) bodies[kGrbmBody] = X_KB * X_BF * truth_.X_FM;
  bodies[kGripperBody] = truth_.X_KW * gripperPose();
  return bodies;
}

void SimulatedStudio::step(double dt_s) {
  if (!(dt_s >= 0.0) || !std::isfinite(dt_s)) throw std::invalid_argument("SimulatedStudio::step: dt must be >= 0");
  const double t_end = t_ + dt_s;
  const double period = 1.0 / config_.tracker.rate_hz;
  while (next_frame_t_ <= t_end) {
    advanceRobotTo(next_frame_t_);
    t_ = next_frame_t_;
    acquireFrame(next_frame_t_);
    next_frame_t_ += period;
  }
  advanceRobotTo(t_end);
  t_ = t_end;
}

void SimulatedStudio::acquireFrame(double t) {
  const auto& tc = config_.tracker;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  const double period = 1.0 / tc.rate_hz;
  TrackerFrame frame;
  frame.t_s = t;
  for (const auto& [name, X_true] : trueBodiesInCamera()) {
    double& until = occluded_until_[name];
    if (t >= until && tc.occlusions_per_s > 0.0 && u(tracker_rng_) < tc.occlusions_per_s * period)
      until = t + std::exponential_distribution<double>(1.0 / std::max(tc.occlusion_mean_s, 1e-6))(tracker_rng_);
    if (t < until) {
      frame.bodies[name] = std::nullopt;
      continue;
    }
    const Eigen::Vector3d dr(n(tracker_rng_), n(tracker_rng_), n(tracker_rng_));
    const Eigen::Vector3d dt(n(tracker_rng_), n(tracker_rng_), n(tracker_rng_));
    core::Pose X = X_true * poseOf(dr * tc.noise_rad, dt * tc.noise_mm);
    double registration_error = std::abs(0.08 + 0.02 * n(tracker_rng_));
    if (tc.glitches_per_s > 0.0 && u(tracker_rng_) < tc.glitches_per_s * period) {
      X = X * poseOf(randomDirection(tracker_rng_) * tc.glitch_rad, randomDirection(tracker_rng_) * tc.glitch_mm);
      registration_error = 0.3 + 0.5 * u(tracker_rng_);
    }
    frame.bodies[name] = BodyObservation{X, registration_error, std::nullopt};
  }
  pending_.emplace_back(t + tc.latency_s, std::move(frame));
}

std::vector<TrackerFrame> SimulatedStudio::takeFrames() {
  std::vector<TrackerFrame> out;
  while (!pending_.empty() && pending_.front().first <= t_ + 1e-12) {
    out.push_back(std::move(pending_.front().second));
    pending_.pop_front();
  }
  return out;
}

void SimulatedStudio::advanceRobotTo(double t) {
  if (t <= robot_t_) return;
  if (mode_ != Mode::Idle) {
    const double end = move_start_t_ + move_duration_s_;
    if (t >= end) {
      q_ = move_to_;
      mode_ = Mode::Idle;
      knot(end, MotionKnot::Arrival);
    } else {
      q_ = move_from_ + (move_to_ - move_from_) * ((t - move_start_t_) / move_duration_s_);
    }
  }
  robot_t_ = t;
}

void SimulatedStudio::beginSegment(const core::JointVector& target, double duration_s, Mode mode) {
  knot(t_, MotionKnot::Command);
  move_from_ = q_;
  move_to_ = target;
  move_start_t_ = t_;
  move_duration_s_ = duration_s;
  if (duration_s > 0.0) {
    mode_ = mode;
  } else {
    q_ = target;
    mode_ = Mode::Idle;
  }
}

double SimulatedStudio::topSpeedDuration(const core::JointVector& target, double speed_fraction) const {
  double duration = 0.0;
  for (int i = 0; i < chain_.dof(); ++i)
    duration = std::max(duration, std::abs(target[i] - q_[i]) /
                                      (chain_.joints()[static_cast<std::size_t>(i)].max_speed_rad_s * speed_fraction));
  return duration;
}

std::optional<std::string> SimulatedStudio::checkTarget(const std::vector<double>& joints_rad) const {
  if (static_cast<int>(joints_rad.size()) != chain_.dof())
    return "expected " + std::to_string(chain_.dof()) + " joint angles, got " + std::to_string(joints_rad.size());
  for (double v : joints_rad)
    if (!std::isfinite(v)) return std::string("a joint target is not a finite number");
  return std::nullopt;
}

namespace {
bool refuse(std::string* why, const std::string& reason) {
  if (why) *why = reason;
  return false;
}
}  // namespace

bool SimulatedStudio::moveJoints(const std::vector<double>& joints_rad, double speed_fraction, std::string* why) {
  if (const auto bad = checkTarget(joints_rad)) return refuse(why, *bad);
  if (!(speed_fraction > 0.0 && speed_fraction <= 1.0))
    return refuse(why, "speed fraction must be in (0, 1], got " + std::to_string(speed_fraction));
  if (error_code_ != 0) return refuse(why, "controller error 0x" + [&] {
    std::ostringstream s;
    s << std::hex << error_code_;
    return s.str();
  }() + " persists until cleared");
  const core::JointVector target = Eigen::Map<const core::JointVector>(joints_rad.data(), chain_.dof());
  if (const auto violation = chain_.limitViolation(target)) {
    error_code_ = 0x1002;
    return refuse(why, "target over limit (0x1002): " + *violation);
  }
  beginSegment(target, topSpeedDuration(target, speed_fraction), Mode::Planned);
  return true;
}

bool SimulatedStudio::streamJoints(const std::vector<double>& joints_rad, std::string* why) {
  if (const auto bad = checkTarget(joints_rad)) return refuse(why, *bad);
  if (error_code_ != 0) return refuse(why, "controller error persists until cleared");
  const core::JointVector target = Eigen::Map<const core::JointVector>(joints_rad.data(), chain_.dof());
  if (const auto violation = chain_.limitViolation(target)) {
    error_code_ = 0x1002;
    return refuse(why, "target over limit (0x1002): " + *violation);
  }
  const core::JointVector& previous = mode_ == Mode::Streaming ? stream_target_ : q_;
  const double jump = (target - previous).cwiseAbs().maxCoeff();
  if (jump >= 10.0 * kRadPerDeg)
    return refuse(why, "streamed target jumps " + std::to_string(jump / kRadPerDeg) +
                           " deg from the previous one (must be under 10 deg per frame)");
  stream_target_ = target;
  // From where the arm is, over the nominal period, slower where a joint would exceed its top
  // speed. A target the arm is at already starts nothing.
  const double duration = target == q_ ? 0.0 : std::max(config_.robot.stream_interpolation_s, topSpeedDuration(target, 1.0));
  beginSegment(target, duration, Mode::Streaming);
  return true;
}

void SimulatedStudio::stopMotion() {
  knot(t_, MotionKnot::Stop);
  mode_ = Mode::Idle;
}

void SimulatedStudio::placeRobot(const core::JointVector& q) {
  if (q.size() != chain_.dof() || !q.allFinite())
    throw std::invalid_argument("simulated studio: placeRobot needs " + std::to_string(chain_.dof()) + " finite joints");
  knot(t_, MotionKnot::Stop);
  mode_ = Mode::Idle;
  q_ = q;
  knot(t_, MotionKnot::Placed);
}

RobotState SimulatedStudio::robotState() {
  std::normal_distribution<double> n(0.0, config_.robot.encoder_noise_rad);
  RobotState s;
  s.t_s = t_;
  core::JointVector measured = q_;
  for (int i = 0; i < measured.size(); ++i) measured[i] += config_.robot.encoder_noise_rad > 0.0 ? n(robot_rng_) : 0.0;
  s.joints_rad.assign(measured.data(), measured.data() + measured.size());
  s.X_BF = chain_.forward(measured);
  s.moving = moving();
  s.error_code = error_code_;
  return s;
}

}  // namespace pamc::devices
