asymtre_test_suite(centralized
  SOURCES
    anytime_search_test.cpp
    bound_test.cpp
    exact_property_test.cpp
    exact_test.cpp
    solver_exact_test.cpp
    paper_claim_test.cpp
    termination_test.cpp
    level2_lp_test.cpp
  DEPS asymtre::centralized)
