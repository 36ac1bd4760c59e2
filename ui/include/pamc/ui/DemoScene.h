#pragma once
// The static scene pamc-studio shows before any device is connected: an illustrative studio
// layout (tracker reference W, the robot base B, the robot model at a posture, the CRBM Tc and
// the camera T on the flange, the workspace box), read from a JSON resource so the numbers are
// data, not code. It is a picture of the frames, not a calibration: the status bar says so.
//
// The file (format "pamc-demo-scene/1", mm and degrees where the key says so):
//   base_in_world, body_in_flange, camera_in_flange: 4x4 poses as in frames-and-formats.md
//   robot_model: "rm65b" or "rm75b";  joints_deg: one angle per joint
//   workspace_in_base: { "min": [x,y,z], "max": [x,y,z] }
//   reference_markers, crbm_markers: marker centres [[x,y,z],...] in W and in Tc
//   description: one line for the status bar

#include "pamc/ui/SceneModel.h"

#include <QString>

namespace pamc::ui {

inline constexpr const char* kDemoSceneResource = ":/studio/demo-scene.json";

struct DemoSceneInfo {
  QString description;
  QString robotModel;
};

// Fills the model (frames W, B, F, Tc, T, the robot's link frames, the bodies "reference" and
// "crbm", the workspace). Throws core::InputError naming the file and key on bad content.
DemoSceneInfo loadDemoScene(SceneModel& model, const QString& path = QString::fromLatin1(kDemoSceneResource));

}  // namespace pamc::ui
