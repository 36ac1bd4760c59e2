// pamc-studio's command line on the offscreen platform (inherited from this test's main): bad
// options are refused with exit code 2, --help succeeds, and --screenshot works even without
// OpenGL (the picture then shows the fallback).

#include <QGuiApplication>
#include <QImage>
#include <QScreen>
#include <QFile>
#include <QProcess>
#include <QProcessEnvironment>
#include <QTemporaryDir>

#include "UiTestSupport.h"

#include <gtest/gtest.h>

namespace {

using namespace pamc::ui::test_support;


TEST(StudioCommandLine, RefusesUnknownOptionsAndArguments) {
  StudioRun run = runStudio({QStringLiteral("--no-such-option")});
  EXPECT_EQ(run.exitCode, 2) << run.output;
  EXPECT_NE(run.output.find("no-such-option"), std::string::npos) << run.output;
  run = runStudio({QStringLiteral("stray")});
  EXPECT_EQ(run.exitCode, 2) << run.output;
  run = runStudio({QStringLiteral("--screenshot")});
  EXPECT_EQ(run.exitCode, 2) << run.output;
  run = runStudio({QStringLiteral("--sim"), QStringLiteral("--tracker"), QStringLiteral("igtl://127.0.0.1:18944")});
  EXPECT_EQ(run.exitCode, 2) << run.output;
  EXPECT_NE(run.output.find("--sim cannot be combined"), std::string::npos) << run.output;
  run = runStudio({QStringLiteral("--theme"), QStringLiteral("purple")});
  EXPECT_EQ(run.exitCode, 2) << run.output;
  EXPECT_NE(run.output.find("unknown theme 'purple'"), std::string::npos) << run.output;
  run = runStudio({QStringLiteral("--robot"), QStringLiteral(" ")});
  EXPECT_EQ(run.exitCode, 2) << run.output;
  EXPECT_NE(run.output.find("--robot needs a value"), std::string::npos) << run.output;
}

TEST(StudioCommandLine, HelpListsTheScreenshotOption) {
  const StudioRun run = runStudio({QStringLiteral("--help")});
  EXPECT_EQ(run.exitCode, 0) << run.output;
  for (const char* option : {"--screenshot", "--sim", "--tracker", "--robot", "--config", "--history", "--theme"})
    EXPECT_NE(run.output.find(option), std::string::npos) << option << "\n" << run.output;
}

TEST(StudioCommandLine, ABrokenStudioConfigurationIsReportedAndTheAppStillStarts) {
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  const QString config = dir.filePath(QStringLiteral("studio.json"));
  QFile file(config);
  ASSERT_TRUE(file.open(QIODevice::WriteOnly));
  file.write(R"({"format": "pamc-studio/1", "robot_model": "rm65b", "no_such_key": 1})");
  file.close();
  const QString path = dir.filePath(QStringLiteral("shot.png"));
  const StudioRun run = runStudio({QStringLiteral("--sim"), QStringLiteral("--config"), config,
                                   QStringLiteral("--screenshot"), path});
  EXPECT_EQ(run.exitCode, 0) << run.output;
  EXPECT_NE(run.output.find("no_such_key"), std::string::npos) << run.output;
  EXPECT_FALSE(QImage(path).isNull());
}

TEST(StudioCommandLine, ScreenshotWorksWithoutOpenGL) {
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  const QString path = dir.filePath(QStringLiteral("offscreen.png"));
  const StudioRun run = runStudio({QStringLiteral("--screenshot"), path});
  ASSERT_EQ(run.exitCode, 0) << run.output;
  const QImage image(path);
  ASSERT_FALSE(image.isNull());
  // The window opens on the screen's available area (offscreen: 800x800) less its frame, no larger.
  const QSize available = QGuiApplication::primaryScreen()->availableGeometry().size().boundedTo(QSize(1600, 1000));
  EXPECT_LE(image.width(), available.width());
  EXPECT_LE(image.height(), available.height());
  EXPECT_GE(image.width(), available.width() - 20);
  EXPECT_GE(image.height(), available.height() - 40);

  const StudioRun unwritable = runStudio({QStringLiteral("--screenshot"), dir.filePath(QStringLiteral("missing/x.png"))});
  EXPECT_EQ(unwritable.exitCode, 1) << unwritable.output;
  EXPECT_NE(unwritable.output.find("missing/x.png"), std::string::npos) << unwritable.output;
}

}  // namespace
