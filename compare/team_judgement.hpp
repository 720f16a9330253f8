// The judgement at the method boundary (DESIGN §4a). A simulated method delivers what its robots
// reported — each robot's final belief, and what the world did to the team (a team change, the
// faults applied) — and this is where the team solution is assembled from those beliefs and core
// judges it, the same way for every protocol. Nothing is repaired before judgement. The
// distributed layer never judges: its runners return beliefs, its sampler hands belief snapshots
// to an observer (distributed/timeline.hpp), and timeline_judge() here judges them.
//
// Assembly rules (assemble_team):
//  - a robot that is dead or absent at the end reports nothing (nullopt) and is failed;
//  - a received item arrives only when its provider is alive, believes it provides that item
//    to that receiver, and can produce it given what it itself runs in the assembled solution
//    (a provider whose own solution did not come together provides only what it derives
//    locally, DESIGN §2). A receiver whose items do not all arrive is failed; this propagates
//    down relay chains (information physically stops flowing), not by asking the validator;
//  - a robot whose own assignment is not one of its potential solutions on the true team (it
//    lost a sensor it relies on) is failed;
//  - belief_mismatch: robots that believe they are solved but are failed in the assembly.
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "asymtre/core/problem.hpp"
#include "asymtre/core/solution.hpp"
#include "asymtre/core/validator.hpp"
#include "asymtre/distributed/asymtre_d.hpp"
#include "asymtre/distributed/belief.hpp"
#include "asymtre/distributed/central_protocol.hpp"
#include "asymtre/distributed/faults.hpp"
#include "asymtre/distributed/timeline.hpp"

namespace asymtre::compare {

using Beliefs = std::vector<std::optional<distributed::Belief>>;

struct TeamAssembly {
  core::TeamSolution solution;
  core::Evaluation evaluation;                  // core::evaluate(truth, solution)
  std::vector<core::RobotIdx> believed_solved;  // robots reporting a solution
  std::vector<core::RobotIdx> mismatched;       // believed solved, failed in the assembly
  std::vector<core::RobotIdx> waiting;          // reported waiting (Belief::waiting)
  int belief_mismatch() const { return static_cast<int>(mismatched.size()); }
};

// `beliefs[r]`: robot r's final report, nullopt when it is dead or absent. Size = truth.size().
TeamAssembly assemble_team(const core::Problem& truth, const Beliefs& beliefs);

// The beliefs assembled and judged on the true team at the end of a run: the sensors lost (the
// team change's and the applied faults') gone, a robot that left out; indices stay the team's.
// Without either, assemble_team(problem, beliefs) itself.
TeamAssembly judge_team(const core::Problem& problem, const Beliefs& beliefs, const std::optional<distributed::TeamChange>& change,
                        const std::vector<distributed::AppliedFault>& faults);

// What a simulated run delivers for judgement (built from a protocol's result by team_report()).
struct TeamReport {
  Beliefs beliefs;                                // each robot's final report
  std::optional<distributed::TeamChange> change;  // the team change applied during the run
  std::vector<distributed::AppliedFault> faults;  // the faults the world applied
  // Sequential help: the beliefs just before each round of releases. The team solution is then
  // the first wave's, assembled on the team as deployed.
  struct Wave {
    double time = 0.0;
    Beliefs beliefs;
  };
  std::vector<Wave> waves;
  nlohmann::json help_durations;  // sequential help: where a help's duration came from (stats.sequential)
  // Alive robots that hold no plan and reported no failure: waiting, whatever they believe.
  std::vector<core::RobotIdx> holding_nothing;
  // Recovery figures are judged from the first fault (virtual seconds) when set: the survivors
  // (alive and still in the team at the end, `in_team`) and when each last became solved.
  std::optional<double> recovery_from;
  std::vector<char> in_team;
  std::vector<std::optional<double>> solved_at;
};
TeamReport team_report(const distributed::NegotiationResult& result);
TeamReport team_report(const distributed::PlanningResult& result);

struct TeamJudgement {
  TeamAssembly team;                             // waiting: the reported waits, then the robots holding nothing
  std::vector<core::RobotIdx> reported_waiting;  // Belief::waiting alone
  struct Wave {
    double time = 0.0;
    core::TeamSolution solution;
    core::Evaluation evaluation;
  };
  struct Sequential {
    std::vector<Wave> waves;
    std::vector<std::pair<int, double>> solved_later;  // robot, virtual seconds
    bool all_served = false;                           // every robot solved in some wave
    bool all_valid = false;                            // every wave passes the validator
    nlohmann::json to_json() const;                    // {waves: [{time, valid, solved, quality}], solved_later, all_served, all_valid}
  };
  std::optional<Sequential> sequential;
  struct Recovery {                  // judged when the report has in_team or recovery_from
    std::optional<double> fault_at;  // recovery_from
    int survivors = 0, survivors_solved = 0;
    // From the fault to the last survivor's (re)solution when every survivor is solved.
    std::optional<double> recovery_time;
    nlohmann::json to_json() const;  // {fault_at, survivors, survivors_solved, recovery_time}; stats.recovery when fault_at
  };
  std::optional<Recovery> recovery;
};
TeamJudgement judge(const core::Problem& problem, const TeamReport& report);

// How many live robots believe they are solved and how many are, sampled during a run, so that
// recovery after a fault is read from the run itself (fault -> all survivors solved again).
struct TimelineSample {
  double at = 0.0;         // virtual seconds
  int live = 0;            // robots alive and still in the team
  int believe_solved = 0;  // of those, robots that believe they are solved
  int solved = 0;          // of those, robots solved in the assembled team solution
  friend bool operator==(const TimelineSample&, const TimelineSample&) = default;
};

struct BeliefTimeline {
  double period = 0.0;  // 0: not sampled
  std::vector<TimelineSample> samples;

  bool empty() const { return samples.empty(); }
  // The first sample at or after `from` at which every live robot is solved (live > 0).
  std::optional<double> all_solved_from(double from) const;
  // The time of the last sample at or after `from` whose (live, solved) differs from the
  // sample before it: after it nothing changes any more (`from` when nothing changes).
  std::optional<double> settled_after(double from) const;
  // {"period", "samples": [[at, live, believe_solved, solved], ...]}
  nlohmann::json to_json() const;
};

// The observer (SimulatorOptions::on_beliefs) that judges every snapshot with judge_team() on the
// true team at that moment (robots dead by then report nothing; sensors failed by then are gone;
// `change` counts from its time on) into `out`, sampled every `period` seconds. `problem` and
// `out` must outlive the run.
distributed::BeliefObserver timeline_judge(const core::Problem& problem, std::optional<distributed::TeamChange> change, double period,
                                           BeliefTimeline& out);

}  // namespace asymtre::compare
