#include "asymtre/experiments/table5_command.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "asymtre/compare/stats.hpp"
#include "asymtre/compare/trial_row.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/experiments/durable_write.hpp"
#include "asymtre/experiments/experiment_report.hpp"
#include "asymtre/experiments/experiment_runner.hpp"

namespace asymtre::experiments {

namespace {

using nlohmann::json;

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// The aggregates of one spec, by (method label, point).
class Aggregates {
 public:
  Aggregates(const ExperimentSpec& spec, const std::vector<json>& rows) : all_(aggregate_rows(spec, rows)) {
    for (const json& a : all_) by_key_[a["method"].get<std::string>() + "|" + a["point"].dump()] = &a;
  }
  // The metric's summary {n, mean, ci95, ...} at (method, point); null when absent.
  const json& get(const std::string& method, const json& point, const std::string& metric) const {
    static const json none;
    const auto it = by_key_.find(method + "|" + point.dump());
    if (it == by_key_.end()) return none;
    const json& group = (*it->second)[compare::is_timing_metric(metric) ? "timing" : "metrics"];
    return group.contains(metric) ? group[metric] : none;
  }
  const json& all() const { return all_; }

 private:
  json all_;
  std::map<std::string, const json*> by_key_;
};

// "0.93 ± 0.02" (mean ± 95 % CI half-width over the point's seeds), or "n/a".
std::string mean_ci(const json& s, const char* f = "%.3f", double scale = 1.0) {
  if (s.is_null() || s["n"].get<int>() == 0) return "n/a";
  return fmt(f, scale * s["mean"].get<double>()) + " ± " + fmt(f, scale * s["ci95"].get<double>());
}
std::string pct_ci(const json& s) {
  if (s.is_null() || s["n"].get<int>() == 0) return "n/a";
  return fmt("%.0f", 100 * s["mean"].get<double>()) + " ± " + fmt("%.0f", 100 * s["ci95"].get<double>()) + "%";
}
double mean_of(const json& s) { return s.is_null() ? 0.0 : s["mean"].get<double>(); }

std::string exponent(const std::optional<compare::PowerFit>& f) {
  return f ? fmt("%.2f", f->exponent) + " (R² " + fmt("%.3f", f->r_squared) + ")" : "n/a";
}
json fit_json(const std::optional<compare::PowerFit>& f) {
  return f ? json{{"exponent", f->exponent}, {"coefficient", f->coefficient}, {"r_squared", f->r_squared}, {"points", f->points}}
           : json(nullptr);
}

json n_axis(const Table5CommandOptions& o, const json& current) {
  if (!o.n_min && !o.n_max && !o.n_step) return current;
  const int lo = o.n_min.value_or(5), hi = o.n_max.value_or(50), step = o.n_step.value_or(5);
  if (lo % 5 != 0)
    throw core::InputError("--n-min: " + std::to_string(lo) + " must be a multiple of 5 (copies of the 5-robot simple case)");
  if (hi % 5 != 0 || hi < lo) throw core::InputError("--n-max: " + std::to_string(hi) + " must be a multiple of 5 and >= --n-min");
  if (step % 5 != 0) throw core::InputError("--n-step: " + std::to_string(step) + " must be a positive multiple of 5");
  json v = json::array();
  for (int n = lo; n <= hi; n += step) v.push_back(n);
  return v;
}

// The report template's settings of a spec: spec.report["table5"][key], a label of one of the
// spec's methods (the template never names a method id itself).
const json& settings(const ExperimentSpec& s) {
  if (!s.report.contains("table5") || !s.report["table5"].is_object())
    throw core::InputError(s.source + ": report.table5: required by asymtre table5 (which label is which row)");
  return s.report["table5"];
}
std::string label(const ExperimentSpec& s, const json& j, const std::string& key, const std::string& path) {
  if (!j.contains(key) || !j[key].is_string()) throw core::InputError(s.source + ": " + path + "." + key + ": required, a method label");
  const std::string l = j[key].get<std::string>();
  if (std::none_of(s.methods.begin(), s.methods.end(), [&](const SpecMethod& m) { return m.label == l; }))
    throw core::InputError(s.source + ": " + path + "." + key + ": \"" + l + "\" is not a label of the spec's methods");
  return l;
}

}  // namespace

std::vector<ExperimentSpec> table5_specs(const Table5CommandOptions& o) {
  std::vector<ExperimentSpec> out;
  for (const auto& [source, text] : table5_spec_texts()) {
    json j = json::parse(text);
    const std::string name = j["name"].get<std::string>();
    for (json& axis : j["sweep"])
      if (axis["axis"] == "n") {
        // The exhaustive search keeps to its own n (up to 20): beyond, every n would run to its budget.
        const json given = axis["values"];
        axis["values"] = n_axis(o, given);
        if (name == "table5_exhaustive") {
          json kept = json::array();
          for (const json& v : axis["values"])
            if (v.get<int>() <= given.back().get<int>()) kept.push_back(v);
          if (kept.empty()) kept.push_back(given.front());
          axis["values"] = kept;
        }
      }
    if (o.heterogeneous && j["team"]["kind"] == "copies")
      j["team"] = {{"kind", "random"}, {"cost_jitter", 0.3}, {"probability_jitter", 0.3}};
    // The protocols and their variants run on the same seeds.
    if ((name == "table5_protocols" || name == "table5_variants") && !o.seeds.empty()) j["seeds"] = o.seeds;
    if (name == "table5_protocols" && o.exact_budget) j["reference"]["nodes"] = *o.exact_budget;
    if (name == "table5_complexity" && o.exact_budget)
      for (json& m : j["methods"])
        if (m.is_object() && m.value("label", std::string()) == j["report"]["table5"].value("exact", std::string()))
          m["params"]["nodes"] = *o.exact_budget;
    out.push_back(parse_experiment_spec(j, source));
  }
  return out;
}

Table5Report render_table5(const std::vector<ExperimentSpec>& specs, const std::vector<std::vector<json>>& rows,
                           std::optional<int> stated) {
  if (specs.size() != 5 || rows.size() != 5) throw std::logic_error("render_table5: five member specs");
  // Members in table5_spec_texts() order.
  const ExperimentSpec &sp = specs[0], &sv = specs[1], &sc = specs[2], &se = specs[3], &sm = specs[4];
  const Aggregates prot(sp, rows[0]), var(sv, rows[1]), cx(sc, rows[2]), exh(se, rows[3]), mm(sm, rows[4]);
  std::vector<int> ns;
  for (const auto& a : sp.sweep)
    if (a.name == "n")
      for (const auto& v : a.values) ns.push_back(v.get<int>());
  int report_n = ns.front();
  for (int n : ns)
    if (n <= 20) report_n = std::max(report_n, n);
  if (stated) report_n = *stated;
  if (std::find(ns.begin(), ns.end(), report_n) == ns.end())
    throw core::InputError("--report-n: " + std::to_string(report_n) + " is not one of the swept n");
  const json& t0 = settings(sp);
  const std::string hardened = label(sp, t0, "negotiation", "report.table5");
  const std::string first_label = label(sc, settings(sc), "first_solution", "report.table5"),
                    exact_label = label(sc, settings(sc), "exact", "report.table5"),
                    exhaustive_label = label(se, settings(se), "exhaustive", "report.table5"),
                    m_negotiation = label(sm, settings(sm), "negotiation", "report.table5"),
                    m_first_label = label(sm, settings(sm), "first_solution", "report.table5");
  auto point_at = [](int n, const std::string& fault) { return json{{"faults", fault}, {"n", n}}; };
  auto P = [&](const std::string& m, const std::string& fault, const char* metric, int n) -> const json& {
    return prot.get(m, point_at(n, fault), metric);
  };
  auto V = [&](const std::string& m, const std::string& fault, const char* metric, int n) -> const json& {
    return var.get(m, point_at(n, fault), metric);
  };
  const int N = report_n;

  // Complexity against n: per-n means of the lossless runs and of the searches.
  struct CxPoint {
    int n;
    double d_robot, d_total, first, exact;
    bool exact_proven;
  };
  std::vector<CxPoint> points;
  std::vector<double> xs, y_robot, y_total, y_first, y_rep, ex_n, ex_y;
  for (int n : ns) {
    CxPoint c{};
    c.n = n;
    c.d_total = mean_of(P(hardened, "none", "operations", n));
    c.d_robot = c.d_total / n;
    const json pn{{"n", n}};
    c.first = mean_of(cx.get(first_label, pn, "operations"));
    c.exact = mean_of(cx.get(exact_label, pn, "operations"));
    points.push_back(c);
    xs.push_back(n);
    y_robot.push_back(c.d_robot);
    y_total.push_back(c.d_total);
    y_first.push_back(c.first);
    y_rep.push_back(c.first * n);
  }
  std::map<int, bool> exact_proven;
  for (const json& r : rows[2])
    if (r["method"] == exact_label) exact_proven[r["n"].get<int>()] = r["status"] != "budget_exhausted";
  for (auto& c : points) {
    c.exact_proven = exact_proven[c.n];
    if (c.exact_proven) {
      ex_n.push_back(c.n);
      ex_y.push_back(c.exact);
    }
  }
  // The exhaustive search per n: complete (every ordering of its space tried within its budget)
  // or stopped at the budget; its space (orderings) is known either way.
  struct Exhaustive {
    int n = 0;
    double ops = 0, space = 0;
    bool complete = false;
  };
  std::vector<Exhaustive> exhaustive;
  for (const json& r : rows[3])
    if (r["method"] == exhaustive_label)
      exhaustive.push_back({r["n"].get<int>(), r["operations"].get<double>(),
                            r["ordering_space"].is_number() ? r["ordering_space"].get<double>() : 0.0, r["status"] != "budget_exhausted"});
  std::sort(exhaustive.begin(), exhaustive.end(), [](const Exhaustive& a, const Exhaustive& b) { return a.n < b.n; });
  const auto fit_robot = compare::fit_power_law(xs, y_robot), fit_total = compare::fit_power_law(xs, y_total),
             fit_first = compare::fit_power_law(xs, y_first), fit_rep = compare::fit_power_law(xs, y_rep),
             fit_exact = compare::fit_power_law(ex_n, ex_y);
  // Complexity against m at fixed n: one point per mix, m = the mean potential solutions per robot.
  std::vector<double> ms, m_robot, m_first;
  int m_n = 0;
  for (const json& a : mm.all()) {
    const json& m = a["metrics"]["potential_solutions"];
    if (m.is_null() || !a["metrics"].contains("operations")) continue;
    if (a["method"] == m_negotiation) {
      ms.push_back(m["mean"].get<double>());
      m_robot.push_back(a["metrics"]["operations"]["mean"].get<double>() / sm.n);
    } else if (a["method"] == m_first_label) {
      m_first.push_back(a["metrics"]["operations"]["mean"].get<double>());
    }
    m_n = sm.n;
  }
  const auto fitm_robot = compare::fit_power_law(ms, m_robot);
  const auto fitm_first = m_first.size() == ms.size() ? compare::fit_power_law(ms, m_first) : std::nullopt;

  std::string exact_growth = "∝ n^" + exponent(fit_exact);
  if (ex_y.size() >= 2 && std::all_of(ex_y.begin(), ex_y.end(), [&](double v) { return v == ex_y.front(); }))
    exact_growth = fmt("%.0f", ex_y.front()) + " at every n (each proven)";
  // Measured where the search finished; beyond, (ops per ordering at the last complete n) x (n / that n:
  // a pass grows linearly in n) x (the orderings at n): marked as extrapolated.
  std::string exhaustive_cell = "exhaustive orderings: not run at n=" + std::to_string(N);
  {
    const Exhaustive* last = nullptr;
    const Exhaustive* here = nullptr;
    for (const auto& e : exhaustive) {
      if (e.complete) last = &e;
      if (e.n == N) here = &e;
    }
    const std::string budget = fmt("%.0e", se.methods.front().params.value("operations", 0.0));
    if (here && here->complete) {
      exhaustive_cell = "exhaustive orderings " + fmt("%.3g", here->ops) + " ops at n=" + std::to_string(N) + " (measured, " +
                        fmt("%.3g", here->space) + " orderings)";
    } else if (here && last && last->space > 0) {
      const double per = last->ops / last->space * N / last->n;
      exhaustive_cell = "exhaustive orderings: measured up to n=" + std::to_string(last->n) + " (" + fmt("%.3g", last->ops) + " ops, " +
                        fmt("%.3g", last->space) + " orderings, within " + budget + " operations); n=" + std::to_string(N) + ": " +
                        fmt("%.3g", here->space) + " orderings, 10^" + fmt("%.1f", std::log10(per * here->space)) +
                        " ops EXTRAPOLATED (ops per ordering x n/" + std::to_string(last->n) + " x orderings)";
    } else if (here) {
      exhaustive_cell = "exhaustive orderings: no n finished within " + budget + " operations";
    }
  }

  std::ostringstream md;
  md << "| Method | Computational Complexity | Solution Quality | Robustness | Maintenance of Knowledge Base | Time per trial |\n"
     << "|---|---|---|---|---|---|\n";
  if (!t0.contains("rows") || !t0["rows"].is_array() || t0["rows"].empty())
    throw core::InputError(sp.source + ": report.table5.rows: required, a non-empty array of {label, title, complexity}");
  for (std::size_t i = 0; i < t0["rows"].size(); ++i) {
    const json& line = t0["rows"][i];
    const std::string at = "report.table5.rows[" + std::to_string(i) + "]";
    const std::string m = label(sp, line, "label", at);
    const std::string kind = line.value("complexity", std::string());
    if (kind != "negotiation" && kind != "search" && kind != "search on every robot")
      throw core::InputError(sp.source + ": " + at + ".complexity: must be negotiation, search or search on every robot");
    const bool d = kind == "negotiation";
    const std::string title = line.value("title", m);
    std::string cxc;
    if (d) {
      std::vector<double> own;
      for (int n : ns) own.push_back(mean_of(P(m, "none", "operations", n)) / n);
      cxc =
          "paper O(mn). ops/robot ∝ n^" + exponent(compare::fit_power_law(xs, own)) + ", ∝ m^" + exponent(fitm_robot) +
          " (n=" + std::to_string(m_n) + ", " + std::to_string(ms.size()) + " mixes, m " +
          (ms.empty() ? std::string("n/a")
                      : fmt("%.1f", *std::min_element(ms.begin(), ms.end())) + "–" + fmt("%.1f", *std::max_element(ms.begin(), ms.end()))) +
          "); team total ∝ n^" + exponent(fit_total) + "; n=" + std::to_string(N) + ": " +
          fmt("%.0f", mean_of(P(m, "none", "operations", N)) / N) + " ops/robot";
    } else {
      const bool every = kind == "search on every robot";
      cxc = "paper first O(mn²), optimum O(mn!). first solution ∝ n^" + exponent(every ? fit_rep : fit_first) +
            (every ? " (all robots)" : "") + ", ∝ m^" + exponent(fitm_first) + "; optimum: B&B nodes " + exact_growth + "; " +
            exhaustive_cell;
    }
    std::string ql = "Q " + mean_ci(P(m, "none", "quality", N)) + "; gap to optimum " + pct_ci(P(m, "none", "gap", N));
    auto surv = [&](const std::string& method, const std::string& fault) {
      return pct_ci(P(method, fault, "survivors_solved_fraction", N));
    };
    std::string rb = "survivors solved: 10% loss " + surv(m, "loss10") + "; a robot dies mid-negotiation " +
                     surv(m, "robot_death_mid_negotiation") + ", right after confirming " + surv(m, "robot_death") +
                     ", 2 s into execution " + surv(m, "robot_death_during_execution");
    if (line.contains("base_station")) {
      const std::string fb = label(sv, line, "base_station", at);
      rb += "; base station dies collecting " + surv(m, "base_death") + ", 2 s into execution " + surv(m, "base_death_during_execution") +
            " (" + fb + ": " + pct_ci(V(fb, "base_death", "survivors_solved_fraction", N)) + ", " +
            pct_ci(V(fb, "base_death_during_execution", "survivors_solved_fraction", N)) + ")";
    } else rb += "; base station dies: n/a (no base station)";
    rb += "; all solved under loss " + pct_ci(P(m, "loss10", "success", N)) + "; robots believing they are solved but not: under loss " +
          mean_ci(P(m, "loss10", "belief_mismatch", N), "%.2f") + ", after a death right after confirming " +
          mean_ci(P(m, "robot_death", "belief_mismatch", N), "%.2f") + " per trial";
    if (line.contains("consistency")) {
      const std::string c = label(sv, line, "consistency", at);
      rb += "; views agree under loss " + pct_ci(P(m, "loss10", "agreement", N)) + "; " + c + ": survivors solved " +
            pct_ci(V(c, "loss10", "survivors_solved_fraction", N)) + ", views agree " + pct_ci(V(c, "loss10", "agreement", N)) + ", at " +
            mean_ci(V(c, "loss10", "consistency_messages", N), "%.1f") + " extra msgs";
    }
    auto msgs = [&](const std::string& suffix) {
      return "sensor loss " + mean_ci(P(m, "change_sensor_loss" + suffix, "maintenance_messages", N), "%.1f") + ", join " +
             mean_ci(P(m, "change_join" + suffix, "maintenance_messages", N), "%.1f") + ", leave " +
             mean_ci(P(m, "change_leave" + suffix, "maintenance_messages", N), "%.1f");
    };
    std::string mt = "msgs/change at 12 s (executing): " + msgs("") + "; at 2 s: " + msgs("_at2") + "; survivors solved after it (12 s) " +
                     surv(m, "change_sensor_loss") + " / " + surv(m, "change_join") + " / " + surv(m, "change_leave") +
                     "; re-plan ops (sensor loss, 12 s) " + mean_ci(P(m, "change_sensor_loss", "maintenance_operations", N), "%.0f");
    std::string tm = "virtual time to solution " + mean_ci(P(m, "none", "time_to_solution", N), "%.2f") + " s; wall " +
                     mean_ci(P(m, "none", "wall_seconds", N), "%.1f", 1000.0) + " ms, CPU (searches) " +
                     mean_ci(P(m, "none", "cpu_seconds", N), "%.2f", 1000.0) + " ms per trial";
    md << "| " << title << " | " << cxc << " | " << ql << " | " << rb << " | " << mt << " | " << tm << " |\n";
  }
  const json& raw_seeds = sp.raw["seeds"];
  const std::string seeds0 =
      raw_seeds.is_object() ? std::to_string(sp.seeds.front()) + ".." + std::to_string(sp.seeds.back()) : raw_seeds.dump();
  md << "\nEvery cell at n = " << N << ": mean ± 95% CI (Student t) over " << sp.seeds.size()
     << " seeds (start offsets up to 10 ms, latency jitter up to 2 ms and the start order drawn per seed; seeds " << seeds0
     << "), never pooled across n; every n is in the JSON report. "
     << (sp.team_kind == "random" ? "Random teams of the paper's types (a new team per seed, cost and probability jitter 0.3)."
                                  : "Copies of the simple case.")
     << " Fits: least squares on log-log of the per-n means (n = " << ns.front() << ".." << ns.back()
     << "), and of the per-mix means at n = " << m_n
     << " for m. Wall time is this machine's, one trial on one thread; CPU is the searches' own.\n\n";
  md << "| n | ASyMTRe-D ops/robot | ASyMTRe-D ops total | first-solution ops | exact B&B nodes |\n"
     << "|---|---|---|---|---|\n";
  for (const auto& c : points) {
    md << "| " << c.n << " | " << fmt("%.0f", c.d_robot) << " | " << fmt("%.0f", c.d_total) << " | " << fmt("%.0f", c.first) << " | "
       << (c.exact_proven ? fmt("%.0f", c.exact) : std::string("not proven")) << " |\n";
  }

  Table5Report out;
  out.markdown = md.str();
  json cxj = json::array();
  for (const auto& c : points)
    cxj.push_back({{"n", c.n},
                   {"asymtre_d_ops_per_robot", c.d_robot},
                   {"asymtre_d_ops_total", c.d_total},
                   {"first_solution_ops", c.first},
                   {"exact_nodes", c.exact},
                   {"exact_proven", c.exact_proven}});
  out.json = {
      {"report", "asymtre.table5"},
      {"version", 2},
      {"stated_n", N},
      {"markdown", out.markdown},
      {"complexity", cxj},
      {"fits",
       {{"asymtre_d_ops_per_robot_n", fit_json(fit_robot)},
        {"asymtre_d_ops_total_n", fit_json(fit_total)},
        {"first_solution_ops_n", fit_json(fit_first)},
        {"replicated_first_ops_total_n", fit_json(fit_rep)},
        {"exact_nodes_n", fit_json(fit_exact)},
        {"asymtre_d_ops_per_robot_m", fit_json(fitm_robot)},
        {"first_solution_ops_m", fit_json(fitm_first)}}},
      {"specs", json::array({sp.raw, sv.raw, sc.raw, se.raw, sm.raw})},
      {"aggregates", {{sp.name, prot.all()}, {sv.name, var.all()}, {sc.name, cx.all()}, {se.name, exh.all()}, {sm.name, mm.all()}}}};
  return out;
}

int run_table5_command(const Table5CommandOptions& o, std::ostream& out, std::ostream& err) {
  const std::vector<ExperimentSpec> specs = table5_specs(o);
  std::vector<const ExperimentSpec*> members;
  std::vector<RunOptions> options;
  for (const auto& s : specs) {
    members.push_back(&s);
    RunOptions r;
    r.out_dir = (std::filesystem::path(o.out_dir) / s.name).string();
    r.threads = o.threads;
    r.command_line = o.command_line;
    options.push_back(r);
  }
  (void)run_experiments(members, options, "asymtre table5", err);
  std::vector<std::vector<json>> rows;
  for (std::size_t i = 0; i < specs.size(); ++i) rows.push_back(read_rows(options[i].out_dir, spec_hash(specs[i]), specs[i].trials()));
  Table5Report r = render_table5(specs, rows, o.report_n);
  r.json["provenance"] = provenance(specs[0], o.command_line);
  write_file_durably(std::filesystem::path(o.out_dir) / "table5.md", r.markdown, "--out");
  if (!o.output.empty() && o.output != "-") {
    const std::filesystem::path path(o.output);
    std::error_code ec;
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
    write_file_durably(path, r.json.dump(1) + "\n", "--output");
    err << "table5: report written to " << o.output << " (trials in " << o.out_dir << ")\n";
  }
  if (o.json) out << r.json.dump(2) << "\n";
  else out << r.markdown;
  return 0;
}

}  // namespace asymtre::experiments
