pamc_add_test(pamc_output_tests core
  SOURCES FreedD1Test.cpp FreedConfigTest.cpp
  LIBS pamc::core)
target_include_directories(pamc_output_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../support)
