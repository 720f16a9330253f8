# Reusable command code (method registry, JSON reports) and the `asymtre` CLI.
asymtre_library(experiments
  SOURCES
    methods.cpp
    report.cpp
  PUBLIC_DEPS asymtre::core)
