#pragma once
// The operator console's camera interaction: trackball camera on the mouse (left rotate, middle
// or shift+left pan, right drag or wheel zoom, ctrl+left spin) and nothing on the keyboard. The
// default VTK style also acts on single letters (w wireframe, s surface, f fly-to, r reset,
// 3 stereo, e and q quit the application...), which an operator typing elsewhere or pressing a
// hot key must never trigger. Camera presets are the app's actions, not keys of the style.

#include <vtkInteractorStyleTrackballCamera.h>

namespace pamc::ui {

class VtkInteractorStyle : public vtkInteractorStyleTrackballCamera {
 public:
  static VtkInteractorStyle* New();
  vtkTypeMacro(VtkInteractorStyle, vtkInteractorStyleTrackballCamera)

  void OnChar() override {}
  void OnKeyPress() override {}
  void OnKeyRelease() override {}

 protected:
  VtkInteractorStyle() = default;
  ~VtkInteractorStyle() override = default;
};

}  // namespace pamc::ui
