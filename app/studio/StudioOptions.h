#pragma once
// pamc-studio's command line, parsed once in main() before anything is shown.

#include "pamc/ui/Theme.h"

#include <QString>
#include <QStringList>

#include <optional>

namespace pamc::studio {

struct StudioOptions {
  std::optional<QString> screenshotPath;  // --screenshot FILE.png: render, write, exit
  std::optional<QString> screenshotPage;  // --screenshot-page NAME: fill that screen first
  bool simulated = false;                 // --sim: tracker and robot on the simulated studio
  std::optional<QString> trackerUri;      // --tracker URI
  std::optional<QString> robotUri;        // --robot URI
  std::optional<QString> configPath;      // --config FILE (pamc-studio/1)
  std::optional<QString> historyFolder;   // --history DIR
  std::optional<ui::Theme> theme;         // --theme dark|light
  int screenshotTimeoutMs = 20000;        // give up when no 3D frame came by then
};

// Parses the arguments; on --help/--version or an error it prints and returns the exit code in
// exitCode (and nullopt).
std::optional<StudioOptions> parseStudioOptions(const QStringList& arguments, int& exitCode);

}  // namespace pamc::studio
