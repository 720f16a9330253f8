#include "asymtre/compare/method.hpp"

#include <chrono>
#include <stdexcept>

#include "asymtre/compare/invariants.hpp"

namespace asymtre::compare {

const char* to_string(Status status) {
  switch (status) {
    case Status::kSolved:
      return "solved";
    case Status::kPartial:
      return "partial";
    case Status::kFailed:
      return "failed";
    case Status::kBudgetExhausted:
      return "budget_exhausted";
    case Status::kInvalid:
      return "invalid";
  }
  return "?";
}

const char* to_string(Termination::Kind kind) {
  switch (kind) {
    case Termination::Kind::kCompleted:
      return "completed";
    case Termination::Kind::kBudget:
      return "budget";
  }
  return "?";
}

void MethodRegistry::add(std::unique_ptr<Method> method) {
  if (!method || method->id().empty()) throw std::logic_error("MethodRegistry::add: a method needs an id");
  if (find(method->id())) throw std::logic_error("MethodRegistry::add: duplicate method \"" + method->id() + "\"");
  methods_.push_back(std::move(method));
}

const Method* MethodRegistry::find(const std::string& id) const {
  for (const auto& m : methods_)
    if (m->id() == id) return m.get();
  return nullptr;
}

std::vector<std::string> MethodRegistry::ids() const {
  std::vector<std::string> out;
  for (const auto& m : methods_) out.push_back(m->id());
  return out;
}

std::string MethodRegistry::describe() const {
  std::string out;
  for (const auto& m : methods_) {
    out += "  " + m->id() + ": " + m->description() + "\n";
    for (const auto& p : m->params().specs()) out += "      " + p.describe() + "\n";
  }
  return out;
}

namespace {

nlohmann::json robot_ids(const core::Problem& p, const std::vector<core::RobotIdx>& robots) {
  nlohmann::json out = nlohmann::json::array();
  for (core::RobotIdx r : robots)
    out.push_back(r >= 0 && r < p.size() ? nlohmann::json(p.scenario().team[static_cast<std::size_t>(r)].id) : nlohmann::json(r));
  return out;
}

nlohmann::json figures_json(const core::Problem& p, const Figures& f) {
  nlohmann::json j{{"time_to_solution", f.time_to_solution},
                   {"wall_seconds", f.wall_seconds},
                   {"cpu_seconds", f.cpu_seconds},
                   {"messages", f.messages},
                   {"bytes", f.bytes},
                   {"mean_message_size", f.messages ? static_cast<double>(f.bytes) / static_cast<double>(f.messages) : 0.0},
                   {"operations", f.operations},
                   {"by_type", f.by_type},
                   {"maintenance",
                    {{"messages", f.maintenance_messages},
                     {"bytes", f.maintenance_bytes},
                     {"operations", f.maintenance_operations},
                     {"emulated", f.maintenance_emulated}}}};
  nlohmann::json robots = nlohmann::json::array();
  for (std::size_t r = 0; r < f.robots.size(); ++r) {
    const RobotFigures& x = f.robots[r];
    robots.push_back({{"robot", r < p.scenario().team.size() ? nlohmann::json(p.scenario().team[r].id) : nlohmann::json(r)},
                      {"messages", x.messages},
                      {"bytes", x.bytes},
                      {"received", x.received},
                      {"operations", x.operations},
                      {"solved_at", x.solved_at ? nlohmann::json(*x.solved_at) : nlohmann::json(nullptr)},
                      {"believes_solved", x.believes_solved}});
  }
  j["robots"] = std::move(robots);
  return j;
}

}  // namespace

nlohmann::json Result::to_json(const core::Problem& problem) const {
  nlohmann::json stats = figures_json(problem, summary.figures);
  for (const auto& [k, v] : summary.details.items()) stats[k] = v;
  return {{"method", method},
          {"seed", seed},
          {"status", to_string(status)},
          {"reason", summary.termination.message},
          {"valid", evaluation.valid},
          {"success", evaluation.success},
          {"solved", evaluation.solved},
          {"quality", evaluation.quality},
          {"belief_mismatch", belief_mismatch()},
          {"mismatched", robot_ids(problem, mismatched)},
          {"params", params},
          {"invariant_violations", invariant_violations},
          {"stats", std::move(stats)}};
}

distributed::TraceHook trace_hook(const Trial& trial) {
  if (!trial.records) return distributed::typed_trace(trial.trace);
  if (!trial.trace) return trial.records;
  return [records = trial.records, typed = distributed::typed_trace(trial.trace)](const distributed::TraceRecord& r) {
    records(r);
    typed(r);
  };
}

Result run_method(const Method& method, const core::Problem& problem, const nlohmann::json& params, const Trial& trial) {
  const Params p = method.params().validate(params, method.id(), problem.scenario());
  Result r;
  r.method = method.id();
  r.seed = trial.seed;
  r.params = p.json();
  const auto t0 = std::chrono::steady_clock::now();
  DeathWatch watch(problem.size());
  if (method.simulated()) {
    Trial watched = trial;
    watched.records = [&watch, user = trial.records](const distributed::TraceRecord& e) {
      watch.observe(e);
      if (user) user(e);
    };
    if (trial.timeline_period > 0.0) watched.beliefs = timeline_judge(problem, trial.change, trial.timeline_period, r.timeline);
    r.summary = method.solve(problem, p, watched);
  } else {
    r.summary = method.solve(problem, p, trial);
  }
  r.summary.figures.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // The method never scores itself: its robots' beliefs are assembled and core judges, on the
  // true team at the end when the run changed it; else core judges its team solution.
  if (const std::optional<TeamReport>& team = r.summary.team) {
    TeamJudgement j = judge(problem, *team);
    r.solution = std::move(j.team.solution);
    r.evaluation = std::move(j.team.evaluation);
    r.believed_solved = std::move(j.team.believed_solved);
    r.mismatched = std::move(j.team.mismatched);
    r.waiting = std::move(j.team.waiting);
    r.summary.details["waiting"] = j.reported_waiting;
    if (j.sequential) {
      nlohmann::json& seq = r.summary.details["sequential"] = j.sequential->to_json();
      if (!team->help_durations.is_null()) seq["help_durations"] = team->help_durations;
    }
    if (j.recovery && j.recovery->fault_at) r.summary.details["recovery"] = j.recovery->to_json();
  } else {
    r.solution = r.summary.solution;
    r.evaluation = core::evaluate(problem, r.solution);
  }
  if (method.simulated()) {
    // The execution phase's end, after which no fault can be detected in time (invariants.hpp).
    std::optional<double> mission_end;
    if (p.has("execution") && p.boolean("execution") && p.has("mission_time")) mission_end = p.number("mission_time");
    r.invariant_violations = check_invariants(problem, r, mission_end);
    for (const std::string& v : watch.violations()) r.invariant_violations.push_back(v);
  }
  if (!r.evaluation.valid) r.status = Status::kInvalid;
  else if (r.summary.termination.kind == Termination::Kind::kBudget) r.status = Status::kBudgetExhausted;
  else if (r.evaluation.success) r.status = Status::kSolved;
  else if (r.evaluation.solved > 0) r.status = Status::kPartial;
  else r.status = Status::kFailed;
  return r;
}

}  // namespace asymtre::compare
