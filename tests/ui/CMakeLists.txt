# ui tests. Two kinds:
#  - pamc-ui-tests: widget behaviour on the offscreen platform (no display, no OpenGL: the 3D view
#    must fall back). Its main() forces QT_QPA_PLATFORM=offscreen and QT_QPA_OFFSCREEN_NO_GLX=1.
#  - pamc-ui-render-tests: real pixels through VTK and Mesa's software OpenGL on a private Xvfb
#    display (run-under-xvfb). Without xvfb-run/Xvfb/xauth they SKIP (exit 77) with the reason.
pamc_add_test(pamc-ui-tests ui
  SOURCES
    OffscreenTestMain.cpp
    DemoSceneTest.cpp
    MainWindowLayoutTest.cpp
    MainWindowTest.cpp
    MultiPoseFlowTest.cpp
    OutputPanelTest.cpp
    SceneModelTest.cpp
    SceneViewFallbackTest.cpp
    StudioCommandLineTest.cpp
    StudioFlowTest.cpp
    StudioScreenshotPagesTest.cpp
    StudioSettingsTest.cpp
    TakesPanelTest.cpp
    TeleopSafetyTest.cpp
  LIBS pamc::ui Qt6::Test Qt6::Network Qt6::Charts)
# TestTiming.h: time limits widened only under the sanitizers.
target_include_directories(pamc-ui-tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(pamc-ui-tests PRIVATE PAMC_STUDIO_EXE="$<TARGET_FILE:pamc-studio>")
add_dependencies(pamc-ui-tests pamc-studio)

add_executable(pamc-ui-render-tests
  RenderTestMain.cpp
  SceneRenderTest.cpp
  LiveSceneRenderTest.cpp
  PlannedPosesRenderTest.cpp
  StudioScreenshotTest.cpp)
target_link_libraries(pamc-ui-render-tests PRIVATE pamc::ui Qt6::Test GTest::gtest pamc_warnings)
target_include_directories(pamc-ui-render-tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(pamc-ui-render-tests PRIVATE PAMC_STUDIO_EXE="$<TARGET_FILE:pamc-studio>")
add_dependencies(pamc-ui-render-tests pamc-studio)

set(xvfb_wrapper ${CMAKE_CURRENT_SOURCE_DIR}/run-under-xvfb)
add_test(NAME ui.render
  COMMAND ${xvfb_wrapper} $<TARGET_FILE:pamc-ui-render-tests> --gtest_filter=-StudioScreenshot.*)
add_test(NAME ui.studio-screenshot
  COMMAND ${xvfb_wrapper} $<TARGET_FILE:pamc-ui-render-tests> --gtest_filter=StudioScreenshot.*)
set_tests_properties(ui.render ui.studio-screenshot PROPERTIES
  LABELS ui
  SKIP_RETURN_CODE 77
  RESOURCE_LOCK xvfb  # xvfb-run -a can pick the same display for two tests started together
  TIMEOUT 240)

pamc_add_test(pamc-comparison-ui-tests ui
  SOURCES OffscreenTestMain.cpp ComparisonPanelTest.cpp
  LIBS pamc::ui Qt6::Test)

# The arm from robot_urdf: the feed's URDF visuals and its fallbacks, offscreen.
pamc_add_test(pamc-urdf-ui-tests ui
  SOURCES OffscreenTestMain.cpp UrdfSceneTest.cpp
  LIBS pamc::ui Qt6::Test)
target_include_directories(pamc-urdf-ui-tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
