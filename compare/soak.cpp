#include "asymtre/compare/soak.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <exception>
#include <iterator>
#include <mutex>
#include <thread>

#include "asymtre/centralized/anytime_search.hpp"
#include "asymtre/compare/method.hpp"
#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/generator.hpp"
#include "asymtre/core/random.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/core/validator.hpp"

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
  json params;  // the method parameters every method of the trial gets (loss, jitter)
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

// Issue 10's draw (transport teams, loss 0/0.1/0.3, revivals after 0.5-4 s), kept as it was so
// the trials earlier regressions name are drawn as then (SoakOptions::issue10_draw).
Drawn draw_issue10(core::Rng& rng) {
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
  if (rng.bernoulli(0.15))
    f.partitions.push_back(
        {{static_cast<dist::RobotId>(rng.below(static_cast<std::uint64_t>(n)))}, rng.uniform(0.0, 4.0), rng.uniform(4.5, 8.0)});
  if (rng.bernoulli(0.2)) f.base_death = draw_when(rng);
  const std::uint64_t seed = rng.below(UINT64_MAX);
  json desc{{"family", "transport"},
            {"robots", n},
            {"k", sc.parameters.max_to_help},
            {"loss", loss},
            {"generator_seed", t.seed},
            {"jitter", t.cost_jitter},
            {"coalition_penalty", sc.parameters.coalition_penalty}};
  desc["max_coalition_size"] = sc.parameters.max_coalition_size ? json(*sc.parameters.max_coalition_size) : json(nullptr);
  return Drawn{core::Problem(std::move(sc)), seed, std::move(desc), std::move(f), json{{"loss", loss}}};
}

