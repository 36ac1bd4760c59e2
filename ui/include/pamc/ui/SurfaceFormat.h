#pragma once
// The OpenGL surface every window of the app uses, as VTK 9.1 needs it: OpenGL 3.2 core,
// double buffered, RGBA8, depth 8, no stencil, no multisampling; contexts shared so a view can
// move to another top-level window (a floating dock) without losing VTK's resources.
// Call before the QApplication is constructed (pamc-studio's main and the GUI tests do).

namespace pamc::ui {

void installDefaultSurfaceFormat();

}  // namespace pamc::ui
