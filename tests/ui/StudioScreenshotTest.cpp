// pamc-studio --sim --screenshot on a real (virtual) display: it starts on the simulated studio,
// renders the main window with its 3D scene and panels, writes a PNG and exits 0. The picture
// must contain the 3D view's background and the axes' colours (the OpenGL content made it into
// the file, not a black hole) and the emergency stop button at the top. Settings go to a
// temporary folder so the test neither reads nor changes the user's.

#include <QImage>
#include <QProcess>
#include <QProcessEnvironment>
#include <QTemporaryDir>

#include <gtest/gtest.h>

#include <set>

namespace {

bool close(const QColor& a, const QColor& b, int tolerance) {
  return std::abs(a.red() - b.red()) <= tolerance && std::abs(a.green() - b.green()) <= tolerance &&
         std::abs(a.blue() - b.blue()) <= tolerance;
}

TEST(StudioScreenshot, WritesTheMainWindowWithItsSceneAsPng) {
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  const QString path = dir.filePath(QStringLiteral("studio.png"));
  QProcess studio;
  studio.setProcessChannelMode(QProcess::MergedChannels);
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert(QStringLiteral("XDG_CONFIG_HOME"), dir.filePath(QStringLiteral("config")));
  env.insert(QStringLiteral("XDG_DATA_HOME"), dir.filePath(QStringLiteral("data")));
  studio.setProcessEnvironment(env);
  studio.start(QStringLiteral(PAMC_STUDIO_EXE), {QStringLiteral("--sim"), QStringLiteral("--screenshot"), path});
  ASSERT_TRUE(studio.waitForStarted(10000)) << studio.errorString().toStdString();
  ASSERT_TRUE(studio.waitForFinished(60000)) << "pamc-studio did not exit within 60 s";
  const std::string output = studio.readAll().toStdString();
  ASSERT_EQ(studio.exitStatus(), QProcess::NormalExit) << output;
  ASSERT_EQ(studio.exitCode(), 0) << output;

  const QImage image(path);
  ASSERT_FALSE(image.isNull()) << "no readable PNG at " << path.toStdString() << "\n" << output;
  EXPECT_GE(image.width(), 1000);
  EXPECT_GE(image.height(), 600);

  std::set<QRgb> colours;
  int background = 0, red = 0, green = 0, blue = 0, black = 0, stopButton = 0;
  const QColor kBackground(30, 34, 42);
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      const QColor c = image.pixelColor(x, y);
      colours.insert(c.rgb());
      if (close(c, kBackground, 2)) ++background;
      if (close(c, QColor(230, 40, 40), 12)) ++red;
      if (close(c, QColor(40, 200, 60), 12)) ++green;
      if (close(c, QColor(50, 110, 255), 12)) ++blue;
      if (c.rgb() == qRgb(0, 0, 0)) ++black;
      if (y < 120 && close(c, QColor(196, 30, 30), 6)) ++stopButton;
    }
  }
  const int pixels = image.width() * image.height();
  EXPECT_GT(colours.size(), 200u) << "a nearly uniform picture";
  // The panels around it take about two thirds of the window.
  EXPECT_GT(background, pixels / 5) << "the 3D view's background fills too little of the window";
  EXPECT_GT(stopButton, 5000) << "no emergency stop button at the top of the window";
  EXPECT_GT(red, 50) << "no x axis in the picture";
  EXPECT_GT(green, 50) << "no y axis in the picture";
  EXPECT_GT(blue, 50) << "no z axis in the picture";
  EXPECT_LT(black, pixels / 20) << "black areas: the OpenGL content was not captured";
}

}  // namespace
