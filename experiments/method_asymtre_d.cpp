#include "experiments/method_asymtre_d.hpp"

#include <fstream>
#include <set>
#include <sstream>

#include "core/scenario_io.hpp"
#include "distributed/asymtre_d.hpp"

namespace asymtre::experiments {

namespace {

using nlohmann::json;

[[noreturn]] void bad(const std::string& key, const std::string& what) {
  throw core::InputError("--param " + key + ": " + what);
}

double number(const json& p, const char* key, double lo, double hi) {
  const json& v = p.at(key);
  if (!v.is_number()) bad(key, "expected a number, got " + v.dump());
  const double x = v.get<double>();
  if (!(x >= lo && x <= hi)) bad(key, "must be in [" + json(lo).dump() + ", " + json(hi).dump() + "], got " + v.dump());
  return x;
}

bool boolean(const json& p, const char* key) {
  const json& v = p.at(key);
  if (!v.is_boolean()) bad(key, "expected true or false, got " + v.dump());
  return v.get<bool>();
}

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
  static const std::set<std::string> known{"order", "start_gap", "trace", "simple_requests", "pn_wait",
                                           "sequential_help", "execution_time", "reply_timeout",
                                           "request_window", "confirmation_timeout", "loss", "jitter_us",
                                           "bandwidth_bps"};
  const json& p = options.params;
  for (const auto& [key, _] : p.items())
    if (!known.count(key)) bad(key, "unknown parameter for asymtre-d");
  constexpr double kBig = 1e9;
  distributed::AsymtreDOptions o;
  if (p.contains("simple_requests")) o.simple_requests = boolean(p, "simple_requests");
  if (p.contains("sequential_help")) o.sequential_help = boolean(p, "sequential_help");
  if (p.contains("pn_wait")) o.pn_wait = number(p, "pn_wait", 0, kBig);
  if (p.contains("execution_time")) o.execution_time = number(p, "execution_time", 1e-6, kBig);
  if (p.contains("reply_timeout")) o.reply_timeout = number(p, "reply_timeout", 1e-6, kBig);
  if (p.contains("request_window")) o.request_window = number(p, "request_window", 1e-6, kBig);
  if (p.contains("confirmation_timeout")) o.confirmation_timeout = number(p, "confirmation_timeout", 1e-6, kBig);

  distributed::SimulatorOptions sim;
  sim.seed = options.seed;
  if (p.contains("loss")) sim.network.loss_probability = number(p, "loss", 0, 1);
  if (p.contains("jitter_us"))
    sim.network.jitter = distributed::Jitter::uniform(static_cast<distributed::Time>(number(p, "jitter_us", 0, kBig)));
  if (p.contains("bandwidth_bps")) sim.network.bandwidth_bps = number(p, "bandwidth_bps", 1, 1e12);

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
