pamc_add_test(pamc_capture_tests devices
  SOURCES CaptureSequencerTest.cpp
  LIBS pamc::devices)
