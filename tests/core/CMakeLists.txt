pamc_add_test(pamc_core_tests core
  SOURCES GeometryTest.cpp DeviationTest.cpp PamcTest.cpp FormatsTest.cpp Tabb2017Test.cpp
  LIBS pamc::core)
target_include_directories(pamc_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
add_subdirectory(kinematics)
add_subdirectory(handeye)
add_subdirectory(teleop)
add_subdirectory(report)
add_subdirectory(safety)
add_subdirectory(output)
add_subdirectory(takes)
