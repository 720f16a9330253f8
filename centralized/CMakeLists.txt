asymtre_library(centralized
  SOURCES
    termination.cpp
    bound.cpp
    anytime_search.cpp
    exact.cpp
    brute_force.cpp
  PUBLIC_DEPS asymtre::core)
