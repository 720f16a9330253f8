#include "asymtre/distributed/replicated_protocol.hpp"

#include "asymtre/distributed/knowledge_base.hpp"
#include "asymtre/distributed/planning_node.hpp"
#include "asymtre/distributed/robot_knowledge.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

namespace asymtre::distributed {

std::string ReplicatedOptions::validate() const {
  auto bad = [](const char* f, double v, bool zero_ok) {
    return !std::isfinite(v) || v < 0.0 || (!zero_ok && v == 0.0)
               ? std::string(f) + ": " + std::to_string(v) + (zero_ok ? " must be finite and >= 0" : " must be finite and > 0")
               : std::string();
  };
  for (auto e : {bad("seconds_per_operation", seconds_per_operation, true), bad("collect_window", collect_window, true),
                 bad("digest_interval", digest_interval, false)})
    if (!e.empty()) return e;
  if (auto e = retransmission.validate("retransmission"); !e.empty()) return e;
  if (auto e = execution.validate(); !e.empty()) return e;
  if (consistency_rounds < 0) return "consistency_rounds: " + std::to_string(consistency_rounds) + " must be >= 0";
  if (auto e = search.validate(); !e.empty()) return "search: " + e;
  return "";
}

namespace {

// Every robot of the team: knows its own capability, the library, C_max and the roster size;
// learns the others' capabilities from their broadcasts and plans itself.
class ReplicatedRobot final : public PlanningAgent {
 public:
  ReplicatedRobot(const RobotKnowledge& knowledge, const ReplicatedOptions& options, int roster, bool joins_late, Time change_at,
                  NodeStats& stats, PlanCache* memo)
      : options_(options),
        self_(knowledge.self),
        roster_(roster),
        team_size_(knowledge.team_size),
        c_max_(knowledge.c_max),
        joins_late_(joins_late),
        change_at_(change_at),
        stats_(stats),
        library_(knowledge.library),
        cap_(own_capability(knowledge)),
        memo_(memo),
        beat_(planning::heartbeat_options(options.execution), [this](RobotId) { heartbeat(); }),
        monitor_(options.execution, [this](RobotId r) { silent(r); }),
        end_(options.execution.end()),
        freeze_(planning::freeze_time(options.execution)),
        period_(seconds(options.execution.period)) {}

  void start(Runtime& rt) override {
    rt_ = &rt;
    attach();
    kb_.update(cap_);
    announce(cap_);
    if (joiner()) return;  // a joiner plans when the team answers
    collect();
  }
  // A revived robot has lost its volatile state (paper/MODEL.md "Incarnations"): what it knew of
  // the others, its plan, what it heard announced. It starts again as deployed, a new
  // incarnation (its heartbeats say so), keeping its capability (its hardware: a sensor that
  // failed stays failed). The others hear the new incarnation and send it their capabilities.
  void on_revive(Runtime& rt) override {
    if (!rt_) return start(rt);  // a late joiner's first start
    ++incarnation_;
    forget();
    start(rt);
  }

