#include "pamc/ui/SceneStyle.h"

namespace pamc::ui {

FrameStyle SceneStyle::frameStyle(const std::string& name) const {
  const auto it = frames.find(name);
  return it != frames.end() ? it->second : defaultFrameStyle(name);
}

FrameStyle SceneStyle::defaultFrameStyle(const std::string& name) {
  FrameStyle style;
  style.label = QString::fromStdString(name);
  return style;
}

SceneStyle SceneStyle::studioDefaults() {
  SceneStyle style;
  auto frame = [](const char* label, double length_mm, QColor colour) {
    FrameStyle f;
    f.label = QString::fromLatin1(label);
    f.axisLength_mm = length_mm;
    f.labelColor = colour;
    return f;
  };
  style.frames["W"] = frame("W", 200.0, QColor(255, 255, 255));
  style.frames["B"] = frame("B", 150.0, QColor(255, 225, 120));
  style.frames["F"] = frame("F", 100.0, QColor(170, 220, 255));
  style.frames["Tc"] = frame("Tc", 60.0, QColor(200, 255, 170));
  style.frames["T"] = frame("T", 70.0, QColor(255, 190, 230));
  style.frames["C"] = frame("C", 80.0, QColor(255, 200, 140));
  style.frames["K"] = frame("K", 150.0, QColor(200, 190, 255));
  return style;
}

}  // namespace pamc::ui
