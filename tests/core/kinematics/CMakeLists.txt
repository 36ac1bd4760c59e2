pamc_add_test(pamc_kinematics_tests core
  SOURCES SerialChainTest.cpp InverseKinematicsTest.cpp AnalyticIkTest.cpp
  LIBS pamc::core)
target_include_directories(pamc_kinematics_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
