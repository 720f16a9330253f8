#include "experiments/method_protocols.hpp"

#include <cmath>
#include <set>
#include <string>

#include "core/scenario_io.hpp"
#include "distributed/replicated_protocol.hpp"

namespace asymtre::experiments {

namespace {

using nlohmann::json;

[[noreturn]] void bad(const std::string& key, const std::string& what) {
  throw core::InputError("--param " + key + ": " + what);
}

double number(const json& p, const char* key, double lo, double hi) {
  const json& v = p.at(key);
  if (!v.is_number() || !(v.get<double>() >= lo && v.get<double>() <= hi))
    bad(key, "expected a number in [" + json(lo).dump() + ", " + json(hi).dump() + "], got " + v.dump());
  return v.get<double>();
}

// The network parameters both protocols share; rejects keys neither the network nor `own` knows.
distributed::SimulatorOptions network(const MethodOptions& o, const std::set<std::string>& own, const char* method) {
  const json& p = o.params;
  for (const auto& [key, _] : p.items())
    if (key != "loss" && key != "jitter_us" && key != "seconds_per_operation" && !own.count(key))
      bad(key, std::string("unknown parameter for ") + method);
  distributed::SimulatorOptions sim;
  sim.seed = o.seed;
  if (p.contains("loss")) sim.network.loss_probability = number(p, "loss", 0, 1);
  if (p.contains("jitter_us"))
    sim.network.jitter = distributed::Jitter::uniform(static_cast<distributed::Time>(number(p, "jitter_us", 0, 1e9)));
  return sim;
}

MethodResult result(const distributed::PlanningResult& r) {
  MethodResult out;
  out.solution = r.solution;
  out.stats = r.stats();
  return out;
}

}  // namespace

MethodResult run_central_protocol_method(const core::Problem& problem, const MethodOptions& options) {
  const distributed::SimulatorOptions sim = network(options, {"station_node"}, "central-protocol");
  const json& p = options.params;
  distributed::CentralOptions o;
  if (p.contains("seconds_per_operation")) o.seconds_per_operation = number(p, "seconds_per_operation", 0, 1);
  if (p.contains("station_node")) {
    if (!p.at("station_node").is_boolean()) bad("station_node", "expected true or false");
    o.station_node = p.at("station_node").get<bool>();
  }
  return result(distributed::run_central(problem, o, sim));
}

MethodResult run_replicated_method(const core::Problem& problem, const MethodOptions& options) {
  const distributed::SimulatorOptions sim = network(options, {"consistency_rounds"}, "replicated");
  const json& p = options.params;
  distributed::ReplicatedOptions o;
  if (p.contains("seconds_per_operation")) o.seconds_per_operation = number(p, "seconds_per_operation", 0, 1);
  if (p.contains("consistency_rounds")) {
    const json& v = p.at("consistency_rounds");
    if (!v.is_number_integer() || v.get<int>() < 0 || v.get<int>() > 100)
      bad("consistency_rounds", "expected an integer in [0, 100], got " + v.dump());
    o.consistency_rounds = v.get<int>();
  }
  return result(distributed::run_replicated(problem, o, sim));
}

}  // namespace asymtre::experiments
