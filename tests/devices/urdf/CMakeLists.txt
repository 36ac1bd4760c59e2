pamc_add_test(pamc_urdf_tests devices
  SOURCES UrdfArmTest.cpp
  LIBS pamc::devices)
target_include_directories(pamc_urdf_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../support)
