#include "asymtre/core/model.hpp"

#include <algorithm>

namespace asymtre::core {

const char* to_string(SchemaKind kind) {
  switch (kind) {
    case SchemaKind::PS: return "PS";
    case SchemaKind::CS: return "CS";
    case SchemaKind::MS: return "MS";
  }
  return "?";
}

Levels Levels::defaults() {
  return Levels{{{"none", 0.0}, {"low", 1.0}, {"medium", 2.0}, {"high", 3.0}},
                {{"none", 1.0}, {"low", 0.5}, {"medium", 0.7}, {"high", 0.9}}};
}

namespace {
template <class T, class F>
int find_by(const std::vector<T>& v, F&& name_of, const std::string& name) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (name_of(v[i]) == name) return static_cast<int>(i);
  return -1;
}
}  // namespace

InfoId Scenario::find_information(const std::string& n) const {
  return find_by(information, [](const InformationType& x) -> const std::string& { return x.name; }, n);
}
SensorId Scenario::find_sensor(const std::string& n) const {
  return find_by(sensors, [](const std::string& x) -> const std::string& { return x; }, n);
}
SchemaId Scenario::find_schema(const std::string& n) const {
  return find_by(schemas, [](const Schema& x) -> const std::string& { return x.name; }, n);
}
TypeId Scenario::find_type(const std::string& n) const {
  return find_by(robot_types, [](const RobotType& x) -> const std::string& { return x.name; }, n);
}
RobotIdx Scenario::find_robot(const std::string& n) const {
  return find_by(team, [](const Robot& x) -> const std::string& { return x.id; }, n);
}

double Scenario::cost(RobotIdx r, SchemaId s) const {
  const auto& o = team[static_cast<std::size_t>(r)].overrides;
  if (auto it = o.find(s); it != o.end() && it->second.cost) return it->second.cost->value;
  return schemas[static_cast<std::size_t>(s)].cost.value;
}

double Scenario::probability(RobotIdx r, SchemaId s) const {
  const auto& o = team[static_cast<std::size_t>(r)].overrides;
  if (auto it = o.find(s); it != o.end() && it->second.probability) return it->second.probability->value;
  return schemas[static_cast<std::size_t>(s)].probability.value;
}

bool Scenario::can_run(RobotIdx r, SchemaId s) const {
  const RobotType& t = robot_types[static_cast<std::size_t>(team[static_cast<std::size_t>(r)].type)];
  if (!std::binary_search(t.schemas.begin(), t.schemas.end(), s)) return false;
  for (SensorId e : schemas[static_cast<std::size_t>(s)].sensors)
    if (!std::binary_search(t.sensors.begin(), t.sensors.end(), e)) return false;
  return true;
}

}  // namespace asymtre::core
