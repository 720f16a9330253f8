// Programmatic scenarios by name, for tests, generators and users who do not start from JSON.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "asymtre/core/model.hpp"

namespace asymtre::core {

class ScenarioBuilder {
 public:
  explicit ScenarioBuilder(std::string name);

  ScenarioBuilder& info(const std::string& name, bool relational = false);
  ScenarioBuilder& ps(const std::string& name, std::vector<std::string> sensors, std::vector<std::vector<std::string>> inputs,
                      std::vector<std::string> outputs, double cost, double probability);
  ScenarioBuilder& ms(const std::string& name, std::vector<std::string> sensors, std::vector<std::vector<std::string>> inputs,
                      std::vector<std::string> outputs, double cost, double probability);
  // transfers: (sent, received)
  ScenarioBuilder& cs(const std::string& name, std::vector<std::string> sensors, std::vector<std::pair<std::string, std::string>> transfers,
                      double cost, double probability);
  ScenarioBuilder& type(const std::string& name, std::vector<std::string> sensors, std::vector<std::string> schemas);
  ScenarioBuilder& robot(const std::string& id, const std::string& type);
  ScenarioBuilder& override_schema(const std::string& robot, const std::string& schema, double cost, double probability);
  ScenarioBuilder& task(std::vector<std::string> motor_schemas);
  ScenarioBuilder& parameters(const Parameters& p);

  // Resolves names to ids; throws std::invalid_argument naming an unknown reference.
  Scenario build() const;

 private:
  struct SchemaSpec {
    std::string name;
    SchemaKind kind;
    std::vector<std::string> sensors;
    std::vector<std::vector<std::string>> inputs;
    std::vector<std::string> outputs;
    std::vector<std::pair<std::string, std::string>> transfers;
    double cost, probability;
  };
  struct TypeSpec {
    std::string name;
    std::vector<std::string> sensors, schemas;
  };
  struct OverrideSpec {
    std::string robot, schema;
    double cost, probability;
  };
  std::string name_;
  std::vector<std::pair<std::string, bool>> infos_;
  std::vector<SchemaSpec> schemas_;
  std::vector<TypeSpec> types_;
  std::vector<std::pair<std::string, std::string>> robots_;
  std::vector<OverrideSpec> overrides_;
  std::vector<std::string> task_;
  Parameters params_;
};

}  // namespace asymtre::core
