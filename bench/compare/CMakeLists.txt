asymtre_benchmark(compare
  SOURCES
    execution_benchmark.cpp
  DEPS asymtre::compare)
