#include "asymtre/experiments/demo.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "asymtre/core/problem.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/core/validator.hpp"
#include "asymtre/experiments/report.hpp"
#include "asymtre/experiments/scenario_arg.hpp"

namespace asymtre::experiments {

namespace {

using json = Json;

int id_of(int id, const char* what, const std::string& name) {
  if (id < 0) throw std::invalid_argument(std::string("unknown ") + what + " \"" + name + "\"");
  return id;
}

std::string fixed(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", x);
  return buf;
}

std::string pad(std::string s, std::size_t width) {
  if (s.size() < width) s.append(width - s.size(), ' ');
  return s;
}

std::string set_text(const core::Scenario& s, const std::vector<core::SchemaId>& ids) {
  std::string out = "{";
  for (const std::string& name : schema_names(s, ids)) out += (out.size() > 1 ? ", " : "") + name;
  return out + "}";
}

std::string item_text(const core::Scenario& s, const core::ReceivedItem& item) {
  return s.information[static_cast<std::size_t>(item.info)].name + " <- " + s.information[static_cast<std::size_t>(item.sent)].name +
         " via " + s.schemas[static_cast<std::size_t>(item.via)].name;
}

void print_potential(std::ostream& out, const core::Problem& problem) {
  const core::Scenario& s = problem.scenario();
  out << "Potential solutions (Eq. 1) with their local utility (sum of Eq. 2 over own activations):\n";
  for (core::RobotIdx r = 0; r < problem.size(); ++r) {
    const core::Robot& robot = s.team[static_cast<std::size_t>(r)];
    out << "  " << robot.id << " (type " << s.robot_types[static_cast<std::size_t>(robot.type)].name
        << (problem.self_sufficient(r) ? ", self-sufficient" : "") << ")\n";
    const auto& potential = problem.potential(r);
    if (potential.empty()) out << "    none: this robot cannot do the task even with help\n";
    for (std::size_t i = 0; i < potential.size(); ++i) {
      std::string line = set_text(s, potential[i].activate);
      for (int item : potential[i].receive) line += " + " + item_text(s, problem.items()[static_cast<std::size_t>(item)]);
      out << "    " << pad(std::to_string(i + 1) + ". " + line, 52) << " U = " << fixed(problem.local_utility(r, static_cast<int>(i)))
          << "\n";
    }
  }
}

void print_figure(std::ostream& out, const core::Problem& problem, const Figure& figure, const core::TeamSolution& solution,
                  const core::Evaluation& e) {
  const core::Scenario& s = problem.scenario();
  out << "\n" << figure.description << "\n";
  for (core::RobotIdx r = 0; r < problem.size(); ++r) {
    const auto& a = solution.robots[static_cast<std::size_t>(r)];
    std::string line = pad(s.team[static_cast<std::size_t>(r)].id, 4);
    if (!a) {
      line += "failed";
    } else {
      line += set_text(s, a->activate);
      for (const core::Receipt& receipt : a->receive) {
        line += " + " + item_text(s, receipt.item) + " from ";
        line += receipt.from >= 0 && receipt.from < problem.size() ? s.team[static_cast<std::size_t>(receipt.from)].id : std::string("?");
      }
    }
    const double q = static_cast<std::size_t>(r) < e.robot_quality.size() ? e.robot_quality[static_cast<std::size_t>(r)] : 0.0;
    out << "  " << pad(line, 56) << " Q_r = " << fixed(q) << "\n";
  }
  out << "  coalitions:";
  for (const auto& members : coalitions(e)) {
    out << " {";
    for (std::size_t i = 0; i < members.size(); ++i) out << (i ? ", " : "") << s.team[static_cast<std::size_t>(members[i])].id;
    out << "}";
  }
  out << "\n";
  for (const core::Violation& v : e.violations) out << "  violation " << v.kind << ": " << v.message << "\n";
  out << "  valid: " << (e.valid ? "yes" : "no") << ", success: " << (e.success ? "yes" : "no") << ", quality Q = " << fixed(e.quality)
      << "\n";
}

}  // namespace

core::TeamSolution resolve(const core::Scenario& s, const NamedSolution& named) {
  core::TeamSolution solution = core::TeamSolution::all_failed(static_cast<int>(s.team.size()));
  for (const auto& [robot_id, assignment] : named) {
    const core::RobotIdx r = id_of(s.find_robot(robot_id), "robot", robot_id);
    core::Assignment a;
    for (const auto& name : assignment.activate) a.activate.push_back(id_of(s.find_schema(name), "schema", name));
    std::sort(a.activate.begin(), a.activate.end());
    for (const NamedReceipt& n : assignment.receive) {
      core::Receipt receipt;
      receipt.item.info = id_of(s.find_information(n.info), "information type", n.info);
      receipt.item.sent = id_of(s.find_information(n.sent), "information type", n.sent);
      receipt.item.via = id_of(s.find_schema(n.via), "schema", n.via);
      receipt.from = id_of(s.find_robot(n.from), "robot", n.from);
      a.receive.push_back(receipt);
    }
    solution.robots[static_cast<std::size_t>(r)] = std::move(a);
  }
  return solution;
}

std::vector<Figure> fig3_coalitions() {
  // r1: type I, r2 and r3: type II, r4: type III, r5: type IV (builtin:transport_simple).
  const NamedAssignment local{{"PS1", "PS2", "MS1"}, {}};
  auto type2_from = [](const std::string& from) { return NamedAssignment{{"PS2", "MS1"}, {{"F1", "F2", "CS1", from}}}; };
  const NamedAssignment type3_from_r1{{"PS2", "PS3", "PS4", "MS1"}, {{"F2", "F1", "CS1", "r1"}}};
  return {
      {"fig3_left",
       "Fig. 3 left: r5 (IV) provides F1 to r2 and r3 (II); r1 (I) provides F2 to r4 (III)",
       {{"r1", local}, {"r2", type2_from("r5")}, {"r3", type2_from("r5")}, {"r4", type3_from_r1}, {"r5", local}}},
      {"fig3_right",
       "Fig. 3 right: r1 (I) provides F2 to r4 (III); r4 provides F1 to r2 (II); r5 (IV) provides F1 to r3 (II)",
       {{"r1", local}, {"r2", type2_from("r4")}, {"r3", type2_from("r5")}, {"r4", type3_from_r1}, {"r5", local}}},
  };
}

int run_demo(std::ostream& out, bool as_json) {
  const std::string source = std::string(kBuiltinPrefix) + "transport_simple";
  const core::Problem problem(load_scenario_arg(source));
  const core::Scenario& s = problem.scenario();

  json figures = json::array();
  if (!as_json) {
    out << "ASyMTRe demo: the transport task of Tang & Parker, Sec. IV-B (" << source << ")\n"
        << problem.size() << " robots, w = " << s.parameters.w << ", max_to_help k = " << s.parameters.max_to_help
        << ", C_max = " << problem.c_max() << "\n\n";
    print_potential(out, problem);
  }
  bool all_valid = true;
  for (const Figure& figure : fig3_coalitions()) {
    const core::TeamSolution solution = resolve(s, figure.solution);
    const core::Evaluation e = core::evaluate(problem, solution);
    all_valid = all_valid && e.valid;
    if (as_json) {
      figures.push_back({{"name", figure.name},
                         {"description", figure.description},
                         {"solution", core::to_json(s, solution)},
                         {"evaluation", evaluation_json(problem, e)}});
    } else {
      print_figure(out, problem, figure, solution, e);
    }
  }
  if (as_json) out << json{{"potential", potential_report(problem, {})}, {"figures", figures}}.dump(2) << "\n";
  // Both figures are valid in the paper; an invalid one means the model and the paper disagree.
  return all_valid ? 0 : 1;
}

}  // namespace asymtre::experiments
