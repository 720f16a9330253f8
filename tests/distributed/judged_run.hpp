// The protocol runners deliver beliefs and the method boundary judges them
// (compare/team_judgement.hpp). These wrappers run a protocol and judge its result the same way,
// so a protocol test reads the judged team solution beside the protocol's own figures.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "asymtre/compare/team_judgement.hpp"
#include "asymtre/distributed/asymtre_d.hpp"
#include "asymtre/distributed/central_protocol.hpp"
#include "asymtre/distributed/replicated_protocol.hpp"

namespace asymtre::distributed {

// What the boundary judges from a run, in the names the protocol results once carried.
struct Judged {
  core::TeamSolution solution;
  core::Evaluation evaluation;
  std::vector<int> believed_solved, waiting, mismatched;  // waiting: Belief::waiting reports
  int belief_mismatch = 0;
  compare::BeliefTimeline timeline;  // judged samples when SimulatorOptions::timeline_period > 0

  void take(compare::TeamJudgement j) {
    solution = std::move(j.team.solution);
    evaluation = std::move(j.team.evaluation);
    believed_solved = std::move(j.team.believed_solved);
    mismatched = std::move(j.team.mismatched);
    waiting = std::move(j.reported_waiting);
    belief_mismatch = static_cast<int>(mismatched.size());
  }
};

struct JudgedNegotiation : NegotiationResult, Judged {
  std::optional<compare::TeamJudgement::Sequential> sequential;  // the waves judged (hides the beliefs)
  int survivors = 0, survivors_solved = 0;
  std::optional<double> recovery_time;
};

struct JudgedPlanning : PlanningResult, Judged {};

namespace judged_detail {

// The simulator options with the boundary's timeline judge installed; `out` must outlive the run.
inline SimulatorOptions sampled(const core::Problem& p, SimulatorOptions so, const std::optional<TeamChange>& change,
                                compare::BeliefTimeline& out) {
  if (so.timeline_period > 0.0) so.on_beliefs = compare::timeline_judge(p, change, so.timeline_period, out);
  return so;
}

inline JudgedNegotiation judged(const core::Problem& p, NegotiationResult r, compare::BeliefTimeline timeline) {
  JudgedNegotiation out;
  static_cast<NegotiationResult&>(out) = std::move(r);
  compare::TeamJudgement j = compare::judge(p, compare::team_report(static_cast<const NegotiationResult&>(out)));
  out.sequential = j.sequential;
  if (j.recovery) {
    out.survivors = j.recovery->survivors;
    out.survivors_solved = j.recovery->survivors_solved;
    out.recovery_time = j.recovery->recovery_time;
  }
  out.take(std::move(j));
  out.timeline = std::move(timeline);
  return out;
}

inline JudgedPlanning judged(const core::Problem& p, PlanningResult r, compare::BeliefTimeline timeline) {
  JudgedPlanning out;
  static_cast<PlanningResult&>(out) = std::move(r);
  out.take(compare::judge(p, compare::team_report(static_cast<const PlanningResult&>(out))));
  out.timeline = std::move(timeline);
  return out;
}

}  // namespace judged_detail

inline JudgedNegotiation judged_asymtre_d(const core::Problem& p, const AsymtreDOptions& o, const SimulatorOptions& so,
                                          const StartOrder& order = {}, const TraceHook& trace = nullptr) {
  compare::BeliefTimeline t;
  NegotiationResult r = run_asymtre_d(p, o, judged_detail::sampled(p, so, std::nullopt, t), order, trace);
  return judged_detail::judged(p, std::move(r), std::move(t));
}
inline JudgedNegotiation judged_asymtre_d(const core::Problem& p, const AsymtreDOptions& o, const SimulatorOptions& so,
                                          const StartOrder& order, TraceSink* trace) {
  compare::BeliefTimeline t;
  NegotiationResult r = run_asymtre_d(p, o, judged_detail::sampled(p, so, std::nullopt, t), order, trace);
  return judged_detail::judged(p, std::move(r), std::move(t));
}
inline JudgedNegotiation judged_asymtre_d(const core::Problem& p, const AsymtreDOptions& o, const SimulatorOptions& so,
                                          const StartOrder& order, const std::optional<TeamChange>& change, const TraceHook& trace) {
  compare::BeliefTimeline t;
  NegotiationResult r = run_asymtre_d(p, o, judged_detail::sampled(p, so, change, t), order, change, trace);
  return judged_detail::judged(p, std::move(r), std::move(t));
}

inline JudgedPlanning judged_central(const core::Problem& p, const CentralOptions& o, const SimulatorOptions& so,
                                     const TraceHook& trace = nullptr) {
  compare::BeliefTimeline t;
  PlanningResult r = run_central(p, o, judged_detail::sampled(p, so, o.change, t), trace);
  return judged_detail::judged(p, std::move(r), std::move(t));
}

inline JudgedPlanning judged_replicated(const core::Problem& p, const ReplicatedOptions& o, const SimulatorOptions& so,
                                        const TraceHook& trace = nullptr) {
  compare::BeliefTimeline t;
  PlanningResult r = run_replicated(p, o, judged_detail::sampled(p, so, o.change, t), trace);
  return judged_detail::judged(p, std::move(r), std::move(t));
}

}  // namespace asymtre::distributed
