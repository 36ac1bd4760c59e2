#pragma once
// Turns a SceneModel and a SceneStyle into VTK actors in one vtkRenderer, and keeps the camera:
// presets (front, top, framing everything) and following a frame as it moves. It is lazy: model
// changes only mark parts dirty, and sync() rebuilds or re-poses just those, right before a
// render. Private to pamc_ui; VTK types are forward-declared so SceneView.cpp stays VTK-free.

#include "pamc/ui/CameraPreset.h"
#include "pamc/ui/SceneModel.h"
#include "pamc/ui/SceneStyle.h"

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <string>

class vtkRenderer;

namespace pamc::ui {

class VtkSceneRenderer {
 public:
  VtkSceneRenderer();
  ~VtkSceneRenderer();
  VtkSceneRenderer(const VtkSceneRenderer&) = delete;
  VtkSceneRenderer& operator=(const VtkSceneRenderer&) = delete;

  vtkRenderer* renderer() const;
  // Once the renderer is in its render window (before the first render): renders without
  // multisampling. VTK 9.1 otherwise draws into an 8-sample framebuffer, which a software
  // renderer pays for on every pixel of every frame.
  void prepareRenderWindow();

  void markDirty(ScenePart part);
  void setStyle(const SceneStyle& style);  // marks everything dirty

  // Applied at the next sync, once the actors exist to be framed.
  void requestCameraPreset(CameraPreset preset);
  void followFrame(std::optional<std::string> name);

  // Brings actors and camera up to date with the model. Call right before rendering.
  void sync(const SceneModel& model);

  // Display coordinates (device pixels, origin bottom-left) of a point of W with the current
  // camera and viewport; nullopt when the point is behind the camera.
  std::optional<Eigen::Vector2d> worldToDisplay(const Eigen::Vector3d& p_W) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> d;
};

}  // namespace pamc::ui
