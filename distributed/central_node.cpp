#include "asymtre/distributed/central_protocol.hpp"

#include <algorithm>
#include <memory>
#include <set>

#include "asymtre/distributed/planning_node.hpp"
#include "asymtre/distributed/robot_knowledge.hpp"

namespace asymtre::distributed {

namespace {

// One node of the central protocol: a robot, the base station, or both in turn (central-fallback
// elects a robot to the role). Knows its own capability (robots), the base it was deployed with,
// the library, C_max, the roster size and the protocol options; learns the rest from messages.
class CentralNode final : public PlanningAgent {
 public:
  CentralNode(const RobotKnowledge& knowledge, bool is_robot, RobotId base, const CentralOptions& options, int roster, Time change_at,
              NodeStats& stats)
      : options_(options),
        self_(knowledge.self),
        deployed_base_(base),
        roster_(roster),
        team_size_(knowledge.team_size),
        c_max_(knowledge.c_max),
        change_at_(change_at),
        stats_(stats),
        library_(knowledge.library),
        knowledge_(knowledge),
        beat_(planning::heartbeat_options(options.execution), [this](RobotId) { heartbeat(); }),
        monitor_(options.execution, [this](RobotId r) { silent(r); }),
        end_(options.execution.end()),
        freeze_(planning::freeze_time(options.execution)) {
    if (is_robot) cap_ = own_capability(knowledge);
  }

  void start(Runtime& rt) override {
    rt_ = &rt;
    base_ = deployed_base_;
    term_ = 0;
    suspected_.clear();
    base_silent_ = false;
    attach();
    if (is_base()) begin_base(roster_);
    else announce();
  }
  // A revived node has lost its volatile state (paper/MODEL.md "Incarnations"): it starts again
  // as its deployment made it, a new incarnation, keeping only what it holds in stable storage
  // — its incarnation number, its plan counter (so its plans stay numbered above every plan it
  // published before) and its capability (its hardware; a sensor that failed stays failed). Its
  // heartbeats carry the new incarnation: the base re-plans for a revived robot, robots
  // re-announce to a revived base, which collects again.
  void on_revive(Runtime& rt) override {
    rt_ = &rt;  // a node killed at its start mark revives without having started
    ++incarnation_;
    forget();
    revived_without_plan_ = true;
    start(rt);
  }

  void on_message(RobotId from, std::span<const std::uint8_t> bytes) override {
    const std::optional<capwire::Message> msg = receive_capability(bytes, stats_, *rt_);
    if (!msg) return;
    heard(from);
    if (const auto* c = std::get_if<capwire::Capability>(&*msg)) {
      // Only a robot speaks for itself here (no forwarding in this protocol), to the base.
      if (c->robot != from) return rt_->reject(Rejection::kSpoofedSender);
      if (c->robot >= team_size_) return rt_->reject(Rejection::kUnknownSender);  // a station node has no capability
      if (!is_base()) return rt_->reject(Rejection::kUnsolicited);
      const bool changed = kb_.update(*c);
      if (options_.retransmission.acknowledged) {
        send(from, capwire::CapabilityAck{c->robot, c->epoch});
        rt_->mark(Moment::kFirstReply);  // the base's first answer to a robot
      }
      if (!changed) return rt_->reject(Rejection::kDuplicate);  // acknowledged again, not applied again
      if (plans_started_ > 0 || ready()) plan();
    } else if (const auto* ack = std::get_if<capwire::CapabilityAck>(&*msg)) {
      if (ack->robot != self_) return rt_->reject(Rejection::kMisaddressed);
      if (from != base_ || !cap_ || ack->epoch != cap_->epoch) return rt_->reject(Rejection::kUnsolicited);
      if (cap_acked_) return rt_->reject(Rejection::kDuplicate);
      cap_acked_ = true;
    } else if (const auto* plan = std::get_if<capwire::SolutionPlan>(&*msg)) {
      if (is_base() || from != base_) return rt_->reject(Rejection::kUnsolicited);
      if (confirmed_) return;  // its dependents may have heard it confirmed: it keeps that plan
      if (!held_ || from != plan_base_ || plan->plan > held_plan_) {
        held_plan_ = plan->plan;
        plan_base_ = from;
        hold(from_plan(*plan, team_size_));
      } else {
        rt_->reject(Rejection::kDuplicate);  // not newer than the plan it holds; acknowledged again
      }
      if (options_.retransmission.acknowledged) send(base_, capwire::SolutionAck{plan->plan});
    } else if (const auto* ack2 = std::get_if<capwire::SolutionAck>(&*msg)) {
      if (!is_base() || ack2->plan != plan_no_) return rt_->reject(Rejection::kUnsolicited);
      if (!acked_.insert(from).second) rt_->reject(Rejection::kDuplicate);
    } else if (const auto* hb = std::get_if<capwire::Heartbeat>(&*msg)) {
      if (hb->base && from != base_ && !options_.fallback)
        return rt_->reject(Rejection::kUnsolicited);  // no elections in plain central: not our base
      if (from >= 0) {                                // link sources are nodes (screened)
        if (static_cast<std::size_t>(from) >= peer_plan_.size()) peer_plan_.resize(static_cast<std::size_t>(from) + 1);
        planning::Announced& a = peer_plan_[static_cast<std::size_t>(from)];
        // An older incarnation cannot speak after a newer one (the dead send nothing): stale.
        if (hb->incarnation < a.incarnation) return rt_->reject(Rejection::kUnsolicited);
        const bool restarted = planning::restarted(a, hb->incarnation, incarnation_);
        a = {hb->plan, rt_->now(), hb->incarnation, true};
        if (restarted) incarnation_changed(from);
      }
      // A robot announcing an older plan missed the newer one (every copy lost): send it again.
      // After the freeze heartbeats announce plan keys: a robot announcing another plan than the
      // final one gets it again.
      // (A robot that left announces no plan after the freeze: it needs none.)
      if (is_base() && !hb->base && plan_no_ > 0 &&
          (frozen() ? (hb->plan & ~planning::kConfirmedBit) != plan_key_ && !departed(from)
                    : (hb->plan & ~planning::kConfirmedBit) < plan_no_))
        send(from, plan_);
      confirm();
      if (hb->base && from != base_) claim_heard(from, hb->term);
    } else {
      rt_->reject(Rejection::kUnsolicited);  // digests and capability requests are replicated's
    }
  }

