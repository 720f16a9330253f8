# One Google Benchmark executable per folder, mirroring the source tree:
#   asymtre_benchmark(<folder> SOURCES x_benchmark.cpp ... DEPS asymtre::<folder>)
# builds asymtre_<folder>_benchmarks. Run benchmarks from a Release build.
function(asymtre_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(asymtre_${name}_benchmarks ${ARG_SOURCES})
  target_link_libraries(asymtre_${name}_benchmarks PRIVATE ${ARG_DEPS} benchmark::benchmark_main)
  target_include_directories(asymtre_${name}_benchmarks PRIVATE ${PROJECT_SOURCE_DIR})  # tests/... fixtures
endfunction()

add_subdirectory(core)
add_subdirectory(centralized)
add_subdirectory(distributed)
add_subdirectory(compare)
