# libFuzzer targets (clang only; configure with the `fuzz` preset). The core library is
# instrumented by the preset's -fsanitize=fuzzer-no-link; the executables link the fuzzer main.
add_executable(asymtre_scenario_fuzz scenario_fuzz.cpp)
target_link_libraries(asymtre_scenario_fuzz PRIVATE asymtre::core)
target_link_options(asymtre_scenario_fuzz PRIVATE -fsanitize=fuzzer)

add_executable(asymtre_wire_fuzz wire_fuzz.cpp)
target_link_libraries(asymtre_wire_fuzz PRIVATE asymtre::distributed)
target_link_options(asymtre_wire_fuzz PRIVATE -fsanitize=fuzzer)

add_executable(asymtre_cli_fuzz cli_fuzz.cpp)
target_link_libraries(asymtre_cli_fuzz PRIVATE asymtre::experiments)
target_link_options(asymtre_cli_fuzz PRIVATE -fsanitize=fuzzer)

add_executable(asymtre_capwire_fuzz capwire_fuzz.cpp)
target_link_libraries(asymtre_capwire_fuzz PRIVATE asymtre::distributed)
target_link_options(asymtre_capwire_fuzz PRIVATE -fsanitize=fuzzer)
