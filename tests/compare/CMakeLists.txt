asymtre_test_suite(compare
  SOURCES
    harness_test.cpp
    method_test.cpp
    stats_test.cpp
  DEPS asymtre::compare)
