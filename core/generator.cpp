#include "asymtre/core/generator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "asymtre/core/builder.hpp"
#include "asymtre/core/random.hpp"

namespace asymtre::core {

Scenario replicate_team(const Scenario& base, int copies) {
  if (copies < 1) throw std::invalid_argument("replicate_team: copies must be >= 1, got " + std::to_string(copies));
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Robot& r : base.team)
    for (const auto& pt : {r.start, r.goal})
      if (pt) {
        lo = std::min(lo, pt->first);
        hi = std::max(hi, pt->first);
      }
  const double stride = hi >= lo ? (hi - lo) + 1.0 : 0.0;  // no points: nothing to shift

  Scenario s = base;
  s.name = base.name + "-x" + std::to_string(copies);
  s.team.clear();
  s.team.reserve(base.team.size() * static_cast<std::size_t>(copies));
  for (int c = 0; c < copies; ++c)
    for (const Robot& r : base.team) {
      Robot copy = r;
      copy.id = "r" + std::to_string(s.team.size() + 1);
      const double dx = stride * c;
      if (copy.start) copy.start->first += dx;
      if (copy.goal) copy.goal->first += dx;
      s.team.push_back(std::move(copy));
    }
  return s;
}

void RandomTeamOptions::validate(const Scenario& base) const {
  auto bad = [](const std::string& m) { throw std::invalid_argument("random_team: " + m); };
  if (n < 1) bad("n must be >= 1, got " + std::to_string(n));
  if (base.robot_types.empty()) bad("the base scenario has no robot types");
  double total = 0.0;
  for (const auto& [name, weight] : type_weights) {
    if (base.find_type(name) < 0) bad("type_weights: unknown robot type \"" + name + "\"");
    if (!std::isfinite(weight) || weight < 0.0)
      bad("type_weights." + name + ": must be a finite number >= 0, got " + std::to_string(weight));
    total += weight;
  }
  if (!type_weights.empty() && !(total > 0.0)) bad("type_weights: at least one weight must be > 0");
  for (const auto& [label, j] : {std::pair{"cost_jitter", cost_jitter}, std::pair{"probability_jitter", probability_jitter}})
    if (!std::isfinite(j) || j < 0.0 || j > 1.0) bad(std::string(label) + " must be in [0, 1], got " + std::to_string(j));
  if (!std::isfinite(world_size) || !(world_size > 0.0)) bad("world_size must be a finite number > 0, got " + std::to_string(world_size));
}

Scenario random_team(const Scenario& base, const RandomTeamOptions& options) {
  options.validate(base);
  // Cumulative weights in type-id order (deterministic regardless of the map's contents).
  std::vector<double> cumulative;
  double total = 0.0;
  for (std::size_t t = 0; t < base.robot_types.size(); ++t) {
    double w = 1.0;
    if (!options.type_weights.empty()) {
      auto it = options.type_weights.find(base.robot_types[t].name);
      w = it == options.type_weights.end() ? 0.0 : it->second;
    }
    total += w;
    cumulative.push_back(total);
  }

  Scenario s = base;
  s.name = base.name + "-random-n" + std::to_string(options.n) + "-s" + std::to_string(options.seed);
  s.team.clear();
  for (int i = 0; i < options.n; ++i) {
    Rng rng(derive_seed(options.seed, {kGeneratorStream, static_cast<std::uint64_t>(i)}));
    Robot r;
    r.id = "r" + std::to_string(i + 1);
    const double u = rng.uniform() * total;
    const auto pick = std::upper_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin();
    // upper_bound skips zero-weight types; u < total keeps pick in range (guard float edges).
    r.type = static_cast<TypeId>(std::min<std::ptrdiff_t>(pick, static_cast<std::ptrdiff_t>(cumulative.size()) - 1));
    const double x0 = rng.uniform(0.0, options.world_size), y0 = rng.uniform(0.0, options.world_size);
    const double x1 = rng.uniform(0.0, options.world_size), y1 = rng.uniform(0.0, options.world_size);
    r.start = std::pair{x0, y0};
    r.goal = std::pair{x1, y1};
    if (options.cost_jitter > 0.0 || options.probability_jitter > 0.0) {
      for (SchemaId sid : base.robot_types[static_cast<std::size_t>(r.type)].schemas) {
        const Schema& sc = base.schemas[static_cast<std::size_t>(sid)];
        SchemaOverride o;
        if (options.cost_jitter > 0.0) {
          const double f = 1.0 + rng.uniform(-options.cost_jitter, options.cost_jitter);
          o.cost = Quantity{std::max(0.0, sc.cost.value * f), ""};
        }
        if (options.probability_jitter > 0.0) {
          const double f = 1.0 + rng.uniform(-options.probability_jitter, options.probability_jitter);
          o.probability = Quantity{std::clamp(sc.probability.value * f, 0.0, 1.0), ""};
        }
        r.overrides[sid] = o;
      }
    }
    s.team.push_back(std::move(r));
  }
  return s;
}

namespace {
std::string pick_name(const char* prefix, std::uint64_t i) { return prefix + std::to_string(i); }
}  // namespace

