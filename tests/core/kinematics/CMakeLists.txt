pamc_add_test(pamc_kinematics_tests core
  SOURCES SerialChainTest.cpp InverseKinematicsTest.cpp
  LIBS pamc::core)
