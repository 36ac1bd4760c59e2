pamc_add_test(pamc_safety_tests core
  SOURCES CollisionModelTest.cpp
  LIBS pamc::core)
target_include_directories(pamc_safety_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