Scenario random_library(std::uint64_t seed, const RandomLibraryOptions& o) {
  Rng rng(seed);
  auto between = [&](int lo, int hi) { return lo + static_cast<int>(rng.below(static_cast<std::uint64_t>(hi - lo + 1))); };
  const double costs[] = {0.0, 1.0, 2.0, 3.0};
  const double probs[] = {0.5, 0.7, 0.9, 1.0};
  auto cost = [&] { return costs[rng.below(4)]; };
  auto prob = [&] { return probs[rng.below(4)]; };

  ScenarioBuilder b("random-" + std::to_string(seed));
  const int infos = between(o.min_info, o.max_info);
  std::vector<std::string> info;
  for (int i = 0; i < infos; ++i) {
    info.push_back(pick_name("F", static_cast<std::uint64_t>(i)));
    b.info(info.back(), rng.bernoulli(o.relational_probability));
  }
  b.info("done");
  const int sensors = between(1, o.max_sensors);
  std::vector<std::string> sensor;
  for (int i = 0; i < sensors; ++i) sensor.push_back(pick_name("E", static_cast<std::uint64_t>(i)));
  auto some_infos = [&](int lo, int hi) {
    std::vector<std::string> out;
    const int count = between(lo, hi);
    for (int i = 0; i < count; ++i) {
      const std::string& x = info[rng.below(info.size())];
      if (std::find(out.begin(), out.end(), x) == out.end()) out.push_back(x);
    }
    return out;
  };

  // The MS inputs first: transfers and PS outputs are biased towards what is needed, so that
  // robots lacking sensors can be completed by others (cooperation is the interesting case).
  std::vector<std::vector<std::string>> ms_inputs;
  const int ms_alts = rng.bernoulli(0.3) ? 2 : 1;
  for (int a = 0; a < ms_alts; ++a) {
    auto alt = some_infos(1, 2);
    if (std::find(ms_inputs.begin(), ms_inputs.end(), alt) == ms_inputs.end()) ms_inputs.push_back(std::move(alt));
  }
  std::vector<std::string> needed;
  for (const auto& alt : ms_inputs) needed.insert(needed.end(), alt.begin(), alt.end());
  auto wanted = [&] { return rng.bernoulli(0.6) ? needed[rng.below(needed.size())] : info[rng.below(info.size())]; };

  std::vector<std::string> ps_names, cs_names;
  const int ps = between(o.min_ps, o.max_ps);
  for (int i = 0; i < ps; ++i) {
    std::vector<std::string> ss;
    if (rng.bernoulli(0.8)) ss.push_back(sensor[rng.below(sensor.size())]);
    std::vector<std::vector<std::string>> inputs;
    const int alts = rng.bernoulli(0.3) ? 2 : 1;
    for (int a = 0; a < alts; ++a) {
      auto alt = rng.bernoulli(0.5) ? std::vector<std::string>{} : some_infos(1, 2);
      if (std::find(inputs.begin(), inputs.end(), alt) == inputs.end()) inputs.push_back(std::move(alt));
    }
    const std::string out = wanted();
    for (auto& alt : inputs) alt.erase(std::remove(alt.begin(), alt.end(), out), alt.end());
    std::sort(inputs.begin(), inputs.end());
    inputs.erase(std::unique(inputs.begin(), inputs.end()), inputs.end());
    ps_names.push_back(pick_name("PS", static_cast<std::uint64_t>(i)));
    b.ps(ps_names.back(), ss, inputs, {out}, cost(), prob());
  }
  const int cs = between(1, o.max_cs);
  for (int i = 0; i < cs; ++i) {
    std::vector<std::pair<std::string, std::string>> tr;
    const int count = between(1, 2);
    for (int t = 0; t < count; ++t) {
      const std::string received = wanted();
      const std::string sent = rng.bernoulli(0.4) ? received : info[rng.below(info.size())];
      bool dup = false;
      for (const auto& [s0, r0] : tr) dup = dup || s0 == sent;
      if (!dup) tr.emplace_back(sent, received);
    }
    cs_names.push_back(pick_name("CS", static_cast<std::uint64_t>(i)));
    b.cs(cs_names.back(), {"comm"}, tr, cost(), prob());
  }
  b.ms("MS0", {}, ms_inputs, {"done"}, cost(), prob());

  const int types = between(o.min_types, o.max_types);
  std::vector<std::string> type_names;
  std::vector<std::vector<std::string>> type_schemas;
  for (int t = 0; t < types; ++t) {
    std::vector<std::string> ss;
    for (const auto& e : sensor)
      if (rng.bernoulli(0.4)) ss.push_back(e);
    if (rng.bernoulli(0.9)) ss.push_back("comm");
    std::vector<std::string> schemas{"MS0"};
    for (const auto& p : ps_names)
      if (rng.bernoulli(0.55)) schemas.push_back(p);
    for (const auto& c : cs_names)
      if (rng.bernoulli(0.8)) schemas.push_back(c);
    type_names.push_back(pick_name("T", static_cast<std::uint64_t>(t)));
    type_schemas.push_back(schemas);
    b.type(type_names.back(), ss, schemas);
  }
  const int n = between(o.min_robots, o.max_robots);
  for (int r = 0; r < n; ++r) {
    const std::size_t t = rng.below(type_names.size());
    const std::string id = pick_name("r", static_cast<std::uint64_t>(r + 1));
    b.robot(id, type_names[t]);
    if (rng.bernoulli(o.override_probability)) {
      const auto& sch = type_schemas[t];
      b.override_schema(id, sch[rng.below(sch.size())], cost(), prob());
    }
  }
  b.task({"MS0"});

  Parameters p;
  const double ws[] = {0.3, 0.5, 0.7, 0.9};
  p.w = ws[rng.below(4)];
  const int ks[] = {0, 1, 1, 2, 2, 3};
  p.max_to_help = ks[rng.below(6)];
  const std::uint64_t cap = rng.below(3);
  if (cap > 0) p.max_coalition_size = static_cast<int>(cap) + 1;  // 2 or 3
  const double penalties[] = {0.0, 0.05, 0.2};
  p.coalition_penalty = penalties[rng.below(3)];
  b.parameters(p);
  return b.build();
}

}  // namespace asymtre::core
