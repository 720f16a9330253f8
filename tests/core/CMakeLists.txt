asymtre_test_suite(core
  SOURCES
    problem_test.cpp
    random_test.cpp
    scenario_io_test.cpp
    generator_test.cpp
    malformed_test.cpp
    fault_schedule_test.cpp
    validator_test.cpp
    coalition_test.cpp
    hostile_input_test.cpp
  DEPS asymtre::core)
