# COIN-OR CBC (coinor-libcbc-dev) for the MIP certified optimum (solver_exact.cpp) and the
# level-2 LP: the imported target PkgConfig::CBC of cmake/asymtreCbc.cmake (shared libraries
# only; asymtreConfig.cmake includes the same file for a consumer).
include(${PROJECT_SOURCE_DIR}/cmake/asymtreCbc.cmake)

asymtre_library(centralized
  SOURCES
    termination.cpp
    bound.cpp
    anytime_search.cpp
    exact.cpp
    exact_bounds.cpp
    exact_level1.cpp
    exact_level2.cpp
    brute_force.cpp
    solver_exact.cpp
    level2_lp.cpp
  PUBLIC_DEPS asymtre::core
  PRIVATE_DEPS PkgConfig::CBC
  PRIVATE_HEADERS exact_solver.hpp)
