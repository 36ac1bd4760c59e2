#pragma once
// Named viewpoints of the 3D scene, relative to the robot base B (W while B is unknown):
// Front looks from +x of B towards the base with z up (y of B to the right); Top looks down z of
// B with the robot's front at the bottom of the screen (y to the right); Oblique looks from the
// front, the robot's right (-y) and above. Each frames everything in the scene, axes included, except
// the workspace box, which may extend beyond the picture.

namespace pamc::ui {

enum class CameraPreset { Front, Top, Oblique };

}  // namespace pamc::ui
