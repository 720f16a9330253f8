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
          {"violations", violations}, {"failures_kept", failures.size()}, {"failures", std::move(f)}};
}

SoakSummary run_soak(const SoakOptions& o) {
  if (std::string e = o.validate(); !e.empty()) throw core::InputError(e);
  SoakSummary s;
  s.trials = o.count;
  std::mutex m;  // guards s, done, error
  int done = 0;
  std::exception_ptr error;

  // One trial's runs, folded into the summary as soon as the trial ends.
  auto work = [&](int i) {
    const Drawn d = draw(o.seed, o.first + i);
    SoakSummary t;
    std::vector<std::pair<std::size_t, SoakFailure>> failures;  // (method index, failure)
    for (std::size_t mi = 0; mi < o.methods.size(); ++mi) {
      const std::string& id = o.methods[mi];
      Trial trial;
      trial.seed = d.seed;
      trial.faults = d.faults;
      trial.trace = o.trace;
      SoakFailure fail{o.first + i, id, d.seed, d.scenario, d.faults.to_json(d.problem.scenario()), {}, {}};
      ++t.runs;
      try {
        const Result r = run_method(*builtin_methods().find(id), d.problem, json{{"loss", d.loss}}, trial);
        switch (r.status) {
          case Status::kSolved: ++t.solved; break;
          case Status::kPartial: ++t.partial; break;
          case Status::kFailed: ++t.failed; break;
          case Status::kBudgetExhausted: ++t.budget_exhausted; break;
          case Status::kInvalid: ++t.invalid; break;
        }
        if (const auto it = r.summary.details.find("faults"); it != r.summary.details.end()) {
          t.faults_applied += it->at("applied").size();
          t.faults_not_applied += it->at("not_applied").size();
        }
        if (!r.invariant_violations.empty()) {
          fail.violations = r.invariant_violations;
          failures.emplace_back(mi, std::move(fail));
        }
      } catch (const std::exception& e) {
        fail.error = e.what();
        failures.emplace_back(mi, std::move(fail));
      }
    }
    std::lock_guard lock(m);
    s.runs += t.runs;
    s.solved += t.solved;
    s.partial += t.partial;
    s.failed += t.failed;
    s.budget_exhausted += t.budget_exhausted;
    s.invalid += t.invalid;
    s.faults_applied += t.faults_applied;
    s.faults_not_applied += t.faults_not_applied;
    s.violations += failures.size();
    // Kept sorted by (trial, method index) and cut to the cap, so the kept failures are the same
    // whichever thread finished first.
    for (auto& [mi, f] : failures) {
      const auto key = std::pair{f.trial, mi};
      auto it = std::upper_bound(s.failures.begin(), s.failures.end(), key, [&](const auto& k, const SoakFailure& x) {
        const auto xi = static_cast<std::size_t>(std::find(o.methods.begin(), o.methods.end(), x.method) - o.methods.begin());
        return k < std::pair{x.trial, xi};
      });
      if (static_cast<std::size_t>(it - s.failures.begin()) >= kSoakFailuresKept) continue;
      s.failures.insert(it, std::move(f));
      if (s.failures.size() > kSoakFailuresKept) s.failures.pop_back();
    }
    ++done;
    if (o.progress) o.progress(done, o.count);
  };

  const int threads = std::max(1, std::min({o.threads, o.count, static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))}));
  std::atomic<int> next{0};
  auto loop = [&] {
    for (int i; (i = next++) < o.count;) {
      try {
        work(i);
      } catch (...) {
        std::lock_guard lock(m);
        if (!error) error = std::current_exception();
        next = o.count;  // stop handing out trials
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
  return s;
}

}  // namespace asymtre::compare
