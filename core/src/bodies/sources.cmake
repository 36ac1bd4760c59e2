# Rigid marker bodies: the tracker's geometry INI and point registration.
target_sources(pamc_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/MarkerGeometry.cpp
  ${CMAKE_CURRENT_LIST_DIR}/PointRegistration.cpp
)