  void on_message(RobotId from, std::span<const std::uint8_t> bytes) override {
    const std::optional<capwire::Message> msg = receive_capability(bytes, stats_, *rt_);
    if (!msg) return;
    heard(from);
    if (const auto* c = std::get_if<capwire::Capability>(&*msg)) {
      if (c->robot < 0 || c->robot >= team_size_) return rt_->reject(Rejection::kUnknownSender);
      if (c->robot != from) {
        // Another robot's capability comes only as the answer to a request this robot made.
        const auto asked = asked_.find({from, c->robot});
        if (asked == asked_.end()) return rt_->reject(Rejection::kUnsolicited);
        asked_.erase(asked);
      }
      if (options_.retransmission.acknowledged && c->robot == from) send(from, capwire::CapabilityAck{c->robot, c->epoch}, false);
      const bool was_known = kb_.find(c->robot) != nullptr;
      if (!kb_.update(*c)) return rt_->reject(Rejection::kDuplicate);  // not newer than what it holds
      kb_changed_at_ = rt_->now();
      // Planned with, so watched, even when known only second-hand: a robot that died with its
      // capability in flight reached some robots only, the others learned it forwarded and,
      // never hearing it, never suspected it (it planned with a dead robot to the end).
      if (options_.execution.enabled && c->robot != self_ && !c->departed && rt_->now() < end_) monitor_.expect(c->robot);
      // A robot we never heard of announcing itself after we planned: a joiner. Tell it who we are.
      if (!was_known && c->robot == from && plans_ > 0 && !joins_late_) send(from, cap_, false);
      if (plans_ > 0 || (rounds_done() && static_cast<int>(kb_.present()) >= roster_) || joiner()) plan();
    } else if (const auto* d = std::get_if<capwire::Digest>(&*msg)) {
      for (const capwire::DigestEntry& e : d->entries)
        if (e.robot < 0 || e.robot >= team_size_) return rt_->reject(Rejection::kUnknownSender);
      const auto wanted = kb_.newer_in(*d);
      for (RobotId w : wanted) asked_.insert({from, w});
      if (!wanted.empty()) send(from, capwire::CapabilityRequest{wanted}, true);
    } else if (const auto* q = std::get_if<capwire::CapabilityRequest>(&*msg)) {
      for (RobotId who : q->robots)
        if (const auto* held = kb_.find(who)) send(from, *held, true);
    } else if (const auto* ack = std::get_if<capwire::CapabilityAck>(&*msg)) {
      if (ack->robot != self_) return rt_->reject(Rejection::kMisaddressed);
      if (ack->epoch != cap_.epoch || !options_.retransmission.acknowledged) return rt_->reject(Rejection::kUnsolicited);
      if (!acks_.insert(from).second) rt_->reject(Rejection::kDuplicate);
    } else if (const auto* hb = std::get_if<capwire::Heartbeat>(&*msg)) {
      if (hb->base) return rt_->reject(Rejection::kUnsolicited);  // no base station in this protocol
      if (from >= 0 && from < team_size_) {                       // link sources are team nodes (screened)
        if (announced_.empty()) announced_.resize(static_cast<std::size_t>(team_size_));
        planning::Announced& a = announced_[static_cast<std::size_t>(from)];
        // An older incarnation cannot speak after a newer one (the dead send nothing): stale.
        if (hb->incarnation < a.incarnation) return rt_->reject(Rejection::kUnsolicited);
        const bool restarted = planning::restarted(a, hb->incarnation, incarnation_);
        a = {hb->term, rt_->now(), hb->incarnation, true};
        if (restarted) {
          // It died and came back within a detection timeout, knowing nothing: tell it who we are
          // (the digest exchange repairs a copy lost). Our knowledge did not change, so neither
          // does our plan; it plans its own once it knows the roster.
          ++stats_.restarts;
          send(from, cap_, false);
        }
      }
      confirm();
      if (rounds_done()) answer_view(from, hb->plan);
    } else {
      rt_->reject(Rejection::kUnsolicited);  // plans and their acks are central's
    }
  }

  void on_sensor_failure(int sensor) override {
    if (!rt_) return;
    change(TeamChange{TeamChangeKind::kSensorLoss, self_, sensor, to_seconds(mission_time(*rt_))});
  }

  NodeOutcome outcome() const override {
    if (const auto b = belief(); b && b->own) return NodeOutcome::kSolved;
    return held_ ? NodeOutcome::kFailed : NodeOutcome::kWaiting;
  }
  std::string failure_reason() const override {
    if (!held_) return "";
    const RobotId dead = confirmed_ ? kBroadcast : planning::relies_on(*held_, self_, suspected_);
    if (dead != kBroadcast) return "relies on robot " + std::to_string(dead) + ", which fell silent";
    if (frozen() && !confirmed_) return "robot " + std::to_string(unconfirmed()) + " did not confirm its plan at the end";
    return outcome() == NodeOutcome::kFailed ? "the plan leaves it unsolved" : "";
  }
  void on_stop() override { stats_.retransmissions = tx_.retransmissions(); }

