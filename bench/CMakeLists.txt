find_package(benchmark 1.7 REQUIRED)

# pamc_add_benchmark(NAME SOURCES... LIBS ...): a Google Benchmark executable in bin/.
function(pamc_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark benchmark::benchmark_main pamc_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
endfunction()

pamc_add_benchmark(pamc_bench_pamc SOURCES PamcBench.cpp LIBS pamc::core)
pamc_add_benchmark(pamc_bench_kinematics SOURCES KinematicsBench.cpp LIBS pamc::core)
pamc_add_benchmark(pamc_bench_handeye SOURCES HandEyeBench.cpp LIBS pamc::core)
pamc_add_benchmark(pamc_bench_teleop SOURCES TeleopBench.cpp LIBS pamc::core)
pamc_add_benchmark(pamc_bench_teleop_loop SOURCES TeleopLoopBench.cpp LIBS pamc::devices)
