#include "asymtre/compare/trial_runner.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <numeric>

#include "asymtre/compare/execution.hpp"
#include "asymtre/compare/world.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/random.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/faults.hpp"
#include "asymtre/distributed/network.hpp"

namespace asymtre::compare {

namespace {

using nlohmann::json;

// Stream ids of the draws a spec adds to a trial (core::derive_seed's first path element).
constexpr std::uint64_t kTeamStream = 0x7465616d;   // "team": a random team per seed
constexpr std::uint64_t kOrderStream = 0x6f726472;  // "ordr": the start order

std::uint64_t fnv1a(const std::string& s, std::uint64_t h = 1469598103934665603ULL) {
  for (const char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  return h;
}

// The k-th permutation of 0..n-1 in lexicographic order (the order std::next_permutation walks).
std::vector<core::RobotIdx> kth_permutation(std::size_t n, std::size_t k) {
  std::vector<core::RobotIdx> pool(n);
  std::iota(pool.begin(), pool.end(), 0);
  std::vector<std::size_t> fact(n + 1, 1);
  for (std::size_t i = 1; i <= n; ++i) fact[i] = fact[i - 1] * i;
  std::vector<core::RobotIdx> out;
  for (std::size_t i = n; i > 0; --i) {
    const std::size_t q = k / fact[i - 1];
    k %= fact[i - 1];
    out.push_back(pool[q]);
    pool.erase(pool.begin() + static_cast<std::ptrdiff_t>(q));
  }
  return out;
}

// The value of a team/scenario/network key at a point: the swept value, else the fixed one.
const json* setting(const ExperimentSpec& spec, const std::vector<json>& point, const std::string& name, const json& fixed) {
  if (const json* v = axis_value(spec, point, name)) return v;
  return fixed.contains(name) ? &fixed[name] : nullptr;
}

core::Scenario make_scenario(const ExperimentSpec& spec, const std::vector<json>& point, std::uint64_t seed) {
  core::Scenario s = spec.base;
  const json* nv = axis_value(spec, point, "n");
  const int n = nv ? static_cast<int>(nv->get<std::int64_t>()) : spec.n;
  const int base_n = static_cast<int>(spec.base.team.size());
  if (spec.team_kind == "copies") {
    s = core::replicate_team(spec.base, n / base_n);
  } else if (spec.team_kind == "random") {
    core::RandomTeamOptions o;
    o.n = n;
    const json* mix = axis_value(spec, point, "mix");
    for (const auto& [type, w] : (mix ? *mix : spec.mix).items()) o.type_weights[type] = w.get<double>();
    o.seed = core::derive_seed(seed, {kTeamStream});
    const json* cj = axis_value(spec, point, "cost_jitter");
    const json* pj = axis_value(spec, point, "probability_jitter");
    o.cost_jitter = cj ? cj->get<double>() : spec.cost_jitter;
    o.probability_jitter = pj ? pj->get<double>() : spec.probability_jitter;
    s = core::random_team(spec.base, o);
  }
  core::Parameters& p = s.parameters;
  for (const std::string key : {"k", "w", "lambda", "max_coalition_size", "reply_timeout", "request_window", "confirmation_timeout"}) {
    const json* v = setting(spec, point, key, spec.parameters);
    if (!v) continue;
    if (key == "k") p.max_to_help = static_cast<int>(v->get<std::int64_t>());
    else if (key == "w") p.w = v->get<double>();
    else if (key == "lambda") p.coalition_penalty = v->get<double>();
    else if (key == "max_coalition_size") p.max_coalition_size = v->is_null() ? std::nullopt : std::optional<int>(v->get<int>());
    else if (key == "reply_timeout") p.timeouts.reply = v->get<double>();
    else if (key == "request_window") p.timeouts.request_window = v->get<double>();
    else p.timeouts.confirmation = v->get<double>();
  }
  return s;
}

distributed::NetworkOptions make_network(const ExperimentSpec& spec, const std::vector<json>& point) {
  const json* model = setting(spec, point, "model", spec.network);
  distributed::NetworkOptions net = distributed::timing_model(model ? model->get<std::string>() : "ideal");
  auto num = [&](const char* key) -> std::optional<double> {
    const json* v = setting(spec, point, key, spec.network);
    return v ? std::optional<double>(v->get<double>()) : std::nullopt;
  };
  if (auto v = num("jitter_us"); v && *v > 0) net.jitter = distributed::Jitter::uniform(static_cast<distributed::Time>(std::llround(*v)));
  if (auto v = num("loss")) net.loss_probability = *v;
  if (auto v = num("bandwidth_bps")) net.bandwidth_bps = *v;
  if (auto v = num("start_offset_max")) net.start_offset_max = distributed::seconds(*v);
  if (auto v = num("cpu_message_us")) net.cpu.per_message = static_cast<distributed::Time>(std::llround(*v));
  if (auto v = num("cpu_utility_us")) net.cpu.per_utility = static_cast<distributed::Time>(std::llround(*v));
  if (auto v = num("processing_us")) net.processing_delay = static_cast<distributed::Time>(std::llround(*v));
  return net;
}

// One value per key, computed once by whichever thread first needs it (deterministic, so which
// thread fills the cache does not matter).
template <class V>
class OnceCache {
 public:
  template <class F>
  V get(const std::string& key, F compute) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (auto it = map_.find(key); it != map_.end()) return it->second;
    }
    V v = compute();
    std::lock_guard<std::mutex> lock(mu_);
    return map_.emplace(key, std::move(v)).first->second;
  }

