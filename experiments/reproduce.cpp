#include "asymtre/experiments/reproduce.hpp"

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <map>
#include <numeric>
#include <sstream>

#include "asymtre/compare/team_judgement.hpp"
#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/random.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/asymtre_d.hpp"

namespace asymtre::experiments {

namespace {

using distributed::Jitter;
using nlohmann::json;

// Coalition structure by robot type: e.g. "II<IV II<IV III<I" (who helps whom).
std::string structure(const core::Problem& p, const core::TeamSolution& t) {
  const core::Scenario& s = p.scenario();
  std::vector<std::string> parts;
  for (std::size_t r = 0; r < t.robots.size(); ++r) {
    const auto& type = s.robot_types[static_cast<std::size_t>(s.team[r].type)].name;
    if (!t.robots[r]) {
      parts.push_back(type + ":failed");
      continue;
    }
    for (const auto& rc : t.robots[r]->receive)
      parts.push_back(type + "<" + s.robot_types[static_cast<std::size_t>(s.team[static_cast<std::size_t>(rc.from)].type)].name);
  }
  std::sort(parts.begin(), parts.end());
  std::string out;
  for (const auto& x : parts) out += (out.empty() ? "" : " ") + x;
  return out;
}

// The two coalitions of Fig. 3, by robot type.
const char* fig3_name(const std::string& s) {
  if (s == "II<IV II<IV III<I") return "Fig. 3 left";
  if (s == "II<III II<IV III<I") return "Fig. 3 right";
  return nullptr;
}

// Runs of the whole command, for the progress callback.
struct RunCount {
  const ReproduceOptions& o;
  std::size_t done = 0;
  std::size_t total() const { return 4 * 120 + static_cast<std::size_t>(o.eq3_trials); }
  void tick() {
    if (o.progress) o.progress(++done, total());
  }
  void stopped() {  // by the budget: the progress line ends at what ran
    if (o.progress) o.progress(done, done);
  }
};

json orders_for(const core::Problem& p, std::int64_t jitter, const ReproduceOptions& o, RunCount& runs) {
  std::vector<core::RobotIdx> order(static_cast<std::size_t>(p.size()));
  std::iota(order.begin(), order.end(), 0);
  int success = 0, trials = 0;
  std::map<std::string, int> structures;
  double quality = 0, time = 0;
  do {
    distributed::SimulatorOptions so;
    so.seed = o.seed + static_cast<std::uint64_t>(trials);
    if (jitter > 0) so.network.jitter = Jitter::uniform(jitter);
    const auto r = distributed::run_asymtre_d(p, {}, so, distributed::StartOrder{order, o.start_gap});
    const compare::TeamAssembly team = compare::judge(p, compare::team_report(r)).team;
    success += team.evaluation.success ? 1 : 0;
    quality += team.evaluation.quality;
    time += r.time_to_solution;
    ++structures[structure(p, team.solution)];
    ++trials;
    runs.tick();
  } while (std::next_permutation(order.begin(), order.end()));
  json st = json::array();
  for (const auto& [s, c] : structures) {
    const char* fig = fig3_name(s);
    st.push_back({{"structure", s}, {"count", c}, {"figure", fig ? json(fig) : json(nullptr)}});
  }
  return {{"jitter_us", jitter},
          {"trials", trials},
          {"success", success},
          {"success_rate", static_cast<double>(success) / trials},
          {"mean_quality", quality / trials},
          {"mean_time_to_solution", time / trials},
          {"structures", st}};
}

json eq3(const core::Scenario& base, const ReproduceOptions& o, RunCount& runs) {
  const core::Problem p(core::replicate_team(base, o.eq3_team_copies));
  const int n = p.size();
  std::uint64_t msgs = 0, bytes = 0, rank = 0, rounds = 0;
  std::map<std::size_t, std::uint64_t> sizes;
  const auto start = std::chrono::steady_clock::now();
  int ran = 0;
  for (int t = 0; t < o.eq3_trials; ++t) {
    if (t > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= o.eq3_budget_seconds) break;
    const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(t);
    std::vector<core::RobotIdx> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    core::Rng rng(core::derive_seed(seed, {0x5eed}));
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    distributed::SimulatorOptions so;
    so.seed = seed;
    so.network.jitter = Jitter::uniform(o.jitter_us);
    const auto r = distributed::run_asymtre_d(p, {}, so, distributed::StartOrder{order, o.start_gap});
    msgs += r.network.messages_sent;
    bytes += r.network.bytes_sent;
    for (const auto& a : r.robots)
      for (const auto& [size, count] : a.sizes) sizes[size] += count;
    for (const auto& a : r.robots) {
      rank += a.rank_messages;
      rounds += a.rounds;
    }
    ++ran;
    runs.tick();
  }
  if (ran < o.eq3_trials) runs.stopped();
  const double s = static_cast<double>(bytes) / static_cast<double>(msgs);
  const double e = static_cast<double>(rank) / static_cast<double>(rounds);
  const double r = 11e6, v = 0.5;
  json dist = json::object();
  for (const auto& [size, count] : sizes) dist[std::to_string(size)] = count;
  return {{"n", n},
          {"trials", ran},
          {"trials_asked", o.eq3_trials},
          {"budget_seconds", o.eq3_budget_seconds},
          {"stopped_by_budget", ran < o.eq3_trials},
          {"mean_message_size_bytes", s},
          {"size_distribution", dist},
          {"messages_in_rank_step", e},
          {"t_min", n * e * s * 8.0 / r + v},
          {"v", v},
          {"bandwidth_bps", r},
          {"paper", {{"mean_message_size_bytes", 11}, {"messages_in_rank_step", 8}, {"t_min", 0.50064}}}};
}

}  // namespace

json reproduce_simple_case(const ReproduceOptions& o) {
  const core::Scenario base = core::parse_scenario(core::transport_simple_json());
  json cases = json::array();
  RunCount runs{o};
  for (int k : {2, 1}) {
    core::Scenario s = base;
    s.parameters.max_to_help = k;
    const core::Problem p(s);
    cases.push_back({{"k", k},
                     {"paper_success_rate", k == 2 ? 1.0 : 0.5},
                     {"no_jitter", orders_for(p, 0, o, runs)},
                     {"jitter", orders_for(p, o.jitter_us, o, runs)}});
  }
  return {{"experiment", "asymtre-d simple case (Sec. IV.B) and Eq. 3 (Sec. IV.C)"},
          {"seed", o.seed},
          {"start_gap", o.start_gap},
          {"simple_case", cases},
          {"eq3", eq3(base, o, runs)}};
}

void print_reproduction(const json& rep, std::ostream& out) {
  out << std::fixed << std::setprecision(3);
  out << "## ASyMTRe-D, simple case: 120 start orders (robots I, II, II, III, IV; w = 0.5; Table III timeouts)\n\n";
  out << "| k | paper success | ours, no jitter | ours, jitter " << rep["simple_case"][0]["jitter"]["jitter_us"].get<int>()
      << " us | mean Q (jitter) | mean time to solution, s (jitter) |\n|---|---|---|---|---|---|\n";
  for (const auto& c : rep["simple_case"]) {
    const auto& nj = c["no_jitter"];
    const auto& j = c["jitter"];
    out << "| " << c["k"].get<int>() << " | " << std::setprecision(0) << 100 * c["paper_success_rate"].get<double>() << " % | "
        << nj["success"].get<int>() << "/120 | " << j["success"].get<int>() << "/120 | " << std::setprecision(3)
        << j["mean_quality"].get<double>() << " | " << j["mean_time_to_solution"].get<double>() << " |\n";
  }
  out << "\nCoalition structures found (receiver<provider, by robot type):\n\n| k | network | structure | count | paper "
         "|\n|---|---|---|---|---|\n";
  for (const auto& c : rep["simple_case"])
    for (const char* which : {"no_jitter", "jitter"})
      for (const auto& st : c[which]["structures"])
        out << "| " << c["k"].get<int>() << " | " << (std::string(which) == "jitter" ? "jitter" : "no jitter") << " | "
            << st["structure"].get<std::string>() << " | " << st["count"].get<int>() << " | "
            << (st["figure"].is_null() ? "" : st["figure"].get<std::string>()) << " |\n";
  const auto& e = rep["eq3"];
  out << "\n## Eq. 3, n = " << e["n"].get<int>() << " (" << e["trials"].get<int>() << " random start orders";
  if (e["stopped_by_budget"].get<bool>())
    out << " of " << e["trials_asked"].get<int>() << " asked: stopped by the " << e["budget_seconds"].get<double>() << " s budget";
  out << ")\n\n"
      << "| figure | paper | ours |\n|---|---|---|\n"
      << "| mean message size s (bytes) | 11 | " << e["mean_message_size_bytes"].get<double>() << " |\n"
      << "| messages received in rank-and-confirm e | about 8 | " << e["messages_in_rank_step"].get<double>() << " |\n"
      << std::setprecision(5) << "| t_min = n e s / r + v (s) | 0.50064 | " << e["t_min"].get<double>() << " |\n";
  out << "\nMessage sizes (bytes: messages):";
  for (const auto& [size, count] : e["size_distribution"].items()) out << " " << size << ": " << count.get<std::uint64_t>();
  out << "\n";
}

}  // namespace asymtre::experiments
