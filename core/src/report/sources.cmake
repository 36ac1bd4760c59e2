# The comparison of calibration methods over repeated runs (the paper's section 3) and manual
# calibration results.
target_sources(pamc_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/ComparisonReport.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ManualCalibration.cpp
)
