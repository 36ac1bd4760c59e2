#pragma once
// Every limit the safety governor enforces, with defaults taken from established servoing and
// surgical teleoperation stacks (devices.md). All of them are keys of the studio configuration.

#include <Eigen/Core>

#include <string>
#include <vector>

namespace pamc::core {

// An axis-aligned box that no part of the arm, the camera volume or the flange may enter,
// given in the tracker reference W or in the robot base B (safety.keep_out).
struct KeepOutBox {
  enum class Frame { World, Base };
  std::string name;
  Frame frame = Frame::World;
  Eigen::Vector3d min_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_mm = Eigen::Vector3d::Zero();
};

// An axis-aligned box in a body's own frame (the camera volume, in T).
struct LocalBox {
  Eigen::Vector3d min_mm;
  Eigen::Vector3d max_mm;
};

struct SafetyLimits {
  double max_data_age_ms = 50.0;           // gripper frame or reference W older than this: halt
  double max_frame_jump_mm = 50.0;         // per tracker frame: no hand moves this fast
  double max_frame_jump_deg = 30.0;
  double max_linear_speed_mm_s = 250.0;    // at the camera
  double max_angular_speed_deg_s = 45.0;
  double joint_speed_fraction = 0.5;       // of the model's maximum joint speeds
  double max_joint_acceleration_deg_s2 = 400.0;
  double joint_limit_margin_deg = 5.0;
  // Workspace box of the camera and the flange in the base frame, and the floor (a plane z =
  // floor_z_mm in the base frame) that they keep floor_clearance_mm above.
  Eigen::Vector3d workspace_min_mm{-700.0, -700.0, -200.0};
  Eigen::Vector3d workspace_max_mm{700.0, 700.0, 900.0};
  double floor_z_mm = -50.0;
  double floor_clearance_mm = 50.0;
  // Condition number of the position-scaled Jacobian: slow down past the first, stop at the
  // second (motion that lowers it is still allowed).
  double singularity_slowdown_condition = 40.0;
  double singularity_stop_condition = 80.0;
  // Drift watchdog: tracked robot body against X_WB * X_BF * X_FM. A body pose relative to W
  // carries W's rotation noise times the distance between them (about 1 mm per frame at 2 m),
  // so the disagreement is averaged (exponentially, over drift_filter_ms) before it is judged,
  // and the motion between the tracker's and the robot's sampling instants is allowed for at
  // drift_timing_ms times the camera's speed.
  double drift_position_mm = 2.0;
  double drift_rotation_deg = 1.0;
  double drift_filter_ms = 200.0;
  double drift_timing_ms = 20.0;
  // Aligned mode: attitudes further apart than this at engagement need a confirmed alignment
  // move, made at alignment_speed_fraction of the speed caps, until within alignment_done_deg.
  double alignment_tolerance_deg = 5.0;
  double alignment_done_deg = 0.5;
  double alignment_speed_fraction = 0.2;
  double robot_ack_timeout_ms = 100.0;     // a command not acknowledged for this long: off
  // Dead-man heartbeat: engagement lapses when the operator's hold was not refreshed for this long.
  double deadman_timeout_ms = 150.0;
  // Reduced-speed mode (on at the first engagement after connecting): the camera's speed cap.
  double reduced_speed_mm_s = 250.0;
  // Whole-arm collision model: every body keeps min_clearance_mm from every other it may not
  // touch; motion toward an obstacle slows over the clearance_slowdown_mm above that.
  double min_clearance_mm = 20.0;
  double clearance_slowdown_mm = 100.0;
  std::vector<KeepOutBox> keep_out;
  // The camera body in T (optical: +z looks): 40 mm ahead of the lens centre to 160 mm behind.
  LocalBox camera_volume_mm{{-60.0, -60.0, -160.0}, {60.0, 60.0, 40.0}};
};

}  // namespace pamc::core
