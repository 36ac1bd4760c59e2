#include "StudioOptions.h"

#include "ScreenshotPages.h"

#include <QCommandLineParser>
#include <QCoreApplication>

#include <cstdio>

namespace pamc::studio {

std::optional<StudioOptions> parseStudioOptions(const QStringList& arguments, int& exitCode) {
  QCommandLineParser parser;
  parser.setApplicationDescription(
      QStringLiteral("PAMC Studio: calibrate a camera robot against an optical tracker and teleoperate it."));
  const QCommandLineOption help = parser.addHelpOption();
  const QCommandLineOption version = parser.addVersionOption();
  const QCommandLineOption screenshot(
      QStringLiteral("screenshot"),
      QStringLiteral("Render the main window once it has started, write it to <file> as PNG and exit "
                     "(0 on success)."),
      QStringLiteral("file"));
  parser.addOption(screenshot);
  const QCommandLineOption screenshotPage(
      QStringLiteral("screenshot-page"),
      QStringLiteral("With --screenshot: first fill one screen as an operator would, then shoot it. <name> is one "
                     "of %1 (multi-pose drives the simulated robot only).")
          .arg(screenshotPageNames().join(QStringLiteral(", "))),
      QStringLiteral("name"));
  parser.addOption(screenshotPage);
  const QCommandLineOption sim(QStringLiteral("sim"),
                               QStringLiteral("Connect the tracker and the robot to the simulated studio (sim://); "
                                              "also the default when no device was ever configured."));
  const QCommandLineOption tracker(QStringLiteral("tracker"),
                                   QStringLiteral("Tracker source: sim://, igtl://HOST:PORT, replay://FILE."),
                                   QStringLiteral("uri"));
  const QCommandLineOption robot(QStringLiteral("robot"),
                                 QStringLiteral("Robot source: sim://, realman://HOST:PORT, replay://FILE."),
                                 QStringLiteral("uri"));
  const QCommandLineOption config(QStringLiteral("config"),
                                  QStringLiteral("Studio configuration file (pamc-studio/1 JSON)."),
                                  QStringLiteral("file"));
  const QCommandLineOption history(QStringLiteral("history"),
                                   QStringLiteral("Folder where calibrations are saved (one new file per save)."),
                                   QStringLiteral("dir"));
  const QCommandLineOption theme(QStringLiteral("theme"),
                                 QStringLiteral("Colours: dark (the default) or light; the choice is kept (also in "
                                                "View > Dark Theme)."),
                                 QStringLiteral("name"));
  parser.addOptions({sim, tracker, robot, config, history, theme});

  if (!parser.parse(arguments)) {
    std::fprintf(stderr, "pamc-studio: %s\nTry 'pamc-studio --help'.\n", qPrintable(parser.errorText()));
    exitCode = 2;
    return std::nullopt;
  }
  if (parser.isSet(help)) {
    std::fputs(qPrintable(parser.helpText()), stdout);
    exitCode = 0;
    return std::nullopt;
  }
  if (parser.isSet(version)) {
    std::printf("pamc-studio %s\n", qPrintable(QCoreApplication::applicationVersion()));
    exitCode = 0;
    return std::nullopt;
  }
  if (!parser.positionalArguments().isEmpty()) {
    std::fprintf(stderr, "pamc-studio: unexpected argument '%s'\nTry 'pamc-studio --help'.\n",
                 qPrintable(parser.positionalArguments().first()));
    exitCode = 2;
    return std::nullopt;
  }
  StudioOptions options;
  if (parser.isSet(screenshot)) {
    const QString path = parser.value(screenshot);
    if (path.isEmpty()) {
      std::fprintf(stderr, "pamc-studio: --screenshot needs a file name\n");
      exitCode = 2;
      return std::nullopt;
    }
    options.screenshotPath = path;
  }
  if (parser.isSet(screenshotPage)) {
    const QString page = parser.value(screenshotPage).trimmed();
    if (!screenshotPageNames().contains(page)) {
      std::fprintf(stderr, "pamc-studio: --screenshot-page: unknown page '%s' (known: %s)\n", qPrintable(page),
                   qPrintable(screenshotPageNames().join(QStringLiteral(", "))));
      exitCode = 2;
      return std::nullopt;
    }
    if (!options.screenshotPath) {
      std::fprintf(stderr, "pamc-studio: --screenshot-page needs --screenshot FILE\n");
      exitCode = 2;
      return std::nullopt;
    }
    options.screenshotPage = page;
  }
  options.simulated = parser.isSet(sim);
  auto value = [&parser](const QCommandLineOption& option, const char* what) -> std::optional<QString> {
    if (!parser.isSet(option)) return std::nullopt;
    const QString v = parser.value(option).trimmed();
    if (v.isEmpty()) {
      std::fprintf(stderr, "pamc-studio: --%s needs a value\n", what);
      return QString();
    }
    return v;
  };
  options.trackerUri = value(tracker, "tracker");
  options.robotUri = value(robot, "robot");
  options.configPath = value(config, "config");
  options.historyFolder = value(history, "history");
  for (const auto* v : {&options.trackerUri, &options.robotUri, &options.configPath, &options.historyFolder}) {
    if (*v && (*v)->isEmpty()) {
      exitCode = 2;
      return std::nullopt;
    }
  }
  if (parser.isSet(theme)) {
    options.theme = ui::themeFromName(parser.value(theme));
    if (!options.theme) {
      std::fprintf(stderr, "pamc-studio: --theme: unknown theme '%s' (known: dark, light)\n",
                   qPrintable(parser.value(theme).trimmed()));
      exitCode = 2;
      return std::nullopt;
    }
  }
  if (options.simulated && (options.trackerUri || options.robotUri)) {
    std::fprintf(stderr, "pamc-studio: --sim cannot be combined with --tracker or --robot\n");
    exitCode = 2;
    return std::nullopt;
  }
  return options;
}

}  // namespace pamc::studio
