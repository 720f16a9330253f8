asymtre_library(distributed
  SOURCES
    event_queue.cpp
    network.cpp
    simulator.cpp
    wire.cpp
  PUBLIC_DEPS asymtre::core)
