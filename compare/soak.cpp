#include "asymtre/compare/soak.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include "asymtre/compare/method.hpp"
#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/random.hpp"
#include "asymtre/core/scenario_io.hpp"

namespace asymtre::compare {

namespace {

namespace dist = distributed;
using nlohmann::json;

constexpr std::uint64_t kSoakStream = 0x736f616b;  // "soak"

struct Drawn {
  core::Problem problem;
  std::uint64_t seed;
  json scenario;
  dist::FaultSchedule faults;
  double loss;
};

dist::When draw_when(core::Rng& rng) {
  dist::When w;
  if (rng.bernoulli(0.6)) {
    w.moment = static_cast<dist::Moment>(rng.below(dist::kMoments));
    w.seconds = rng.bernoulli(0.5) ? 0.0 : rng.uniform(0.0, 3.0);
  } else {
    w.seconds = rng.uniform(0.0, 8.0);
  }
  return w;
}

Drawn draw(std::uint64_t master, int trial) {
  core::Rng rng(core::derive_seed(master, {kSoakStream, static_cast<std::uint64_t>(trial)}));
  static const core::Scenario base = core::parse_scenario(core::transport_simple_json());
  core::RandomTeamOptions t;
  t.n = 3 + static_cast<int>(rng.below(6));  // 3..8 robots
  t.seed = rng.below(UINT64_MAX);
  t.cost_jitter = rng.bernoulli(0.5) ? 0.2 : 0.0;
  t.probability_jitter = t.cost_jitter;
  core::Scenario sc = core::random_team(base, t);
  sc.parameters.max_to_help = 1 + static_cast<int>(rng.below(2));
  if (rng.bernoulli(0.3)) sc.parameters.max_coalition_size = 2 + static_cast<int>(rng.below(2));
  if (rng.bernoulli(0.3)) sc.parameters.coalition_penalty = 0.05;
  const double loss = std::array{0.0, 0.0, 0.1, 0.3}[rng.below(4)];

  dist::FaultSchedule f;
  const int n = t.n;
  const int deaths = static_cast<int>(rng.below(3));
  for (int i = 0; i < deaths; ++i) {
    dist::RobotDeath d;
    d.robot = static_cast<dist::RobotId>(rng.below(static_cast<std::uint64_t>(n)));
    d.when = draw_when(rng);
    if (rng.bernoulli(0.3)) d.revive_after = rng.uniform(0.5, 4.0);
    f.deaths.push_back(d);
  }
  if (rng.bernoulli(0.4)) {
    // A sensor the robot has (every type here has comm; most have more).
    const dist::RobotId r = static_cast<dist::RobotId>(rng.below(static_cast<std::uint64_t>(n)));
    const auto& sensors = sc.robot_types[static_cast<std::size_t>(sc.team[static_cast<std::size_t>(r)].type)].sensors;
    if (!sensors.empty()) f.sensor_failures.push_back({r, sensors[rng.below(sensors.size())], draw_when(rng)});
  }
  if (rng.bernoulli(0.2)) f.burst = dist::BurstLoss{0.05, 0.3, 0.0, 0.9};
  if (rng.bernoulli(0.15)) f.partitions.push_back({{static_cast<dist::RobotId>(rng.below(static_cast<std::uint64_t>(n)))}, rng.uniform(0.0, 4.0), rng.uniform(4.5, 8.0)});
  if (rng.bernoulli(0.2)) f.base_death = draw_when(rng);
  const std::uint64_t seed = rng.below(UINT64_MAX);
  json desc{{"robots", n}, {"k", sc.parameters.max_to_help}, {"loss", loss}, {"generator_seed", t.seed},
            {"jitter", t.cost_jitter}, {"coalition_penalty", sc.parameters.coalition_penalty}};
  desc["max_coalition_size"] = sc.parameters.max_coalition_size ? json(*sc.parameters.max_coalition_size) : json(nullptr);
  return Drawn{core::Problem(std::move(sc)), seed, std::move(desc), std::move(f), loss};
}

}  // namespace

std::string SoakOptions::validate() const {
  if (count < 1 || count > 1'000'000) return "--count: " + std::to_string(count) + " is not in [1, 1000000]";
  if (first < 0 || first > 1'000'000'000) return "--first: " + std::to_string(first) + " is not in [0, 1000000000]";
  if (threads < 1 || threads > 1024) return "--threads: " + std::to_string(threads) + " is not in [1, 1024]";
  if (methods.empty()) return "--method: at least one method";
  for (const auto& m : methods) {
    const Method* x = builtin_methods().find(m);
    if (!x) return "--method: unknown method '" + m + "'";
    if (!x->simulated()) return "--method: " + m + " runs on no network (the soak needs a simulated method)";
  }
  return {};
}

json SoakSummary::to_json() const {
  json f = json::array();
  for (const SoakFailure& x : failures)
    f.push_back({{"trial", x.trial}, {"method", x.method}, {"seed", x.seed}, {"scenario", x.scenario}, {"faults", x.faults},
                 {"violations", x.violations}, {"error", x.error}});
  return {{"trials", trials}, {"runs", runs},
          {"status", {{"solved", solved}, {"partial", partial}, {"failed", failed}, {"budget_exhausted", budget_exhausted}, {"invalid", invalid}}},
          {"faults_applied", faults_applied}, {"faults_not_applied", faults_not_applied},
          {"violations", failures.size()}, {"failures", std::move(f)}};
}

SoakSummary run_soak(const SoakOptions& o) {
  if (std::string e = o.validate(); !e.empty()) throw core::InputError(e);
  struct Row {
    std::vector<Result> results;
    std::vector<SoakFailure> failures;
  };
  std::vector<Row> rows(static_cast<std::size_t>(o.count));
  auto work = [&](int i) {
    const Drawn d = draw(o.seed, o.first + i);
    Row& row = rows[static_cast<std::size_t>(i)];
    for (const std::string& id : o.methods) {
      Trial trial;
      trial.seed = d.seed;
      trial.faults = d.faults;
      trial.trace = o.trace;
      SoakFailure fail{o.first + i, id, d.seed, d.scenario, d.faults.to_json(d.problem.scenario()), {}, {}};
      try {
        Result r = run_method(*builtin_methods().find(id), d.problem, json{{"loss", d.loss}}, trial);
        if (!r.invariant_violations.empty()) {
          fail.violations = r.invariant_violations;
          row.failures.push_back(fail);
        }
        row.results.push_back(std::move(r));
      } catch (const std::exception& e) {
        fail.error = e.what();
        row.failures.push_back(fail);
      }
    }
  };
  const int threads = std::max(1, std::min({o.threads, o.count, static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))}));
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex m;
  auto loop = [&] {
    for (int i; (i = next++) < o.count;) {
      try {
        work(i);
      } catch (...) {
        std::lock_guard lock(m);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) {
    try {
      pool.emplace_back(loop);
    } catch (const std::system_error&) {
      break;  // fewer threads than asked: the results are the same
    }
  }
  loop();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);

  SoakSummary s;
  s.trials = o.count;
  for (Row& row : rows) {
    for (const Result& r : row.results) {
      ++s.runs;
      switch (r.status) {
        case Status::kSolved: ++s.solved; break;
        case Status::kPartial: ++s.partial; break;
        case Status::kFailed: ++s.failed; break;
        case Status::kBudgetExhausted: ++s.budget_exhausted; break;
        case Status::kInvalid: ++s.invalid; break;
      }
      if (const auto it = r.summary.details.find("faults"); it != r.summary.details.end()) {
        s.faults_applied += it->at("applied").size();
        s.faults_not_applied += it->at("not_applied").size();
      }
    }
    for (SoakFailure& f : row.failures) {
      if (!f.error.empty()) ++s.runs;
      s.failures.push_back(std::move(f));
    }
  }
  return s;
}

}  // namespace asymtre::compare
