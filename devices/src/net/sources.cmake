# The network drivers (OpenIGTLink tracker, Realman robot), their simulated servers, and the
# FreeD D1 camera-pose output over UDP.
target_sources(pamc_devices PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/IgtlCodec.cpp
  ${CMAKE_CURRENT_LIST_DIR}/IgtlTracker.cpp
  ${CMAKE_CURRENT_LIST_DIR}/FakeIgtlServer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/RealmanCodec.cpp
  ${CMAKE_CURRENT_LIST_DIR}/RealmanRobot.cpp
  ${CMAKE_CURRENT_LIST_DIR}/FakeRealmanController.cpp
  ${CMAKE_CURRENT_LIST_DIR}/FreedOutput.cpp
  ${CMAKE_CURRENT_LIST_DIR}/PosixSocket.cpp
  ${CMAKE_CURRENT_LIST_DIR}/UriQuery.cpp
)
