target_sources(pamc_devices PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/CaptureSequencer.cpp
)
