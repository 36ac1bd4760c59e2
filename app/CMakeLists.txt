add_executable(pamc-cli
  cli/main.cpp
  cli/CliArgs.cpp
  cli/CalibrateCommand.cpp
  cli/CompareCommand.cpp
  cli/TrackCommand.cpp
  cli/RobotCommand.cpp
  cli/SimulateCommand.cpp
  cli/FakeTrackerCommand.cpp
  cli/FakeRobotCommand.cpp
  cli/StopSignals.cpp
  cli/TeleopCommand.cpp
  cli/CaptureCommand.cpp
  cli/TrackCameraCommand.cpp
  cli/TakeCommand.cpp
  cli/ExperimentCommand.cpp
  cli/ReportCommand.cpp
)
target_link_libraries(pamc-cli PRIVATE pamc::core pamc::devices pamc::charts pamc_warnings)
install(TARGETS pamc-cli)

if(PAMC_BUILD_UI)
  add_subdirectory(studio)
endif()
