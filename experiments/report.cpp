#include "asymtre/experiments/report.hpp"

#include <algorithm>
#include <map>
#include <string_view>
#include <unordered_set>

namespace asymtre::experiments {

namespace {

using json = Json;

const std::string& schema_name(const core::Scenario& s, core::SchemaId id) { return s.schemas[static_cast<std::size_t>(id)].name; }
const std::string& info_name(const core::Scenario& s, core::InfoId id) { return s.information[static_cast<std::size_t>(id)].name; }

}  // namespace

std::vector<std::string> schema_names(const core::Scenario& s, const std::vector<core::SchemaId>& ids) {
  std::vector<core::SchemaId> sorted = ids;
  std::sort(sorted.begin(), sorted.end(), [&](core::SchemaId a, core::SchemaId b) {
    const core::Schema& x = s.schemas[static_cast<std::size_t>(a)];
    const core::Schema& y = s.schemas[static_cast<std::size_t>(b)];
    return std::pair(static_cast<int>(x.kind), x.name) < std::pair(static_cast<int>(y.kind), y.name);
  });
  std::vector<std::string> names;
  for (core::SchemaId id : sorted) names.push_back(schema_name(s, id));
  return names;
}

json potential_json(const core::Problem& problem, core::RobotIdx r) {
  const core::Scenario& s = problem.scenario();
  const core::Robot& robot = s.team[static_cast<std::size_t>(r)];
  const core::RobotType& type = s.robot_types[static_cast<std::size_t>(robot.type)];

  json schemas = json::object();
  for (const std::string& name : schema_names(s, type.schemas)) {
    const core::SchemaId id = s.find_schema(name);
    if (!problem.can_run(r, id)) continue;
    schemas[name] = {{"cost", s.cost(r, id)}, {"probability", s.probability(r, id)}, {"utility", problem.utility(r, id)}};
  }

  json solutions = json::array();
  const auto& potential = problem.potential(r);
  for (std::size_t i = 0; i < potential.size(); ++i) {
    const core::PotentialSolution& p = potential[i];
    json activate = schema_names(s, p.activate);
    json receive = json::array();
    for (int item_index : p.receive) {
      const core::ReceivedItem& item = problem.items()[static_cast<std::size_t>(item_index)];
      receive.push_back({{"info", info_name(s, item.info)}, {"sent", info_name(s, item.sent)}, {"via", schema_name(s, item.via)}});
    }
    solutions.push_back({{"activate", std::move(activate)},
                         {"receive", std::move(receive)},
                         {"local_utility", problem.local_utility(r, static_cast<int>(i))}});
  }

  const int best = problem.best_local(r);
  return {{"id", robot.id},
          {"type", type.name},
          {"self_sufficient", problem.self_sufficient(r)},
          {"best_local", best < 0 ? json(nullptr) : json(best)},
          {"schemas", std::move(schemas)},
          {"solutions", std::move(solutions)}};
}

json potential_report(const core::Problem& problem, const std::vector<core::RobotIdx>& robots) {
  const core::Scenario& s = problem.scenario();
  json list = json::array();
  if (robots.empty()) {
    for (core::RobotIdx r = 0; r < problem.size(); ++r) list.push_back(potential_json(problem, r));
  } else {
    for (core::RobotIdx r : robots) list.push_back(potential_json(problem, r));
  }
  return {
      {"scenario", s.name}, {"team_size", problem.size()}, {"w", s.parameters.w}, {"c_max", problem.c_max()}, {"robots", std::move(list)}};
}

std::vector<std::vector<core::RobotIdx>> coalitions(const core::Evaluation& e) {
  std::map<int, std::vector<core::RobotIdx>> by_index;
  for (std::size_t r = 0; r < e.coalition.size(); ++r)
    if (e.coalition[r] >= 0) by_index[e.coalition[r]].push_back(static_cast<core::RobotIdx>(r));
  std::vector<std::vector<core::RobotIdx>> out;
  for (auto& [index, members] : by_index) out.push_back(std::move(members));
  std::sort(out.begin(), out.end());  // members are ascending, so this orders by smallest member
  return out;
}

json evaluation_json(const core::Problem& problem, const core::Evaluation& e) {
  const core::Scenario& s = problem.scenario();
  auto robot_id = [&](core::RobotIdx r) -> json {
    if (r < 0 || r >= problem.size()) return nullptr;
    return s.team[static_cast<std::size_t>(r)].id;
  };
  json violations = json::array();
  for (const core::Violation& v : e.violations)
    violations.push_back({{"kind", v.kind}, {"robot", robot_id(v.robot)}, {"message", v.message}});
  // Appended, not looked up: an ordered_json key lookup is linear, so operator[] per robot was
  // quadratic in the team size (a repeated id, possible only in a scenario built in code, is
  // still assigned in place).
  json robot_quality = json::object();
  auto& entries = static_cast<json::object_t::Container&>(robot_quality.get_ref<json::object_t&>());
  entries.reserve(std::min(e.robot_quality.size(), s.team.size()));
  std::unordered_set<std::string_view> seen;
  for (std::size_t r = 0; r < e.robot_quality.size() && r < s.team.size(); ++r) {
    if (seen.insert(s.team[r].id).second) entries.emplace_back(s.team[r].id, e.robot_quality[r]);
    else robot_quality[s.team[r].id] = e.robot_quality[r];
  }
  json groups = json::array();
  for (const auto& members : coalitions(e)) {
    json ids = json::array();
    for (core::RobotIdx r : members) ids.push_back(robot_id(r));
    groups.push_back(std::move(ids));
  }
  return {{"valid", e.valid},     {"violations", std::move(violations)},       {"success", e.success},           {"solved", e.solved},
          {"quality", e.quality}, {"robot_quality", std::move(robot_quality)}, {"coalitions", std::move(groups)}};
}

}  // namespace asymtre::experiments
