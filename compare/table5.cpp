#include "asymtre/compare/table5.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

#include "asymtre/centralized/anytime_search.hpp"
#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/scenario_io.hpp"

namespace asymtre::compare {

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
std::string pct(double v) { return fmt("%.0f%%", 100.0 * v); }
std::string mean_ci(const SampleSummary& s, const char* f = "%.3f") {
  if (s.count == 0) return "n/a";
  return fmt(f, s.mean) + " ± " + fmt(f, s.ci95_half);
}
std::string exponent(const std::optional<PowerFit>& fit) {
  return fit ? fmt("%.2f", fit->exponent) + " (R² " + fmt("%.3f", fit->r_squared) + ")" : "n/a";
}

// Mean over every n of one (method, fault) aggregate column.
struct Pooled {
  std::vector<double> v;
  SampleSummary summary() const { return summarize(v); }
};

}  // namespace

std::string Table5Options::validate() const {
  if (n_min < 5 || n_min % 5 != 0) return "--n-min: " + std::to_string(n_min) + " must be a multiple of 5 (copies of the 5-robot simple case), >= 5";
  if (n_max < n_min || n_max % 5 != 0) return "--n-max: " + std::to_string(n_max) + " must be a multiple of 5 and >= --n-min";
  if (n_step < 5 || n_step % 5 != 0) return "--n-step: " + std::to_string(n_step) + " must be a positive multiple of 5";
  if (seeds.empty()) return "--seeds: at least one seed";
  if (threads < 1) return "--threads: must be >= 1";
  if (exact_node_budget < 1) return "--exact-budget: must be >= 1";
  return "";
}

