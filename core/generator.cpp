#include "asymtre/core/generator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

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
    if (!std::isfinite(j) || j < 0.0 || j > 1.0)
      bad(std::string(label) + " must be in [0, 1], got " + std::to_string(j));
  if (!std::isfinite(world_size) || !(world_size > 0.0))
    bad("world_size must be a finite number > 0, got " + std::to_string(world_size));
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

}  // namespace asymtre::core