  void on_sensor_failure(int sensor) override {
    if (!rt_ || !cap_) return;
    change(TeamChange{TeamChangeKind::kSensorLoss, self_, sensor, to_seconds(mission_time(*rt_))});
  }

  // The robot itself changes (its sensor fails, it leaves): it re-announces (the base robot
  // knows at once and re-plans).
  void change(const TeamChange& c) override {
    if (!rt_ || !cap_) return;
    cap_ = planning::changed_capability(*cap_, c);
    if (cap_->departed) {
      held_.reset();
      held_key_ = 0;
    }
    // What it runs or provides may need what it lost: its plan is void until a new one comes.
    if (held_ && !is_base()) void_ = true;
    if (is_base()) {
      if (kb_.update(*cap_)) plan();
    } else {
      announce();
    }
  }

  std::optional<Belief> belief() const override {
    if (!cap_ || cap_->departed) return std::nullopt;
    if (!held_) {
      if (!failure_.empty()) return std::nullopt;  // an explicit failure: believes nothing
      Belief w;
      w.waiting = true;
      return w;
    }
    Belief b = planning::belief_from_plan(*held_, self_);
    // Confirmed, its direct providers announced this plan confirmed after the freeze, and theirs
    // before them: an older suspicion of a robot further up its chain (a bursty link of its own
    // to that robot) no longer says anything (soak seed 3, trial 2248: r4 confirmed through r1,
    // still suspecting r1's provider r2, dropped its solution, and its receiver r3, confirmed
    // by r4, believed in help r4 no longer gave).
    if ((!confirmed_ && planning::relies_on(*held_, self_, suspected_) != kBroadcast) || void_ || (frozen() && !confirmed_)) b.own.reset();
    return b;
  }
  const std::optional<core::TeamSolution>& held() const override { return held_; }

  NodeOutcome outcome() const override {
    if (const auto b = belief(); b && b->own) return NodeOutcome::kSolved;
    if (held_ || !failure_.empty() || !cap_ || cap_->departed) return NodeOutcome::kFailed;
    return NodeOutcome::kWaiting;
  }
  std::string failure_reason() const override {
    if (held_) {
      const RobotId dead = confirmed_ ? kBroadcast : planning::relies_on(*held_, self_, suspected_);
      if (dead != kBroadcast) return "relies on robot " + std::to_string(dead) + ", which fell silent";
      if (void_) return "it lost a sensor and no new plan came";
      if (frozen() && !confirmed_)
        return "robot " + std::to_string(unconfirmed()) + " did not confirm plan " + std::to_string(held_plan_) + " at the end";
      if (!belief() || !belief()->own) return "the plan leaves it unsolved";
      return "";
    }
    return failure_;
  }

