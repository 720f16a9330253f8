#include "asymtre/experiments/generate.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "asymtre/core/generator.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/experiments/scenario_arg.hpp"

namespace asymtre::experiments {

namespace {

double parse_number(const std::string& text, const std::string& context) {
  if (text.empty()) throw core::InputError("--mix: missing weight for " + context);
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v) || v < 0)
    throw core::InputError("--mix: weight of " + context + " must be a finite number >= 0, got \"" + text + "\"");
  return v;
}

void check_jitter(const char* flag, double value) {
  if (!std::isfinite(value) || value < 0 || value > 1)
    throw core::InputError(std::string(flag) + ": must be in [0, 1], got " + std::to_string(value));
}

}  // namespace

std::map<std::string, double> parse_mix(const core::Scenario& base, const std::string& mix) {
  std::map<std::string, double> weights;
  std::size_t pos = 0;
  while (pos <= mix.size()) {
    const std::size_t comma = std::min(mix.find(',', pos), mix.size());
    const std::string item = mix.substr(pos, comma - pos);
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) throw core::InputError("--mix: expected TYPE=WEIGHT, got \"" + item + "\"");
    const std::string type = item.substr(0, eq);
    if (base.find_type(type) < 0) {
      std::string known;
      for (const auto& t : base.robot_types) known += (known.empty() ? "" : ", ") + t.name;
      throw core::InputError("--mix: unknown robot type \"" + type + "\" (known: " + known + ")");
    }
    if (weights.count(type)) throw core::InputError("--mix: type \"" + type + "\" given twice");
    weights[type] = parse_number(item.substr(eq + 1), "type \"" + type + "\"");
    pos = comma + 1;
  }
  double total = 0;
  for (const auto& [type, w] : weights) total += w;
  if (total <= 0) throw core::InputError("--mix: at least one weight must be positive");
  return weights;
}

core::Scenario generate_scenario(const GenerateOptions& options) {
  const std::string source = options.base.empty() ? std::string(kBuiltinPrefix) + options.builtin : options.base;
  const core::Scenario base = load_scenario_arg(source);
  try {
    if (options.copies > 0) return core::replicate_team(base, options.copies);
    core::RandomTeamOptions random;
    random.n = options.random;
    random.seed = options.seed;
    check_jitter("--cost-jitter", options.cost_jitter);
    check_jitter("--probability-jitter", options.probability_jitter);
    random.cost_jitter = options.cost_jitter;
    random.probability_jitter = options.probability_jitter;
    if (!options.mix.empty()) random.type_weights = parse_mix(base, options.mix);
    random.validate(base);
    return core::random_team(base, random);
  } catch (const std::invalid_argument& e) {  // the generators' own checks
    throw core::InputError(std::string("generate: ") + e.what());
  }
}

}  // namespace asymtre::experiments
