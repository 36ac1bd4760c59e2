# pamc::ui: widgets, the VTK scene view and the main window. Qt 6 widgets are public (the
# headers derive from them); VTK is PRIVATE and never appears in a header under include/.
#
# Debian 12's VTK ships its Qt module for Qt 5 only, so the components are listed explicitly
# (a bare find_package(VTK) pulls in GUISupportQt and with it libQt5*) and the Qt 6 bridge is
# our own (src/VtkBridgeWidget.*, see ../shared/design/vtk-in-qt6.md).
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore
  CommonDataModel
  CommonExecutionModel
  CommonMath
  CommonTransforms
  FiltersCore
  FiltersSources
  RenderingCore
  RenderingOpenGL2
  RenderingFreeType
  RenderingUI
  InteractionStyle
  IOGeometry
)

# Calibration solves and pose planning run on QtConcurrent's pool (qt6-base-dev ships it).
find_package(Qt6 6.4 REQUIRED COMPONENTS Concurrent)

# Only this layer declares Q_OBJECT classes, so only it runs moc.
set(CMAKE_AUTOMOC ON)

add_library(pamc_ui
  include/pamc/ui/CalibrationPanel.h
  include/pamc/ui/CalibrationStore.h
  include/pamc/ui/ComparisonPanel.h
  include/pamc/ui/DevicePanel.h
  include/pamc/ui/DeviceSession.h
  include/pamc/ui/DeviationChart.h
  include/pamc/ui/MethodResultsTable.h
  include/pamc/ui/MultiPosePanel.h
  include/pamc/ui/OutputPanel.h
  include/pamc/ui/Studio.h
  include/pamc/ui/TeleopPanel.h
  include/pamc/ui/DeadmanHold.h
  include/pamc/ui/NewFile.h
  include/pamc/ui/TakeTimeline.h
  include/pamc/ui/TakesPanel.h
  include/pamc/ui/Theme.h
  src/CalibrationPanel.cpp
  src/CalibrationStore.cpp
  src/ComparisonPanel.cpp
  src/DevicePanel.cpp
  src/DeviceSession.cpp
  src/DeviationChart.cpp
  src/MethodResultsTable.cpp
  src/MultiPosePanel.cpp
  src/OutputPanel.cpp
  src/RobotPose.h
  src/Studio.cpp
  src/TeleopPanel.cpp
  src/DeadmanHold.cpp
  src/NewFile.cpp
  src/TakeTimeline.cpp
  src/TakesPanel.cpp
  src/Theme.cpp
  include/pamc/ui/DemoScene.h
  include/pamc/ui/MainWindow.h
  include/pamc/ui/SceneModel.h
  include/pamc/ui/SceneStyle.h
  include/pamc/ui/SceneView.h
  include/pamc/ui/SurfaceFormat.h
  include/pamc/ui/CameraPreset.h
  src/DemoScene.cpp
  src/MainWindow.cpp
  src/SceneFallbackWidget.cpp
  src/SceneFallbackWidget.h
  src/SceneModel.cpp
  src/SceneModelUpdater.cpp
  include/pamc/ui/SceneModelUpdater.h
  src/SceneStyle.cpp
  src/SceneView.cpp
  src/SurfaceFormat.cpp
  src/VtkBridgeWidget.cpp
  src/VtkBridgeWidget.h
  src/VtkInteractorStyle.cpp
  src/VtkInteractorStyle.h
  src/VtkSceneRenderer.cpp
  src/VtkSceneRenderer.h
)
add_library(pamc::ui ALIAS pamc_ui)
set_target_properties(pamc_ui PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The target form keeps the resources alive when pamc_ui is a static library.
qt_add_resources(pamc_ui pamc_studio_resources
  PREFIX /
  BASE ${PROJECT_SOURCE_DIR}/resources
  FILES ${PROJECT_SOURCE_DIR}/resources/studio/demo-scene.json)
target_include_directories(pamc_ui PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(pamc_ui
  PUBLIC pamc::core pamc::devices pamc::charts Qt6::Widgets Qt6::OpenGL Qt6::OpenGLWidgets
  PRIVATE ${VTK_LIBRARIES} Qt6::Charts Qt6::Concurrent pamc_warnings)
# Registers the OpenGL object factories (mapper, renderer, text): without it VTK has no
# concrete classes at run time.
vtk_module_autoinit(TARGETS pamc_ui MODULES ${VTK_LIBRARIES})
