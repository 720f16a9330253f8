# Table V's specs are compiled in, so `asymtre table5` runs from any directory; editing one re-runs
# the configure step.
foreach(member protocols variants complexity exhaustive m)
  string(TOUPPER ${member} upper)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/table5_${member}.json ASYMTRE_TABLE5_${upper})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/table5_${member}.json)
endforeach()
configure_file(table5_specs.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/table5_specs.cpp @ONLY)

# Not installed: the CLI's implementation. Reusable command code (method registry, JSON reports, demo, generate) and the `asymtre` CLI.
asymtre_library(experiments INTERNAL
  SOURCES
    cli.cpp
    demo.cpp
    durable_write.cpp
    fault_args.cpp
    flag_values.cpp
    experiment_command.cpp
    experiment_paper.cpp
    experiment_report.cpp
    experiment_runner.cpp
    experiment_spec.cpp
    generate.cpp
    process_group.cpp
    progress.cpp
    render_command.cpp
    report.cpp
    reproduce.cpp
    robot_command.cpp
    robot_report.cpp
    scenario_arg.cpp
    table5_command.cpp
    team_command.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/table5_specs.cpp
  PUBLIC_DEPS asymtre::core asymtre::distributed asymtre::compare
  PRIVATE_DEPS CLI11::CLI11)
target_compile_definitions(asymtre_experiments PRIVATE ASYMTRE_VERSION="${PROJECT_VERSION}"
  ASYMTRE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(asymtre main.cpp)
target_link_libraries(asymtre PRIVATE asymtre::experiments)
# One robot of a DDS team per process; `asymtre team run` launches it from its own directory, so
# building the CLI builds it too.
add_executable(asymtre-robot robot_main.cpp)
target_link_libraries(asymtre-robot PRIVATE asymtre::experiments)
add_dependencies(asymtre asymtre-robot)
install(TARGETS asymtre asymtre-robot RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
