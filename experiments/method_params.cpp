#include "asymtre/experiments/method_params.hpp"

#include <cmath>
#include <limits>

#include "asymtre/core/scenario_io.hpp"

namespace asymtre::experiments::params {

using nlohmann::json;

void bad(const std::string& key, const std::string& what) { throw core::InputError("--param " + key + ": " + what); }

void reject_unknown(const json& p, const std::set<std::string>& known, const std::string& method) {
  for (const auto& [key, _] : p.items())
    if (!known.count(key)) bad(key, "unknown parameter for " + method);
}

double number(const json& p, const char* key, double lo, double hi) {
  const json& v = p.at(key);
  if (!v.is_number()) bad(key, "expected a number, got " + v.dump());
  const double x = v.get<double>();
  if (!(x >= lo && x <= hi)) bad(key, "must be in [" + json(lo).dump() + ", " + json(hi).dump() + "], got " + v.dump());
  return x;
}

double non_negative(const json& p, const char* key) {
  const json& v = p.at(key);
  if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0)
    bad(key, "expected a finite number >= 0, got " + v.dump());
  return v.get<double>();
}

std::int64_t positive_integer(const json& p, const char* key) {
  const json& v = p.at(key);
  if (!v.is_number_integer() || v.get<std::int64_t>() < 1) bad(key, "expected an integer >= 1, got " + v.dump());
  return v.get<std::int64_t>();
}

bool boolean(const json& p, const char* key) {
  const json& v = p.at(key);
  if (!v.is_boolean()) bad(key, "expected true or false, got " + v.dump());
  return v.get<bool>();
}

const std::set<std::string>& network_keys() {
  static const std::set<std::string> keys{"loss", "jitter_us", "bandwidth_bps"};
  return keys;
}

distributed::SimulatorOptions simulator_options(const MethodOptions& o) {
  const json& p = o.params;
  distributed::SimulatorOptions sim;
  sim.seed = o.seed;
  if (p.contains("loss")) sim.network.loss_probability = number(p, "loss", 0, 1);
  if (p.contains("jitter_us"))
    sim.network.jitter = distributed::Jitter::uniform(static_cast<distributed::Time>(number(p, "jitter_us", 0, 1e9)));
  if (p.contains("bandwidth_bps")) sim.network.bandwidth_bps = number(p, "bandwidth_bps", 1, 1e12);
  return sim;
}

}  // namespace asymtre::experiments::params
