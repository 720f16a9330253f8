#include "asymtre/compare/experiment_spec.hpp"

namespace asymtre::compare {

using nlohmann::json;

std::size_t ExperimentSpec::points() const {
  std::size_t p = 1;
  for (const auto& a : sweep) p *= a.values.size();
  return p;
}

std::size_t ExperimentSpec::seed_slots() const {
  if (order != "permutations") return seeds.size();
  std::size_t f = 1;
  for (std::size_t i = 2; i <= base.team.size(); ++i) f *= i;
  return f;
}

std::vector<json> ExperimentSpec::point(std::size_t p) const {
  std::vector<json> out(sweep.size());
  for (std::size_t i = sweep.size(); i-- > 0;) {
    out[i] = sweep[i].values[p % sweep[i].values.size()];
    p /= sweep[i].values.size();
  }
  return out;
}

const json* axis_value(const ExperimentSpec& spec, const std::vector<json>& point, const std::string& name) {
  for (std::size_t i = 0; i < spec.sweep.size(); ++i)
    if (spec.sweep[i].name == name) return &point[i];
  return nullptr;
}

}  // namespace asymtre::compare