  // The robot itself changes (its sensor fails, it leaves): it re-announces and re-plans.
  void change(const TeamChange& c) override {
    if (!rt_) return;
    cap_ = planning::changed_capability(cap_, c);
    kb_.update(cap_);
    announce(cap_);
    if (cap_.departed) {
      held_.reset();
      held_key_ = 0;
      return;
    }
    plan();
  }

  std::optional<Belief> belief() const override {
    if (cap_.departed) return std::nullopt;
    if (!held_) {
      Belief w;
      w.waiting = true;  // it plans at the end of its collect window at the latest
      return w;
    }
    Belief b = planning::belief_from_plan(*held_, self_);
    // Confirmed: its chain was heard after the freeze; an older suspicion further up it no
    // longer counts (as central's, soak seed 3 trial 2248).
    if ((!confirmed_ && planning::relies_on(*held_, self_, suspected_) != kBroadcast) || (frozen() && !confirmed_)) b.own.reset();
    return b;
  }
  const std::optional<core::TeamSolution>& held() const override { return held_; }

 private:
  bool joiner() const { return joins_late_ && plans_ == 0 && kb_.size() <= 1; }
  // Plans no longer change: heartbeats now announce final plans (their term field carries the
  // held plan's key in this protocol, which has no elections).
  bool frozen() const { return options_.execution.enabled && rt_->now() >= freeze_; }
  RobotId unconfirmed() const {
    if (!held_) return kBroadcast;
    return planning::unconfirmed(*held_, self_, held_key_, announced_, freeze_);
  }
  void confirm() {
    if (!confirmed_ && held_ && frozen() && unconfirmed() == kBroadcast) confirmed_ = true;
  }
  static std::uint32_t key_of(const core::TeamSolution& plan) { return planning::plan_key(plan); }
  bool rounds_done() const { return options_.consistency_rounds == 0 || rounds_finished_; }

  void send(RobotId to, const capwire::Message& m, bool consistency) {
    const auto k = capwire::kind_index(capwire::kind_of(m));
    const auto before = stats_.bytes[k];
    planning::send_counted(*rt_, to, m, stats_, change_at_);
    if (consistency) {
      ++stats_.consistency_messages;
      stats_.consistency_bytes += stats_.bytes[k] - before;
    }
  }

  void announce(const capwire::Capability& c) {
    acks_.clear();
    tx_.start(
        *rt_, options_.retransmission, [this, c](int) { send(kBroadcast, c, false); },
        [this] {
          for (RobotId r = 0; r < roster_; ++r)
            if (r != self_ && !acks_.count(r) && !suspected_.count(r)) return false;
          return true;
        });
    rt_->mark(Moment::kFirstReply);
  }

  void attach() {
    // The mission's instants on this robot's clock.
    end_ = options_.execution.end_on(*rt_);
    freeze_ = rt_->mission_start() + planning::freeze_time(options_.execution);
    beat_.attach(*rt_);
    monitor_.attach(*rt_);
    suspected_.clear();
    if (options_.execution.enabled) beat_.add(kBroadcast);
  }
  // The heartbeat carries a 32-bit digest of what the robot knows: a robot that hears a
  // different one answers with its full digest, and the existing digest/request exchange brings
  // the two views together (anti-entropy during execution: a capability lost at deployment is
  // repaired, so views and plans agree again).
  std::uint32_t view() const { return static_cast<std::uint32_t>(kb_.digest().hash & 0xffffffffU); }
  void heartbeat() {
    confirm();
    send(kBroadcast, capwire::Heartbeat{held_key_ | (confirmed_ ? planning::kConfirmedBit : 0), view(), false, incarnation_}, false);
  }

