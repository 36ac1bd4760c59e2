target_sources(pamc_devices PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/TakePlayer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/TakeRecorder.cpp
)
