asymtre_benchmark(centralized
  SOURCES
    anytime_search_benchmark.cpp
    exact_benchmark.cpp
  DEPS asymtre::centralized)