// The fault-free team can form a coalition: the anytime search (a small budget) finds a solution
// in which some robot receives something. Cooperation is what the protocols are for, and a random
// library often gives every robot a local solution or none at all.
bool cooperates(const core::Problem& p) {
  centralized::AnytimeSearch::Options o;
  o.termination = centralized::operation_budget(20'000);
  const auto best = centralized::AnytimeSearch::solve(p, o).best;
  for (const auto& a : best.robots)
    if (a && !a->receive.empty()) return true;
  return false;
}

// The resilience studies' loss levels (experiments/resilience_loss.json: 0-50 %), with 5 % (the
// issue's 5-20 % runs) and their mean burst lengths (resilience_burst.json: L = 1..16 messages at
// 10 % long-run loss).
constexpr std::array kLossLevels{0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5};
constexpr std::array kBurstLengths{1.0, 2.0, 4.0, 8.0, 16.0};
// Revival inside one detection timeout (the execution phase's 1.5 s by default): the team cannot
// have noticed the death, only the new incarnation tells it (paper/MODEL.md "Incarnations").
constexpr double kWithinTimeout = 1.45;

// The widened draw: a scenario family (transport teams, random task libraries, tracking teams),
// the studies' loss levels and bursts, latency jitter, deaths with revivals inside and beyond the
// detection timeout (central's base, robot 0, among the victims), sensor failures, partitions
// and base deaths.
Drawn draw_wide(core::Rng& rng, const std::vector<std::string>& families) {
  static const core::Scenario transport = core::parse_scenario(core::transport_simple_json());
  static const core::Scenario tracking = core::parse_scenario(core::tracking_json());
  const std::string& family = families[rng.below(families.size())];
  json desc{{"family", family}};
  core::Scenario sc;
  if (family == "library") {
    // A library whose robots can help each other (up to 16 draws; the last one is kept anyway).
    for (int attempt = 0; attempt < 16; ++attempt) {
      const std::uint64_t seed = rng.below(UINT64_MAX);
      sc = core::random_library(seed);
      desc["generator_seed"] = seed;
      if (cooperates(core::Problem(sc))) break;
    }
  } else {
    core::RandomTeamOptions t;
    t.n = 3 + static_cast<int>(rng.below(6));  // 3..8 robots
    t.seed = rng.below(UINT64_MAX);
    t.cost_jitter = rng.bernoulli(0.5) ? 0.2 : 0.0;
    t.probability_jitter = t.cost_jitter;
    sc = core::random_team(family == "tracking" ? tracking : transport, t);
    sc.parameters.max_to_help = 1 + static_cast<int>(rng.below(2));
    sc.parameters.max_coalition_size.reset();
    if (rng.bernoulli(family == "tracking" ? 0.7 : 0.3)) sc.parameters.max_coalition_size = 2 + static_cast<int>(rng.below(2));
    sc.parameters.coalition_penalty = rng.bernoulli(0.3) ? 0.05 : 0.0;
    desc["generator_seed"] = t.seed;
    desc["jitter"] = t.cost_jitter;
  }
  const int n = static_cast<int>(sc.team.size());
  desc["robots"] = n;
  desc["k"] = sc.parameters.max_to_help;
  desc["coalition_penalty"] = sc.parameters.coalition_penalty;
  desc["max_coalition_size"] = sc.parameters.max_coalition_size ? json(*sc.parameters.max_coalition_size) : json(nullptr);
  json params{{"loss", kLossLevels[rng.below(kLossLevels.size())]}};
  if (rng.bernoulli(0.5)) params["jitter_us"] = 2000;  // the studies' network

  auto robot = [&] { return static_cast<dist::RobotId>(rng.below(static_cast<std::uint64_t>(n))); };
  dist::FaultSchedule f;
  const int deaths = static_cast<int>(rng.below(3));
  for (int i = 0; i < deaths; ++i) {
    dist::RobotDeath d;
    d.robot = robot();
    d.when = draw_when(rng);
    const double u = rng.uniform(0.0, 1.0);
    if (u < 0.25) d.revive_after = rng.uniform(0.01, kWithinTimeout);
    else if (u < 0.45) d.revive_after = rng.uniform(1.6, 4.0);
    f.deaths.push_back(d);
  }
  if (rng.bernoulli(0.25)) {
    // Central's base (robot 0) dies at a protocol moment and is back before anyone can notice.
    dist::RobotDeath d{0,
                       dist::When{static_cast<dist::Moment>(rng.below(dist::kMoments)), rng.bernoulli(0.5) ? 0.0 : rng.uniform(0.0, 2.0)},
                       rng.uniform(0.01, kWithinTimeout)};
    f.deaths.push_back(d);
  }
  if (rng.bernoulli(0.4)) {
    const dist::RobotId r = robot();
    const auto& sensors = sc.robot_types[static_cast<std::size_t>(sc.team[static_cast<std::size_t>(r)].type)].sensors;
    if (!sensors.empty()) f.sensor_failures.push_back({r, sensors[rng.below(sensors.size())], draw_when(rng)});
  }
  if (rng.bernoulli(0.2)) {
    const double leave = 1.0 / kBurstLengths[rng.below(kBurstLengths.size())];
    f.burst = dist::BurstLoss{leave / 9.0, leave, 0.0, 1.0};
  }
  if (rng.bernoulli(0.15)) f.partitions.push_back({{robot()}, rng.uniform(0.0, 4.0), rng.uniform(4.5, 8.0)});
  if (rng.bernoulli(0.15)) f.base_death = draw_when(rng);
  const std::uint64_t seed = rng.below(UINT64_MAX);
  desc["loss"] = params["loss"];
  return Drawn{core::Problem(std::move(sc)), seed, std::move(desc), std::move(f), std::move(params)};
}

Drawn draw(const SoakOptions& o, int trial) {
  core::Rng rng(core::derive_seed(o.seed, {kSoakStream, static_cast<std::uint64_t>(trial)}));
  return o.issue10_draw ? draw_issue10(rng) : draw_wide(rng, o.families);
}

}  // namespace

