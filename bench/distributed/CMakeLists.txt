asymtre_benchmark(distributed
  SOURCES
    asymtre_d_benchmark.cpp
    event_queue_benchmark.cpp
    network_benchmark.cpp
  DEPS asymtre::distributed asymtre::compare)  # the boundary's judgement of a run
