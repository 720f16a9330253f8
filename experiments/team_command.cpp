#include "asymtre/experiments/team_command.hpp"

#include <CLI/CLI.hpp>

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <climits>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <optional>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "asymtre/compare/method.hpp"
#include "asymtre/compare/team_judgement.hpp"
#include "asymtre/core/problem.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/central_protocol.hpp"
#include "asymtre/distributed/dds_runtime.hpp"
#include "asymtre/experiments/cli.hpp"
#include "asymtre/experiments/flag_values.hpp"
#include "asymtre/experiments/process_group.hpp"
#include "asymtre/experiments/robot_command.hpp"
#include "asymtre/experiments/robot_report.hpp"
#include "asymtre/experiments/scenario_arg.hpp"

namespace asymtre::experiments {

namespace fs = std::filesystem;
namespace dist = asymtre::distributed;
using nlohmann::json;
using Json = nlohmann::ordered_json;

struct TeamCommand {
  CLI::App* run = nullptr;
  std::string scenario;
  std::vector<std::string> methods, transports, kills, params;
  std::string run_id, seed = "1", deadline = "120", clock_rate = "1", discovery_timeout = "10", out_dir;
  bool print_commands = false, json = false, reliable = false;
};

namespace {

// Set by SIGINT/SIGTERM while robots run: the group is killed and the command ends.
volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void on_interrupt(int) { g_interrupted = 1; }

// Installs the handlers for its lifetime.
class InterruptGuard {
 public:
  InterruptGuard() {
    g_interrupted = 0;
    struct sigaction sa {};
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~InterruptGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

struct Settings {
  int run = 0;
  std::uint32_t team_key = 0;
  std::uint64_t seed = 1;
  double deadline = 120, clock_rate = 1, discovery_timeout = 10;
  bool reliable = false;
  std::vector<std::pair<int, double>> kills;  // robot, real seconds after the launch
  std::vector<std::string> params;            // --param KEY=VALUE, for every robot and the simulator alike
};

// One team's outcome, the same fields for both transports.
struct TeamOutcome {
  std::string method, transport;
  core::TeamSolution solution;
  core::Evaluation evaluation;
  std::uint64_t messages = 0, bytes = 0;
  std::optional<double> time_to_solution;  // agent (dds) or virtual (sim) seconds
  std::optional<double> wall_to_solution;  // dds: real seconds from the launch to the last robot's solution
  double wall_seconds = 0.0;               // real seconds of the whole run
  double cpu_mean = 0.0, cpu_max = 0.0;    // dds: CPU seconds per robot process
  std::vector<std::string> problems;       // robot processes that failed, robots that lost a peer
  int failed_processes = 0;                // robot processes that did not exit 0 (or were killed)
  nlohmann::json robots = nlohmann::json::array();
};

std::string quoted(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./:=+,") == std::string::npos)
    return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

fs::path robot_binary() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw core::InputError("team run: cannot find this program (/proc/self/exe: " + ec.message() + ")");
  const fs::path robot = self.parent_path() / "asymtre-robot";
  if (!fs::exists(robot)) throw core::InputError("team run: " + robot.string() + " not found (it is built with asymtre)");
  return robot;
}

std::vector<std::string> robot_command(const fs::path& binary, const std::string& scenario, const std::string& method, int robot,
                                       const Settings& s, const fs::path& out) {
  std::ostringstream rate, deadline, discovery;
  rate << s.clock_rate;
  deadline << s.deadline;
  discovery << s.discovery_timeout;
  std::vector<std::string> args{binary.string(),
                                "--scenario",
                                scenario,
                                "--robot",
                                std::to_string(robot),
                                "--method",
                                method,
                                "--run",
                                std::to_string(s.run),
                                "--team-key",
                                std::to_string(s.team_key),
                                "--seed",
                                std::to_string(s.seed),
                                "--deadline",
                                deadline.str(),
                                "--clock-rate",
                                rate.str(),
                                "--discovery-timeout",
                                discovery.str(),
                                "--reliable",
                                s.reliable ? "yes" : "no",
                                "--out",
                                out.string()};
  for (const std::string& p : s.params) {
    args.push_back("--param");
    args.push_back(p);
  }
  return args;
}

std::string report_path(const fs::path& dir, const std::string& method, int robot) {
  return (dir / (method + "-robot-" + std::to_string(robot) + ".json")).string();
}

TeamOutcome run_dds(const core::Problem& problem, const std::string& scenario, const std::string& method, const Settings& s,
                    const fs::path& dir, std::ostream& err) {
  TeamOutcome t;
  t.method = method;
  t.transport = "dds";
  const int n = problem.size();
  const fs::path binary = robot_binary();
  for (int r = 0; r < n; ++r) fs::remove(report_path(dir, method, r));
  const auto start = std::chrono::steady_clock::now();
  const std::int64_t launch_us =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  ProcessGroup group;
  {
    InterruptGuard guard;
    for (int r = 0; r < n; ++r) group.spawn(robot_command(binary, scenario, method, r, s, report_path(dir, method, r)));
    std::vector<char> killed(static_cast<std::size_t>(n), 0);
    const auto strike = [&](double elapsed) {
      for (const auto& [robot, at] : s.kills)
        if (!killed[static_cast<std::size_t>(robot)] && elapsed >= at && !group.status(static_cast<std::size_t>(robot))) {
          ::kill(group.pid(static_cast<std::size_t>(robot)), SIGKILL);
          killed[static_cast<std::size_t>(robot)] = 1;
        }
    };
    // Each robot ends by its own deadline; the margin covers its start-up and its report.
    if (!group.wait_all(s.deadline + 10.0, &g_interrupted, strike)) {
      if (g_interrupted) {
        err << "asymtre team run: interrupted; the " << n << " robot processes were killed\n";
        throw std::runtime_error("interrupted");
      }
      t.problems.push_back("robots still running " + std::to_string(s.deadline + 10.0) + " s after the launch were killed");
    }
  }
  t.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::vector<std::optional<dist::Belief>> beliefs(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) {
    const std::string id = problem.scenario().team[static_cast<std::size_t>(r)].id;
    const std::optional<int> st = group.status(static_cast<std::size_t>(r));
    const bool struck = std::any_of(s.kills.begin(), s.kills.end(), [r](const auto& k) { return k.first == r; });
    if (struck && st && WIFSIGNALED(*st) && WTERMSIG(*st) == SIGKILL) {
      t.problems.push_back("robot " + id + " killed (--kill): it reports nothing and counts as failed");
      continue;
    }
    if (!st || !WIFEXITED(*st) || WEXITSTATUS(*st) != 0) {
      ++t.failed_processes;
      t.problems.push_back("robot " + id + " (pid " + std::to_string(group.pid(static_cast<std::size_t>(r))) +
                           "): " + (st ? ProcessGroup::describe(*st) : std::string("killed")));
      continue;
    }
    const std::string path = report_path(dir, method, r);
    const RobotReport rep = robot_report_from_json(problem, core::parse_json_text(read_input_arg(path, "robot report")), path);
    if (rep.robot != r) throw core::InputError(path + ": robot: " + std::to_string(rep.robot) + ", expected " + std::to_string(r));
    beliefs[static_cast<std::size_t>(r)] = rep.belief;
    t.cpu_mean += rep.cpu_seconds / n;
    t.cpu_max = std::max(t.cpu_max, rep.cpu_seconds);
    t.messages += rep.messages;
    t.bytes += rep.bytes;
    if (rep.solved_at) {
      t.time_to_solution = std::max(t.time_to_solution.value_or(0.0), *rep.solved_at);
      const double wall = static_cast<double>(rep.mission_start_unix_us - launch_us) / 1e6 + *rep.solved_at / rep.clock_rate;
      t.wall_to_solution = std::max(t.wall_to_solution.value_or(0.0), wall);
    }
    if (!rep.team_discovered) t.problems.push_back("robot " + id + " started without having discovered the whole team");
    for (const auto& [peer, at] : rep.losses)
      t.problems.push_back("robot " + id + " lost " + problem.scenario().team[static_cast<std::size_t>(peer)].id + "'s liveliness at " +
                           std::to_string(at) + " s");
    t.robots.push_back({{"robot", id},
                        {"solved_at", rep.solved_at ? json(*rep.solved_at) : json(nullptr)},
                        {"discovery_seconds", rep.discovery_seconds},
                        {"wall_seconds", rep.wall_seconds},
                        {"cpu_seconds", rep.cpu_seconds},
                        {"reason", rep.reason},
                        {"messages", rep.messages},
                        {"bytes", rep.bytes},
                        {"rejected", rep.rejected}});
  }
  // The simulator's assembly and judgement (no team change, no fault schedule here).
  const compare::TeamAssembly team = compare::judge_team(problem, beliefs, std::nullopt, {});
  t.solution = team.solution;
  t.evaluation = team.evaluation;
  return t;
}

TeamOutcome run_sim(const core::Problem& problem, const std::string& method, const Settings& s) {
  const compare::Method* m = compare::builtin_methods().find(method);
  compare::Trial trial;
  trial.seed = s.seed;
  const compare::Result r = compare::run_method(*m, problem, parse_params(s.params), trial);
  TeamOutcome t;
  t.method = method;
  t.transport = "sim";
  t.solution = r.solution;
  t.evaluation = r.evaluation;
  t.messages = r.summary.figures.messages;
  t.bytes = r.summary.figures.bytes;
  t.time_to_solution = r.summary.figures.time_to_solution;
  t.wall_seconds = r.summary.figures.wall_seconds;
  for (const std::string& v : r.invariant_violations) t.problems.push_back("invariant: " + v);
  return t;
}

// "{r1 r2} {r3}": the coalitions core found in the solution, and who receives what from whom.
std::string coalitions(const core::Problem& problem, const TeamOutcome& t) {
  const core::Scenario& s = problem.scenario();
  std::map<int, std::vector<std::size_t>> by;
  for (std::size_t r = 0; r < t.evaluation.coalition.size(); ++r)
    if (t.solution.robots[r]) by[t.evaluation.coalition[r]].push_back(r);
  std::string out;
  for (const auto& [c, members] : by) {
    out += out.empty() ? "{" : " {";
    for (std::size_t i = 0; i < members.size(); ++i) out += (i ? " " : "") + s.team[members[i]].id;
    out += "}";
  }
  std::string help;
  for (std::size_t r = 0; r < t.solution.robots.size(); ++r) {
    if (!t.solution.robots[r]) continue;
    for (const core::Receipt& rc : t.solution.robots[r]->receive) {
      const bool known = rc.from >= 0 && static_cast<std::size_t>(rc.from) < s.team.size();
      help += (help.empty() ? "" : ", ") + s.team[r].id + " <- " + (known ? s.team[static_cast<std::size_t>(rc.from)].id : "?") + " " +
              s.information[static_cast<std::size_t>(rc.item.info)].name;
    }
  }
  std::vector<std::string> failed;
  for (std::size_t r = 0; r < t.solution.robots.size(); ++r)
    if (!t.solution.robots[r]) failed.push_back(s.team[r].id);
  if (!failed.empty()) {
    out += " failed:";
    for (const auto& f : failed) out += " " + f;
  }
  return out + (help.empty() ? "" : "; " + help);
}

std::string seconds_text(const std::optional<double>& v) {
  if (!v) return "-";
  std::ostringstream o;
  o << std::fixed << std::setprecision(3) << *v;
  return o.str();
}

Json to_json(const core::Problem& problem, const TeamOutcome& t) {
  Json j;
  j["method"] = t.method;
  j["transport"] = t.transport;
  j["valid"] = t.evaluation.valid;
  j["success"] = t.evaluation.success;
  j["solved"] = t.evaluation.solved;
  j["quality"] = t.evaluation.quality;
  j["time_to_solution"] = t.time_to_solution ? Json(*t.time_to_solution) : Json(nullptr);
  j["wall_to_solution"] = t.wall_to_solution ? Json(*t.wall_to_solution) : Json(nullptr);
  j["wall_seconds"] = t.wall_seconds;
  if (t.transport == "dds") j["cpu_seconds_per_robot"] = {{"mean", t.cpu_mean}, {"max", t.cpu_max}};
  j["messages"] = t.messages;
  j["bytes"] = t.bytes;
  j["bytes_per_message"] = t.messages ? static_cast<double>(t.bytes) / static_cast<double>(t.messages) : 0.0;
  j["solution"] = core::to_json(problem.scenario(), t.solution);
  j["problems"] = t.problems;
  if (!t.robots.empty()) j["robots"] = t.robots;
  return j;
}

}  // namespace

std::shared_ptr<TeamCommand> add_team_command(CLI::App& app) {
  auto c = std::make_shared<TeamCommand>();
  CLI::App* team = app.add_subcommand(
      "team", "The team as real processes: `team run SCENARIO` (one asymtre-robot process per robot, Cyclone DDS on loopback)");
  team->require_subcommand(1);
  c->run = team->add_subcommand(
      "run",
      "Launch one robot process per robot for each method, assemble and judge the team solution; report time to solution, messages, bytes");
  c->run->add_option("scenario", c->scenario, "Scenario JSON file or builtin:NAME (every robot process reads it)")->required();
  c->run->add_option("--method", c->methods, "asymtre-d, central, central-fallback, replicated (repeatable; default all four)");
  c->run->add_option("--transport", c->transports,
                     "dds (robot processes) or sim (the simulator), repeatable for both side by side (default dds)");
  c->run->add_option("--run", c->run_id,
                     "Run id in [0, 232], the DDS domain id: teams with different ids run side by side (default: from the process id)");
  c->run->add_option("--seed", c->seed, "Master seed in [0, 2^64-1] (default 1)");
  c->run->add_option("--deadline", c->deadline, "Real seconds in [1, 3600] after which every robot stops (default 120)");
  c->run->add_option("--clock-rate", c->clock_rate, "Agent seconds per real second in [0.1, 20] for the robots (default 1: real time)");
  c->run->add_option("--discovery-timeout", c->discovery_timeout,
                     "Real seconds in [0.5, 600] a robot waits for the whole team (default 10)");
  c->run->add_option("--out", c->out_dir, "Keep the robots' reports in this directory (default: a temporary one, removed)");
  c->run->add_flag("--print-commands", c->print_commands,
                   "Print the robots' command lines (to run them on other machines) instead of launching them");
  c->run->add_flag("--json", c->json, "Print the runs as a JSON array");
  c->run->add_option("--kill", c->kills,
                     "ROBOT@SECONDS: SIGKILL that robot's process SECONDS (in [0, 3600]) of real time after the launch (dds; repeatable)");
  c->run->add_flag("--reliable", c->reliable, "Negotiation frames on reliable DDS QoS instead of best effort (to measure what it changes)");
  c->run->add_option("--param", c->params,
                     "Method parameter KEY=VALUE for every robot and the simulator alike (repeatable; as `asymtre solve --param`)");
  return c;
}

int run_team_command(const TeamCommand& c, std::ostream& out, std::ostream& err) {
  if (!c.run || !c.run->parsed()) return -1;
  Settings s;
  s.run = c.run_id.empty() ? static_cast<int>(getpid() % (dist::kMaxDdsDomain + 1))
                           : static_cast<int>(integer_flag("--run", c.run_id, dist::kMaxDdsDomain));
  s.seed = integer_flag("--seed", c.seed, UINT64_MAX);
  // A fresh partition per invocation: another team given the same run id stays apart.
  s.team_key = std::random_device{}();
  s.deadline = number_flag("--deadline", c.deadline, 1, 3600);
  s.clock_rate = number_flag("--clock-rate", c.clock_rate, 0.1, 20);
  s.discovery_timeout = number_flag("--discovery-timeout", c.discovery_timeout, 0.5, 600);
  s.reliable = c.reliable;
  s.params = c.params;
  std::vector<std::string> methods = c.methods.empty() ? robot_methods() : c.methods;
  for (const std::string& m : methods)
    if (std::find(robot_methods().begin(), robot_methods().end(), m) == robot_methods().end())
      throw core::InputError("--method: \"" + m.substr(0, 40) + "\" is not one of " + robot_method_list());
  std::vector<std::string> transports = c.transports.empty() ? std::vector<std::string>{"dds"} : c.transports;
  for (const std::string& t : transports)
    if (t != "dds" && t != "sim") throw core::InputError("--transport: \"" + t.substr(0, 40) + "\" is neither dds nor sim");
  const bool dds = std::find(transports.begin(), transports.end(), "dds") != transports.end();
  if (dds && c.scenario == "-") throw core::InputError("scenario: - (stdin) cannot reach n robot processes: give a file or builtin:NAME");

  core::Problem problem(load_scenario_arg(c.scenario));
  if (dds && (problem.size() < 2 || problem.size() > dist::kMaxDdsTeam))
    throw core::InputError(c.scenario + ": a DDS team has 2 to " + std::to_string(dist::kMaxDdsTeam) + " robots, this one " +
                           std::to_string(problem.size()));
  // A bad parameter is refused here, once, not by n robot processes.
  for (const std::string& m : methods) {
    const compare::Method& method = *compare::builtin_methods().find(m);
    (void)method.params().validate(parse_params(s.params), m, problem.scenario());
  }
  // The robots resolve the scenario themselves, from wherever they are started.
  for (const std::string& k : c.kills) {
    const auto at = k.find('@');
    if (at == std::string::npos) throw core::InputError("--kill: \"" + k.substr(0, 40) + "\" is not ROBOT@SECONDS");
    const std::string id = k.substr(0, at);
    int robot = -1;
    for (std::size_t r = 0; r < problem.scenario().team.size(); ++r)
      if (problem.scenario().team[r].id == id) robot = static_cast<int>(r);
    if (robot < 0) throw core::InputError("--kill: \"" + id.substr(0, 40) + "\" is not a robot of the scenario");
    s.kills.push_back({robot, number_flag("--kill", k.substr(at + 1), 0, 3600)});
  }
  const std::string scenario = c.scenario.rfind(kBuiltinPrefix, 0) == 0 ? c.scenario : fs::absolute(c.scenario).string();

  fs::path dir = c.out_dir;
  std::optional<fs::path> temporary;
  if (c.print_commands) {
    if (dir.empty()) dir = "robot-reports";
    const fs::path binary = robot_binary();
    for (const std::string& m : methods)
      for (int r = 0; r < problem.size(); ++r) {
        std::string line;
        for (const std::string& a : robot_command(binary, scenario, m, r, s, report_path(dir, m, r)))
          line += (line.empty() ? "" : " ") + quoted(a);
        out << line << "\n";
      }
    return kExitOk;
  }
  if (dds) {
    if (dir.empty()) {
      std::string tmpl = (fs::temp_directory_path() / "asymtre-team-XXXXXX").string();
      if (!mkdtemp(tmpl.data()))
        throw core::InputError("team run: cannot create a temporary directory in " + fs::temp_directory_path().string());
      dir = tmpl;
      temporary = dir;
    } else {
      std::error_code ec;
      fs::create_directories(dir, ec);
      if (ec || !fs::is_directory(dir)) throw core::InputError("--out: " + dir.string() + ": " + (ec ? ec.message() : "not a directory"));
    }
  }
  struct Cleanup {
    std::optional<fs::path> dir;
    ~Cleanup() {
      std::error_code ec;
      if (dir) fs::remove_all(*dir, ec);
    }
  } cleanup{temporary};

  std::vector<TeamOutcome> outcomes;
  try {
    for (const std::string& m : methods)
      for (const std::string& t : transports) {
        outcomes.push_back(t == "dds" ? run_dds(problem, scenario, m, s, dir, err) : run_sim(problem, m, s));
        if (!c.json) {
          const TeamOutcome& o = outcomes.back();
          out << o.method << " over " << o.transport << ": " << (o.evaluation.valid ? "valid" : "INVALID") << ", solved "
              << o.evaluation.solved << "/" << problem.size() << ", quality " << o.evaluation.quality << "\n"
              << "  coalitions: " << coalitions(problem, o) << "\n"
              << "  time to solution: " << seconds_text(o.time_to_solution) << (o.transport == "dds" ? " agent s" : " virtual s");
          if (o.transport == "dds") out << ", " << seconds_text(o.wall_to_solution) << " s wall from the launch";
          out << "; run " << seconds_text(o.wall_seconds) << " s wall";
          if (o.transport == "dds")
            out << ", CPU per robot process " << seconds_text(o.cpu_mean) << " s mean, " << seconds_text(o.cpu_max) << " s max";
          out << "\n"
              << "  messages " << o.messages << ", payload bytes " << o.bytes << " ("
              << seconds_text(o.messages ? static_cast<double>(o.bytes) / static_cast<double>(o.messages) : 0.0) << " per message)\n";
          for (const std::string& p : o.problems) out << "  note: " << p << "\n";
          out.flush();
        }
      }
  } catch (const std::runtime_error& e) {
    if (g_interrupted) return 130;
    throw;
  }
  if (c.json) {
    Json all = Json::array();
    for (const TeamOutcome& o : outcomes) all.push_back(to_json(problem, o));
    out << all.dump(2) << "\n";
  }
  bool ok = true;
  for (const TeamOutcome& o : outcomes) {
    ok = ok && o.evaluation.valid && o.failed_processes == 0;
  }
  return ok ? kExitOk : kExitInvalid;
}

}  // namespace asymtre::experiments
