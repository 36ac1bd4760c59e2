pamc_add_test(pamc_devices_tests devices
  SOURCES SimulatedStudioTest.cpp SimulatedDevicesTest.cpp SessionTest.cpp RigidBodyTest.cpp DeviceFactoryTest.cpp EventLogTest.cpp
          RealtimeThreadTest.cpp
  LIBS pamc::devices)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/net/CMakeLists.txt)
  add_subdirectory(net)
endif()
add_subdirectory(teleop)
add_subdirectory(capture)
add_subdirectory(urdf)
add_subdirectory(takes)
