#include "pamc/ui/Theme.h"

#include <QAbstractAxis>
#include <QApplication>
#include <QChart>
#include <QLegend>
#include <QStyle>
#include <QStyleFactory>

namespace pamc::ui {

QString themeName(Theme theme) { return theme == Theme::Dark ? QStringLiteral("dark") : QStringLiteral("light"); }

std::optional<Theme> themeFromName(const QString& name) {
  const QString n = name.trimmed().toLower();
  if (n == QLatin1String("dark")) return Theme::Dark;
  if (n == QLatin1String("light")) return Theme::Light;
  return std::nullopt;
}

QPalette themePalette(Theme theme) {
  if (theme == Theme::Light) {
    // Fusion's own palette: light greys, black text.
    QStyle* fusion = QStyleFactory::create(QStringLiteral("Fusion"));
    QPalette palette = fusion ? fusion->standardPalette() : QPalette(QColor(239, 239, 239));
    delete fusion;
    return palette;
  }
  // Dark grey rather than black (edges and text stay apart), text a soft white.
  const QColor window(45, 48, 53), base(31, 34, 38), text(228, 230, 233), disabledText(125, 130, 137);
  QPalette p;
  p.setColor(QPalette::Window, window);
  p.setColor(QPalette::WindowText, text);
  p.setColor(QPalette::Base, base);
  p.setColor(QPalette::AlternateBase, QColor(40, 44, 49));
  p.setColor(QPalette::ToolTipBase, QColor(58, 63, 69));
  p.setColor(QPalette::ToolTipText, QColor(240, 240, 240));
  p.setColor(QPalette::PlaceholderText, QColor(138, 143, 150));
  p.setColor(QPalette::Text, text);
  p.setColor(QPalette::Button, QColor(56, 60, 66));
  p.setColor(QPalette::ButtonText, text);
  p.setColor(QPalette::BrightText, QColor(255, 107, 107));
  p.setColor(QPalette::Light, QColor(78, 83, 90));
  p.setColor(QPalette::Midlight, QColor(64, 69, 76));
  p.setColor(QPalette::Mid, QColor(38, 41, 45));
  p.setColor(QPalette::Dark, QColor(26, 28, 31));
  p.setColor(QPalette::Shadow, QColor(14, 15, 17));
  p.setColor(QPalette::Highlight, QColor(47, 109, 181));
  p.setColor(QPalette::HighlightedText, Qt::white);
  p.setColor(QPalette::Link, QColor(110, 178, 255));
  p.setColor(QPalette::LinkVisited, QColor(170, 140, 255));
  for (QPalette::ColorRole role : {QPalette::WindowText, QPalette::Text, QPalette::ButtonText})
    p.setColor(QPalette::Disabled, role, disabledText);
  p.setColor(QPalette::Disabled, QPalette::Base, QColor(38, 41, 45));
  p.setColor(QPalette::Disabled, QPalette::Button, QColor(48, 51, 56));
  p.setColor(QPalette::Disabled, QPalette::Highlight, QColor(70, 75, 82));
  p.setColor(QPalette::Disabled, QPalette::HighlightedText, disabledText);
  return p;
}

Theme themeOf(const QPalette& palette) {
  return palette.color(QPalette::Window).lightness() < 128 ? Theme::Dark : Theme::Light;
}

void applyTheme(Theme theme) {
  if (QApplication::style()->name().compare(QLatin1String("fusion"), Qt::CaseInsensitive) != 0)
    QApplication::setStyle(QStringLiteral("Fusion"));
  QApplication::setPalette(themePalette(theme));
}

QColor signalColour(Signal signal, const QPalette& palette) {
  const bool dark = themeOf(palette) == Theme::Dark;
  switch (signal) {
    case Signal::Danger: return dark ? QColor(255, 110, 110) : QColor(210, 48, 48);
    case Signal::Warning: return dark ? QColor(232, 172, 40) : QColor(192, 138, 0);
    case Signal::Good: return dark ? QColor(86, 204, 110) : QColor(46, 158, 68);
    case Signal::Info: return dark ? QColor(96, 170, 255) : QColor(42, 127, 212);
    case Signal::Neutral: return dark ? QColor(160, 165, 172) : QColor(128, 128, 128);
  }
  return palette.color(QPalette::WindowText);
}

QString signalColourName(Signal signal, const QPalette& palette) { return signalColour(signal, palette).name(); }

void styleChart(QChart& chart, const QPalette& palette) {
  const QColor text = palette.color(QPalette::WindowText);
  const QColor grid = palette.color(QPalette::Mid).lightness() < 128 ? palette.color(QPalette::Light)
                                                                     : palette.color(QPalette::Midlight);
  chart.setBackgroundBrush(palette.brush(QPalette::Base));
  chart.setBackgroundPen(Qt::NoPen);
  chart.setPlotAreaBackgroundVisible(false);
  chart.setTitleBrush(text);
  chart.legend()->setLabelColor(text);
  for (QAbstractAxis* axis : chart.axes()) {
    axis->setLabelsColor(text);
    axis->setTitleBrush(text);
    axis->setGridLineColor(grid);
    axis->setLinePenColor(grid);
  }
}

}  // namespace pamc::ui
