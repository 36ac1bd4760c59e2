pamc_add_test(pamc_take_player_tests devices
  SOURCES TakePlayerTest.cpp
  LIBS pamc::devices)