  // Everything volatile, as before the robot first started (on_revive).
  void forget() {
    tx_.stop();
    kb_ = {};
    own_memo_ = {};  // volatile too: a revived robot searches again
    held_.reset();
    held_key_ = 0;
    confirmed_ = false;
    announced_.clear();
    plans_ = 0;
    computing_ = false;  // a search under way died with the robot (its timer is gone)
    dirty_ = false;
    rounds_finished_ = false;
    asked_.clear();
    acks_.clear();
    kb_changed_at_ = 0;
  }
  // A different view is answered with the full digest (n entries; at most once per heartbeat
  // period per robot, as heartbeats come), but not while this robot's own knowledge is still
  // arriving: at deployment every first heartbeat carries a partial view, and answering each
  // was n(n-1) digests of n entries (and the view compared first cost a digest per heartbeat).
  void answer_view(RobotId from, std::uint32_t theirs) {
    if (rt_->now() - kb_changed_at_ < period_ || theirs == view()) return;
    send(from, kb_.digest(), true);
  }

  // Any message is a sign of life; a robot heard again is planned with again.
  void heard(RobotId from) {
    if (!options_.execution.enabled) return;
    if (rt_->now() < end_ && !monitor_.heard(from)) monitor_.expect(from);
    if (!suspected_.empty() && suspected_.erase(from) != 0) replan_on_detection();
  }
  void silent(RobotId r) {
    ++stats_.detections;
    suspected_.insert(r);
    replan_on_detection();
  }
  void replan_on_detection() {
    if (plans_ == 0) return;  // the first plan will use what is known then
    ++stats_.replans_on_detection;
    plan();
  }

  // Collects for a window (after digest rounds, if any), then plans its first plan.
  void collect() {
    if (options_.consistency_rounds > 0) {
      rt_->schedule(seconds(options_.collect_window), [this] { digest_round(0); });
    } else {
      rt_->schedule(seconds(options_.collect_window), [this] {
        if (plans_ == 0) plan();
      });
      if (static_cast<int>(kb_.present()) >= roster_) plan();
    }
  }

  void digest_round(int round) {
    send(kBroadcast, kb_.digest(), true);
    if (round + 1 < options_.consistency_rounds) {
      rt_->schedule(seconds(options_.digest_interval), [this, round] { digest_round(round + 1); });
    } else {
      // Give the last requests time to be answered, then plan.
      rt_->schedule(seconds(options_.digest_interval), [this] {
        rounds_finished_ = true;
        if (plans_ == 0) plan();
      });
    }
  }

  void plan() {
    if (frozen() && held_) return;  // its final plan is announced
    ++plans_;
    if (computing_) {
      dirty_ = true;
      return;
    }
    computing_ = true;
    dirty_ = false;
    // Without a suspect the knowledge base itself (a copy per plan was n^2 capability copies).
    const PlanOutcome out =
        suspected_.empty() ? plan_from_knowledge(library_, kb_, team_size_, c_max_, options_.search, memo())
                           : plan_from_knowledge(library_, planning::without(kb_, suspected_), team_size_, c_max_, options_.search, memo());
    const Time cost = planning::tally_search(stats_, out, mission_time(*rt_), change_at_, options_.seconds_per_operation);
    rt_->compute(cost, [this, sol = out.solution] {
      computing_ = false;
      if (frozen() && held_) return;  // started before the freeze: too late to change
      const bool first = !held_;
      if (!cap_.departed) {
        held_ = sol;
        held_key_ = key_of(sol);
      }
      stats_.plan_at = to_seconds(mission_time(*rt_));
      if (first && held_) {
        rt_->mark(Moment::kConfirmed);
        rt_->mark(Moment::kExecuting);
      }
      if (dirty_) plan();
    });
  }