 private:
  std::mutex mu_;
  std::map<std::string, V> map_;
};

}  // namespace

std::string spec_hash(const ExperimentSpec& spec) {
  const std::uint64_t h = fnv1a(core::to_json(spec.base).dump(), fnv1a(spec.raw.dump()));
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

json draw_random_robots(const json& faults, const core::Scenario& scenario, std::uint64_t seed) {
  if (!faults.is_object() || !faults.contains("deaths") || !faults["deaths"].is_array()) return faults;
  json out = faults;
  core::Rng rng(core::derive_seed(seed, {kFaultStream, 1}));
  for (json& d : out["deaths"])
    if (d.is_object() && d.contains("robot") && d["robot"] == "random" && !scenario.team.empty())
      d["robot"] = scenario.team[static_cast<std::size_t>(rng.below(scenario.team.size()))].id;
  return out;
}

std::optional<distributed::TeamChange> draw_team_change(const json& change, const core::Scenario& s, std::uint64_t seed,
                                                        const std::string& path) {
  if (change.is_null()) return std::nullopt;
  if (!change.is_object()) throw core::InputError(path + ": must be {\"kind\": \"sensor_loss\" | \"join\" | \"leave\", \"at\": seconds}");
  for (const auto& [k, v] : change.items())
    if (k != "kind" && k != "at") throw core::InputError(path + "." + k + ": unknown key (known: kind, at)");
  if (!change.contains("kind") || !change["kind"].is_string()) throw core::InputError(path + ".kind: required, a string");
  const std::string kind = change["kind"].get<std::string>();
  distributed::TeamChange c;
  if (kind == "sensor_loss") c.kind = distributed::TeamChangeKind::kSensorLoss;
  else if (kind == "join") c.kind = distributed::TeamChangeKind::kJoin;
  else if (kind == "leave") c.kind = distributed::TeamChangeKind::kLeave;
  else throw core::InputError(path + ".kind: \"" + kind + "\" is not one of sensor_loss, join, leave");
  if (!change.contains("at") || !change["at"].is_number() || !(change["at"].get<double>() > 0.0) ||
      !(change["at"].get<double>() <= core::kMaxSeconds))
    throw core::InputError(path + ".at: required, seconds in (0, " + json(core::kMaxSeconds).dump() + "]");
  c.at = change["at"].get<double>();
  const int n = static_cast<int>(s.team.size());
  if (n < 2) throw core::InputError(path + ": a team change needs at least 2 robots (robot 0 is central's base)");
  core::Rng rng(core::derive_seed(seed, {kFaultStream, 2}));
  // Robot 0 is the base station of `central`: a change there is the base-death fault's business.
  c.robot = 1 + static_cast<int>(rng.below(static_cast<std::uint64_t>(n - 1)));
  if (c.kind != distributed::TeamChangeKind::kSensorLoss) return c;
  // A robot with a sensor to lose.
  for (int tries = 0; tries < n; ++tries) {
    const auto& type = s.robot_types[static_cast<std::size_t>(s.team[static_cast<std::size_t>(c.robot)].type)];
    if (!type.sensors.empty()) {
      c.sensor = type.sensors[static_cast<std::size_t>(rng.below(type.sensors.size()))];
      return c;
    }
    c.robot = 1 + c.robot % (n - 1);
  }
  throw core::InputError(path + ": no robot but robot 0 has a sensor to lose");
}

TrialRow run_trial(const ExperimentSpec& spec, std::size_t index, const MethodRegistry& registry) {
  const std::size_t S = spec.seed_slots(), M = spec.methods.size();
  const std::size_t slot = index % S, m = (index / S) % M, p = index / S / M;
  const std::vector<json> point = spec.point(p);
  const std::uint64_t seed = spec.order == "permutations" ? spec.seeds.front() + slot : spec.seeds[slot];
  const SpecMethod& sm = spec.methods[m];
  const Method* found = registry.find(sm.method);
  if (!found) throw core::InputError("methods[" + std::to_string(m) + "].method: unknown method \"" + sm.method + "\"");
  const Method& method = *found;

  const core::Problem problem(make_scenario(spec, point, seed));
  Trial trial;
  trial.seed = seed;
  trial.network = make_network(spec, point);
  trial.retransmission = spec.retransmission;
  trial.timeline_period = spec.timeline_period;

  json params = sm.params;
  json axes = json::object();
  auto schedule = [&](const json& faults, const std::string& path) {
    return distributed::parse_fault_schedule(draw_random_robots(faults, problem.scenario(), seed), problem.scenario(), path);
  };
  if (!spec.faults.is_null()) trial.faults = schedule(spec.faults, "faults");
  for (std::size_t i = 0; i < spec.sweep.size(); ++i) {
    if (spec.sweep[i].target == AxisTarget::kFaults) {
      const json& v = point[i];
      const std::string path = "sweep[" + std::to_string(i) + "].values[" + v["name"].get<std::string>() + "]";
      trial.faults = schedule(v["faults"], path + ".faults");
      if (v.contains("loss")) trial.network.loss_probability = v["loss"].get<double>();
      if (v.contains("change")) trial.change = draw_team_change(v["change"], problem.scenario(), seed, path + ".change");
      axes["faults"] = v["name"];
      continue;
    }
    axes[spec.sweep[i].name] = point[i];
    if (spec.sweep[i].target == AxisTarget::kMethod && method.params().find(spec.sweep[i].name)) params[spec.sweep[i].name] = point[i];
  }
  // The start order (asymtre-d's robot priority), drawn per seed.
  if (method.params().find("order") && !params.contains("order") && spec.order != "identity") {
    std::vector<core::RobotIdx> order;
    const std::size_t n = static_cast<std::size_t>(problem.size());
    if (spec.order == "permutations") {
      order = kth_permutation(n, slot);
    } else {
      order.resize(n);
      std::iota(order.begin(), order.end(), 0);
      core::Rng rng(core::derive_seed(seed, {kOrderStream}));
      for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    }
    std::string text;
    for (core::RobotIdx r : order) text += (text.empty() ? "" : ",") + problem.scenario().team[static_cast<std::size_t>(r)].id;
    params["order"] = text;
  }
  if (method.params().find("start_gap") && !params.contains("start_gap")) params["start_gap"] = spec.start_gap;

  const std::string hash = spec_hash(spec);
  // The reference optimum, once per team.
  std::optional<Reference> reference;
  if (spec.reference_nodes) {
    static OnceCache<Reference> references;
    const std::string key = std::to_string(*spec.reference_nodes) + "|" + std::to_string(fnv1a(core::to_json(problem.scenario()).dump()));
    reference = references.get(key, [&] { return compute_reference(problem, *spec.reference_nodes); });
  }

  const Result r = run_method(method, problem, params, trial);
  TrialRow row = make_row(problem, trial, r, reference ? &*reference : nullptr);
  row.index = index;
  row.point = axes;
  row.method = sm.label;
  row.spec_hash = hash;
  if (params.contains("order")) row.order = params["order"].get<std::string>();

  // quality_retained: against the trial's fault-free twin, run once per (spec, method, seed,
  // other axes): the same for every fault value of a point.
  const double loss = params.contains("loss") ? params["loss"].get<double>() : trial.network.loss_probability;
  if (!trial.faults.empty() || loss > 0.0 || trial.change) {
    Trial twin = trial;
    twin.faults = {};
    twin.change.reset();
    twin.network.loss_probability = 0.0;
    twin.trace = nullptr;
    twin.timeline_period = 0.0;
    json p0 = params;
    p0.erase("loss");
    json key = axes;
    key.erase("faults");
    key.erase("loss");
    static OnceCache<double> twins;
    const double q0 = twins.get(hash + "|" + sm.label + "|" + std::to_string(seed) + "|" + key.dump(),
                                [&] { return run_method(method, problem, p0, twin).evaluation.quality; });
    row.quality_fault_free = q0;
    if (q0 > 0.0) row.quality_retained = r.evaluation.quality / q0;
  }
  if (spec.execute || problem.scenario().world) {
    const World world = read_world(problem.scenario(), seed);
    const Execution ex = check_execution(problem, r.solution, world, seed);
    row.executable = ex.executable;
    row.makespan = ex.makespan;
    row.execution_reason = ex.reason();
    row.planning_seconds = ex.planning_seconds;
  }
  return row;
}

}  // namespace asymtre::compare
