#include "asymtre/experiments/robot_command.hpp"

#include <sys/resource.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "asymtre/compare/method.hpp"
#include "asymtre/core/problem.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/dds_runtime.hpp"
#include "asymtre/experiments/cli.hpp"
#include "asymtre/experiments/durable_write.hpp"
#include "asymtre/experiments/flag_values.hpp"
#include "asymtre/experiments/robot_report.hpp"
#include "asymtre/experiments/scenario_arg.hpp"

namespace asymtre::experiments {

namespace dist = asymtre::distributed;

namespace {

constexpr const char* kUsage =
    "usage: asymtre-robot --scenario FILE --robot ID --out FILE [--method M] [--run K] [--seed S] [--team-key K]\n"
    "                     [--deadline SEC] [--clock-rate R] [--discovery-timeout SEC] [--lease SEC] [--reliable yes|no]\n"
    "                     [--param KEY=VALUE ...]\n"
    "One robot of a team, on Cyclone DDS (loopback), in this process. The team is the scenario's robots, one\n"
    "process each; the central methods' base station is robot 0's process.\n"
    "  --scenario FILE         scenario JSON, - for stdin, or builtin:NAME\n"
    "  --robot ID              this robot: the scenario's robot id (r1) or its index (0)\n"
    "  --out FILE              where the report (final belief and figures, JSON) is written\n"
    "  --method M              asymtre-d, central, central-fallback or replicated (default asymtre-d)\n"
    "  --run K                 run id in [0, 232]: the DDS domain id (teams with different ids run side by side; default 0)\n"
    "  --seed S                master seed in [0, 2^64-1] (default 1)\n"
    "  --team-key K            the team's DDS partition in [0, 2^32-1]: teams sharing a domain stay apart (default 0)\n"
    "  --deadline SEC          real seconds in [1, 3600] after which the robot stops whatever its state (default 120)\n"
    "  --clock-rate R          agent seconds per real second in [0.1, 20] (default 1: real time)\n"
    "  --discovery-timeout SEC real seconds in [0.5, 600] to wait for the whole team before starting (default 10)\n"
    "  --lease SEC             liveliness lease in real seconds, [0.1, 60] (default 1)\n"
    "  --reliable yes|no       negotiation frames on reliable DDS QoS instead of best effort (default no)\n"
    "  --param KEY=VALUE       a parameter of the method, as `asymtre solve --param` (repeatable; `asymtre solve --help`\n"
    "                          lists them with their ranges; defaults as `solve` runs the method)\n"
    "Exit: 0 ran to its end, 2 bad arguments or input, 3 internal error.\n";

int robot_index(const core::Scenario& s, const std::string& id) {
  for (std::size_t r = 0; r < s.team.size(); ++r)
    if (s.team[r].id == id) return static_cast<int>(r);
  std::size_t used = 0;
  long long x = -1;
  try {
    x = std::stoll(id, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (!id.empty() && used == id.size() && x >= 0 && static_cast<std::size_t>(x) < s.team.size()) return static_cast<int>(x);
  std::string known;
  for (const auto& r : s.team) known += (known.empty() ? "" : ", ") + r.id;
  throw core::InputError("--robot: \"" + id.substr(0, 40) + "\" is neither a robot of the scenario (" + known + ") nor an index in [0, " +
                         std::to_string(s.team.size() - 1) + "]");
}

}  // namespace

const std::vector<std::string>& robot_methods() {
  // The registered protocols: methods whose robots are agents (Method::robot_node).
  static const std::vector<std::string> m = [] {
    std::vector<std::string> ids;
    for (const std::string& id : compare::builtin_methods().ids())
      if (compare::builtin_methods().find(id)->simulated()) ids.push_back(id);
    return ids;
  }();
  return m;
}

std::string robot_method_list() {
  std::string out;
  for (const auto& m : robot_methods()) out += (out.empty() ? "" : ", ") + m;
  return out;
}

bool parse_robot_args(int argc, const char* const* argv, RobotCommandOptions& o, std::ostream& out) {
  bool has_scenario = false, has_robot = false, has_out = false;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "-h" || flag == "--help") {
      out << kUsage;
      return false;
    }
    if (flag.rfind("--", 0) != 0) throw core::InputError("unexpected argument \"" + flag.substr(0, 40) + "\" (flags start with --)");
    if (i + 1 >= argc) throw core::InputError(flag + ": needs a value");
    const std::string v = argv[++i];
    if (flag == "--scenario") {
      o.scenario = v;
      has_scenario = true;
    } else if (flag == "--robot") {
      o.robot = v;
      has_robot = true;
    } else if (flag == "--out") {
      if (v.empty()) throw core::InputError("--out: empty file name");
      o.out = v;
      has_out = true;
    } else if (flag == "--method") {
      bool known = false;
      for (const auto& m : robot_methods()) known = known || m == v;
      if (!known) throw core::InputError("--method: \"" + v.substr(0, 40) + "\" is not one of " + robot_method_list());
      o.method = v;
    } else if (flag == "--run") {
      o.run = static_cast<int>(integer_flag(flag, v, dist::kMaxDdsDomain));
    } else if (flag == "--team-key") {
      o.team_key = static_cast<std::uint32_t>(integer_flag(flag, v, UINT32_MAX));
    } else if (flag == "--seed") {
      o.seed = integer_flag(flag, v, UINT64_MAX);
    } else if (flag == "--deadline") {
      o.deadline = number_flag(flag, v, 1, 3600);
    } else if (flag == "--clock-rate") {
      o.clock_rate = number_flag(flag, v, 0.1, 20);
    } else if (flag == "--discovery-timeout") {
      o.discovery_timeout = number_flag(flag, v, 0.5, 600);
    } else if (flag == "--reliable") {
      if (v != "yes" && v != "no") throw core::InputError("--reliable: must be yes or no, got \"" + v.substr(0, 40) + "\"");
      o.reliable = v == "yes";
    } else if (flag == "--param") {
      o.params.push_back(v);
    } else if (flag == "--lease") {
      o.lease = number_flag(flag, v, 0.1, 60);
    } else {
      throw core::InputError("unknown flag " + flag.substr(0, 40) + " (asymtre-robot --help lists them)");
    }
  }
  if (!has_scenario) throw core::InputError("--scenario: required");
  if (!has_robot) throw core::InputError("--robot: required");
  if (!has_out) throw core::InputError("--out: required");
  return true;
}

int run_robot(const RobotCommandOptions& o, std::ostream& /*err*/) {
  core::Problem problem(load_scenario_arg(o.scenario));
  const int robot = robot_index(problem.scenario(), o.robot);
  if (problem.size() < 2 || problem.size() > dist::kMaxDdsTeam)
    throw core::InputError(o.scenario + ": a DDS team has 2 to " + std::to_string(dist::kMaxDdsTeam) + " robots, this one " +
                           std::to_string(problem.size()));
  // The method's own parameters and defaults, validated as `solve` validates them.
  const compare::Method& method = *compare::builtin_methods().find(o.method);
  const compare::Params params = method.params().validate(parse_params(o.params), o.method, problem.scenario());
  std::optional<compare::RobotNode> node = method.robot_node(problem, params, robot);
  if (!node) throw core::InputError("--method: " + o.method + " has no robot agents");

  dist::DdsOptions d;
  d.team_size = problem.size();
  d.self = robot;
  d.domain_id = o.run;
  d.team_key = o.team_key;
  d.seed = o.seed;
  d.clock_rate = o.clock_rate;
  d.lease = o.lease;
  d.reliable = o.reliable;
  d.discovery_timeout = o.discovery_timeout;
  d.deadline = o.deadline;
  dist::DdsRuntime runtime(d, *node->agent);
  const dist::DdsSummary s = runtime.run();

  RobotReport r;
  r.method = o.method;
  r.robot = robot;
  r.run = o.run;
  r.seed = o.seed;
  r.belief = node->belief();
  const compare::RobotNode::Counters counters = node->counters();
  r.messages = counters.messages;
  r.bytes = counters.bytes;
  r.received = counters.received;
  r.operations = counters.operations;
  r.solved_at = counters.solved_at;
  r.reason = s.reason;
  r.team_discovered = s.team_discovered;
  r.discovery_seconds = s.discovery_seconds;
  r.mission_start_unix_us = s.mission_start_unix_us;
  r.wall_seconds = s.wall_seconds;
  r.clock_rate = o.clock_rate;
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) == 0)
    r.cpu_seconds = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                    static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) / 1e6;
  for (const dist::PeerLoss& l : s.losses) r.losses.push_back({l.robot, l.at});
  for (int k = 0; k < dist::kRejections; ++k)
    if (const auto c = s.stats.rejected[static_cast<std::size_t>(k)]) r.rejected[dist::to_string(static_cast<dist::Rejection>(k))] = c;
  write_file_durably(o.out, to_json(r).dump(1) + "\n", "--out");
  return kExitOk;
}

int robot_main(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  try {
    RobotCommandOptions o;
    if (!parse_robot_args(argc, argv, o, out)) return kExitOk;
    return run_robot(o, err);
  } catch (const core::InputError& e) {
    err << "asymtre-robot: " << e.what() << "\n";
    return kExitInput;
  } catch (const std::invalid_argument& e) {  // the model's limits (core::Problem), options
    err << "asymtre-robot: " << e.what() << "\n";
    return kExitInput;
  } catch (const std::exception& e) {
    err << "asymtre-robot: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}

}  // namespace asymtre::experiments
