# One GoogleTest executable per folder, mirroring the source tree.
function(asymtre_test_suite name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(asymtre_${name}_tests ${ARG_SOURCES})
  target_link_libraries(asymtre_${name}_tests PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(asymtre_${name}_tests PRIVATE
    ASYMTRE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ASYMTRE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}")
  gtest_discover_tests(asymtre_${name}_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endfunction()

add_subdirectory(core)