  void on_stop() override { stats_.retransmissions = cap_tx_.retransmissions() + plan_tx_.retransmissions(); }

 private:
  bool is_base() const { return base_ == self_; }
  bool executing() const { return options_.execution.enabled && rt_->now() < end_; }
  // Plans no longer change (the base publishes none): heartbeats now announce final plans.
  bool frozen() const { return options_.execution.enabled && rt_->now() >= freeze_; }
  // After the freeze: the first provider that did not announce the plan it holds, confirmed.
  RobotId unconfirmed() const {
    if (!held_) return kBroadcast;
    return planning::unconfirmed(*held_, self_, held_key_, peer_plan_, freeze_);
  }
  void confirm() {
    if (!confirmed_ && held_ && !void_ && frozen() && unconfirmed() == kBroadcast) confirmed_ = true;
  }

  void send(RobotId to, const capwire::Message& m) { planning::send_counted(*rt_, to, m, stats_, change_at_); }

  void attach() {
    // The mission's instants on this robot's clock.
    end_ = options_.execution.end_on(*rt_);
    freeze_ = rt_->mission_start() + planning::freeze_time(options_.execution);
    beat_.attach(*rt_);
    monitor_.attach(*rt_);
    if (!options_.execution.enabled) return;
    beat_.add(kBroadcast);
    if (!is_base()) monitor_.expect(base_);
    if (rt_->now() < end_)
      rt_->schedule(end_ - rt_->now(), [this] {
        if (!is_base() && !held_ && failure_.empty()) failure_ = "no plan from the base station by the end of the mission";
      });
  }

  void heartbeat() {
    confirm();
    // Plan numbers until the freeze (the base resends a newer plan to a robot announcing an older
    // one), then the key of the plan's content (the confirmation compares what plans say).
    std::uint32_t plan = is_base() && !cap_ ? plan_no_ : held_plan_;
    if (frozen() && plan != 0) plan = is_base() && !cap_ ? plan_key_ : held_key_;
    send(kBroadcast, capwire::Heartbeat{term_, void_ ? 0 : plan | (confirmed_ ? planning::kConfirmedBit : 0), is_base(), incarnation_});
  }

  bool departed(RobotId r) const {
    const capwire::Capability* c = kb_.find(r);
    return c && c->departed;
  }

  // Node `r` announced a new incarnation: the old one died (inside a detection timeout, or this
  // node would have suspected it) and took its volatile state along.
  void incarnation_changed(RobotId r) {
    ++stats_.restarts;
    if (r == base_ && !is_base()) {
      // The base lost what it knew: tell it again (it plans once it knows the roster, or at the
      // end of its collect window). The plan held stays until a newer one comes.
      announce();
    } else if (is_base() && plans_started_ > 0) {
      // A robot lost its plan: plan again (number + 1), which every robot hears.
      ++stats_.replans_on_detection;
      plan();
    }
  }

  // Everything volatile, as before the node first started (on_revive).
  void forget() {
    rt_->cancel(election_);
    election_ = kNoTimer;
    rt_->cancel(collect_);
    collect_ = kNoTimer;
    cap_tx_.stop();
    plan_tx_.stop();
    cap_acked_ = false;
    announced_ = false;
    held_.reset();
    held_plan_ = 0;
    held_key_ = 0;
    plan_base_ = kBroadcast;
    failure_.clear();
    peer_plan_.clear();
    void_ = false;
    confirmed_ = false;
    kb_ = {};
    plans_started_ = 0;
    expected_ = 0;
    computing_ = false;
    dirty_ = false;
    plan_ = {};
    plan_key_ = 0;
    acked_.clear();
  }

  // Any message is a sign of life.
  void heard(RobotId from) {
    if (!options_.execution.enabled) return;
    if (executing() && !monitor_.heard(from)) monitor_.expect(from);
    if (suspected_.empty() || suspected_.erase(from) == 0) return;
    if (from == base_ && base_silent_) {
      // The base is back (revived, or a partition healed): tell it who we are again.
      base_silent_ = false;
      rt_->cancel(election_);
      announce();
      return;
    }
    membership_changed();
  }

  void silent(RobotId r) {
    ++stats_.detections;
    suspected_.insert(r);
    if (r == base_ && !is_base()) {
      base_silent_ = true;
      if (!options_.fallback) {
        if (!held_ && failure_.empty()) failure_ = "the base station fell silent before sending a plan";
        return;
      }
      // Lowest live id first: wait one period per lower id not known to be dead.
      int rank = 0;
      for (RobotId i = 0; i < self_ && i < roster_; ++i)
        if (i != base_ && !suspected_.count(i)) ++rank;
      const std::uint32_t term = term_;
      rt_->cancel(election_);
      election_ = rt_->schedule(seconds(options_.execution.period * rank), [this, term] {
        if (term_ == term && base_silent_) claim();
      });
      return;
    }
    membership_changed();
  }

