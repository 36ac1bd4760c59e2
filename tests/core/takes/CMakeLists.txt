pamc_add_test(pamc_take_tests core
  SOURCES TakeTest.cpp
  LIBS pamc::core)
