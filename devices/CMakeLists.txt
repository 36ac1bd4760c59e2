# pamc::devices: narrow interfaces for the hardware and their implementations. Qt Core and
# Network for threads, timers and sockets; never widgets, never VTK.
find_package(Threads REQUIRED)
add_library(pamc_devices
  src/Tracker.cpp
  src/DeviceFactory.cpp
  src/EventLog.cpp
  src/RealtimeThread.cpp
  src/sim/GripperScript.cpp
  src/sim/SimulatedStudio.cpp
  src/sim/SimulatedDevices.cpp
  src/sim/Scenarios.cpp
  src/session/SessionFormat.cpp
  src/session/SessionRecorder.cpp
  src/session/ReplayDevices.cpp
)
add_library(pamc::devices ALIAS pamc_devices)
target_include_directories(pamc_devices PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(pamc_devices
  PUBLIC pamc::core Qt6::Core Qt6::Network Threads::Threads
  PRIVATE pamc_warnings)
set_target_properties(pamc_devices PROPERTIES POSITION_INDEPENDENT_CODE ON)
include(src/net/sources.cmake)
include(src/teleop/sources.cmake)
include(src/capture/sources.cmake)
include(src/urdf/sources.cmake)
include(src/takes/sources.cmake)
