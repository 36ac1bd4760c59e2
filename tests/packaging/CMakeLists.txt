# The Debian package end to end: cpack builds it from this build tree, dpkg-deb checks its
# control data and files, and both binaries run from the extracted package (no build tree).
# Needs pamc-cli and pamc-studio built (cpack installs them); skips without dpkg-deb or
# xvfb-run.
if(NOT PAMC_BUILD_UI)
  return()
endif()
add_test(NAME packaging_deb
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check-deb.sh
          ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR} ${PROJECT_VERSION})
set_tests_properties(packaging_deb PROPERTIES
  LABELS app
  SKIP_RETURN_CODE 77
  TIMEOUT 180
  RUN_SERIAL ON)
