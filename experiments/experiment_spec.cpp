#include "asymtre/experiments/experiment_spec.hpp"

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "asymtre/compare/method.hpp"
#include "asymtre/compare/trial_runner.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/faults.hpp"
#include "asymtre/experiments/scenario_arg.hpp"

namespace asymtre::experiments {

namespace {

using nlohmann::json;

struct Ctx {
  std::string source;
  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw core::InputError(source + ": " + path + ": " + what);
  }
};

std::string show(const json& v) {
  std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

void only_keys(const Ctx& c, const json& j, const std::string& path, std::initializer_list<const char*> keys) {
  if (!j.is_object()) c.fail(path.empty() ? "(top level)" : path, "must be an object, got " + show(j));
  for (const auto& [k, v] : j.items()) {
    bool ok = false;
    for (const char* key : keys) ok = ok || k == key;
    if (!ok) {
      std::string known;
      for (const char* key : keys) known += (known.empty() ? "" : ", ") + std::string(key);
      c.fail(path.empty() ? k : path + "." + k, "unknown key (known: " + known + ")");
    }
  }
}

double number_in(const Ctx& c, const json& v, const std::string& path, double lo, double hi) {
  if (!v.is_number()) c.fail(path, "must be a number, got " + show(v));
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi) c.fail(path, show(v) + " is not in [" + show(lo) + ", " + show(hi) + "]");
  return x;
}

std::int64_t integer_in(const Ctx& c, const json& v, const std::string& path, std::int64_t lo, std::int64_t hi) {
  if (!v.is_number_integer()) c.fail(path, "must be an integer, got " + show(v));
  if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
    c.fail(path, show(v) + " is not in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  const auto x = v.get<std::int64_t>();
  if (x < lo || x > hi) c.fail(path, show(v) + " is not in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}

std::string text(const Ctx& c, const json& v, const std::string& path) {
  if (!v.is_string()) c.fail(path, "must be a string, got " + show(v));
  return v.get<std::string>();
}

const std::vector<std::string> kTeamAxes{"n", "cost_jitter", "probability_jitter", "mix"};
const std::vector<std::string> kScenarioAxes{
    "k", "w", "lambda", "max_coalition_size", "reply_timeout", "request_window", "confirmation_timeout"};
const std::vector<std::string> kNetworkAxes{"model",         "jitter_us",        "loss",           "bandwidth_bps",
                                            "processing_us", "start_offset_max", "cpu_message_us", "cpu_utility_us"};

}  // namespace

namespace {

bool in(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }

}  // namespace

std::vector<std::string> builtin_axes() {
  std::vector<std::string> out = kTeamAxes;
  out.insert(out.end(), kScenarioAxes.begin(), kScenarioAxes.end());
  out.insert(out.end(), kNetworkAxes.begin(), kNetworkAxes.end());
  return out;
}

namespace {

// One value of a team, scenario or network key, range-checked.
void check_value(const Ctx& c, const ExperimentSpec& s, const std::string& key, const json& v, const std::string& path) {
  const int base_n = static_cast<int>(s.base.team.size());
  if (key == "n") {
    const auto n = integer_in(c, v, path, 1, 2000);
    if (s.team_kind == "copies" && n % base_n != 0)
      c.fail(path, std::to_string(n) + " is not a multiple of the base team size " + std::to_string(base_n) + " (team.kind copies)");
    if (s.team_kind == "base" && n != base_n)
      c.fail(path, "team.kind base fixes n at " + std::to_string(base_n) + " (use team.kind copies or random)");
  } else if (key == "cost_jitter" || key == "probability_jitter" || key == "w" || key == "loss") {
    number_in(c, v, path, 0, 1);
  } else if (key == "k") {
    integer_in(c, v, path, 0, 100000);
  } else if (key == "lambda") {
    number_in(c, v, path, 0, 100);
  } else if (key == "max_coalition_size") {
    if (!v.is_null()) integer_in(c, v, path, 1, 100000);
  } else if (key == "reply_timeout" || key == "request_window" || key == "confirmation_timeout") {
    number_in(c, v, path, 1e-3, 1e6);
  } else if (key == "model") {
    const std::string m = text(c, v, path);
    if (m != "ideal" && m != "paper") c.fail(path, "\"" + m + "\" is not a timing model (ideal, paper)");
  } else if (key == "jitter_us" || key == "processing_us") {
    number_in(c, v, path, 0, 1e9);
  } else if (key == "bandwidth_bps") {
    number_in(c, v, path, 1, 1e12);
  } else if (key == "start_offset_max") {
    number_in(c, v, path, 0, 1e3);
  } else if (key == "cpu_message_us" || key == "cpu_utility_us") {
    number_in(c, v, path, 0, 1e7);
  }
  if (key == "mix") {
    if (!v.is_object() || v.empty()) c.fail(path, "must be an object {type: weight}");
    double total = 0;
    for (const auto& [type, w] : v.items()) {
      if (s.base.find_type(type) < 0) c.fail(path + "." + type, "unknown robot type");
      total += number_in(c, w, path + "." + type, 0, 1e6);
    }
    if (!(total > 0)) c.fail(path, "the weights sum to 0");
  }
  if (key == "cost_jitter" || key == "probability_jitter" || key == "mix")
    if (s.team_kind != "random") c.fail(path, key + " needs team.kind random");
}

}  // namespace

bool is_suite(const json& j) { return j.is_object() && j.contains("suite"); }

namespace {

// The file a spec path names, for telling whether two paths are one spec.
std::string file_identity(const std::string& path) {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::weakly_canonical(path, ec);
  return ec ? std::filesystem::path(path).lexically_normal().string() : p.string();
}

// Members of a suite, a member that is a suite itself expanded in place; `chain` holds the
// suites being expanded, outermost first, so one that comes back is a cycle.
void expand_suite(const json& j, const std::string& source, std::vector<std::string>& chain, std::vector<std::string>& out) {
  const Ctx c{source};
  only_keys(c, j, "", {"name", "title", "suite"});
  if (!j["suite"].is_array() || j["suite"].empty()) c.fail("suite", "must be a non-empty array of spec files");
  const std::filesystem::path dir = std::filesystem::path(source).parent_path();
  for (std::size_t i = 0; i < j["suite"].size(); ++i) {
    const std::string at = "suite[" + std::to_string(i) + "]";
    const std::string f = (dir / text(c, j["suite"][i], at)).string();
    const std::string id = file_identity(f);
    for (std::size_t k = 0; k < chain.size(); ++k) {
      if (file_identity(chain[k]) != id) continue;
      std::string cycle;
      for (std::size_t m = k; m < chain.size(); ++m) cycle += chain[m] + " -> ";
      c.fail(at, "a cycle of suites: " + cycle + f);
    }
    const json member = load_spec_json(f);
    if (!is_suite(member)) {
      out.push_back(f);
      continue;
    }
    chain.push_back(f);
    expand_suite(member, f, chain, out);
    chain.pop_back();
  }
}

}  // namespace

std::vector<std::string> suite_members(const json& j, const std::string& source) {
  std::vector<std::string> chain{source}, out;
  expand_suite(j, source, chain, out);
  return out;
}

json load_spec_json(const std::string& path) {
  try {
    return core::parse_json_text(read_input_arg(path, "spec"));
  } catch (const core::InputError& e) {
    throw core::InputError(name_source(path, e.what()));
  }
}

ExperimentSpec load_experiment_spec(const std::string& path) { return parse_experiment_spec(load_spec_json(path), path); }

ExperimentSpec parse_experiment_spec(const json& j, const std::string& source) {
  const Ctx c{source};
  only_keys(c, j, "",
            {"name", "title", "description", "scenario", "team", "parameters", "network", "start", "methods", "sweep", "seeds", "figures",
             "schema", "faults", "retransmission", "timeline_period", "reference", "execute", "report"});
  ExperimentSpec s;
  s.source = source;
  s.raw = j;
  if (j.contains("schema") && integer_in(c, j["schema"], "schema", 1, 1000) != kExperimentSchema)
    c.fail("schema", "this build reads schema " + std::to_string(kExperimentSchema));
  if (!j.contains("name")) c.fail("name", "required");
  s.name = text(c, j["name"], "name");
  if (s.name.empty() || s.name.size() > 64 ||
      s.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") != std::string::npos)
    c.fail("name", "\"" + s.name + "\" must be 1-64 characters of letters, digits, _ and -");
  if (j.contains("title")) s.title = text(c, j["title"], "title");
  if (j.contains("description")) (void)text(c, j["description"], "description");

  if (j.contains("scenario")) {
    s.scenario = text(c, j["scenario"], "scenario");
    if (s.scenario.rfind(kBuiltinPrefix, 0) != 0 && !std::filesystem::path(s.scenario).is_absolute())
      s.scenario = (std::filesystem::path(source).parent_path() / s.scenario).string();
  }
  try {
    s.base = load_scenario_arg(s.scenario);
  } catch (const core::InputError& e) {
    c.fail("scenario", e.what());
  }

  if (j.contains("team")) {
    const json& t = j["team"];
    only_keys(c, t, "team", {"kind", "n", "mix", "cost_jitter", "probability_jitter"});
    if (t.contains("kind")) {
      s.team_kind = text(c, t["kind"], "team.kind");
      if (s.team_kind != "base" && s.team_kind != "copies" && s.team_kind != "random")
        c.fail("team.kind", "\"" + s.team_kind + "\" is not one of base, copies, random");
    }
    if (t.contains("n")) {
      check_value(c, s, "n", t["n"], "team.n");
      s.n = static_cast<int>(t["n"].get<std::int64_t>());
    }
    if (t.contains("mix")) {
      check_value(c, s, "mix", t["mix"], "team.mix");
      s.mix = t["mix"];
    }
    for (const char* k : {"cost_jitter", "probability_jitter"})
      if (t.contains(k)) {
        check_value(c, s, k, t[k], std::string("team.") + k);
        (std::string(k) == "cost_jitter" ? s.cost_jitter : s.probability_jitter) = t[k].get<double>();
      }
  }
  if (s.n == 0) s.n = static_cast<int>(s.base.team.size());

  if (j.contains("parameters")) {
    const json& p = j["parameters"];
    if (!p.is_object()) c.fail("parameters", "must be an object");
    for (const auto& [k, v] : p.items()) {
      if (!in(kScenarioAxes, k))
        c.fail("parameters." + k,
               "unknown scenario parameter (known: k, w, lambda, max_coalition_size, reply_timeout, request_window, confirmation_timeout)");
      check_value(c, s, k, v, "parameters." + k);
    }
    s.parameters = p;
  }
  if (j.contains("network")) {
    const json& p = j["network"];
    if (!p.is_object()) c.fail("network", "must be an object");
    for (const auto& [k, v] : p.items()) {
      if (!in(kNetworkAxes, k))
        c.fail("network." + k,
               "unknown network key (known: model, jitter_us, loss, bandwidth_bps, processing_us, start_offset_max, cpu_message_us, "
               "cpu_utility_us)");
      check_value(c, s, k, v, "network." + k);
    }
    s.network = p;
  }
  // Fault schedules (distributed/faults.hpp), robots and sensors named as in the base team: one
  // schedule for every trial, or {"faults": {...}} values of a "faults" axis.
  auto check_faults = [&](const json& f, const std::string& path) {
    try {
      (void)distributed::parse_fault_schedule(compare::draw_random_robots(f, s.base, 0), s.base, path);
    } catch (const core::InputError& e) {
      throw core::InputError(source + ": " + e.what());
    }
  };
  if (j.contains("faults")) {
    check_faults(j["faults"], "faults");
    s.faults = j["faults"];
  }
  if (j.contains("retransmission")) {
    try {
      s.retransmission = distributed::parse_retransmission(j["retransmission"], "retransmission");
    } catch (const core::InputError& e) {
      throw core::InputError(source + ": " + e.what());
    }
  }
  if (j.contains("reference")) {
    only_keys(c, j["reference"], "reference", {"nodes"});
    if (!j["reference"].contains("nodes")) c.fail("reference.nodes", "required");
    s.reference_nodes = integer_in(c, j["reference"]["nodes"], "reference.nodes", 1, 10'000'000'000);
  }
  if (j.contains("report")) {
    if (!j["report"].is_object()) c.fail("report", "must be an object {template: settings} (read by the report that uses it)");
    s.report = j["report"];
  }
  if (j.contains("execute")) {
    if (!j["execute"].is_boolean()) c.fail("execute", "must be true or false, got " + show(j["execute"]));
    s.execute = j["execute"].get<bool>();
  }
  if (j.contains("timeline_period")) s.timeline_period = number_in(c, j["timeline_period"], "timeline_period", 1e-3, 1e3);
  if (j.contains("start")) {
    const json& st = j["start"];
    only_keys(c, st, "start", {"order", "gap"});
    if (st.contains("order")) {
      s.order = text(c, st["order"], "start.order");
      if (s.order != "random" && s.order != "identity" && s.order != "permutations")
        c.fail("start.order", "\"" + s.order + "\" is not one of random, identity, permutations");
    }
    if (st.contains("gap")) s.start_gap = number_in(c, st["gap"], "start.gap", 0, 1e6);
  }
  if (s.order == "permutations" && s.base.team.size() > 8)
    c.fail("start.order", "permutations of " + std::to_string(s.base.team.size()) + " robots are too many (at most 8 robots)");

  // Methods.
  if (!j.contains("methods") || !j["methods"].is_array() || j["methods"].empty())
    c.fail("methods", "required: a non-empty array of method ids or {label, method, params}");
  const auto& reg = compare::builtin_methods();
  for (std::size_t i = 0; i < j["methods"].size(); ++i) {
    const json& m = j["methods"][i];
    const std::string at = "methods[" + std::to_string(i) + "]";
    SpecMethod sm;
    if (m.is_string()) {
      sm.method = sm.label = m.get<std::string>();
    } else {
      only_keys(c, m, at, {"label", "method", "params"});
      if (!m.contains("method")) c.fail(at + ".method", "required");
      sm.method = text(c, m["method"], at + ".method");
      sm.label = m.contains("label") ? text(c, m["label"], at + ".label") : sm.method;
      if (m.contains("params")) sm.params = m["params"];
    }
    const compare::Method* method = reg.find(sm.method);
    if (!method) {
      std::string known;
      for (const auto& id : reg.ids()) known += (known.empty() ? "" : ", ") + id;
      c.fail(at + ".method", "unknown method \"" + sm.method + "\" (known: " + known + ")");
    }
    if (!sm.params.is_object()) c.fail(at + ".params", "must be an object");
    try {
      (void)method->params().validate(sm.params, sm.method);
    } catch (const core::InputError& e) {
      c.fail(at + ".params", e.what());
    }
    if (sm.label.empty() || sm.label.find_first_of(",\"\n") != std::string::npos)
      c.fail(at + ".label", "must be non-empty, without commas, quotes or newlines");
    for (const auto& other : s.methods)
      if (other.label == sm.label) c.fail(at + ".label", "\"" + sm.label + "\" used twice");
    s.methods.push_back(std::move(sm));
  }

  // Sweep axes.
  if (j.contains("sweep")) {
    if (!j["sweep"].is_array()) c.fail("sweep", "must be an array of {axis, values | range}");
    std::set<std::string> seen;
    for (std::size_t i = 0; i < j["sweep"].size(); ++i) {
      const json& a = j["sweep"][i];
      const std::string at = "sweep[" + std::to_string(i) + "]";
      only_keys(c, a, at, {"axis", "values", "range"});
      if (!a.contains("axis")) c.fail(at + ".axis", "required");
      SweepAxis ax;
      ax.name = text(c, a["axis"], at + ".axis");
      if (!seen.insert(ax.name).second) c.fail(at + ".axis", "\"" + ax.name + "\" swept twice");
      if (a.contains("values") == a.contains("range")) c.fail(at, "give exactly one of values, range");
      if (a.contains("values")) {
        if (!a["values"].is_array() || a["values"].empty()) c.fail(at + ".values", "must be a non-empty array");
        for (const auto& v : a["values"]) ax.values.push_back(v);
      } else {
        const json& r = a["range"];
        if (!r.is_array() || r.size() != 3) c.fail(at + ".range", "must be [first, last, step]");
        const double lo = number_in(c, r[0], at + ".range[0]", -1e12, 1e12);
        const double hi = number_in(c, r[1], at + ".range[1]", lo, 1e12);
        const double step = number_in(c, r[2], at + ".range[2]", 1e-9, 1e12);
        const double count = std::floor((hi - lo) / step + 1e-9) + 1;
        if (count > 10000) c.fail(at + ".range", "more than 10000 values");
        const bool ints = r[0].is_number_integer() && r[2].is_number_integer();
        for (int k = 0; k < static_cast<int>(count); ++k) {
          const double x = lo + k * step;
          ax.values.push_back(ints ? json(static_cast<std::int64_t>(std::llround(x))) : json(std::round(x * 1e9) / 1e9));
        }
      }
      if (ax.values.size() > 10000) c.fail(at + ".values", "more than 10000 values");
      {
        // A value twice would run its trials twice and give two aggregate groups one point.
        const bool faults_axis = ax.name == "faults";
        std::map<json, std::size_t> first;
        for (std::size_t v = 0; v < ax.values.size(); ++v) {
          const json& key = faults_axis && ax.values[v].is_object() && ax.values[v].contains("name") ? ax.values[v]["name"] : ax.values[v];
          const auto [it, fresh] = first.emplace(key, v);
          if (!fresh)
            c.fail(at + ".values[" + std::to_string(v) + "]" + (faults_axis ? ".name" : ""),
                   show(key) + " repeats " + at + ".values[" + std::to_string(it->second) + "]" + (faults_axis ? ".name" : ""));
        }
      }
      {
        // A swept key also given a fixed value: the sweep would override it silently.
        std::string fixed;
        if (in(kScenarioAxes, ax.name) && s.parameters.contains(ax.name)) fixed = "parameters." + ax.name;
        if (in(kNetworkAxes, ax.name) && s.network.contains(ax.name)) fixed = "network." + ax.name;
        if (in(kTeamAxes, ax.name) && j.contains("team") && j["team"].contains(ax.name)) fixed = "team." + ax.name;
        if (ax.name == "faults" && j.contains("faults")) fixed = "faults";
        for (std::size_t m = 0; m < s.methods.size() && fixed.empty(); ++m)
          if (s.methods[m].params.contains(ax.name)) fixed = "methods[" + std::to_string(m) + "].params." + ax.name;
        if (!fixed.empty()) c.fail(at + ".axis", "\"" + ax.name + "\" is swept and also fixed at " + fixed + "; give it in one place");
      }
      if (in(kTeamAxes, ax.name)) ax.target = AxisTarget::kTeam;
      else if (in(kScenarioAxes, ax.name)) ax.target = AxisTarget::kScenario;
      else if (in(kNetworkAxes, ax.name)) ax.target = AxisTarget::kNetwork;
      else ax.target = AxisTarget::kMethod;
      if (ax.name == "faults") {
        ax.target = AxisTarget::kFaults;
        for (std::size_t v = 0; v < ax.values.size(); ++v) {
          const std::string vp = at + ".values[" + std::to_string(v) + "]";
          const json& fv = ax.values[v];
          if (!fv.is_object() || !fv.contains("name") || !fv["name"].is_string() || !fv.contains("faults"))
            c.fail(vp, "must be {\"name\": \"...\", \"faults\": {...}}");
          only_keys(c, fv, vp, {"name", "faults", "loss", "change"});
          check_faults(fv["faults"], vp + ".faults");
          if (fv.contains("loss")) {
            if (s.network.contains("loss")) c.fail(vp + ".loss", "the loss is also fixed at network.loss; give it in one place");
            number_in(c, fv["loss"], vp + ".loss", 0, 1);
          }
          if (fv.contains("change")) {
            try {
              (void)compare::draw_team_change(fv["change"], s.base, 0, vp + ".change");
            } catch (const core::InputError& e) {
              throw core::InputError(source + ": " + e.what());
            }
          }
        }
        s.sweep.push_back(std::move(ax));
        continue;
      }
      if (ax.name == "n" && s.order == "permutations") c.fail(at + ".axis", "n cannot be swept with start.order permutations");
      for (std::size_t v = 0; v < ax.values.size(); ++v) {
        const std::string vp = at + ".values[" + std::to_string(v) + "]";
        if (ax.target != AxisTarget::kMethod) {
          check_value(c, s, ax.name, ax.values[v], vp);
          continue;
        }
        bool declared = false;
        for (const auto& m : s.methods) {
          const compare::Method* method = reg.find(m.method);
          if (!method->params().find(ax.name)) continue;
          declared = true;
          json p = m.params;
          p[ax.name] = ax.values[v];
          try {
            (void)method->params().validate(p, m.method);
          } catch (const core::InputError& e) {
            c.fail(vp, e.what());
          }
        }
        if (!declared) {
          std::string known;
          for (const auto& b : builtin_axes()) known += (known.empty() ? "" : ", ") + b;
          c.fail(at + ".axis", "\"" + ax.name + "\" is neither a spec axis (" + known + ") nor a parameter of a listed method");
        }
      }
      s.sweep.push_back(std::move(ax));
    }
  }

  // A faults value's "loss" is the loss of its trials: no other place may set it.
  for (std::size_t i = 0; i < s.sweep.size(); ++i) {
    if (s.sweep[i].target != AxisTarget::kFaults) continue;
    for (std::size_t v = 0; v < s.sweep[i].values.size(); ++v) {
      if (!s.sweep[i].values[v].contains("loss")) continue;
      const std::string vp = "sweep[" + std::to_string(i) + "].values[" + std::to_string(v) + "].loss";
      for (const auto& ax : s.sweep)
        if (ax.name == "loss") c.fail(vp, "the loss is also swept (axis \"loss\"); give it in one place");
      for (std::size_t m = 0; m < s.methods.size(); ++m)
        if (s.methods[m].params.contains("loss"))
          c.fail(vp, "the loss is also fixed at methods[" + std::to_string(m) + "].params.loss; give it in one place");
    }
  }

  // Seeds.
  if (!j.contains("seeds")) c.fail("seeds", "required: {first, count} or an array of seeds");
  const json& sd = j["seeds"];
  if (sd.is_array()) {
    if (sd.empty()) c.fail("seeds", "must not be empty");
    std::set<std::uint64_t> seen;
    for (std::size_t i = 0; i < sd.size(); ++i) {
      const std::string at = "seeds[" + std::to_string(i) + "]";
      if (!sd[i].is_number_unsigned() && !(sd[i].is_number_integer() && sd[i].get<std::int64_t>() >= 0))
        c.fail(at, "must be an integer in [0, 2^64-1], got " + show(sd[i]));
      if (!seen.insert(sd[i].get<std::uint64_t>()).second) c.fail(at, "seed " + show(sd[i]) + " listed twice");
      s.seeds.push_back(sd[i].get<std::uint64_t>());
    }
  } else {
    only_keys(c, sd, "seeds", {"first", "count"});
    if (!sd.contains("first") || !sd.contains("count")) c.fail("seeds", "needs first and count");
    if (!sd["first"].is_number_unsigned() && !(sd["first"].is_number_integer() && sd["first"].get<std::int64_t>() >= 0))
      c.fail("seeds.first", "must be an integer in [0, 2^64-1], got " + show(sd["first"]));
    const auto first = sd["first"].get<std::uint64_t>();
    const auto count = integer_in(c, sd["count"], "seeds.count", 1, 100000);
    if (first > UINT64_MAX - static_cast<std::uint64_t>(count)) c.fail("seeds", "first + count overflows 2^64");
    for (std::int64_t i = 0; i < count; ++i) s.seeds.push_back(first + static_cast<std::uint64_t>(i));
  }
  if (s.trials() > 2'000'000) c.fail("sweep", std::to_string(s.trials()) + " trials: more than 2000000");

  // Figures.
  if (j.contains("figures")) {
    if (!j["figures"].is_array()) c.fail("figures", "must be an array");
    for (std::size_t i = 0; i < j["figures"].size(); ++i) {
      const json& f = j["figures"][i];
      const std::string at = "figures[" + std::to_string(i) + "]";
      only_keys(c, f, at, {"name", "title", "x", "y", "z", "xlabel", "ylabel", "kind", "xscale", "paper", "where"});
      FigureSpec fs;
      for (const char* k : {"name", "x", "y"})
        if (!f.contains(k)) c.fail(at + "." + k, "required");
      fs.name = text(c, f["name"], at + ".name");
      if (fs.name.empty() || fs.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") != std::string::npos)
        c.fail(at + ".name", "must be lower-case letters, digits, _ and -");
      fs.x = text(c, f["x"], at + ".x");
      fs.y = text(c, f["y"], at + ".y");
      if (f.contains("kind")) fs.kind = text(c, f["kind"], at + ".kind");
      if (fs.kind != "lines" && fs.kind != "points" && fs.kind != "heatmap")
        c.fail(at + ".kind", "\"" + fs.kind + "\" is not lines, points or heatmap");
      if (f.contains("xscale")) {
        fs.xscale = text(c, f["xscale"], at + ".xscale");
        if (fs.xscale != "linear" && fs.xscale != "log") c.fail(at + ".xscale", "\"" + fs.xscale + "\" is not linear or log");
        if (fs.kind == "heatmap") c.fail(at + ".xscale", "not for kind heatmap (its cells are categories)");
      }
      for (const char* k : {"title", "xlabel", "ylabel", "z"})
        if (f.contains(k)) {
          const std::string v = text(c, f[k], at + "." + k);
          if (std::string(k) == "title") fs.title = v;
          if (std::string(k) == "xlabel") fs.xlabel = v;
          if (std::string(k) == "ylabel") fs.ylabel = v;
          if (std::string(k) == "z") fs.z = v;
        }
      auto swept = [&](const std::string& a) {
        for (const auto& ax : s.sweep)
          if (ax.name == a) return true;
        return false;
      };
      if (!swept(fs.x)) c.fail(at + ".x", "\"" + fs.x + "\" is not a swept axis");
      const std::string& metric = fs.kind == "heatmap" ? fs.z : fs.y;
      if (!metric.empty() && !in(metric_names(), metric)) {
        std::string known;
        for (const auto& m : metric_names()) known += (known.empty() ? "" : ", ") + m;
        c.fail(at + (fs.kind == "heatmap" ? ".z" : ".y"), "\"" + metric + "\" is not a metric (" + known + ")");
      }
      if (fs.kind == "heatmap") {
        if (!swept(fs.y)) c.fail(at + ".y", "\"" + fs.y + "\" is not a swept axis (heatmap)");
        if (fs.z.empty()) c.fail(at + ".z", "required for a heatmap");
      } else if (!fs.z.empty()) {
        c.fail(at + ".z", "only for kind heatmap");
      }
      if (f.contains("paper")) {
        fs.paper = f["paper"];
        only_keys(c, fs.paper, at + ".paper", {"vline", "hline", "points", "cell", "label"});
        if (fs.paper.contains("cell")) {
          const json& cell = fs.paper["cell"];
          const std::string cp = at + ".paper.cell";
          if (fs.kind != "heatmap") c.fail(cp, "only for kind heatmap");
          if (!cell.is_object() || cell.size() != 2 || !cell.contains(fs.x) || !cell.contains(fs.y))
            c.fail(cp, "must be {\"" + fs.x + "\": value, \"" + fs.y + "\": value}");
          for (const std::string& a : {fs.x, fs.y}) {
            const auto ax = std::find_if(s.sweep.begin(), s.sweep.end(), [&](const SweepAxis& x) { return x.name == a; });
            // A faults value is named by its name, as in a row's point.
            auto named = [&](const json& v) { return ax->target == AxisTarget::kFaults && v.is_object() ? v["name"] : v; };
            if (ax != s.sweep.end() &&
                std::none_of(ax->values.begin(), ax->values.end(), [&](const json& v) { return named(v) == cell[a]; }))
              c.fail(cp + "." + a, cell[a].dump() + " is not one of the axis's values");
          }
        }
        for (const char* k : {"vline", "hline"})
          if (fs.paper.contains(k)) number_in(c, fs.paper[k], at + ".paper." + k, -1e12, 1e12);
        if (fs.paper.contains("points")) {
          if (!fs.paper["points"].is_array()) c.fail(at + ".paper.points", "must be [[x, y], ...]");
          for (std::size_t p = 0; p < fs.paper["points"].size(); ++p) {
            const json& pt = fs.paper["points"][p];
            const std::string pp = at + ".paper.points[" + std::to_string(p) + "]";
            if (!pt.is_array() || pt.size() != 2) c.fail(pp, "must be [x, y]");
            number_in(c, pt[0], pp + "[0]", -1e12, 1e12);
            number_in(c, pt[1], pp + "[1]", -1e12, 1e12);
          }
        }
      }
      if (f.contains("where")) {
        if (!f["where"].is_object()) c.fail(at + ".where", "must be an object {axis or method: value}");
        fs.where = f["where"];
        for (const auto& [k, v] : fs.where.items())
          if (k != "method" && !swept(k)) c.fail(at + ".where." + k, "is neither method nor a swept axis");
      }
      for (const auto& other : s.figures)
        if (other.name == fs.name) c.fail(at + ".name", "\"" + fs.name + "\" used twice");
      s.figures.push_back(std::move(fs));
    }
  }
  return s;
}

}  // namespace asymtre::experiments
