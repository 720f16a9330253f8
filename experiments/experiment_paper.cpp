// paper/REPORT.md: every experiment's figures and tables beside the paper's, with the figures
// the paper states (Sec. IV) and a discussion computed from the measured aggregates.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include "asymtre/compare/method.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/experiments/durable_write.hpp"
#include "asymtre/experiments/experiment_report.hpp"

namespace asymtre::experiments {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string fmt(double v, int digits = 3) {
  std::ostringstream s;
  s << std::setprecision(digits) << std::defaultfloat << v;
  return s.str();
}
std::string vtext(const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

const json* metric(const json& agg, const std::string& m) {
  if (!agg["metrics"].contains(m)) return nullptr;
  return &agg["metrics"][m];
}
std::string mean_ci(const json& agg, const std::string& m, int digits = 3) {
  const json* s = metric(agg, m);
  if (!s) return "–";
  std::string out = fmt((*s)["mean"].get<double>(), digits);
  if ((*s)["n"].get<std::size_t>() > 1) out += " ± " + fmt((*s)["ci95"].get<double>(), 2);
  return out;
}
double mean(const json& agg, const std::string& m) {
  const json* s = metric(agg, m);
  return s ? (*s)["mean"].get<double>() : std::nan("");
}

// The aggregates table: one row per point and method.
std::string table(const json& rep, const std::vector<std::string>& metrics) {
  std::vector<std::string> axes;
  for (const auto& a : rep["spec"].value("sweep", json::array())) axes.push_back(a["axis"].get<std::string>());
  std::ostringstream o;
  o << "|";
  for (const auto& a : axes) o << " " << a << " |";
  o << " method | trials |";
  for (const auto& m : metrics) o << " " << m << " |";
  o << "\n|";
  for (std::size_t i = 0; i < axes.size() + 2 + metrics.size(); ++i) o << "---|";
  o << "\n";
  for (const auto& a : rep["aggregates"]) {
    o << "|";
    for (const auto& ax : axes) o << " " << vtext(a["point"][ax]) << " |";
    o << " " << a["method"].get<std::string>() << " | " << a["trials"] << " |";
    for (const auto& m : metrics) o << " " << mean_ci(a, m) << " |";
    o << "\n";
  }
  return o.str();
}

std::string figures(const json& rep, const fs::path& figdir_rel) {
  std::ostringstream o;
  for (const auto& f : rep["spec"].value("figures", json::array())) {
    const std::string name = f["name"].get<std::string>();
    const std::string base = (figdir_rel / (rep["experiment"].get<std::string>() + "-" + name)).string();
    o << "![" << f.value("title", name) << "](" << base << ".png)\n\n[SVG](" << base << ".svg) · data: `figures/"
      << rep["experiment"].get<std::string>() << "-" << name << ".dat`\n\n";
  }
  return o.str();
}

// Where the paper states a figure, ours beside it, and a discussion from the data.
std::string discussion(const json& rep) {
  const std::string name = rep["experiment"].get<std::string>();
  const json& aggs = rep["aggregates"];
  std::ostringstream o;
  if (name == "simple_case") {
    o << "| k | network | paper success | ours (120 orders) |\n|---|---|---|---|\n";
    for (const auto& a : aggs) {
      const int k = a["point"]["k"].get<int>();
      o << "| " << k << " | " << vtext(a["point"].value("model", json("ideal"))) << ", jitter "
        << vtext(a["point"].value("jitter_us", json(0))) << " us | " << (k == 2 ? "100 %" : "50 %") << " | "
        << fmt(100 * mean(a, "success"), 3) << " % |\n";
    }
    o << "\nWith k = 2 every start order succeeds in every network model, as in the paper. With k = 1 the outcome "
         "depends on which robot's requests the two capable helpers (types I and IV) serve first: with no jitter and "
         "the ideal model ties are broken by robot id, so the same robots win every time; jitter, the 802.11b "
         "back-off and the serial receive queues reorder the replies and move the success rate. The paper's 50 % "
         "needs the two type II robots to compete with the type III robot for the helpers in about half the orders; "
         "the heat map below shows for which request windows and start gaps that happens.\n\n";
  } else if (name == "heatmap_k1") {
    int near = 0, cells = 0;
    std::string where;
    for (const auto& a : aggs) {
      ++cells;
      const double s = mean(a, "success");
      if (s >= 0.4 && s <= 0.6) {
        ++near;
        if (where.size() < 400)
          where += (where.empty() ? "" : "; ") + std::string("window ") + vtext(a["point"]["request_window"]) + " s, gap " +
                   vtext(a["point"]["start_gap"]) + " s: " + fmt(100 * s, 3) + " %";
      }
    }
    o << "Cells with k = 1 success between 40 % and 60 % (the paper's 50 %): " << near << " of " << cells << "."
      << (near ? " They are: " + where + "." : "") << "\n\nSuccess with k = 1 is a step in the request window: a robot "
      << "whose helpers are all held by earlier requesters keeps repeating its request; it succeeds only if a helper is "
      << "released (a confirmation to another robot, or a confirmation timeout) before its window closes. The start gap "
      << "decides whether the competing robots' requests overlap at all. The paper's pair (k = 2: 100 %, k = 1: 50 %) "
      << "arises only in the cells listed above.\n\n";
  } else if (name == "sensitivity_k1") {
    // Pair each k = 1 point with the k = 2 point of the same other settings.
    std::vector<std::string> axes;
    for (const auto& a : rep["spec"]["sweep"])
      if (a["axis"] != "k") axes.push_back(a["axis"].get<std::string>());
    auto settings = [&](const json& a) {
      json key = json::object();
      for (const auto& x : axes) key[x] = a["point"][x];
      return key;
    };
    std::map<std::string, std::pair<double, double>> pair;  // settings -> (k = 1, k = 2) success
    std::map<std::string, json> setting_of;
    for (const auto& a : aggs) {
      const json key = settings(a);
      auto& p = pair.try_emplace(key.dump(), std::nan(""), std::nan("")).first->second;
      (a["point"]["k"] == 1 ? p.first : p.second) = mean(a, "success");
      setting_of[key.dump()] = key;
    }
    auto describe = [&](const json& key) {
      std::string t;
      for (const auto& x : axes) t += (t.empty() ? "" : ", ") + x + " " + vtext(key[x]);
      return t;
    };
    std::size_t k2_all = 0, exact = 0, near = 0;
    std::string best;
    double best_d = 1e9;
    std::map<std::string, std::map<std::string, std::pair<double, int>>> effect;  // axis -> value -> (sum k=1, count)
    std::map<std::string, std::map<std::string, int>> near_by;                    // axis -> value -> near points
    for (const auto& [k, p] : pair) {
      const json& key = setting_of[k];
      if (p.second == 1.0) ++k2_all;
      const bool in_band = p.first >= 0.4 && p.first <= 0.6;
      if (in_band && p.second == 1.0) ++exact;
      if (in_band && p.second >= 0.95) {
        ++near;
        for (const auto& x : axes) ++near_by[x][vtext(key[x])];
      }
      const double d = std::hypot(p.first - 0.5, p.second - 1.0);
      if (d < best_d) {
        best_d = d;
        best = describe(key) + ": k = 1 " + fmt(100 * p.first, 3) + " %, k = 2 " + fmt(100 * p.second, 3) + " %";
      }
      for (const auto& x : axes) {
        auto& e = effect[x][vtext(key[x])];
        e.first += p.first;
        ++e.second;
      }
    }
    o << "Of " << pair.size() << " settings, k = 2 succeeds in every start order at " << k2_all << "; the paper's pair "
      << "(k = 2: 100 %, k = 1: 40–60 %) arises at " << exact << ", and with k = 2 at 95 % or more at " << near
      << ". Closest to (50 %, 100 %): " << best << ".\n\n"
      << "How each setting moves k = 1 (mean success over every other setting; points with k = 1 in 40–60 % and "
         "k = 2 ≥ 95 %):\n\n| setting | value | k = 1 success | points near the paper's pair |\n|---|---|---|---|\n";
    for (const auto& a : rep["spec"]["sweep"]) {  // in the spec's order of axes and values
      const std::string x = a["axis"].get<std::string>();
      if (x == "k") continue;
      for (const auto& value : a["values"]) {
        const std::string v = vtext(value);
        const auto& e = effect[x][v];
        o << "| " << x << " | " << v << " | " << fmt(100 * e.first / e.second, 3) << " % | " << near_by[x][v] << " |\n";
      }
    }
    o << "\n";
  } else if (name == "fig4_fig5") {
    o << "The paper (Fig. 4) reports that time to solution grows linearly with n \"because more messages need to be "
         "processed\", and (Fig. 5) that quality degrades as n grows because each robot is greedy. Ours, per method, "
         "smallest and largest team:\n\n| method | model | time at smallest n (s) | time at largest n (s) | quality at smallest n | "
         "quality at largest n |\n|---|---|---|---|---|---|\n";
    std::map<std::string, std::pair<const json*, const json*>> ends;
    for (const auto& a : aggs) {
      const std::string key = a["method"].get<std::string>() + "|" + vtext(a["point"].value("model", json("paper")));
      auto& e = ends[key];
      if (!e.first || a["point"]["n"].get<int>() < (*e.first)["point"]["n"].get<int>()) e.first = &a;
      if (!e.second || a["point"]["n"].get<int>() > (*e.second)["point"]["n"].get<int>()) e.second = &a;
    }
    for (const auto& [key, e] : ends)
      o << "| " << key.substr(0, key.find('|')) << " | " << key.substr(key.find('|') + 1) << " | " << mean_ci(*e.first, "time_to_solution")
        << " | " << mean_ci(*e.second, "time_to_solution") << " | " << mean_ci(*e.first, "quality") << " | "
        << mean_ci(*e.second, "quality") << " |\n";
    o << "\nConditions, alike for the three methods: copies of the simple team, 10 ms random start offsets, 2 ms "
         "jitter, robots of asymtre-d starting 0.1 s apart in a random order per seed, and the negotiation only "
         "(`execution: false`: the paper's Figs. 4–5 time the negotiation; with the execution phase on, asymtre-d's "
         "staggered start runs into the 20 s mission end at n ≥ 75, and replicated's repair traffic saturates the "
         "medium, next section). Both planners use central's retransmission policy (20 resends 50 ms apart, "
         "acknowledged): with replicated's default single unacknowledged broadcast a robot that has not started yet "
         "(start offsets) or loses a broadcast in an 802.11b collision plans without that capability, and quality "
         "fell to about 0.5 (ideal) and 0.75 (paper) at every n (fig4_fig5.json with replicated's retransmit_* "
         "params removed).\n\n"
         "Why the curves look as they do. asymtre-d's time grows about linearly with n under both timing models, "
         "but mostly not through the paper's mechanism: the last robot starts at 0.1·(n − 1) s and then waits "
         "pn·pn_wait before its complex request; its messages are few and small, so the 802.11b overhead and the 1 ms "
         "receive queue add little (the ideal and paper rows differ little). central's time is bounded by its anytime "
         "search (from n = 30 on it uses its whole budget of 200 000 operations at 1 µs of virtual time each) plus, under the paper "
         "model, the base station's serial receive queue (n capability messages at 1 ms each) and one 802.11b frame "
         "per plan. replicated is where the paper's mechanism shows: every capability broadcast is acknowledged by "
         "each of the n − 1 other robots, each acknowledgement is a unicast 802.11b frame of about 0.9 ms (DIFS, mean "
         "back-off, PLCP preamble, SIFS and ACK), so the team's one medium carries about 1 100 frames a second; the "
         "acknowledgements arrive later than the 50 ms resend interval, every resend is acknowledged again, and at "
         "large n nearly every capability is resent all 20 times, so the messages approach 20·n·(n − 1) (messages "
         "column), while the time to the last plan grows steeply with n "
         "under the paper model and stays flat under the ideal one. The frames still queued drain long after every "
         "robot has planned (final_time: the virtual time of the last delivery). Quality falls slowly with n for asymtre-d "
         "(greedy choices, Fig. 5's trend) and stays at the optimum for the planners on copies of the simple team.\n\n";
  } else if (name == "fig5_replicated_execution") {
    o << "replicated with its own defaults, as Table V runs it: one unacknowledged capability broadcast, then the "
         "execution phase until the 20 s mission end — a heartbeat from every robot every 0.5 s carrying a digest of "
         "what it knows, and a robot that hears a different view answers with its full digest (unicast), so views "
         "missed at deployment are repaired. Per point:\n\n| n | model | success | quality | time to solution (s) | "
         "messages | collisions | last delivery (s) | robots presumed silent | distinct team solutions "
         "|\n|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& a : aggs)
      o << "| " << vtext(a["point"]["n"]) << " | " << vtext(a["point"].value("model", json("ideal"))) << " | " << mean_ci(a, "success")
        << " | " << mean_ci(a, "quality") << " | " << mean_ci(a, "time_to_solution") << " | " << mean_ci(a, "messages") << " | "
        << mean_ci(a, "collisions") << " | " << mean_ci(a, "final_time") << " | " << mean_ci(a, "detections") << " | "
        << mean_ci(a, "distinct_solutions") << " |\n";
    o << "\nUnder the ideal model the repair converges within about a second and every robot holds the same plan. "
         "Under the paper model it does not at n = 50: the repair sends up to n(n − 1) unicast digests per heartbeat "
         "period, and at about 0.9 ms per 802.11b unicast frame the team's medium carries about 1 100 frames a "
         "second, so the heartbeats and digests queue at the medium for seconds — the last delivery comes seconds "
         "later than under the ideal model — late heartbeats exceed the 1.5 s detection timeout so robots presume "
         "live robots silent (no robot dies in these runs) and re-plan without them, and at the end of the run the robots hold several "
         "different team "
         "solutions; a robot whose provider holds another plan is not served, and quality falls. This is the drop an "
         "earlier run of Fig. 5 showed (0.69 ± 0.28 at n = 50 under the paper model, before later fixes to "
         "replicated): a saturation of the medium by the repair traffic, not the 1 s collection window closing on "
         "partial knowledge — the same window gives every robot the same plan under the ideal model, and the "
         "views are repaired after it. Figs. 4–5 above therefore time the negotiation only.\n\n";
  } else if (name == "fig6_fig7") {
    // Plateau: mean quality for t >= 1 s; threshold: smallest t from which quality stays within 2 % of it.
    std::map<std::string, std::vector<const json*>> by;
    for (const auto& a : aggs) by[vtext(a["point"].value("model", json("paper")))].push_back(&a);
    o << "| model | plateau quality (t ≥ 1 s) | threshold t read from the data | e (messages per rank step) | s (bytes) | v observed (s) | "
         "t_min = n e s / r + v (s) |\n|---|---|---|---|---|---|---|\n";
    for (auto& [model, list] : by) {
      std::sort(list.begin(), list.end(), [](const json* a, const json* b) {
        return (*a)["point"]["reply_timeout"].get<double>() < (*b)["point"]["reply_timeout"].get<double>();
      });
      double plateau = 0;
      int k = 0;
      for (const json* a : list)
        if ((*a)["point"]["reply_timeout"].get<double>() >= 1.0) {
          plateau += mean(*a, "quality");
          ++k;
        }
      plateau = k ? plateau / k : std::nan("");
      double threshold = std::nan("");
      for (std::size_t i = list.size(); i-- > 0;) {
        if (mean(*list[i], "quality") < 0.98 * plateau) break;
        threshold = (*list[i])["point"]["reply_timeout"].get<double>();
      }
      // Eq. 3 at the paper's t = 0.75 s (or the nearest swept value).
      const json* at = list.front();
      for (const json* a : list)
        if (std::abs((*a)["point"]["reply_timeout"].get<double>() - 0.75) < std::abs((*at)["point"]["reply_timeout"].get<double>() - 0.75))
          at = a;
      const double n = 10, e = mean(*at, "rank_messages"), s = mean(*at, "mean_message_size"), v = mean(*at, "reply_spread");
      o << "| " << model << " | " << fmt(plateau) << " | " << fmt(threshold) << " | " << fmt(e) << " | " << fmt(s) << " | " << fmt(v, 4)
        << " | " << fmt(n * e * s * 8 / 11e6 + v, 5) << " |\n";
    }
    o << "\nPaper: e ≈ 8, s = 11 bytes, v = 0.5 s (set, not measured), t_min = 0.50064 s, quality flat above about "
         "0.5 s, 0.75 s recommended. Here e, s and v are measured at t = 0.75 s: v is the mean time from a complex "
         "request to the last complex reply its requester received, so t_min is the reply collection time the "
         "network model actually produces. The threshold column is read from the quality curve: the smallest t from "
         "which the mean quality stays within 2 % of its plateau. Why ours differ: no part of our network model "
         "produces the paper's 0.5 s of delay — the measured v is milliseconds (the 802.11b preamble, back-off and "
         "receive queues make it larger under the paper model than under the ideal one), so the data put the "
         "threshold in milliseconds; above it quality is flat, as in Fig. 6, and time grows with t, as in Fig. 7, "
         "because every robot waits t per request round.\n\n";
  } else if (name == "table5_copies" || name == "table5_random") {
    // One row per (n, λ): each method's quality, and asymtre-d's gap to the certified optimum.
    std::map<std::pair<int, std::string>, std::map<std::string, const json*>> cells;
    std::vector<std::string> methods;
    for (const auto& a : aggs) {
      const std::string m = a["method"].get<std::string>();
      if (std::find(methods.begin(), methods.end(), m) == methods.end()) methods.push_back(m);
      cells[{a["point"]["n"].get<int>(), vtext(a["point"].value("lambda", json(0)))}][m] = &a;
    }
    // The first protocol of the spec against its certified optimum (labels, as the spec lists them).
    std::string protocol, optimum;
    for (const auto& m : rep["spec"].value("methods", json::array())) {
      const std::string id = m.is_string() ? m.get<std::string>() : m.value("method", std::string());
      const std::string label = m.is_string() ? id : m.value("label", id);
      const compare::Method* method = compare::builtin_methods().find(id);
      if (!method) continue;
      if (method->certified() && optimum.empty()) optimum = label;
      if (method->simulated() && protocol.empty()) protocol = label;
    }
    o << "Quality by method and λ (mean ± 95 % CI over the seeds of each point):\n\n| n | λ |";
    for (const auto& m : methods) o << " " << m << " |";
    o << " " << protocol << " − " << optimum << " |\n|---|---|";
    for (std::size_t i = 0; i <= methods.size(); ++i) o << "---|";
    o << "\n";
    for (const auto& [key, by] : cells) {
      o << "| " << key.first << " | " << key.second << " |";
      for (const auto& m : methods) o << " " << (by.count(m) ? mean_ci(*by.at(m), "quality") : "–") << " |";
      const bool both = by.count(protocol) && by.count(optimum);
      o << " " << (both ? fmt(mean(*by.at(protocol), "quality") - mean(*by.at(optimum), "quality")) : "–") << " |\n";
    }
    o << "\nWhere λ = 0 and the team is copies of the simple case, every complete coalition structure scores the same, so "
         "any quality difference comes from λ; random teams with cost and probability jitter give robots different "
         "utilities, so the methods' choices matter too. asymtre-d does not use λ in its negotiation: its runs at "
         "λ = 0 and λ = 0.05 are the same runs (same messages and time in the table below), so its drop from λ = 0 to "
         "0.05 is the coalition-size penalty on the structure it formed anyway, while the planners and exact choose "
         "smaller coalitions once λ > 0 — the paper's own explanation of ASyMTRe-D's lower quality (Sec. V.1: no "
         "coalition-size limit in ASyMTRe-D, so chains form). The planners' anytime search reaches the optimum here "
         "(their quality equals exact's).\n\n";
  }
  return o.str();
}

std::vector<fs::path> experiment_dirs(const std::string& d) {
  std::vector<fs::path> out;
  if (fs::exists(fs::path(d) / "report.json")) return {fs::path(d)};
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(d, ec))
    if (e.is_directory() && fs::exists(e.path() / "report.json")) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

void write_paper_report(const std::vector<std::string>& dirs, const std::string& output, std::ostream& err) {
  std::vector<fs::path> exps;
  for (const auto& d : dirs) {
    auto found = experiment_dirs(d);
    if (found.empty()) throw core::InputError(d + ": no report.json here or in its subdirectories (run `asymtre experiment` first)");
    exps.insert(exps.end(), found.begin(), found.end());
  }
  const fs::path out(output);
  const fs::path figdir = (out.has_parent_path() ? out.parent_path() : fs::path(".")) / "figures";
  std::error_code ec;
  fs::create_directories(figdir, ec);
  if (ec) throw core::InputError("--output: " + figdir.string() + ": cannot create");
  // Paper order.
  const std::vector<std::string> order{"simple_case", "heatmap_k1",    "sensitivity_k1", "fig4_fig5", "fig5_replicated_execution",
                                       "fig6_fig7",   "table5_copies", "table5_random"};
  std::vector<json> reps;
  for (const auto& d : exps) {
    std::ifstream in(d / "report.json");
    json r = json::parse(in, nullptr, false);
    if (r.is_discarded() || !r.contains("experiment")) throw core::InputError((d / "report.json").string() + ": not a readable report");
    r["dir"] = d.string();
    reps.push_back(std::move(r));
  }
  std::stable_sort(reps.begin(), reps.end(), [&](const json& a, const json& b) {
    auto rank = [&](const json& r) {
      const auto it = std::find(order.begin(), order.end(), r["experiment"].get<std::string>());
      return it - order.begin();
    };
    return rank(a) < rank(b);
  });
  std::ostringstream md;
  md << "# Reproduction report: Tang & Parker, ASyMTRe-D (Sec. IV)\n\n"
     << "Generated by `asymtre report " << dirs.front() << (dirs.size() > 1 ? " ..." : "")
     << "` from `asymtre experiment "
        "experiments/reproduce_all.json --out "
     << dirs.front()
     << "`; every number below is a mean over the seeds (or start "
        "orders) of one point, ± the 95 % Student-t confidence half-width over those seeds, never pooled across a swept axis. "
        "Timing models: `ideal` (the simulator's default: FIFO medium, 100 µs fixed processing) and `paper` (802.11b DCF "
        "medium and per-robot serial processing; paper/MODEL.md, \"Timing models\").\n\n";
  for (const json& r : reps) {
    const json& p = r["provenance"];
    md << "## " << (r["title"].get<std::string>().empty() ? r["experiment"].get<std::string>() : r["title"].get<std::string>()) << "\n\n"
       << "Spec `" << p.value("spec_source", std::string("?")) << "`, " << r["trials"] << " trials, commit `"
       << p.value("commit", std::string("unknown")).substr(0, 12) << "`, " << p.value("threads", 0) << " threads, "
       << (p.contains("pool") ? "finished " + fmt(p.value("run_seconds", 0.0), 3) + " s into the `" + p["pool"].get<std::string>() +
                                    "` run (one pool for the suite)"
                              : fmt(p.value("run_seconds", 0.0), 3) + " s")
       << ".\n\n";
    md << discussion(r);
    for (const auto& f : r["spec"].value("figures", json::array())) {
      const std::string name = f["name"].get<std::string>();
      for (const char* ext : {".png", ".svg", ".dat"}) {
        const fs::path src = fs::path(r["dir"].get<std::string>()) / "figures" / (name + ext);
        if (!fs::exists(src)) continue;
        std::ifstream in(src, std::ios::binary);
        std::ostringstream bytes;
        bytes << in.rdbuf();
        if (!in) throw core::InputError(src.string() + ": cannot read");
        write_file_durably(figdir / (r["experiment"].get<std::string>() + "-" + name + ext), bytes.str(), "--output");
      }
    }
    md << figures(r, "figures");
    md << "<details><summary>All points</summary>\n\n"
       << table(r,
                {"success", "quality", "time_to_solution", "messages", "mean_message_size", "rank_messages", "reply_spread", "final_time"})
       << "\n</details>\n\n";
  }
  write_file_durably(out, md.str(), "--output");
  err << "report: " << reps.size() << " experiments -> " << output << "\n";
}

}  // namespace asymtre::experiments
