// GoogleTest main for the rendering tests: they need an X display with GLX on the xcb platform
// (tests/ui/run-under-xvfb provides one). Anywhere else they SKIP with exit code 77 and say why,
// rather than crash inside Qt or pass without having drawn anything.

#include "pamc/ui/SurfaceFormat.h"

#include <QApplication>

#include <gtest/gtest.h>

#include <cstdio>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (GTEST_FLAG_GET(list_tests)) return RUN_ALL_TESTS();
  if (qgetenv("QT_QPA_PLATFORM") != "xcb" || qEnvironmentVariableIsEmpty("DISPLAY")) {
    std::printf("SKIP: the rendering tests need QT_QPA_PLATFORM=xcb and an X display (DISPLAY); "
                "run them through tests/ui/run-under-xvfb, as ctest does\n");
    return 77;
  }
  pamc::ui::installDefaultSurfaceFormat();
  QApplication app(argc, argv);
  return RUN_ALL_TESTS();
}
