asymtre_benchmark(core
  SOURCES
    hostile_input_benchmark.cpp
  DEPS asymtre::core)