  const ReplicatedOptions& options_;
  std::uint32_t incarnation_ = 0;  // stable storage (survives a death), as cap_
  RobotId self_;
  int roster_, team_size_;
  double c_max_;
  bool joins_late_;
  Time change_at_;
  NodeStats& stats_;
  core::Scenario library_;
  capwire::Capability cap_;
  Runtime* rt_ = nullptr;
  KnowledgeBase kb_;
  PlanCache* memo_ = nullptr;  // a memo its host shares among its robots, or none
  PlanCache own_memo_;         // else its own
  PlanCache* memo() { return memo_ ? memo_ : &own_memo_; }
  std::optional<core::TeamSolution> held_;
  std::uint32_t held_key_ = 0;                  // key_of(*held_), 0: none
  bool confirmed_ = false;                      // after the freeze: its providers confirmed the plan it holds
  std::vector<planning::Announced> announced_;  // by robot: the plan key it last announced (empty: none heard)
  int plans_ = 0;
  bool computing_ = false, dirty_ = false, rounds_finished_ = false;
  Retransmitter tx_;
  std::multiset<std::pair<RobotId, RobotId>> asked_;  // (robot asked, capability) requests not answered yet
  std::set<RobotId> acks_;                            // robots that acknowledged the current capability
  StreamSender beat_;
  StreamMonitor monitor_;
  std::set<RobotId> suspected_;
  Time kb_changed_at_ = 0;  // when a capability last changed what it knows
  // The execution phase's instants on its clock, converted at start: every heartbeat heard reads them.
  Time end_, freeze_, period_;
};

}  // namespace

std::unique_ptr<PlanningAgent> make_replicated_robot(const RobotKnowledge& knowledge, const ReplicatedOptions& options, int roster,
                                                     bool joins_late, Time change_at, NodeStats& stats, PlanCache* memo) {
  return std::make_unique<ReplicatedRobot>(knowledge, options, roster, joins_late, change_at, stats, memo);
}

PlanningResult run_replicated(const core::Problem& problem, const ReplicatedOptions& options, const SimulatorOptions& sim_options,
                              const TraceHook& trace) {
  const int n = problem.size();
  if (auto e = options.validate(); !e.empty()) throw std::invalid_argument("replicated options: " + e);
  if (options.change) {
    if (auto e = options.change->validate(problem.scenario()); !e.empty()) throw std::invalid_argument("replicated options: " + e);
  }
  const Time change_at = planning::change_time(options.change);
  const int roster = planning::roster_size(n, options.change);
  const bool join = options.change && options.change->kind == TeamChangeKind::kJoin;
  // Where compute() charges the modelled cost, one memo serves every robot (each is still
  // charged its search); on a real runtime each robot keeps its own.
  PlanCache memo;
  const planning::Protocol protocol{"replicated", n, std::nullopt, options.change, options.retransmission, options.execution};
  const auto make = [&](int r, NodeStats& st, const Host& host) {
    return make_replicated_robot(knowledge_of(problem, r), options, roster, join && options.change->robot == r, change_at, st,
                                 host.charges_modelled_cost() ? &memo : nullptr);
  };
  return planning::run_planning_protocol(
      problem, protocol, sim_options, trace, make, [&](PlanningResult& result, const std::vector<PlanningAgent*>& robots, const Host& sim) {
        for (const NodeStats& s : result.nodes) {
          result.consistency_messages += s.consistency_messages;
          result.consistency_bytes += s.consistency_bytes;
        }
        // Disagreement among the robots that are alive and still in the team.
        std::vector<std::pair<core::TeamSolution, int>> groups;
        int voters = 0;
        for (int r = 0; r < n; ++r) {
          if (!sim.alive(r)) continue;
          if (options.change && options.change->kind == TeamChangeKind::kLeave && options.change->robot == r) continue;
          const auto& b = robots[static_cast<std::size_t>(r)]->held();
          ++voters;
          const core::TeamSolution held = b ? *b : core::TeamSolution{};
          auto it = std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == held; });
          if (it == groups.end()) groups.emplace_back(held, 1);
          else ++it->second;
        }
        int majority = 0;
        for (const auto& [k, count] : groups) majority = std::max(majority, count);
        result.distinct_solutions = static_cast<int>(groups.size());
        result.agreement = groups.size() <= 1;
        result.disagreeing_robots = voters - majority;
      });
}

}  // namespace asymtre::distributed
