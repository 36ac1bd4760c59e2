# libFuzzer targets, one per parser, built only with PAMC_BUILD_FUZZERS=ON and clang.
# scripts/fuzz-smoke configures build-fuzz/ (with AddressSanitizer + UBSan) and runs each target
# for a short time on the seeds in corpus/<target>/.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "PAMC_BUILD_FUZZERS needs clang (CMAKE_CXX_COMPILER=clang++): the fuzzers are not built")
  return()
endif()

# The parsers under test, compiled from their own sources with coverage instrumentation: the
# core's file formats and the device codecs, without the rest of the core or anything of Qt.
set(core_src ${PROJECT_SOURCE_DIR}/core/src)
add_library(pamc_fuzz_parsers STATIC
  ${core_src}/Formats.cpp
  ${core_src}/CalibrationResult.cpp
  ${core_src}/Geometry.cpp
  ${PROJECT_SOURCE_DIR}/devices/src/net/IgtlCodec.cpp
  ${PROJECT_SOURCE_DIR}/devices/src/net/RealmanCodec.cpp)
set(has_geometry_ini OFF)
if(EXISTS ${core_src}/bodies/MarkerGeometry.cpp)
  target_sources(pamc_fuzz_parsers PRIVATE ${core_src}/bodies/MarkerGeometry.cpp)
  set(has_geometry_ini ON)
endif()
target_include_directories(pamc_fuzz_parsers PUBLIC
  ${PROJECT_SOURCE_DIR}/core/include ${PROJECT_SOURCE_DIR}/devices/include)
target_link_libraries(pamc_fuzz_parsers PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE pamc_warnings)
target_compile_options(pamc_fuzz_parsers PRIVATE -fsanitize=fuzzer-no-link)
set_target_properties(pamc_fuzz_parsers PROPERTIES AUTOMOC OFF)

function(pamc_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE pamc_fuzz_parsers pamc_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES AUTOMOC OFF)
endfunction()

pamc_add_fuzzer(fuzz_igtl_stream)
pamc_add_fuzzer(fuzz_igtl_body)
pamc_add_fuzzer(fuzz_realman_reply)
pamc_add_fuzzer(fuzz_samples_json)
pamc_add_fuzzer(fuzz_result_json)
if(has_geometry_ini)
  pamc_add_fuzzer(fuzz_geometry_ini)
endif()
