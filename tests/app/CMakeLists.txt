pamc_add_test(pamc_cli_tests app
  SOURCES CliContractTest.cpp TeleopCliTest.cpp RobotMovejCliTest.cpp CaptureCliTest.cpp TrackCameraCliTest.cpp
          TakeCliTest.cpp
  LIBS pamc::core)
target_include_directories(pamc_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
add_dependencies(pamc_cli_tests pamc-cli)
add_subdirectory(devices)
pamc_add_test(pamc_cli_report_tests app
  SOURCES ExperimentReportCliTest.cpp
  LIBS pamc::core Qt6::Gui)
target_include_directories(pamc_cli_report_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
add_dependencies(pamc_cli_report_tests pamc-cli)
