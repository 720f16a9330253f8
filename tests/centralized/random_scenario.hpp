// Random scenarios with random type libraries, for property tests and benchmarks (and any other
// suite that wants small random instances: include this header, it only needs asymtre::core).
// Everything is drawn from core::Rng seeded by the caller, so a seed names an instance.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "asymtre/core/builder.hpp"
#include "asymtre/core/model.hpp"
#include "asymtre/core/problem.hpp"
#include "asymtre/core/random.hpp"

namespace asymtre::centralized::testing {

struct RandomScenarioOptions {
  int min_robots = 2, max_robots = 7;
  int min_info = 2, max_info = 5;        // information types besides the MS output
  double relational_probability = 0.35;  // each information type
  int max_sensors = 3;                   // besides "comm"
  int min_ps = 2, max_ps = 6;
  int max_cs = 2;
  int min_types = 1, max_types = 4;
  double override_probability = 0.15;    // per robot: override one schema (a class of its own)
};

inline std::string pick_name(const char* prefix, std::uint64_t i) { return prefix + std::to_string(i); }

// A scenario that also satisfies Table I (only the MS produces "done", which feeds nothing).
inline core::Scenario random_scenario(std::uint64_t seed, const RandomScenarioOptions& o = {}) {
  core::Rng rng(seed);
  auto between = [&](int lo, int hi) { return lo + static_cast<int>(rng.below(static_cast<std::uint64_t>(hi - lo + 1))); };
  const double costs[] = {0.0, 1.0, 2.0, 3.0};
  const double probs[] = {0.5, 0.7, 0.9, 1.0};
  auto cost = [&] { return costs[rng.below(4)]; };
  auto prob = [&] { return probs[rng.below(4)]; };

  core::ScenarioBuilder b("random-" + std::to_string(seed));
  const int infos = between(o.min_info, o.max_info);
  std::vector<std::string> info;
  for (int i = 0; i < infos; ++i) {
    info.push_back(pick_name("F", static_cast<std::uint64_t>(i)));
    b.info(info.back(), rng.bernoulli(o.relational_probability));
  }
  b.info("done");
  const int sensors = between(1, o.max_sensors);
  std::vector<std::string> sensor;
  for (int i = 0; i < sensors; ++i) sensor.push_back(pick_name("E", static_cast<std::uint64_t>(i)));
  auto some_infos = [&](int lo, int hi) {
    std::vector<std::string> out;
    const int count = between(lo, hi);
    for (int i = 0; i < count; ++i) {
      const std::string& x = info[rng.below(info.size())];
      if (std::find(out.begin(), out.end(), x) == out.end()) out.push_back(x);
    }
    return out;
  };

  // The MS inputs first: transfers and PS outputs are biased towards what is needed, so that
  // robots lacking sensors can be completed by others (cooperation is the interesting case).
  std::vector<std::vector<std::string>> ms_inputs;
  const int ms_alts = rng.bernoulli(0.3) ? 2 : 1;
  for (int a = 0; a < ms_alts; ++a) {
    auto alt = some_infos(1, 2);
    if (std::find(ms_inputs.begin(), ms_inputs.end(), alt) == ms_inputs.end()) ms_inputs.push_back(std::move(alt));
  }
  std::vector<std::string> needed;
  for (const auto& alt : ms_inputs) needed.insert(needed.end(), alt.begin(), alt.end());
  auto wanted = [&] { return rng.bernoulli(0.6) ? needed[rng.below(needed.size())] : info[rng.below(info.size())]; };

  std::vector<std::string> ps_names, cs_names;
  const int ps = between(o.min_ps, o.max_ps);
  for (int i = 0; i < ps; ++i) {
    std::vector<std::string> ss;
    if (rng.bernoulli(0.8)) ss.push_back(sensor[rng.below(sensor.size())]);
    std::vector<std::vector<std::string>> inputs;
    const int alts = rng.bernoulli(0.3) ? 2 : 1;
    for (int a = 0; a < alts; ++a) {
      auto alt = rng.bernoulli(0.5) ? std::vector<std::string>{} : some_infos(1, 2);
      if (std::find(inputs.begin(), inputs.end(), alt) == inputs.end()) inputs.push_back(std::move(alt));
    }
    const std::string out = wanted();
    for (auto& alt : inputs) alt.erase(std::remove(alt.begin(), alt.end(), out), alt.end());
    std::sort(inputs.begin(), inputs.end());
    inputs.erase(std::unique(inputs.begin(), inputs.end()), inputs.end());
    ps_names.push_back(pick_name("PS", static_cast<std::uint64_t>(i)));
    b.ps(ps_names.back(), ss, inputs, {out}, cost(), prob());
  }
  const int cs = between(1, o.max_cs);
  for (int i = 0; i < cs; ++i) {
    std::vector<std::pair<std::string, std::string>> tr;
    const int count = between(1, 2);
    for (int t = 0; t < count; ++t) {
      const std::string received = wanted();
      const std::string sent = rng.bernoulli(0.4) ? received : info[rng.below(info.size())];
      bool dup = false;
      for (const auto& [s0, r0] : tr) dup = dup || s0 == sent;
      if (!dup) tr.emplace_back(sent, received);
    }
    cs_names.push_back(pick_name("CS", static_cast<std::uint64_t>(i)));
    b.cs(cs_names.back(), {"comm"}, tr, cost(), prob());
  }
  b.ms("MS0", {}, ms_inputs, {"done"}, cost(), prob());

  const int types = between(o.min_types, o.max_types);
  std::vector<std::string> type_names;
  std::vector<std::vector<std::string>> type_schemas;
  for (int t = 0; t < types; ++t) {
    std::vector<std::string> ss;
    for (const auto& e : sensor)
      if (rng.bernoulli(0.4)) ss.push_back(e);
    if (rng.bernoulli(0.9)) ss.push_back("comm");
    std::vector<std::string> schemas{"MS0"};
    for (const auto& p : ps_names)
      if (rng.bernoulli(0.55)) schemas.push_back(p);
    for (const auto& c : cs_names)
      if (rng.bernoulli(0.8)) schemas.push_back(c);
    type_names.push_back(pick_name("T", static_cast<std::uint64_t>(t)));
    type_schemas.push_back(schemas);
    b.type(type_names.back(), ss, schemas);
  }
  const int n = between(o.min_robots, o.max_robots);
  for (int r = 0; r < n; ++r) {
    const std::size_t t = rng.below(type_names.size());
    const std::string id = pick_name("r", static_cast<std::uint64_t>(r + 1));
    b.robot(id, type_names[t]);
    if (rng.bernoulli(o.override_probability)) {
      const auto& sch = type_schemas[t];
      b.override_schema(id, sch[rng.below(sch.size())], cost(), prob());
    }
  }
  b.task({"MS0"});

  core::Parameters p;
  const double ws[] = {0.3, 0.5, 0.7, 0.9};
  p.w = ws[rng.below(4)];
  const int ks[] = {0, 1, 1, 2, 2, 3};
  p.max_to_help = ks[rng.below(6)];
  const std::uint64_t cap = rng.below(3);
  if (cap > 0) p.max_coalition_size = static_cast<int>(cap) + 1;  // 2 or 3
  const double penalties[] = {0.0, 0.05, 0.2};
  p.coalition_penalty = penalties[rng.below(3)];
  b.parameters(p);
  return b.build();
}

// Size of the brute-force space (choice vectors, ignoring provider combinations), capped.
inline double choice_space(const core::Problem& p) {
  double total = 1.0;
  for (core::RobotIdx r = 0; r < p.size(); ++r) total *= 1.0 + static_cast<double>(p.potential(r).size());
  return total;
}

// Whether some robot has a solution with received items (the interesting case).
inline bool needs_cooperation(const core::Problem& p) {
  for (core::RobotIdx r = 0; r < p.size(); ++r)
    for (const auto& s : p.potential(r))
      if (!s.local() && !p.self_sufficient(r)) return true;
  return false;
}

}  // namespace asymtre::centralized::testing
