#pragma once
// The studio's look: the Fusion style with a dark palette (the default: studio floors are dark)
// or a light one, for the whole application. The dark palette keeps the colours the panels use
// for meaning legible (signalColour(): a halt's red, amber warnings, green and blue states, each a
// lighter shade on the dark palette) and the red emergency stop, which paints its own background. Charts follow the palette through styleChart(). GUI thread only.

#include <QColor>
#include <QPalette>
#include <QString>

#include <optional>

class QChart;

namespace pamc::ui {

enum class Theme { Dark, Light };

// "dark" or "light", as on the command line and in the settings.
QString themeName(Theme theme);
// The theme of that name (case-insensitive, surrounding spaces ignored); nullopt for another.
std::optional<Theme> themeFromName(const QString& name);

QPalette themePalette(Theme theme);
// The theme whose window colour the palette has (dark when the window is darker than mid-grey).
Theme themeOf(const QPalette& palette);

// Sets the Fusion style and the theme's palette on the application: every widget follows.
void applyTheme(Theme theme);

// The colours the panels give meaning to, readable on the palette's window and base colours:
// darker shades on a light palette, lighter ones on a dark palette.
enum class Signal { Danger, Warning, Good, Info, Neutral };
QColor signalColour(Signal signal, const QPalette& palette);
// The same as a style-sheet colour, "#rrggbb".
QString signalColourName(Signal signal, const QPalette& palette);

// A chart's background, plot area, axes, grid and legend in the palette's colours (its series
// keep theirs).
void styleChart(QChart& chart, const QPalette& palette);

}  // namespace pamc::ui
