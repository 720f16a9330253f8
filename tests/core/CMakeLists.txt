asymtre_test_suite(core
  SOURCES
    random_test.cpp
  DEPS asymtre::core)
