cmake_minimum_required(VERSION 3.25)
project(asymtre VERSION 0.1.0 DESCRIPTION "ASyMTRe multi-robot coalition formation framework" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ASYMTRE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ASYMTRE_BUILD_BENCH "Build the Google Benchmark suites" ON)
option(ASYMTRE_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)

include(GNUInstallDirs)

# asymtre_find / asymtre_find_dependency: find_package that names the Debian package to install.
include(cmake/asymtreFind.cmake)

asymtre_find_dependency(nlohmann_json nlohmann-json3-dev 3.10 CONFIG)
# Only the CLI uses CLI11; it is not part of the installed package.
asymtre_find(CLI11 libcli11-dev CONFIG)
asymtre_find(Boost libboost-math-dev 1.74)  # Boost.Math (header-only) for compare/stats.cpp
# The execution check (compare/world, compare/execution): Eigen in compare's headers, OMPL
# (and the Boost libraries it needs) linked privately.
asymtre_find_dependency(Eigen3 libeigen3-dev 3.3 CONFIG)
asymtre_find(ompl libompl-dev 1.5)
# The DDS runtime (distributed/dds_runtime): Cyclone DDS's C library, and idlc (cyclonedds-tools)
# for idlc_generate, whose generated type descriptors are C (hence LANGUAGES C above).
asymtre_find_dependency(CycloneDDS "cyclonedds-dev cyclonedds-tools" CONFIG)

# One include root: sources and users both write #include <asymtre/core/problem.hpp>. In the
# build tree build/include/asymtre/<folder> links to the source folder.
set(ASYMTRE_BUILD_INCLUDE ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${ASYMTRE_BUILD_INCLUDE}/asymtre)
foreach(folder core centralized distributed compare experiments)
  if(NOT EXISTS ${ASYMTRE_BUILD_INCLUDE}/asymtre/${folder})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${ASYMTRE_BUILD_INCLUDE}/asymtre/${folder} SYMBOLIC)
  endif()
endforeach()

# Helper: one library target per folder, with an asymtre:: alias and the install/export set.
# INTERNAL: built for the CLI only, neither installed nor exported. PRIVATE_HEADERS: headers of
# the folder that are not installed (implementation details).
function(asymtre_library name)
  cmake_parse_arguments(ARG "INTERNAL" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS;PRIVATE_HEADERS" ${ARGN})
  add_library(asymtre_${name} ${ARG_SOURCES})
  add_library(asymtre::${name} ALIAS asymtre_${name})
  set_target_properties(asymtre_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME asymtre_${name})
  target_include_directories(asymtre_${name} PUBLIC
    $<BUILD_INTERFACE:${ASYMTRE_BUILD_INCLUDE}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(asymtre_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_features(asymtre_${name} PUBLIC cxx_std_20)
  if(ARG_INTERNAL)
    return()
  endif()
  install(TARGETS asymtre_${name} EXPORT asymtreTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  set(excludes)
  foreach(h ${ARG_PRIVATE_HEADERS})
    list(APPEND excludes PATTERN ${h} EXCLUDE)
  endforeach()
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${name}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/asymtre/${name}
    FILES_MATCHING PATTERN "*.hpp" ${excludes})
endfunction()

add_subdirectory(core)
add_subdirectory(centralized)
add_subdirectory(distributed)
add_subdirectory(compare)
add_subdirectory(experiments)

if(ASYMTRE_BUILD_TESTS)
  enable_testing()
  asymtre_find(GTest "libgtest-dev libgmock-dev" CONFIG)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(ASYMTRE_BUILD_BENCH)
  asymtre_find(benchmark libbenchmark-dev CONFIG)
  add_subdirectory(bench)
endif()

if(ASYMTRE_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(CMakePackageConfigHelpers)
get_property(_asymtre_deps GLOBAL PROPERTY ASYMTRE_CONFIG_DEPENDENCIES)
list(REMOVE_DUPLICATES _asymtre_deps)
list(JOIN _asymtre_deps "\n" ASYMTRE_CONFIG_DEPENDENCIES)
set(ASYMTRE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/asymtre)
install(EXPORT asymtreTargets NAMESPACE asymtre:: DESTINATION ${ASYMTRE_CMAKE_DIR})
configure_package_config_file(cmake/asymtreConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/asymtreConfig.cmake INSTALL_DESTINATION ${ASYMTRE_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/asymtreConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/asymtreConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/asymtreConfigVersion.cmake cmake/asymtreCbc.cmake
  DESTINATION ${ASYMTRE_CMAKE_DIR})
