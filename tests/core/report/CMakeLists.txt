pamc_add_test(pamc_core_report_tests core
  SOURCES ComparisonReportTest.cpp ManualCalibrationTest.cpp
  LIBS pamc::core)
