// pamc-studio --screenshot on a real (virtual) display: it starts, renders the main window with
// its 3D scene, writes a PNG and exits 0. The picture must contain the 3D view's background and
// the axes' colours, i.e. the OpenGL content made it into the file, not a black hole.

#include <QImage>
#include <QProcess>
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
  studio.start(QStringLiteral(PAMC_STUDIO_EXE), {QStringLiteral("--screenshot"), path});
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
  int background = 0, red = 0, green = 0, blue = 0, black = 0;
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
    }
  }
  const int pixels = image.width() * image.height();
  EXPECT_GT(colours.size(), 200u) << "a nearly uniform picture";
  EXPECT_GT(background, pixels / 3) << "the 3D view's background fills too little of the window";
  EXPECT_GT(red, 50) << "no x axis in the picture";
  EXPECT_GT(green, 50) << "no y axis in the picture";
  EXPECT_GT(blue, 50) << "no z axis in the picture";
  EXPECT_LT(black, pixels / 20) << "black areas: the OpenGL content was not captured";
}

}  // namespace
