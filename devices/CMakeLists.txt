# pamc::devices: narrow interfaces for the hardware and their implementations. Qt Core and
# Network for threads, timers and sockets; never widgets, never VTK.
add_library(pamc_devices
  src/Tracker.cpp
)
add_library(pamc::devices ALIAS pamc_devices)
target_include_directories(pamc_devices PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(pamc_devices
  PUBLIC pamc::core Qt6::Core Qt6::Network
  PRIVATE pamc_warnings)
set_target_properties(pamc_devices PROPERTIES POSITION_INDEPENDENT_CODE ON)