std::string shell_word(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.,:/=@+") == std::string::npos)
    return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

namespace {
// What a failure of `method` on drawn trial `trial` reports: the trial, and the commands that run it
// again (the soak's, and `asymtre solve` on the drawn scenario, which the record carries).
SoakFailure record(const SoakOptions& o, const Drawn& d, int trial, const std::string& method) {
  SoakFailure f{trial, method, d.seed, d.scenario, d.faults.to_json(d.problem.scenario()), {}, {}, d.params, {}, {}, {}};
  f.command = "asymtre soak --seed " + std::to_string(o.seed) + " --first " + std::to_string(trial) + " --count 1 --method " +
              shell_word(method) + (o.issue10_draw ? " --issue10-draw" : "");
  if (!o.issue10_draw && o.families != SoakOptions{}.families)
    for (const std::string& fam : o.families) f.command += " --family " + shell_word(fam);
  f.solve = "asymtre solve SCENARIO.json --method " + shell_word(method) + " --seed " + std::to_string(d.seed);
  for (const auto& [key, value] : d.params.items()) f.solve += " --param " + shell_word(key + "=" + value.dump());
  f.solve += " --faults <(echo " + shell_word(f.faults.dump()) + ")";
  f.scenario_json = core::to_json(d.problem.scenario());
  return f;
}
}  // namespace

SoakFailure describe_trial(const SoakOptions& o, int trial, const std::string& method) { return record(o, draw(o, trial), trial, method); }

std::string SoakOptions::validate() const {
  if (count < 1 || count > 1'000'000) return "--count: " + std::to_string(count) + " is not in [1, 1000000]";
  if (first < 0 || first > 1'000'000'000) return "--first: " + std::to_string(first) + " is not in [0, 1000000000]";
  if (threads < 1 || threads > 1024) return "--threads: " + std::to_string(threads) + " is not in [1, 1024]";
  if (methods.empty()) return "--method: at least one method";
  if (families.empty()) return "--family: at least one scenario family";
  for (const auto& f : families)
    if (f != "transport" && f != "library" && f != "tracking")
      return "--family: unknown scenario family '" + f + "' (transport, library, tracking)";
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
    f.push_back({{"trial", x.trial},
                 {"method", x.method},
                 {"seed", x.seed},
                 {"scenario", x.scenario},
                 {"params", x.params},
                 {"faults", x.faults},
                 {"violations", x.violations},
                 {"error", x.error},
                 {"command", x.command},
                 {"solve", x.solve},
                 {"scenario_json", x.scenario_json}});
  return {{"trials", trials},
          {"runs", runs},
          {"status",
           {{"solved", solved}, {"partial", partial}, {"failed", failed}, {"budget_exhausted", budget_exhausted}, {"invalid", invalid}}},
          {"faults_applied", faults_applied},
          {"faults_not_applied", faults_not_applied},
          {"violations", violations},
          {"failures_kept", failures.size()},
          {"failures", std::move(f)}};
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
    const Drawn d = draw(o, o.first + i);
    SoakSummary t;
    std::vector<SoakFailure> failures;  // in method order; the record is built for failures only
    for (const std::string& id : o.methods) {
      Trial trial;
      trial.seed = d.seed;
      trial.faults = d.faults;
      trial.trace = o.trace;
      ++t.runs;
      try {
        const Result r = run_method(*builtin_methods().find(id), d.problem, d.params, trial);
        switch (r.status) {
          case Status::kSolved:
            ++t.solved;
            break;
          case Status::kPartial:
            ++t.partial;
            break;
          case Status::kFailed:
            ++t.failed;
            break;
          case Status::kBudgetExhausted:
            ++t.budget_exhausted;
            break;
          case Status::kInvalid:
            ++t.invalid;
            break;
        }
        if (const auto it = r.summary.details.find("faults"); it != r.summary.details.end()) {
          t.faults_applied += it->at("applied").size();
          t.faults_not_applied += it->at("not_applied").size();
        }
        if (!r.invariant_violations.empty()) {
          failures.push_back(record(o, d, o.first + i, id));
          failures.back().violations = r.invariant_violations;
        }
      } catch (const std::exception& e) {
        failures.push_back(record(o, d, o.first + i, id));
        failures.back().error = e.what();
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
    // One trial's failures go in together, after every kept one of a lower trial, and the list is
    // cut to the cap: the kept failures are the same whichever thread finished first.
    const auto at = std::upper_bound(s.failures.begin(), s.failures.end(), o.first + i,
                                     [](int trial, const SoakFailure& x) { return trial < x.trial; });
    s.failures.insert(at, std::make_move_iterator(failures.begin()), std::make_move_iterator(failures.end()));
    if (s.failures.size() > kSoakFailuresKept) s.failures.resize(kSoakFailuresKept);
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
