// Implementation details shared by the central and replicated protocols (not installed): the
// counted send, a planning node's private search, the belief a held plan gives, the result
// filled from the robots' reports, and the one runner both protocols use.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "asymtre/distributed/belief.hpp"
#include "asymtre/distributed/central_protocol.hpp"

namespace asymtre::distributed::planning {

// Counts one encoded message on `stats` (maintenance when sent at or after `change_at`, in
// mission time) and hands it to the runtime (to = kBroadcast broadcasts).
void send_counted(Runtime& rt, RobotId to, const capwire::Message& m, NodeStats& stats, Time change_at);
Time change_time(const std::optional<TeamChange>& change);

// Counts one search on the node's figures (maintenance when it started at or after the change,
// `started` in mission time) and returns its modelled cost, its operations at
// `seconds_per_operation` each: what the node hands to Runtime::compute.
Time tally_search(NodeStats& stats, const PlanOutcome& outcome, Time started, Time change_at, double seconds_per_operation);

// What robot `self` believes when it holds team plan `plan` (team indices).
Belief belief_from_plan(const core::TeamSolution& plan, RobotId self);

// The capability after a change the robot itself experiences (its sensor fails, it leaves).
capwire::Capability changed_capability(const capwire::Capability& c, const TeamChange& change);

// The first robot of `silent` that `self` depends on in `plan`, directly or through a relay
// (kBroadcast: none).
RobotId relies_on(const core::TeamSolution& plan, RobotId self, const std::set<RobotId>& silent);
// `kb` without the capabilities of `silent` robots (what a node plans with after a detection).
KnowledgeBase without(const KnowledgeBase& kb, const std::set<RobotId>& silent);
// Fills the result's explicit failures, waiting robots and liveness totals from the robots'
// own reports (alive robots still in the team only).
void outcomes(PlanningResult& result, const std::vector<PlanningAgent*>& robots, const Host& sim, const std::optional<TeamChange>& change);

// After the mission end (no new suspicion is raised then) heartbeats run one detection timeout,
// so a robot presumed dead just before the end can still be heard and taken back; then plans are
// frozen (freeze_time) and heartbeats run two more detection timeouts, announcing each robot's
// final plan and whether it is confirmed: a robot is confirmed once each of its providers
// announced the same plan, confirmed, after the freeze (robots that receive nothing are confirmed
// at once); it believes it is solved only when confirmed (paper/MODEL.md, "Plans confirmed at
// the end"). A confirmed robot keeps its plan, so confirmation spreads from the leaves up.
// Both instants count from the robot's mission start.
inline Time freeze_time(const ExecutionOptions& e) { return seconds(e.duration + e.detection_timeout); }
inline ExecutionOptions heartbeat_options(ExecutionOptions e) {
  e.duration += 3 * e.detection_timeout;
  return e;
}
inline constexpr std::uint32_t kConfirmedBit = 0x80000000U;  // in an announced plan key
// A 31-bit key of a plan's content (FNV-1a over its encoding with plan number 0; never 0, the
// confirmed bit clear): what a node announces in the confirmation after the freeze, so that two
// plans are the same only when they say the same (two bases of central-fallback that did not hear
// each other numbered different plans alike: soak seed 1 trial 1703).
std::uint32_t plan_key(const core::TeamSolution& plan);
// What a node last heard another announce in a heartbeat (plan key | kConfirmedBit) and when.
struct Announced {
  std::uint32_t key = 0;
  Time at = 0;
  std::uint32_t incarnation = 0;  // the sender's, from its heartbeats (0: as deployed)
  bool heard = false;             // a heartbeat came (since this node's own last revival)
};
// Whether a heartbeat announcing `incarnation` tells `self_incarnation`'s node that the sender
// died and revived since `a`: every node starts as incarnation 0 (deployment knowledge), so a
// node that never died compares with 0; a revived node forgot what it heard and takes the first
// heartbeat of each node as it comes.
inline bool restarted(const Announced& a, std::uint32_t incarnation, std::uint32_t self_incarnation) {
  return incarnation > a.incarnation && (a.heard || self_incarnation == 0);
}
// The first direct provider of `self` in `plan` that did not announce `key`, confirmed, at or
// after `since` (kBroadcast: every one did). `heard` is indexed by node id; an entry never
// written (key 0) or beyond its end is a node not heard from: a map insert per heartbeat was
// most of the cost of a node that hears every other at n = 1000.
RobotId unconfirmed(const core::TeamSolution& plan, RobotId self, std::uint32_t key, const std::vector<Announced>& heard, Time since);

// What robots 0..n-1 report now (the belief timeline, timeline.hpp): the beliefs of the live
// robots still in the team (a leaver is out from the change's time on).
TeamView team_view(const std::vector<PlanningAgent*>& agents, int n, const Host& sim, const std::optional<TeamChange>& change);

// The deploy-time roster size (a robot that joins later is not on it).
int roster_size(int n, const std::optional<TeamChange>& change);

// Fills the result's beliefs, the robots without a plan and the totals. `beliefs[r]` is robot
// r's final report (nullopt: dead, departed, or holds no plan and believes nothing).
void finish(PlanningResult& result, const core::Problem& problem, const std::optional<TeamChange>& change,
            const std::vector<std::optional<Belief>>& beliefs, const std::vector<bool>& holds_plan, const Host& sim);

// What the runner needs to know of a planning protocol.
struct Protocol {
  std::string method;           // PlanningResult::method
  int nodes = 0;                // robots 0..n-1, then any station node
  std::optional<RobotId> base;  // SimulatorOptions::base (where a base_death strikes), when it has one
  std::optional<TeamChange> change;
  RetransmissionPolicy retransmission;
  ExecutionOptions execution;
};
// Builds node `id` (its figures go to `stats`) on `host`.
using NodeFactory = std::function<std::unique_ptr<PlanningAgent>(int id, NodeStats& stats, const Host& host)>;
// Adds a protocol's own figures to the result from its robots (0..n-1) before the host goes.
using ResultTail = std::function<void(PlanningResult& result, const std::vector<PlanningAgent*>& robots, const Host& host)>;

// The runner both planning protocols share: the host `sim` asks for (a joining robot absent until
// the change), one node per id from `make`, the team change applied to its robot at its time,
// belief snapshots to SimulatorOptions::on_beliefs, the run to its end, and the result filled
// from each robot's final report (the dead report nothing).
PlanningResult run_planning_protocol(const core::Problem& problem, const Protocol& protocol, const SimulatorOptions& sim,
                                     const TraceHook& trace, const NodeFactory& make, const ResultTail& tail = {});

}  // namespace asymtre::distributed::planning
