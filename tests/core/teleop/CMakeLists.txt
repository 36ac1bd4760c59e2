pamc_add_test(pamc_teleop_tests core
  SOURCES TeleopMappingTest.cpp SafetyGovernorTest.cpp
  LIBS pamc::core)
