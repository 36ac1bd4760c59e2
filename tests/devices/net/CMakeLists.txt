# The network drivers against their simulated servers over loopback sockets, the codecs on bytes,
# the FreeD camera-pose output over UDP,
# and our OpenIGTLink codec against the reference library, Debian's libOpenIGTLink
# (libopenigtlink-dev, installed by scripts/install-deps). The interoperability test is required:
# without the library the build stops here rather than silently leaving the test out.
find_package(OpenIGTLink REQUIRED)
pamc_add_test(pamc_net_tests devices
  SOURCES IgtlCodecTest.cpp IgtlInteropTest.cpp IgtlTrackerTest.cpp RealmanCodecTest.cpp RealmanRobotTest.cpp
          FreedOutputTest.cpp
  LIBS pamc::devices)
target_include_directories(pamc_net_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../support)
target_include_directories(pamc_net_tests SYSTEM PRIVATE ${OpenIGTLink_INCLUDE_DIRS})
target_link_directories(pamc_net_tests PRIVATE ${OpenIGTLink_LIBRARY_DIRS})
target_link_libraries(pamc_net_tests PRIVATE ${OpenIGTLink_LIBRARIES})
