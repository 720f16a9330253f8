# compare: the harness behind Table V (methods x scenarios x seeds x faults -> rows, statistics).
asymtre_library(compare
  SOURCES
    harness.cpp
    stats.cpp
    table5.cpp
  PUBLIC_DEPS asymtre::distributed asymtre::centralized asymtre::core)
# Provenance: the commit at configure time (the harness falls back to `git rev-parse HEAD`).
execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  OUTPUT_VARIABLE ASYMTRE_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
target_compile_definitions(asymtre_compare PRIVATE ASYMTRE_GIT_COMMIT="${ASYMTRE_GIT_COMMIT}")
