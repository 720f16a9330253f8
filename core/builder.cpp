#include "asymtre/core/builder.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>

namespace asymtre::core {

ScenarioBuilder::ScenarioBuilder(std::string name) : name_(std::move(name)) {}

ScenarioBuilder& ScenarioBuilder::info(const std::string& name, bool relational) {
  infos_.emplace_back(name, relational);
  return *this;
}

ScenarioBuilder& ScenarioBuilder::ps(const std::string& name, std::vector<std::string> sensors,
                                     std::vector<std::vector<std::string>> inputs, std::vector<std::string> outputs, double cost,
                                     double probability) {
  schemas_.push_back({name, SchemaKind::kPS, std::move(sensors), std::move(inputs), std::move(outputs), {}, cost, probability});
  return *this;
}

ScenarioBuilder& ScenarioBuilder::ms(const std::string& name, std::vector<std::string> sensors,
                                     std::vector<std::vector<std::string>> inputs, std::vector<std::string> outputs, double cost,
                                     double probability) {
  schemas_.push_back({name, SchemaKind::kMS, std::move(sensors), std::move(inputs), std::move(outputs), {}, cost, probability});
  return *this;
}

ScenarioBuilder& ScenarioBuilder::cs(const std::string& name, std::vector<std::string> sensors,
                                     std::vector<std::pair<std::string, std::string>> transfers, double cost, double probability) {
  schemas_.push_back({name, SchemaKind::kCS, std::move(sensors), {}, {}, std::move(transfers), cost, probability});
  return *this;
}

ScenarioBuilder& ScenarioBuilder::type(const std::string& name, std::vector<std::string> sensors, std::vector<std::string> schemas) {
  types_.push_back({name, std::move(sensors), std::move(schemas)});
  return *this;
}

ScenarioBuilder& ScenarioBuilder::robot(const std::string& id, const std::string& type) {
  robots_.emplace_back(id, type);
  return *this;
}

ScenarioBuilder& ScenarioBuilder::override_schema(const std::string& robot, const std::string& schema, double cost, double probability) {
  overrides_.push_back({robot, schema, cost, probability});
  return *this;
}

ScenarioBuilder& ScenarioBuilder::task(std::vector<std::string> motor_schemas) {
  task_ = std::move(motor_schemas);
  return *this;
}

ScenarioBuilder& ScenarioBuilder::parameters(const Parameters& p) {
  params_ = p;
  return *this;
}

Scenario ScenarioBuilder::build() const {
  Scenario s;
  s.name = name_;
  s.parameters = params_;
  for (const auto& [n, rel] : infos_) s.information.push_back({n, "", rel});
  std::set<std::string> sensors;
  for (const auto& sc : schemas_) sensors.insert(sc.sensors.begin(), sc.sensors.end());
  for (const auto& t : types_) sensors.insert(t.sensors.begin(), t.sensors.end());
  s.sensors.assign(sensors.begin(), sensors.end());
  auto need = [](int id, const std::string& what, const std::string& name) {
    if (id < 0) throw std::invalid_argument("unknown " + what + " \"" + name + "\"");
    return id;
  };
  auto infos = [&](const std::vector<std::string>& names) {
    std::vector<InfoId> out;
    for (const auto& n : names) out.push_back(need(s.find_information(n), "information type", n));
    return out;
  };
  auto sensor_ids = [&](const std::vector<std::string>& names) {
    std::vector<SensorId> out;
    for (const auto& n : names) out.push_back(s.find_sensor(n));
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  };
  for (const auto& spec : schemas_) {
    Schema sc;
    sc.name = spec.name;
    sc.kind = spec.kind;
    sc.sensors = sensor_ids(spec.sensors);
    for (const auto& alt : spec.inputs) sc.inputs.push_back(infos(alt));
    if (sc.kind != SchemaKind::kCS && sc.inputs.empty()) sc.inputs.push_back({});
    sc.outputs = infos(spec.outputs);
    for (const auto& [sent, recv] : spec.transfers)
      sc.transfers.emplace_back(need(s.find_information(sent), "information type", sent),
                                need(s.find_information(recv), "information type", recv));
    std::sort(sc.transfers.begin(), sc.transfers.end());
    sc.cost = {spec.cost, ""};
    sc.probability = {spec.probability, ""};
    s.schemas.push_back(std::move(sc));
  }
  for (const auto& t : types_) {
    RobotType rt{t.name, sensor_ids(t.sensors), {}};
    for (const auto& n : t.schemas) rt.schemas.push_back(need(s.find_schema(n), "schema", n));
    std::sort(rt.schemas.begin(), rt.schemas.end());
    rt.schemas.erase(std::unique(rt.schemas.begin(), rt.schemas.end()), rt.schemas.end());
    s.robot_types.push_back(std::move(rt));
  }
  for (const auto& [id, type] : robots_) {
    Robot r;
    r.id = id;
    r.type = need(s.find_type(type), "robot type", type);
    s.team.push_back(std::move(r));
  }
  for (const auto& o : overrides_) {
    const RobotIdx r = need(s.find_robot(o.robot), "robot", o.robot);
    const SchemaId sc = need(s.find_schema(o.schema), "schema", o.schema);
    s.team[static_cast<std::size_t>(r)].overrides[sc] = {Quantity{o.cost, ""}, Quantity{o.probability, ""}};
  }
  for (const auto& m : task_) s.task.push_back(need(s.find_schema(m), "schema", m));
  return s;
}

}  // namespace asymtre::core
