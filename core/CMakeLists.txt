asymtre_library(core
  SOURCES
    builder.cpp
    model.cpp
    problem.cpp
    solution.cpp
    validator.cpp
    coalition.cpp
    random.cpp
    json_read.cpp
    fault_schedule.cpp
    world_spec.cpp
    scenario_io.cpp
    builtin_scenarios.cpp
    generator.cpp
  PUBLIC_DEPS nlohmann_json::nlohmann_json Eigen3::Eigen)
