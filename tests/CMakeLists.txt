# One GoogleTest executable per folder, mirroring the source tree.
function(asymtre_test_suite name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(asymtre_${name}_tests ${ARG_SOURCES})
  target_link_libraries(asymtre_${name}_tests PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_include_directories(asymtre_${name}_tests PRIVATE ${PROJECT_SOURCE_DIR})  # tests/... helpers
  target_compile_definitions(asymtre_${name}_tests PRIVATE
    ASYMTRE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ASYMTRE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}")
  gtest_discover_tests(asymtre_${name}_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endfunction()

add_subdirectory(core)
add_subdirectory(centralized)
add_subdirectory(distributed)
add_subdirectory(compare)
add_subdirectory(experiments)

# The installed package works for a project outside the tree: install into a temporary prefix,
# then configure, build and run tests/consumer against it (with this build's compiler flags).
add_test(NAME package.consumer COMMAND ${CMAKE_COMMAND}
  -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
  -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -DGENERATOR=${CMAKE_GENERATOR}
  -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
  -DCXX_FLAGS=${CMAKE_CXX_FLAGS} -DEXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}
  -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(package.consumer PROPERTIES TIMEOUT 600
  ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")

# The configure-time dependency checks name the Debian package to install (tests/setup).
add_test(NAME package.setup_checks COMMAND ${CMAKE_COMMAND}
  -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/setup -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/setup
  -DCMAKE_DIR=${PROJECT_SOURCE_DIR}/cmake -DGENERATOR=${CMAKE_GENERATOR}
  -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
  -P ${CMAKE_CURRENT_SOURCE_DIR}/setup/run_setup_test.cmake)
set_tests_properties(package.setup_checks PROPERTIES TIMEOUT 300)
