asymtre_test_suite(centralized
  SOURCES
    exact_property_test.cpp
    paper_claim_test.cpp
  DEPS asymtre::centralized)
