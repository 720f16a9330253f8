# compare: the method interface and registry, the one trial runner (spec -> trial -> row), statistics.
asymtre_library(compare
  SOURCES
    builtin_methods.cpp
    execution.cpp
    experiment_spec.cpp
    invariants.cpp
    soak.cpp
    method.cpp
    params.cpp
    provenance.cpp
    stats.cpp
    team_judgement.cpp
    trial_row.cpp
    trial_runner.cpp
    world.cpp
  PUBLIC_DEPS asymtre::distributed asymtre::centralized asymtre::core Eigen3::Eigen
  PRIVATE_DEPS ${OMPL_LIBRARIES})
# OMPL is used by execution.cpp alone (not in any installed header).
target_include_directories(asymtre_compare SYSTEM PRIVATE ${OMPL_INCLUDE_DIR})
# Provenance: the commit at configure time (the harness falls back to `git rev-parse HEAD`).
execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  OUTPUT_VARIABLE ASYMTRE_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
target_compile_definitions(asymtre_compare PRIVATE ASYMTRE_GIT_COMMIT="${ASYMTRE_GIT_COMMIT}")
# Boost.Math is header-only and used by stats.cpp alone: a private include path, so it stays out
# of the installed package's link interface (no Boost::headers in asymtreTargets).
target_include_directories(asymtre_compare SYSTEM PRIVATE ${Boost_INCLUDE_DIRS})
