#pragma once
// The simulated studio that the threaded teleoperation tests run against in real time, with
// the loop's configuration holding the true base pose and mounts as its calibration. Quiet (no
// occlusions, no glitches) unless a test asks for the tracker's faults; each test file sets
// the time limits it judges by.

#include "pamc/core/StudioConfig.h"
#include "pamc/devices/sim/SimulatedDevices.h"

#include <memory>

namespace pamc::testing {

struct TeleopRig {
  std::shared_ptr<devices::SimulatedStudioRunner> runner;
  core::StudioConfig config;
  core::Pose X_WB;
};

inline TeleopRig makeTeleopRig(devices::GripperMotion motion, bool tracker_faults = false) {
  devices::SimulatedStudioConfig scene;
  scene.gripper_motion = motion;
  if (!tracker_faults) {
    scene.tracker.occlusions_per_s = 0.0;
    scene.tracker.glitches_per_s = 0.0;
  }
  TeleopRig rig;
  rig.runner = std::make_shared<devices::SimulatedStudioRunner>(scene);
  const devices::StudioTruth truth = rig.runner->withStudio([](devices::SimulatedStudio& s) { return s.truth(); });
  rig.X_WB = truth.X_WB;
  rig.config.X_FT = truth.X_FT;
  rig.config.X_FTc = truth.X_FTc;
  rig.config.reference_body = devices::kReferenceBody;
  rig.config.gripper_body = devices::kGripperBody;
  return rig;
}

}  // namespace pamc::testing