  // A node fell silent or came back: the base plans without (with) it.
  void membership_changed() {
    if (!is_base() || plans_started_ == 0) return;
    ++stats_.replans_on_detection;
    plan();
  }

  // central-fallback: this robot takes the base role for term + 1.
  void claim() {
    ++term_;
    ++stats_.elections;
    base_ = self_;
    base_silent_ = false;
    cap_tx_.stop();
    plan_no_ = std::max(plan_no_, held_plan_);
    int expected = 0;
    for (RobotId i = 0; i < roster_; ++i)
      if (!suspected_.count(i)) ++expected;
    begin_base(expected);
    heartbeat();  // the claim
  }

  void claim_heard(RobotId from, std::uint32_t term) {
    if (term < term_ || (term == term_ && from > base_)) return;
    const bool was_base = is_base();
    base_ = from;
    term_ = term;
    base_silent_ = false;
    suspected_.erase(from);
    rt_->cancel(election_);
    if (was_base) {
      plan_tx_.stop();
      rt_->cancel(collect_);
    }
    if (executing()) monitor_.expect(from);
    announce();
  }

  // --- robot side ---
  void announce() {
    if (!cap_) return;
    cap_acked_ = false;
    const bool first = !announced_;
    announced_ = true;
    cap_tx_.start(
        *rt_, options_.retransmission, [this](int) { send(base_, *cap_); }, [this] { return cap_acked_; });
    if (first) rt_->mark(Moment::kFirstReply);
  }

  void hold(std::optional<core::TeamSolution> plan) {
    const bool first = !held_;
    held_ = cap_ && cap_->departed ? std::nullopt : std::move(plan);
    held_key_ = held_ ? planning::plan_key(*held_) : 0;
    // A plan the base computed before it knew this robot's sensor loss may need the lost sensor
    // (soak seed 3 trial 624: the loss at the start, the plan from the first capability, the
    // newer plan lost while the robot was dead, then the base died): void as well.
    void_ = held_ && cap_ && cap_->epoch > 0 && !is_base() && !own_part_possible(*held_);
    stats_.plan_at = to_seconds(mission_time(*rt_));
    failure_.clear();
    if (first && held_) {
      rt_->mark(Moment::kConfirmed);
      rt_->mark(Moment::kExecuting);
    }
  }

  // --- base side ---
  void begin_base(int expected) {
    kb_ = {};
    plans_started_ = 0;
    computing_ = false;
    dirty_ = false;
    acked_.clear();
    expected_ = expected;
    if (cap_) kb_.update(*cap_);
    rt_->cancel(collect_);
    collect_ = rt_->schedule(seconds(options_.collect_window), [this] {
      if (plans_started_ == 0) plan();
    });
    if (ready()) plan();
  }

  int known_present() const {
    int n = 0;
    for (const auto& [robot, c] : kb_.entries())
      if (!c.departed && !suspected_.count(robot)) ++n;
    return n;
  }
  bool ready() const { return known_present() >= expected_; }

  void plan() {
    if (final_out()) return;
    ++plans_started_;
    if (computing_) {
      dirty_ = true;
      return;
    }
    computing_ = true;
    dirty_ = false;
    const PlanOutcome out = plan_from_knowledge(library_, planning::without(kb_, suspected_), team_size_, c_max_, options_.search);
    const Time cost = planning::tally_search(stats_, out, mission_time(*rt_), change_at_, options_.seconds_per_operation);
    const std::uint32_t term = term_;
    rt_->compute(cost, [this, term, sol = out.solution] {
      computing_ = false;
      if (is_base() && term == term_ && !final_out()) publish(sol);
    });
  }

  // After the freeze the final plan is out and no other is published; a base revived since then
  // forgot it and publishes one more from what the robots announce again (the same knowledge
  // gives the same plan, so the robots confirmed by its old incarnation still hold).
  bool final_out() const { return frozen() && plan_no_ > 0 && !revived_without_plan_; }

