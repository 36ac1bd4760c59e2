# The network drivers against their simulated servers over loopback sockets, the codecs on bytes,
# and (when Debian's libOpenIGTLink is there) our OpenIGTLink codec against the reference one.
set(net_test_sources
  IgtlCodecTest.cpp
  IgtlTrackerTest.cpp
  RealmanCodecTest.cpp
  RealmanRobotTest.cpp
)
find_package(OpenIGTLink QUIET)
if(OpenIGTLink_FOUND)
  list(APPEND net_test_sources IgtlInteropTest.cpp)
endif()
pamc_add_test(pamc_net_tests devices SOURCES ${net_test_sources} LIBS pamc::devices)
if(OpenIGTLink_FOUND)
  target_include_directories(pamc_net_tests SYSTEM PRIVATE ${OpenIGTLink_INCLUDE_DIRS})
  target_link_directories(pamc_net_tests PRIVATE ${OpenIGTLink_LIBRARY_DIRS})
  target_link_libraries(pamc_net_tests PRIVATE ${OpenIGTLink_LIBRARIES})
else()
  message(STATUS "libOpenIGTLink not found: the OpenIGTLink interoperability tests are not built")
endif()
