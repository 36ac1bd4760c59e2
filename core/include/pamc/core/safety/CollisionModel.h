#pragma once
// The whole-arm collision model: each link of the arm as a capsule sized from the arm's real
// dimensions, the camera volume (safety.camera_volume_mm, a box in the camera frame T), the
// floor and the studio's keep-out boxes (safety.keep_out, in W or B), with self-collision
// between links that are not neighbours. It answers the one question the safety governor, the
// calibration planner and `robot movej` ask: how close does posture q bring any part of the arm
// to something it must not touch, and is a straight joint move clear all along.
//
//   CollisionModel model(chain, limits, X_WB, X_FT);
//   const Clearance c = model.clearance(q);      // c.distance_mm, c.between
//   if (auto block = model.checkJointPath(q0, q1)) ... block->reason ...
//
// The bodies: "base" (the fixed column up to the shoulder), "upper arm", "forearm", "wrist" (the
// J5 module about the wrist centre), "flange" (the J6 module ending at the flange face) and
// "camera volume"; obstacles: "floor" (z = floor_z_mm in B) and every keep-out box. The base
// cannot move, so it is exempt from both (it stands on the floor, perhaps on a table that a box
// describes): they constrain the moving bodies. Neighbouring links, and the camera volume with
// the wrist and flange it is mounted on, are exempt from each other; so are the forearm and the
// flange, whose approach the J5 limit already bounds.
//
// clearance() costs a few microseconds (bench/CollisionBench.cpp): capsule pairs and the floor
// in closed form, boxes with FCL only where a cheap lower bound says the pair could be the
// closest; it does not allocate except for copying the pair's name into the result.
//
// Distances are computed with FCL (a private dependency: no FCL type in this header). Pure and
// const after construction; safe to use from several threads on separate instances.

#include "pamc/core/kinematics/SerialChain.h"
#include "pamc/core/teleop/SafetyLimits.h"

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace pamc::core {

struct Clearance {
  // The smallest signed distance between two bodies that must stay apart: negative when they
  // overlap (how deep), so that a move out of an overlap still shows as gaining distance.
  double distance_mm = std::numeric_limits<double>::infinity();
  std::string between;  // the two bodies, e.g. "forearm and keep-out \"tracker stand\""
};

// The smallest clearance at a posture and where it is: the closest point on each of the two
// bodies, in B, in the order Clearance::between names them (the floor's point, or a keep-out
// box's, second). Where the bodies overlap, the two points span the deepest overlap.
struct ClearancePoints {
  Clearance clearance;
  Eigen::Vector3d first_mm = Eigen::Vector3d::Zero(), second_mm = Eigen::Vector3d::Zero();
};

// A segment with a radius, in the base frame B: how a link is modelled (and drawn).
struct Capsule {
  std::string name;  // "upper arm", "forearm", ...
  Eigen::Vector3d a_mm, b_mm;
  double radius_mm = 0.0;
};

// A box placed in B (a keep-out box, or the camera volume at a posture).
struct PlacedBox {
  std::string name;
  Pose X_BBox;                 // the box frame in B (W for a keep-out box in W, T for the camera)
  Eigen::Vector3d min_mm, max_mm;  // extent in its own frame
};

struct PathBlock {
  double fraction = 0.0;       // where along the move (0 start, 1 end) clearance is first lost
  JointVector joints;          // the posture there
  Clearance clearance;
  std::string reason;          // one sentence for the operator
};

class CollisionModel {
 public:
  // limits: camera_volume_mm, keep_out, floor_z_mm, min_clearance_mm. X_WB places the keep-out
  // boxes given in W; X_FT the camera volume. Throws InputError for a chain without collision
  // geometry (known: rm65b, rm75b) and for an empty camera volume or keep-out box.
  CollisionModel(const SerialChain& chain, const SafetyLimits& limits, const Pose& X_WB, const Pose& X_FT);
  ~CollisionModel();
  CollisionModel(CollisionModel&&) noexcept;
  CollisionModel& operator=(CollisionModel&&) noexcept;

  // Throws InputError when q has the wrong number of joints.
  Clearance clearance(const JointVector& q) const;
  // The same, with the two closest points (for drawing; dearer than clearance() where the
  // closest pair involves a box).
  ClearancePoints clearancePoints(const JointVector& q) const;
  // The first posture on the straight joint-space move q_from -> q_to where the clearance falls
  // below min_clearance_mm (sampled so that no point of the arm moves more than 5 mm between
  // checks, then narrowed down to a fraction of a millimetre), or nullopt when the whole move is
  // clear. A move that starts below the clearance is allowed as long as it never gets closer
  // than where it started.
  std::optional<PathBlock> checkJointPath(const JointVector& q_from, const JointVector& q_to) const;

  // For drawing: the link capsules and the camera volume at q, and the keep-out boxes, all in B.
  std::vector<Capsule> linkCapsules(const JointVector& q) const;
  PlacedBox cameraVolume(const JointVector& q) const;
  std::vector<PlacedBox> keepOutBoxes() const;
  double minClearanceMm() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pamc::core
