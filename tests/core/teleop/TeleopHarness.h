#pragma once
// A minimal closed loop for the governor's tests: a robot that reaches every streamed target
// by the next cycle, a tracker that reports the operator's gripper pose with optional faults,
// and a recorder (StreamAudit) that checks every streamed command and every stop against the
// limits: each send_stop counts as the robot's immediate stop, sent in that cycle.

#include "StreamAudit.h"
#include "pamc/core/teleop/SafetyGovernor.h"

#include <functional>
#include <numbers>
#include <vector>
#include "pamc/core/Units.h"

using pamc::core::kRadPerDeg;

namespace pamc::testing {

using namespace pamc::core;

inline JointVector homeJoints() {
  JointVector q(6);
  q << 0.0, 20 * kRadPerDeg, 70 * kRadPerDeg, 0.0, 60 * kRadPerDeg, 0.0;
  return q;
}

inline Pose studioBase() {  // X_WB: the robot base about 2 m from the reference
  return makePose(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.1, 0.2, 1.0).normalized()).toRotationMatrix(),
                  {1500.0, -900.0, 1200.0});
}
// The camera 80 mm out on the flange axis, its body (the default camera volume, behind the lens
// in the optical T) reaching outward from there: T = the flange turned half a turn about x.
inline Pose cameraMount() { return makePose(Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal().toDenseMatrix(), {0.0, 0.0, 80.0}); }

class TeleopHarness {
 public:
  TeleopHarness(const SafetyLimits& limits = {}, const Pose& X_WB = studioBase())
      : governor(rm65b(), limits, X_WB, cameraMount()), stream(governor.chain(), limits, cameraMount()), X_WB_(X_WB) {
    robot.connected = true;
    robot.joints = homeJoints();
  }

  // The gripper frame placed so that, in relative mode, the camera starts where it is.
  Pose gripperAtCamera(const Eigen::Vector3d& offset_in_camera = {0.0, 0.0, 300.0}) const {
    const Pose X_WT = X_WB_ * governor.chain().forward(robot.joints) * cameraMount();
    return X_WT * makePose(Eigen::Matrix3d::Identity(), offset_in_camera);
  }

  // One cycle at t with the gripper pose (or none); the robot then reaches the target.
  GovernorOutput cycle(double t, const std::optional<Pose>& X_WC, const std::optional<Pose>& X_WM = std::nullopt) {
    std::optional<GripperInput> in;
    if (X_WC) {
      last_seen_ = GripperInput{*X_WC, t};
    }
    if (last_seen_) in = last_seen_;
    robot.last_ack_t_s = t;
    governor.refreshDeadman(t);  // the operator keeps holding engage
    const GovernorOutput out = governor.cycle(t, in, robot, X_WM);
    audit(t, out);
    if (out.joints) robot.joints = *out.joints;
    return out;
  }

  // The operator's emergency stop at t, between cycles, recorded like a cycle's output.
  GovernorOutput emergencyStop(double t) {
    const GovernorOutput out = governor.emergencyStop(t);
    audit(t, out);
    return out;
  }

  void audit(double t, const GovernorOutput& out) {
    stream.check(t, out.joints);
    if (out.send_stop) stream.stopSent(t, StopCommand::Immediate);
    if (out.send_slow_stop) stream.stopSent(t, StopCommand::Slow);
  }

  SafetyGovernor governor;
  RobotFeedback robot;
  StreamAudit stream;

 private:
  Pose X_WB_;
  std::optional<GripperInput> last_seen_;
};

}  // namespace pamc::testing
