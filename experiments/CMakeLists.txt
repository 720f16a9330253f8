# Not installed: the CLI's implementation. Reusable command code (method registry, JSON reports, demo, generate) and the `asymtre` CLI.
asymtre_library(experiments INTERNAL
  SOURCES
    cli.cpp
    demo.cpp
    durable_write.cpp
    fault_args.cpp
    experiment_command.cpp
    experiment_paper.cpp
    experiment_report.cpp
    experiment_runner.cpp
    experiment_spec.cpp
    generate.cpp
    progress.cpp
    render_command.cpp
    report.cpp
    reproduce.cpp
    scenario_arg.cpp
    table5_command.cpp
  PUBLIC_DEPS asymtre::core asymtre::distributed asymtre::compare
  PRIVATE_DEPS CLI11::CLI11)
target_compile_definitions(asymtre_experiments PRIVATE ASYMTRE_VERSION="${PROJECT_VERSION}"
  ASYMTRE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(asymtre main.cpp)
target_link_libraries(asymtre PRIVATE asymtre::experiments)
install(TARGETS asymtre RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