  void publish(const core::TeamSolution& solution) {
    revived_without_plan_ = false;
    ++plan_no_;
    plan_ = to_plan(solution, plan_no_);
    plan_key_ = planning::plan_key(solution);
    if (cap_) {
      held_plan_ = plan_no_;
      plan_base_ = self_;
      hold(solution);
    } else {
      // A station node's moments: its plan is out, the team executes.
      rt_->mark(Moment::kConfirmed);
      rt_->mark(Moment::kExecuting);
    }
    acked_.clear();
    plan_tx_.start(
        *rt_, options_.retransmission, [this](int) { send(kBroadcast, plan_); },
        [this] {
          for (const auto& [robot, c] : kb_.entries())
            if (robot != self_ && !c.departed && !suspected_.count(robot) && !acked_.count(robot)) return false;
          return true;
        });
    if (dirty_) plan();
  }

  const CentralOptions& options_;
  // Stable storage (survives a death): the incarnation number, the plan counter plan_no_ and the
  // capability cap_ (below).
  std::uint32_t incarnation_ = 0;
  RobotId self_, deployed_base_;
  int roster_, team_size_;
  double c_max_;
  Time change_at_;
  NodeStats& stats_;
  core::Scenario library_;
  RobotKnowledge knowledge_;  // as deployed; own_part_possible() applies its sensor losses

  // Its own part of `plan` (what it runs and what it provides) is possible with the sensors it
  // has now (its capability).
  bool own_part_possible(const core::TeamSolution& plan) const {
    if (!cap_ || self_ < 0 || static_cast<std::size_t>(self_) >= plan.robots.size()) return true;
    RobotKnowledge k = knowledge_;
    std::vector<core::SensorId>& sensors = k.library.robot_types[static_cast<std::size_t>(k.robot().type)].sensors;
    std::erase_if(sensors, [this](core::SensorId x) {
      return !std::binary_search(cap_->sensors.begin(), cap_->sensors.end(), static_cast<std::uint32_t>(x));
    });
    const core::Problem model = own_problem(k);
    const std::optional<core::Assignment>& mine = plan.robots[static_cast<std::size_t>(self_)];
    const int own = mine ? core::find_potential(model, 0, *mine) : -1;
    if (mine && own < 0) return false;
    for (const std::optional<core::Assignment>& a : plan.robots)
      if (a)
        for (const core::Receipt& rc : a->receive)
          if (rc.from == self_) {
            const int i = model.find_item(rc.item);
            if (i < 0 || !model.service(0, own, i)) return false;
          }
    return true;
  }
  std::optional<capwire::Capability> cap_;  // nullopt: a station node
  Runtime* rt_ = nullptr;
  // Roles and liveness.
  RobotId base_ = 0;
  std::uint32_t term_ = 0;
  std::set<RobotId> suspected_;
  bool base_silent_ = false;
  TimerId election_ = kNoTimer;
  StreamSender beat_;
  StreamMonitor monitor_;
  Time end_, freeze_;  // the mission end and the freeze on its clock, converted at start (read per heartbeat)
  // Robot side.
  Retransmitter cap_tx_;
  bool cap_acked_ = false, announced_ = false;
  std::optional<core::TeamSolution> held_;
  std::uint32_t held_plan_ = 0;
  std::uint32_t held_key_ = 0;  // planning::plan_key(*held_) (0: none), announced after the freeze
  RobotId plan_base_ = kBroadcast;
  std::string failure_;
  // The plan each node last announced, by node id (key 0: nothing heard): a map insert per
  // heartbeat was most of central's cost at n = 1000.
  std::vector<planning::Announced> peer_plan_;
  bool void_ = false;       // it lost a sensor since its plan came
  bool confirmed_ = false;  // after the freeze: its providers confirmed the plan it holds
  // Base side.
  KnowledgeBase kb_;
  int plans_started_ = 0, expected_ = 0;
  bool computing_ = false, dirty_ = false;
  std::uint32_t plan_no_ = 0;          // stable: the last plan number it published
  bool revived_without_plan_ = false;  // revived, and published nothing since
  capwire::SolutionPlan plan_;
  std::uint32_t plan_key_ = 0;  // planning::plan_key of plan_
  std::set<RobotId> acked_;
  Retransmitter plan_tx_;
  TimerId collect_ = kNoTimer;
};

}  // namespace

std::unique_ptr<PlanningAgent> make_central_robot(const RobotKnowledge& knowledge, const CentralOptions& options, RobotId base,
                                                  Time change_at, NodeStats& stats) {
  return std::make_unique<CentralNode>(knowledge, true, base, options, knowledge.team_size, change_at, stats);
}

std::unique_ptr<PlanningAgent> make_central_base(const RobotKnowledge& knowledge, bool is_robot, const CentralOptions& options, int roster,
                                                 Time change_at, NodeStats& stats) {
  return std::make_unique<CentralNode>(knowledge, is_robot, knowledge.self, options, roster, change_at, stats);
}

}  // namespace asymtre::distributed
