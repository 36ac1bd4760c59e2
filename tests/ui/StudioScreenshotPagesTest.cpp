// pamc-studio --screenshot-page: each documentation screen is filled by the app itself (a PAMC
// calibration, a multi-pose drive and solve on the simulated robot) and written as PNG; unknown
// pages and a page without --screenshot are refused, and the multi-pose page never drives a
// robot that is not simulated. Runs on the offscreen platform inherited from this test's main.

#include <QFile>
#include <QImage>
#include <QProcess>
#include <QProcessEnvironment>
#include <QTemporaryDir>

#include "UiTestSupport.h"

#include <gtest/gtest.h>

namespace {

using namespace pamc::ui::test_support;

const QString kFastSim = QStringLiteral("sim://?speed=4&rate=150&occlusions=0");


TEST(StudioScreenshotPages, UnknownPagesAndAPageWithoutAFileAreRefused) {
  QTemporaryDir dir;
  StudioRun run = runStudio({QStringLiteral("--screenshot"), dir.filePath(QStringLiteral("x.png")),
                       QStringLiteral("--screenshot-page"), QStringLiteral("nonsense")});
  EXPECT_EQ(run.exitCode, 2) << run.output;
  EXPECT_NE(run.output.find("unknown page 'nonsense'"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("multi-pose"), std::string::npos) << run.output;
  run = runStudio({QStringLiteral("--screenshot-page"), QStringLiteral("pamc")});
  EXPECT_EQ(run.exitCode, 2) << run.output;
  EXPECT_NE(run.output.find("needs --screenshot"), std::string::npos) << run.output;
  run = runStudio({QStringLiteral("--help")});
  EXPECT_NE(run.output.find("--screenshot-page"), std::string::npos) << run.output;
}

TEST(StudioScreenshotPages, TheMultiPosePageNeverDrivesARealRobot) {
  QTemporaryDir dir;
  const QString png = dir.filePath(QStringLiteral("mp.png"));
  const StudioRun run = runStudio({QStringLiteral("--tracker"), kFastSim, QStringLiteral("--robot"),
                             QStringLiteral("realman://127.0.0.1:1"), QStringLiteral("--history"), dir.path(),
                             QStringLiteral("--screenshot"), png, QStringLiteral("--screenshot-page"),
                             QStringLiteral("multi-pose")});
  EXPECT_EQ(run.exitCode, 1) << run.output;
  EXPECT_NE(run.output.find("only with the simulated robot"), std::string::npos) << run.output;
  EXPECT_FALSE(QFile::exists(png));
}

TEST(StudioScreenshotPages, PamcAndMultiPosePagesAreFilledAndWritten) {
  QTemporaryDir dir;
  for (const char* page : {"pamc", "multi-pose"}) {
    const QString png = dir.filePath(QStringLiteral("%1.png").arg(QLatin1String(page)));
    const StudioRun run = runStudio({QStringLiteral("--tracker"), kFastSim, QStringLiteral("--robot"), kFastSim,
                               QStringLiteral("--history"), dir.path(), QStringLiteral("--screenshot"), png,
                               QStringLiteral("--screenshot-page"), QLatin1String(page)},
                              90000);
    EXPECT_EQ(run.exitCode, 0) << page << "\n" << run.output;
    const QImage image(png);
    ASSERT_FALSE(image.isNull()) << page << "\n" << run.output;
    EXPECT_GE(image.width(), 760) << page;  // the offscreen screen's 800 less the window's frame
    EXPECT_GE(image.height(), 500) << page;
  }
}

}  // namespace
