asymtre_benchmark(distributed
  SOURCES
    event_queue_benchmark.cpp
    network_benchmark.cpp
  DEPS asymtre::distributed)
