pamc_add_test(pamc_take_tests core
  SOURCES TakeTest.cpp
  LIBS pamc::core)
target_include_directories(pamc_take_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
