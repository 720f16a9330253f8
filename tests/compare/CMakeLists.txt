asymtre_test_suite(compare
  SOURCES
    trial_runner_test.cpp
    invariants_test.cpp
    method_test.cpp
    option_table_test.cpp
    soak_test.cpp
    stats_test.cpp
    execution_test.cpp
    world_test.cpp
  DEPS asymtre::compare)
