pamc_add_test(pamc_cli_devices_tests app
  SOURCES SimulatedStudioCliTest.cpp
  LIBS pamc::core)
target_include_directories(pamc_cli_devices_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
add_dependencies(pamc_cli_devices_tests pamc-cli)
