#pragma once
// The static scene pamc-studio shows before any device is connected. What the studio
// configuration knows (robot model, CRBM mount X_FTc, camera mount X_FT, workspace box, body
// names) comes from a core::StudioConfig; what only a live studio would tell (where the base
// stands in W, the robot's posture, the marker layouts) comes from a small JSON resource, so the
// numbers are data, not code. It is a picture of the frames, not a calibration: the status bar
// says so.
//
// The file (format "pamc-demo-scene/1", mm, and degrees where the key says so):
//   base_in_world: a 4x4 pose as in frames-and-formats.md (X_WB of the picture)
//   tracker_in_world: optional, a 4x4 pose X_WK of the tracker camera K
//   joints_deg: one angle per joint of the configured robot model, within its limits
//   reference_markers, crbm_markers: marker centres [[x,y,z],...] in W and in Tc
//   description: one line for the status bar

#include "pamc/core/StudioConfig.h"
#include "pamc/ui/SceneModel.h"

#include <QString>

namespace pamc::ui {

inline constexpr const char* kDemoSceneResource = ":/studio/demo-scene.json";

struct DemoSceneInfo {
  QString description;
  QString robotModel;
};

// Fills the model (frames W, B, F, Tc, T and K when given, the robot's link frames and the
// collision model's link capsules, the reference and CRBM bodies under the configuration's
// names, the workspace box, the floor, the camera and the tracker). Throws core::InputError naming the file
// and key on bad content, leaving the model untouched.
DemoSceneInfo loadDemoScene(SceneModel& model, const core::StudioConfig& config = {},
                            const QString& path = QString::fromLatin1(kDemoSceneResource));

}  // namespace pamc::ui
