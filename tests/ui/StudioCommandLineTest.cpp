// pamc-studio's command line on the offscreen platform (inherited from this test's main): bad
// options are refused with exit code 2, --help succeeds, and --screenshot works even without
// OpenGL (the picture then shows the fallback).

#include <QImage>
#include <QProcess>
#include <QTemporaryDir>

#include <gtest/gtest.h>

namespace {

struct StudioRun {
  int exitCode = -1;
  std::string output;
};

StudioRun runStudio(const QStringList& arguments) {
  QProcess studio;
  studio.setProcessChannelMode(QProcess::MergedChannels);
  studio.start(QStringLiteral(PAMC_STUDIO_EXE), arguments);
  EXPECT_TRUE(studio.waitForStarted(10000)) << studio.errorString().toStdString();
  EXPECT_TRUE(studio.waitForFinished(30000)) << "pamc-studio did not exit";
  EXPECT_EQ(studio.exitStatus(), QProcess::NormalExit);
  return {studio.exitCode(), studio.readAll().toStdString()};
}

TEST(StudioCommandLine, RefusesUnknownOptionsAndArguments) {
  StudioRun run = runStudio({QStringLiteral("--no-such-option")});
  EXPECT_EQ(run.exitCode, 2) << run.output;
  EXPECT_NE(run.output.find("no-such-option"), std::string::npos) << run.output;
  run = runStudio({QStringLiteral("stray")});
  EXPECT_EQ(run.exitCode, 2) << run.output;
  run = runStudio({QStringLiteral("--screenshot")});
  EXPECT_EQ(run.exitCode, 2) << run.output;
}

TEST(StudioCommandLine, HelpListsTheScreenshotOption) {
  const StudioRun run = runStudio({QStringLiteral("--help")});
  EXPECT_EQ(run.exitCode, 0) << run.output;
  EXPECT_NE(run.output.find("--screenshot"), std::string::npos) << run.output;
}

TEST(StudioCommandLine, ScreenshotWorksWithoutOpenGL) {
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  const QString path = dir.filePath(QStringLiteral("offscreen.png"));
  const StudioRun run = runStudio({QStringLiteral("--screenshot"), path});
  ASSERT_EQ(run.exitCode, 0) << run.output;
  const QImage image(path);
  ASSERT_FALSE(image.isNull());
  EXPECT_GE(image.width(), 1000);

  const StudioRun unwritable = runStudio({QStringLiteral("--screenshot"), dir.filePath(QStringLiteral("missing/x.png"))});
  EXPECT_EQ(unwritable.exitCode, 1) << unwritable.output;
  EXPECT_NE(unwritable.output.find("missing/x.png"), std::string::npos) << unwritable.output;
}

}  // namespace
