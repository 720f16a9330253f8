# COIN-OR CBC (coinor-libcbc-dev) for the MIP certified optimum (solver_exact.cpp); linked by
# path so the installed export needs no pkg-config target.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CBC REQUIRED cbc)

asymtre_library(centralized
  SOURCES
    termination.cpp
    bound.cpp
    anytime_search.cpp
    exact.cpp
    brute_force.cpp
    solver_exact.cpp
    level2_lp.cpp
  PUBLIC_DEPS asymtre::core
  PRIVATE_DEPS ${CBC_LINK_LIBRARIES})
target_include_directories(asymtre_centralized SYSTEM PRIVATE ${CBC_INCLUDE_DIRS})
