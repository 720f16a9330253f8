asymtre_benchmark(centralized
  SOURCES
    anytime_search_benchmark.cpp
    exact_benchmark.cpp
  DEPS asymtre::centralized)

# h13lp spike (not landed): the level-2 set-partitioning LP by column generation on CLP.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CBC_PROBE REQUIRED cbc)
add_executable(h13lp_probe h13lp_probe.cpp)
target_link_libraries(h13lp_probe PRIVATE asymtre::centralized ${CBC_PROBE_LINK_LIBRARIES})
target_include_directories(h13lp_probe PRIVATE ${PROJECT_SOURCE_DIR})
target_include_directories(h13lp_probe SYSTEM PRIVATE ${CBC_PROBE_INCLUDE_DIRS})
