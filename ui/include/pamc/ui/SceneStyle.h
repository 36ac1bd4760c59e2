#pragma once
// How the scene looks: per-frame label, axis length and visibility, and the colours of the
// robot, bodies, workspace, keep-out boxes, clearance label, ghost, floor grid, camera and
// tracker. It is the display half of the data/display split (the data is SceneModel): the same
// model can be shown by two views with different styles.
//
// Usage: start from SceneStyle::studioDefaults(), change what you need, SceneView::setStyle().
// Axes are always drawn x red, y green, z blue.

#include <QColor>
#include <QString>

#include <map>
#include <string>

namespace pamc::ui {

struct FrameStyle {
  QString label;                 // drawn next to the origin; empty draws no label
  double axisLength_mm = 100.0;
  bool visible = true;
  QColor labelColor = QColor(235, 235, 235);
};

struct SceneStyle {
  QColor background = QColor(30, 34, 42);

  // Styles of named frames; frames without an entry get defaultFrameStyle(name).
  std::map<std::string, FrameStyle> frames;

  bool robotVisible = true;
  QColor robotColor = QColor(205, 208, 214);       // the links, shaded
  QColor robotJointColor = QColor(70, 78, 92);     // the joint housings about each joint axis
  double robotLinkRadius_mm = 18.0;                // links without the model's capsules

  bool bodiesVisible = true;
  QColor markerColor = QColor(240, 240, 240);
  QColor hiddenMarkerColor = QColor(110, 110, 110);  // a body the tracker does not see now
  double markerRadius_mm = 6.0;
  double bodyAxisLength_mm = 60.0;

  bool workspaceVisible = true;
  QColor workspaceColor = QColor(90, 160, 220);

  bool keepOutVisible = true;
  QColor keepOutColor = QColor(225, 60, 60);
  double keepOutOpacity = 0.22;  // the faces; the edges are drawn opaque

  QColor clearanceColor = QColor(255, 200, 60);  // the clearance label, and the links it names

  // The floor grid: a line every 100 mm, a brighter one and a label every 500 mm.
  bool floorVisible = true;
  QColor floorMinorColor = QColor(52, 58, 70);
  QColor floorMajorColor = QColor(84, 94, 112);
  QColor floorLabelColor = QColor(150, 160, 178);

  // The camera at T with its view frustum, and the tracker at K with its measurement volume.
  bool camerasVisible = true;
  QColor cameraBodyColor = QColor(45, 50, 60);
  QColor frustumColor = QColor(120, 220, 255);  // the frustum's edges
  QColor trackerBodyColor = QColor(40, 44, 52);
  QColor trackerVolumeColor = QColor(125, 110, 220);  // the measurement volume's edges

  bool ghostVisible = true;
  QColor ghostColor = QColor(255, 170, 40);
  double ghostOpacity = 0.4;
  double ghostAxisLength_mm = 80.0;

  FrameStyle frameStyle(const std::string& name) const;
  static FrameStyle defaultFrameStyle(const std::string& name);

  // Labels and sizes for the project's frames W, B, F, Tc, T, C and K.
  static SceneStyle studioDefaults();
};

}  // namespace pamc::ui
