pamc_add_test(pamc_teleop_loop_tests devices
  SOURCES TeleopLoopTest.cpp
  LIBS pamc::devices)
