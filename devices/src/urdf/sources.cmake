# The URDF reader (robot_urdf): liburdfdom (Debian liburdfdom-dev), private to pamc_devices.
find_package(urdfdom REQUIRED)
target_sources(pamc_devices PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/UrdfArm.cpp
)
target_link_libraries(pamc_devices PRIVATE urdfdom::urdfdom_model)
