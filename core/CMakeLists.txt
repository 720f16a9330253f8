asymtre_library(core
  SOURCES
    model.cpp
    random.cpp
  PUBLIC_DEPS nlohmann_json::nlohmann_json Eigen3::Eigen)
