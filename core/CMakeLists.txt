# pamc::core: the mathematics and the rules. Standard library, Eigen and nlohmann-json in its
# interface; FCL (the Flexible Collision Library, Debian libfcl-dev) privately, for the collision
# model's distances, with no FCL type in any header. No Qt, no VTK, no sockets, no threads of its own.
find_package(fcl 0.7 REQUIRED)

add_library(pamc_core
  src/Calibration.cpp
  src/CalibrationResult.cpp
  src/Deviation.cpp
  src/Formats.cpp
  src/Geometry.cpp
  src/Pamc.cpp
  src/RobustStats.cpp
  src/StudioConfig.cpp
)
add_library(pamc::core ALIAS pamc_core)
target_include_directories(pamc_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(pamc_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE pamc_warnings)
set_target_properties(pamc_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Each part of the core below src/ lists its own sources (target_sources on pamc_core).
# include(src/<part>/sources.cmake)
include(src/kinematics/sources.cmake)
include(src/bodies/sources.cmake)
include(src/teleop/sources.cmake)
include(src/handeye/sources.cmake)
include(src/report/sources.cmake)
include(src/safety/sources.cmake)
include(src/output/sources.cmake)
include(src/takes/sources.cmake)
