// Table V row 3, "centralized ASyMTRe on every robot": every robot broadcasts its capability
// under the retransmission policy (retransmission.hpp; default: once, unacknowledged, so under
// loss views can differ; acknowledged: every robot of the roster answers with a CapabilityAck
// and the broadcast is resent until all have, or the count runs out) and plans on what it knows — as soon as it knows the whole roster, or
// `collect_window` after its start — with the same anytime search as `central`, each robot
// paying the search's operations in virtual time. A capability that changes a robot's
// knowledge after it planned makes it re-plan.
//
// Disagreement: after the run the robots' team solutions are compared (PlanningResult's
// agreement / distinct_solutions / disagreeing_robots); the team solution is assembled from
// the robots' beliefs (belief.hpp): a received item counts only when the provider's own plan
// has it too. Every robot is an actor (robot_knowledge.hpp) and searches on its own.
//
// Optional consistency round (`consistency_rounds` > 0): from the end of the collect window,
// every robot broadcasts a digest of its knowledge base (capwire::Digest) `consistency_rounds`
// times, `digest_interval` apart; a robot that sees a digest with capabilities it lacks (or
// holds older) requests them from that robot (CapabilityRequest), which answers with the
// capabilities (forwarded). Robots plan after the last round; messages of the round are counted
// as consistency cost.
//
// Execution phase (`execution.enabled`, execution.hpp): every robot broadcasts a
// Heartbeat every `execution.period` until the mission ends and watches every robot it has
// heard from; one silent for `execution.detection_timeout` is removed from what it plans with
// and the robot re-plans locally (deterministic in what it knows, so survivors that detected the
// same deaths agree); a robot heard again is taken back. Until its new plan is ready, a robot
// that depends on a silent robot reports an explicit failure. Sensor failures
// (Agent::on_sensor_failure) re-broadcast the capability. The heartbeat carries a digest of the
// robot's knowledge; a robot hearing a different one sends its Digest and the consistency
// exchange below repairs the views (counted as consistency traffic). Moments: kFirstReply when it first
// broadcasts its capability, kConfirmed when it first holds a plan, kExecuting right after.
//
// Team changes: the changed robot broadcasts its new capability; a robot receiving a
// capability of a robot it did not know (a joiner) answers with its own, so the joiner learns
// the team; every robot re-plans.
#pragma once

#include <string>

#include "asymtre/distributed/central_protocol.hpp"

namespace asymtre::distributed {

struct ReplicatedOptions {
  double seconds_per_operation = kDefaultSecondsPerOperation;
  centralized::AnytimeSearch::Options search = CentralOptions::default_search();
  double collect_window = 1.0;                                                       // s
  RetransmissionPolicy retransmission = RetransmissionPolicy::replicated_default();  // capability broadcasts
  ExecutionOptions execution;     // heartbeats, detection and the mission end (off by default)
  int consistency_rounds = 0;     // 0 = no consistency round
  double digest_interval = 0.05;  // s
  std::optional<TeamChange> change;

  std::string validate() const;  // empty when valid
};

// One robot of the protocol, built only from what it knows (see make_central_robot).
// `joins_late`: it is deployed after the others (a joiner waits for the team to answer).
// `memo` (optional, must outlive the agent): a plan cache shared by the robots of one host,
// given only where Runtime::compute charges the modelled cost (Host::charges_modelled_cost: the
// simulator). The search is a pure function of the knowledge base, so a robot that finds the
// plan another robot already computed for the same knowledge gets the same plan and is charged
// the same operations in virtual time: only the simulator's own CPU is saved (n robots
// searching the same view cost one search, not n). On a real runtime the charge is the real
// elapsed time, which a shared memo would make free for all but the first: nullptr, and the
// robot keeps a memo of its own (same plans; paper/MODEL.md "The runtime interface").
std::unique_ptr<PlanningAgent> make_replicated_robot(const RobotKnowledge& knowledge, const ReplicatedOptions& options, int roster,
                                                     bool joins_late, Time change_at, NodeStats& stats, PlanCache* memo = nullptr);

// Throws std::invalid_argument for invalid options.
PlanningResult run_replicated(const core::Problem& problem, const ReplicatedOptions& options, const SimulatorOptions& sim,
                              const TraceHook& trace = nullptr);

}  // namespace asymtre::distributed
