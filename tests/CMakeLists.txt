find_package(GTest 1.12 REQUIRED)
include(GoogleTest)

# pamc_add_test(NAME LABELS SOURCES... LIBS ...): one GoogleTest executable in bin/, its cases
# registered with ctest under the layer's label. A quoted list such as "devices;property" adds
# labels and registers the executable as a single test.
function(pamc_add_test name label)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock pamc_warnings)
  target_compile_definitions(${name} PRIVATE
    PAMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PAMC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  list(LENGTH label label_count)
  if(label_count EQUAL 1)
    gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
  else()
    # gtest_discover_tests cannot pass a list of labels: register the executable as one test.
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES LABELS "${label}")
  endif()
endfunction()

add_subdirectory(core)
add_subdirectory(devices)
add_subdirectory(app)
add_subdirectory(packaging)
if(PAMC_BUILD_UI)
  add_subdirectory(ui)
endif()

if(PAMC_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
