// The one trial runner (DESIGN §4 "One harness"): trial `index` of an experiment spec — its point,
// method and seed — run through a method registry and judged into one TrialRow
// (compare/trial_row.hpp). Every study, Table V included, runs its trials through run_trial;
// experiments/experiment_runner.hpp adds the result directory (resume, shards, durable writes).
//
// What a seed draws (each from its own stream of the trial seed, core::derive_seed): a random
// team ("team"), the start order ("ordr"), the network's start offsets and jitter (the
// simulator), a "random" robot of a death and the robot of a team change ("fault").
//
// Faults-axis values may carry, besides {"name", "faults"}: "loss" (the per-receiver loss of the
// trials at that value) and "change": {"kind": "sensor_loss" | "join" | "leave", "at": seconds}
// (a team change mid-run, of a robot drawn per seed, robot 0 excepted: central's base). A death
// in a schedule may name "robot": "random".
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "asymtre/compare/experiment_spec.hpp"
#include "asymtre/compare/method.hpp"
#include "asymtre/compare/trial_row.hpp"

namespace asymtre::compare {

inline constexpr std::uint64_t kFaultStream = 0x6661756c74;  // "fault"

// FNV-1a of the spec as written and the loaded base scenario: the identity of a result set.
std::string spec_hash(const ExperimentSpec& spec);

// Throws core::InputError for a parameter only the trial's team can reject (an unknown robot).
TrialRow run_trial(const ExperimentSpec& spec, std::size_t index, const MethodRegistry& registry = builtin_methods());

// A faults JSON object with every death's "robot": "random" replaced by a robot of `scenario`
// drawn from `seed`'s fault stream (the spec parser checks schedules with seed 0).
nlohmann::json draw_random_robots(const nlohmann::json& faults, const core::Scenario& scenario, std::uint64_t seed);

// The team change of a faults-axis value's "change" (nullopt without one), its robot drawn
// from `seed`'s fault stream. Throws core::InputError naming `path` for a bad value.
std::optional<distributed::TeamChange> draw_team_change(const nlohmann::json& change, const core::Scenario& scenario, std::uint64_t seed,
                                                        const std::string& path);

}  // namespace asymtre::compare
