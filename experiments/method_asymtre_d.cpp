#include "asymtre/experiments/method_asymtre_d.hpp"

#include <fstream>
#include <set>
#include <sstream>

#include "asymtre/core/scenario_io.hpp"
#include "asymtre/experiments/method_params.hpp"
#include "asymtre/distributed/asymtre_d.hpp"

namespace asymtre::experiments {

namespace {

using nlohmann::json;
using params::bad;
using params::boolean;
using params::number;

std::vector<core::RobotIdx> parse_order(const core::Scenario& s, const json& v) {
  if (!v.is_string()) bad("order", "expected robot ids separated by commas");
  std::vector<core::RobotIdx> out;
  std::stringstream in(v.get<std::string>());
  std::string id;
  std::set<core::RobotIdx> seen;
  while (std::getline(in, id, ',')) {
    const core::RobotIdx r = s.find_robot(id);
    if (r < 0) bad("order", "unknown robot \"" + id + "\"");
    if (!seen.insert(r).second) bad("order", "robot \"" + id + "\" listed twice");
    out.push_back(r);
  }
  if (out.size() != s.team.size())
    bad("order", "names " + std::to_string(out.size()) + " robots, the team has " + std::to_string(s.team.size()));
  return out;
}

}  // namespace

MethodResult run_asymtre_d_method(const core::Problem& problem, const MethodOptions& options) {
  std::set<std::string> known{"order", "start_gap", "trace", "simple_requests", "pn_wait", "sequential_help",
                              "execution_time", "reply_timeout", "request_window", "confirmation_timeout"};
  known.insert(params::network_keys().begin(), params::network_keys().end());
  const json& p = options.params;
  params::reject_unknown(p, known, "asymtre-d");
  constexpr double kBig = 1e9;
  distributed::AsymtreDOptions o;
  if (p.contains("simple_requests")) o.simple_requests = boolean(p, "simple_requests");
  if (p.contains("sequential_help")) o.sequential_help = boolean(p, "sequential_help");
  if (p.contains("pn_wait")) o.pn_wait = number(p, "pn_wait", 0, kBig);
  if (p.contains("execution_time")) o.execution_time = number(p, "execution_time", 1e-6, kBig);
  if (p.contains("reply_timeout")) o.reply_timeout = number(p, "reply_timeout", 1e-6, kBig);
  if (p.contains("request_window")) o.request_window = number(p, "request_window", 1e-6, kBig);
  if (p.contains("confirmation_timeout")) o.confirmation_timeout = number(p, "confirmation_timeout", 1e-6, kBig);

  const distributed::SimulatorOptions sim = params::simulator_options(options);

  distributed::StartOrder order;
  if (p.contains("order")) order.order = parse_order(problem.scenario(), p.at("order"));
  if (p.contains("start_gap")) order.start_gap = number(p, "start_gap", 0, kBig);

  distributed::TraceSink sink;
  const bool tracing = p.contains("trace");
  if (tracing && !p.at("trace").is_string()) bad("trace", "expected a file name");
  const distributed::NegotiationResult r =
      distributed::run_asymtre_d(problem, o, sim, order, tracing ? &sink : nullptr);
  if (tracing) {
    const std::string path = p.at("trace").get<std::string>();
    std::ofstream f(path, std::ios::binary);
    for (const auto& line : sink.lines) f << line << "\n";
    if (!f) throw core::InputError("--trace: " + path + ": cannot write");
  }
  MethodResult out;
  out.solution = r.solution;
  out.stats = r.stats();
  return out;
}

}  // namespace asymtre::experiments
