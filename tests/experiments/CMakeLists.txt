asymtre_test_suite(experiments
  SOURCES
    cli_test.cpp
  DEPS asymtre::experiments)
# The CLI tests run the real binary, as scripts and users do.
add_dependencies(asymtre_experiments_tests asymtre)
target_compile_definitions(asymtre_experiments_tests PRIVATE ASYMTRE_CLI="$<TARGET_FILE:asymtre>")

# Experiment specs, runner and reports (library level).
asymtre_test_suite(experiment_runs
  SOURCES
    experiment_test.cpp
  DEPS asymtre::experiments)

# `asymtre render` and the execution parts of solve / validate (in process).
asymtre_test_suite(render
  SOURCES
    render_command_test.cpp
  DEPS asymtre::experiments)

# The team as real processes (`asymtre team run`, asymtre-robot over Cyclone DDS on loopback),
# the process group that reaps them, and both programs' bad input.
asymtre_test_suite(team
  SOURCES
    process_group_test.cpp
    robot_report_test.cpp
    team_test.cpp
  DEPS asymtre::experiments)
add_dependencies(asymtre_team_tests asymtre asymtre-robot)
target_compile_definitions(asymtre_team_tests PRIVATE ASYMTRE_CLI="$<TARGET_FILE:asymtre>" ASYMTRE_ROBOT="$<TARGET_FILE:asymtre-robot>")
