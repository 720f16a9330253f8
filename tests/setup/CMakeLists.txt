# A tiny project that runs the build's dependency checks (cmake/asymtreFind.cmake,
# cmake/asymtreCbc.cmake) on their own, so that run_setup_test.cmake can make a dependency
# missing and read what the configure step says.
cmake_minimum_required(VERSION 3.25)
project(asymtre_setup_check LANGUAGES CXX)

include(${ASYMTRE_CMAKE_DIR}/asymtreFind.cmake)
if(CASE STREQUAL "package")
  asymtre_find(asymtre_no_such_package asymtre-no-such-deb CONFIG)
elseif(CASE STREQUAL "cbc")
  include(${ASYMTRE_CMAKE_DIR}/asymtreCbc.cmake)
  get_target_property(libs PkgConfig::CBC INTERFACE_LINK_LIBRARIES)
  message(STATUS "cbc link libraries: ${libs}")
else()
  message(FATAL_ERROR "CASE must be 'package' or 'cbc', not '${CASE}'")
endif()
