find_package(GTest 1.12 REQUIRED)
include(GoogleTest)

# pamc_add_test(NAME LABEL SOURCES... LIBS ...): one GoogleTest executable in bin/, its cases
# registered with ctest under the layer's label.
function(pamc_add_test name label)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock pamc_warnings)
  target_compile_definitions(${name} PRIVATE
    PAMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PAMC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(core)
set(layers devices app)
if(PAMC_BUILD_UI)
  list(APPEND layers ui)
endif()
foreach(layer ${layers})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()
