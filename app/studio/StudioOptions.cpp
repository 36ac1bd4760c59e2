#include "StudioOptions.h"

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
  return options;
}

}  // namespace pamc::studio
