asymtre_test_suite(distributed
  SOURCES
    event_queue_test.cpp
    simulator_test.cpp
    wire_test.cpp
  DEPS asymtre::distributed)