Table5Result run_table5(const Table5Options& options, const Provenance& provenance) {
  if (auto e = options.validate(); !e.empty()) throw std::invalid_argument(e);
  Table5Result out;
  const core::Scenario base = core::parse_scenario(core::transport_simple_json());
  HarnessSpec& spec = out.spec;
  spec.seeds = options.seeds;
  spec.threads = options.threads;
  spec.exact_node_budget = options.exact_node_budget;
  spec.faults = standard_faults();
  for (const auto& f : maintenance_faults()) spec.faults.push_back(f);
  // DESIGN §4a: one reliability budget for every method (central's historical policy: 20
  // resends 50 ms apart, acknowledged; ASyMTRe-D applies it to its confirmations).
  spec.retransmission = distributed::RetransmissionPolicy::central_default();
  // The base-death cells also show the variant that elects a new base.
  spec.methods.push_back({"central-fallback", "central-fallback", nlohmann::json::object()});
  for (int n = options.n_min; n <= options.n_max; n += options.n_step) {
    core::Scenario s;
    if (options.heterogeneous) {
      core::RandomTeamOptions r;
      r.n = n;
      r.seed = options.team_seed;
      r.cost_jitter = r.probability_jitter = 0.3;
      s = core::random_team(base, r);
      s.name = "random-" + std::to_string(n);
    } else {
      s = core::replicate_team(base, n / 5);
      s.name = "simple-x" + std::to_string(n / 5);
    }
    spec.scenarios.push_back({s.name, s});
  }
  spec.progress = options.progress;
  out.harness = run_harness(spec);

  // Complexity: the lossless trials, and the central search's own counts.
  std::map<int, std::vector<const TrialRow*>> lossless_d;
  for (const auto& r : out.harness.rows)
    if (r.fault == "none" && r.method == "asymtre-d") lossless_d[r.n].push_back(&r);
  for (std::size_t i = 0; i < spec.scenarios.size(); ++i) {
    const core::Problem p(spec.scenarios[i].scenario);
    ComplexityPoint c;
    c.n = p.size();
    for (const TrialRow* r : lossless_d[c.n]) c.asymtre_d_ops_total += static_cast<double>(r->operations);
    if (!lossless_d[c.n].empty()) c.asymtre_d_ops_total /= static_cast<double>(lossless_d[c.n].size());
    c.asymtre_d_ops_per_robot = c.asymtre_d_ops_total / c.n;
    centralized::AnytimeSearch::Options first;
    first.termination = centralized::first_solution();
    const auto fs = centralized::AnytimeSearch::solve(p, first);
    c.central_first_ops = static_cast<double>(fs.operations);
    c.replicated_first_ops_total = c.central_first_ops * c.n;
    const Reference& ref = out.harness.references[i];
    c.exact_proven = ref.proven;
    c.exact_nodes = ref.proven ? static_cast<double>(ref.nodes) : 0.0;
    // Exhaustive ordering search (use_symmetry = false): n! orderings of one greedy pass each.
    c.naive_optimum_log10_ops = std::log10(std::max(1.0, c.central_first_ops)) + std::lgamma(c.n + 1.0) / std::log(10.0);
    out.complexity.push_back(c);
  }
  std::vector<double> ns, d_robot, d_total, cf, ex_n, ex, rep;
  for (const auto& c : out.complexity) {
    ns.push_back(c.n);
    d_robot.push_back(c.asymtre_d_ops_per_robot);
    d_total.push_back(c.asymtre_d_ops_total);
    cf.push_back(c.central_first_ops);
    rep.push_back(c.replicated_first_ops_total);
    if (c.exact_proven) {
      ex_n.push_back(c.n);
      ex.push_back(c.exact_nodes);
    }
  }
  out.fit_asymtre_d_per_robot = fit_power_law(ns, d_robot);
  out.fit_asymtre_d_total = fit_power_law(ns, d_total);
  out.fit_central_first = fit_power_law(ns, cf);
  out.fit_exact = fit_power_law(ex_n, ex);
  out.fit_replicated = fit_power_law(ns, rep);

  // Pool each (method, fault) over every n.
  std::map<std::pair<std::string, std::string>, std::map<std::string, Pooled>> pool;
  for (const auto& r : out.harness.rows) {
    auto& p = pool[{r.method, r.fault}];
    p["quality"].v.push_back(r.quality);
    if (r.gap) p["gap"].v.push_back(*r.gap);
    if (r.gap_low) p["gap_low"].v.push_back(*r.gap_low);
    if (r.gap_high) p["gap_high"].v.push_back(*r.gap_high);
    p["survivors"].v.push_back(r.survivor_solved_fraction);
    p["success"].v.push_back(r.success ? 1.0 : 0.0);
    p["valid"].v.push_back(r.valid ? 1.0 : 0.0);
    p["maint_msgs"].v.push_back(static_cast<double>(r.maintenance_messages));
    p["maint_ops"].v.push_back(static_cast<double>(r.maintenance_operations));
    p["messages"].v.push_back(static_cast<double>(r.messages));
    p["time"].v.push_back(r.time_to_solution);
    if (r.agreement) p["agree"].v.push_back(*r.agreement ? 1.0 : 0.0);
    p["consistency"].v.push_back(static_cast<double>(r.consistency_messages));
    p["mismatch"].v.push_back(static_cast<double>(r.belief_mismatch));
    p["emulated"].v.push_back(r.maintenance_emulated ? 1.0 : 0.0);
  }
  auto get = [&](const std::string& m, const std::string& f, const std::string& col) { return pool[{m, f}][col].summary(); };

  const ComplexityPoint& last = out.complexity.back();
  // On copies the bound closes every choice vector at the root: one node at every n, where a
  // fitted exponent (0, R² 1 by convention) would read as a measured growth.
  std::string exact_growth = "∝ n^" + exponent(out.fit_exact);
  {
    std::vector<double> proven;
    for (const auto& c : out.complexity)
      if (c.exact_proven) proven.push_back(c.exact_nodes);
    if (proven.size() >= 2 && std::all_of(proven.begin(), proven.end(), [&](double v) { return v == proven.front(); }))
      exact_growth = fmt("%.0f", proven.front()) + " at every n (each proven)";
  }
  std::ostringstream md;
  md << "| Method | Computational Complexity | Solution Quality | Robustness | Maintenance of Knowledge Base |\n"
     << "|---|---|---|---|---|\n";
  const std::vector<std::pair<std::string, std::string>> rows{
      {"asymtre-d", "1. ASyMTRe-D"}, {"central", "2. Centralized ASyMTRe on one robot (base station)"},
      {"replicated", "3. Centralized ASyMTRe on every robot"}};
  for (const auto& row : rows) {
    const std::string& m = row.first;  // not a structured binding: clang 14 cannot capture those
    const std::string& title = row.second;
    std::string cx;
    if (m == "asymtre-d") {
      cx = "paper O(mn). ops/robot ∝ n^" + exponent(out.fit_asymtre_d_per_robot) + "; team total ∝ n^" +
           exponent(out.fit_asymtre_d_total) + "; n=" + std::to_string(last.n) + ": " + fmt("%.0f", last.asymtre_d_ops_per_robot) + " ops/robot";
    } else {
      cx = "paper first O(mn²), optimum O(mn!). first solution ∝ n^" + exponent(m == "central" ? out.fit_central_first : out.fit_replicated) +
           (m == "replicated" ? " (all robots)" : "") + "; optimum: B&B nodes " + exact_growth +
           ", exhaustive orderings 10^" + fmt("%.0f", last.naive_optimum_log10_ops) + " ops at n=" + std::to_string(last.n);
    }
    const auto q = get(m, "none", "quality"), gap = get(m, "none", "gap");
    std::string ql = "Q " + mean_ci(q) + "; gap to optimum " + (gap.count ? pct(gap.mean) + " ± " + pct(gap.ci95_half) : std::string("n/a"));
    // Trials whose reference optimum is not proven: the certified interval of their gap.
    if (const auto lo = get(m, "none", "gap_low"), hi = get(m, "none", "gap_high"); lo.count)
      ql += "; unproven n: gap in [" + pct(lo.mean) + ", " + pct(hi.mean) + "] (" + std::to_string(lo.count) + " trials)";
    // Survivors solved at the end of the 20 s mission, per fault line of standard_faults().
    auto surv = [&](const std::string& method, const std::string& fault) { return pct(get(method, fault, "survivors").mean); };
    std::string rb = "survivors solved: 10% loss " + surv(m, "loss10") + "; a robot dies mid-negotiation " +
                     surv(m, "robot_death_mid_negotiation") + ", right after confirming " + surv(m, "robot_death") +
                     ", 2 s into execution " + surv(m, "robot_death_during_execution");
    // Only central has a base station; for the others the base-death lines strike nobody.
    if (m == "central")
      rb += "; base station dies collecting (its first acknowledgement) " + surv(m, "base_death") + ", 2 s into execution " +
            surv(m, "base_death_during_execution") + " (central-fallback: " + surv("central-fallback", "base_death") + ", " +
            surv("central-fallback", "base_death_during_execution") + ")";
    else
      rb += "; base station dies: n/a (no base station)";
    rb += "; all solved under loss " + pct(get(m, "loss10", "success").mean) + "; robots believing they are solved but not, under loss: " +
          fmt("%.2f", get(m, "loss10", "mismatch").mean) + " per trial, after deaths: " +
          fmt("%.2f", (get(m, "robot_death", "mismatch").mean + get(m, "robot_death_mid_negotiation", "mismatch").mean +
                       get(m, "robot_death_during_execution", "mismatch").mean) / 3.0) + " per trial";
    if (m == "replicated") {
      const std::string c = "replicated+consistency";
      rb += "; views agree under loss " + pct(get(m, "loss10", "agree").mean) + "; with a consistency round (2 digest rounds): survivors solved " +
            pct(get(c, "loss10", "survivors").mean) + ", views agree " + pct(get(c, "loss10", "agree").mean) + ", at " +
            fmt("%.1f", get(c, "loss10", "consistency").mean) + " extra msgs";
    }
    // Negotiation/planning messages sent from the change on (streams and heartbeats excluded).
    auto msgs = [&](const std::string& suffix) {
      return "sensor loss " + mean_ci(get(m, "change_sensor_loss" + suffix, "maint_msgs"), "%.1f") + ", join " +
             mean_ci(get(m, "change_join" + suffix, "maint_msgs"), "%.1f") + ", leave " +
             mean_ci(get(m, "change_leave" + suffix, "maint_msgs"), "%.1f");
    };
    std::string mt = "msgs/change at 12 s (executing): " + msgs("") + "; at 2 s: " + msgs("_at2") +
                     "; survivors solved after it (12 s) " + pct(get(m, "change_sensor_loss", "survivors").mean) + " / " +
                     pct(get(m, "change_join", "survivors").mean) + " / " + pct(get(m, "change_leave", "survivors").mean) +
                     "; re-plan ops (sensor loss, 12 s) " + fmt("%.0f", get(m, "change_sensor_loss", "maint_ops").mean);
    if (get(m, "change_sensor_loss", "emulated").mean > 0)
      mt += " (EMULATED: the changed team re-negotiates from scratch; messages of the affected robots counted)";
    md << "| " << title << " | " << cx << " | " << ql << " | " << rb << " | " << mt << " |\n";
  }
  md << "\nn = " << options.n_min << ".." << options.n_max << " step " << options.n_step
     << (options.heterogeneous ? " (random teams of the paper's types, team seed " + std::to_string(options.team_seed) +
                                     ", cost and probability jitter 0.3)"
                               : std::string(" (copies of the simple case)"))
     << ", seeds";
  for (auto s : options.seeds) md << " " << s;
  md << "; " << out.harness.rows.size() << " trials, every solution validated by core (valid in "
     << pct([&] {
          double v = 0;
          for (const auto& r : out.harness.rows) v += r.valid ? 1 : 0;
          return v / static_cast<double>(out.harness.rows.size());
        }())
     << "). Means ± 95% CI (Student t) over n and seeds.\n\n"
     << "| n | ASyMTRe-D ops/robot | ASyMTRe-D ops total | central first-solution ops | exact B&B nodes | log10 exhaustive ops |\n|---|---|---|---|---|---|\n";
  for (const auto& c : out.complexity)
    md << "| " << c.n << " | " << fmt("%.0f", c.asymtre_d_ops_per_robot) << " | " << fmt("%.0f", c.asymtre_d_ops_total) << " | "
       << fmt("%.0f", c.central_first_ops) << " | " << (c.exact_proven ? fmt("%.0f", c.exact_nodes) : std::string("not proven")) << " | "
       << fmt("%.1f", c.naive_optimum_log10_ops) << " |\n";
  out.markdown = md.str();

  out.report = report_json(spec, out.harness, provenance);
  out.report["table5"]["markdown"] = out.markdown;
  nlohmann::json cx = nlohmann::json::array();
  for (const auto& c : out.complexity)
    cx.push_back({{"n", c.n}, {"asymtre_d_ops_per_robot", c.asymtre_d_ops_per_robot}, {"asymtre_d_ops_total", c.asymtre_d_ops_total},
                  {"central_first_ops", c.central_first_ops}, {"replicated_first_ops_total", c.replicated_first_ops_total},
                  {"exact_proven", c.exact_proven}, {"exact_nodes", c.exact_nodes},
                  {"naive_optimum_log10_ops", c.naive_optimum_log10_ops}});
  out.report["table5"]["complexity"] = cx;
  auto fitj = [](const std::optional<PowerFit>& f) {
    return f ? nlohmann::json{{"exponent", f->exponent}, {"coefficient", f->coefficient}, {"r_squared", f->r_squared}, {"points", f->points}}
             : nlohmann::json(nullptr);
  };
  out.report["table5"]["fits"] = {{"asymtre_d_ops_per_robot", fitj(out.fit_asymtre_d_per_robot)},
                                  {"asymtre_d_ops_total", fitj(out.fit_asymtre_d_total)},
                                  {"central_first_ops", fitj(out.fit_central_first)},
                                  {"exact_nodes", fitj(out.fit_exact)},
                                  {"replicated_first_ops_total", fitj(out.fit_replicated)}};
  return out;
}

}  // namespace asymtre::compare
