#include "asymtre/experiments/method_protocols.hpp"

#include <cmath>
#include <set>
#include <string>

#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/replicated_protocol.hpp"
#include "asymtre/experiments/method_params.hpp"

namespace asymtre::experiments {

namespace {

using nlohmann::json;
using params::bad;
using params::number;

// The trial's simulator, after rejecting keys neither the network, the search cost nor `own` know.
distributed::SimulatorOptions network(const MethodOptions& o, std::set<std::string> own, const char* method) {
  own.insert(params::network_keys().begin(), params::network_keys().end());
  own.insert("seconds_per_operation");
  params::reject_unknown(o.params, own, method);
  return params::simulator_options(o);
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
    o.station_node = params::boolean(p, "station_node");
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
