// The ASyMTRe-D negotiation agent (paper Sec. III.B) as a state machine over the Runtime
// interface, in the paper's three steps:
//  1. make request: simple requests to count potential helpers pn, a wait proportional to pn,
//     then complex requests, repeated every t until the request window ends (report failure);
//  2. serve request and submit help: first come first served, a capacity of max_to_help held
//     per requester until it confirms, releases or the confirmation timeout runs out;
//  3. rank and confirm help: the best offer per item, the coalition-size cap, then the best
//     solution by utility with ties to the earliest arrival; confirmations are broadcast, so
//     the helpers not chosen are released.
// The agent is an actor (DESIGN §4a): it is built from its RobotKnowledge only and keeps its own
// one-robot model (index 0 there is itself); on the wire it is knowledge.self.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "asymtre/core/problem.hpp"
#include "asymtre/distributed/belief.hpp"
#include "asymtre/distributed/execution.hpp"
#include "asymtre/distributed/retransmission.hpp"
#include "asymtre/distributed/robot_knowledge.hpp"
#include "asymtre/distributed/runtime.hpp"
#include "asymtre/distributed/wire.hpp"

namespace asymtre::distributed {

struct AsymtreDOptions {
  // Table III, seconds. Default: the scenario's parameters.timeouts.
  std::optional<double> reply_timeout;         // t: wait for replies, then rank (or repeat)
  std::optional<double> request_window;        // repeat requests this long, then report failure
  std::optional<double> confirmation_timeout;  // a helper holds its offer this long
  // Make-request step: broadcast simple requests first to count potential helpers pn, then
  // wait pn * pn_wait before the complex requests. false = time-critical mode (complex at once).
  bool simple_requests = true;
  double pn_wait = 0.25;  // seconds per potential helper (the paper gives no value)
  // Sequential help: a helper is released after helping a robot for `execution_time` seconds
  // (it broadcasts a cancellation); robots that reported failure then try again.
  bool sequential_help = false;
  double execution_time = 30.0;
  // Sequential help with a motion model (compare::GuidanceTimes): the seconds `helper`
  // needs to help `receiver` when it was last freed from helping `previous` (-1: nobody yet, it is
  // at its start); nullopt (or unset): execution_time. Asked when a help session starts.
  std::function<std::optional<double>(RobotId helper, RobotId previous, RobotId receiver)> help_duration;

  // Options not in the paper (paper/asymtre_d.md "At scale"); the defaults are the paper's.
  // Replies (H1, H2) go to every robot, as every message in the paper does. false: they are
  // addressed to the requester only, and so are the cancellations that only release an offer
  // (not taken, expired; no helps edge to withdraw). Same airtime on the shared medium; the
  // robots not addressed ignore these messages anyway, so this changes what they receive, not
  // what they decide (only the draws of the per-link jitter and loss streams move).
  bool broadcast_replies = true;
  // Serve step, first come first served on a randomised clock: a helper takes a complex request
  // up `uniform(0, reply_backoff)` seconds after it arrives (its own random stream). 0 = in
  // arrival order (the paper). On a shared medium every helper hears the requests in the same
  // order, so with 0 all helpers hold their k offers for the same first requesters.
  double reply_backoff = 0.0;
  // A robot whose own negotiation is still open also serves what it can derive locally (DESIGN
  // §2); false = it serves only once solved or failed (the paper). When true, a robot never
  // takes help from a robot it (indirectly) helps, and refuses a confirmation from a robot
  // that (indirectly) helps it, as far as it has heard: the helps graph stays acyclic.
  bool serve_while_negotiating = false;

  // Execution phase (not in the paper's experiments; paper/asymtre_d.md "Execution
  // phase"): after the negotiation every helper streams what it provides to each receiver
  // (wire::Stream, every execution.period); a receiver that hears nothing from a provider for
  // execution.detection_timeout, or hears it withdraw, re-negotiates; a helper that loses a
  // sensor withdraws from what it can no longer produce. The mission ends execution.duration
  // after the robot's mission start: a robot still negotiating then reports failure. Off: the
  // paper's protocol.
  ExecutionOptions execution;
  // The trial's retransmission policy (retransmission.hpp, the same budget every protocol gets):
  // each confirmation is resent up to count times, interval apart; acknowledged: until the
  // provider's first stream arrives (the stream is the acknowledgement; without the execution
  // phase there is none, so nothing is resent). nullopt: one confirmation (the paper).
  std::optional<RetransmissionPolicy> confirmations;

  // The paper's protocol (the defaults).
  static AsymtreDOptions paper() { return {}; }
  // The options that make copies of the simple team negotiate at n = 1000 (addressed replies,
  // a reply back-off of 0.2 s, serving while negotiating).
  static AsymtreDOptions at_scale();

  std::string validate() const;  // empty when valid, else "field: problem"
};

// Every wire::MessageKind (the paper's six, HelpEnded and Stream), indexed by kind - 1.
inline constexpr std::size_t kMessageKinds = 8;

// Per-robot figures: the agent's measurement sink. It only writes them; nothing reads them back.
struct AgentStats {
  std::array<std::uint64_t, kMessageKinds> sent{};   // by wire::MessageKind - 1
  std::array<std::uint64_t, kMessageKinds> bytes{};  // bytes sent by kind
  std::map<std::size_t, std::uint64_t> sizes;        // encoded size -> messages sent
  std::uint64_t received = 0;
  std::uint64_t rank_messages = 0;     // messages received while waiting to rank (Eq. 3's e)
  std::uint64_t replies = 0;           // complex replies addressed to it
  std::uint64_t operations = 0;        // utility evaluations and comparisons
  std::uint64_t rounds = 0;            // complex-request rounds
  std::optional<double> solved_at;     // seconds after its mission start when it last obtained a solution
  std::optional<double> failed_at;     // seconds after its mission start when it reported failure
  std::optional<double> completed_at;  // sequential help: when its helpers finished
  // Execution phase and recovery.
  std::uint64_t streams_received = 0;  // stream messages from its providers for its round
  std::uint64_t detections = 0;        // providers given up after the detection timeout
  std::uint64_t withdrawals = 0;       // receivers it withdrew from (a sensor failed)
  std::uint64_t renegotiations = 0;    // times it lost its solution and negotiated again
  std::uint64_t stale_streams = 0;     // streams it answered with a cancellation (not its provider)
  std::uint64_t partial_streams = 0;   // streams from its provider that left out an item it takes from it
  std::uint64_t cap_withdrawals = 0;   // solutions given up: its coalition was over the cap (check_cap)
  std::uint64_t sensor_failures = 0;
  std::optional<double> executing_at;  // first Moment::kExecuting
  bool unconfirmed = false;            // solved at the mission end, never confirmed: it reported failure
};

class AsymtreDAgent final : public Agent {
 public:
  // Knows only what its robot is programmed with; max_to_help, the coalition cap and the
  // default timeouts come from knowledge.library.parameters. Starts `start_delay` after start.
  AsymtreDAgent(const RobotKnowledge& knowledge, const AsymtreDOptions& options, Time start_delay, AgentStats& stats);

  void start(Runtime& rt) override;
  void on_revive(Runtime& rt) override;
  void on_message(RobotId from, std::span<const std::uint8_t> bytes) override;
  // Its sensor `sensor` fails: its own model changes; it withdraws from the receivers it can no
  // longer serve and, when its own solution needs the sensor, negotiates again for itself.
  void on_sensor_failure(int sensor) override;
  // The robot leaves the team (TeamChange Leave): it withdraws from every partner, then takes
  // no further part and reports no belief.
  void leave();
  bool departed() const { return departed_; }

  // Final state.
  RobotId self() const { return self_; }
  const core::Problem& model() const { return *model_; }                // its own model (changes with a sensor failure)
  int own() const { return own_; }                                      // potential-solution index in its own model, -1 = none
  const std::vector<RobotId>& providers() const { return providers_; }  // per item, team ids
  bool serves(RobotId r) const { return receivers_.count(r) != 0; }
  bool failed() const { return phase_ == Phase::kFailed; }
  // Sequential help: when the earliest help session still running ends, after its mission start
  // (kForever: none).
  Time next_help_end() const;
  std::size_t open_holds() const { return holds_.size(); }  // offers still held for requesters
  // Items this robot asks for, in request order (wire item positions index this list).
  const std::vector<int>& wanted() const { return wanted_; }
  // What it believes at this moment: its assignment (receipts name providers by team id) and
  // every (receiver, item) it believes it provides.
  Belief belief() const;

 private:
  enum class Phase {
    kIdle,
    kSimpleRequesting,   // step 1: simple requests out, counting potential helpers pn
    kPriorityWait,       // step 1: waiting pn * pn_wait before the complex requests
    kComplexRequesting,  // step 1: complex requests out; offers collected for step 3
    kSolved,
    kFailed,
  };
  struct Offer {
    RobotId from;
    int item;  // index into the model's items()
    double utility;
    std::uint64_t arrival;  // FCFS order
  };
  // Step 3: the offers picked for one potential solution.
  struct Candidate {
    int solution = -1;
    double utility = 0.0;
    std::uint64_t last_arrival = 0;   // latest arrival among its picks (FCFS between solutions)
    std::vector<const Offer*> picks;  // per received item
  };
  // Step 2: a requester's latest complex request, kept to know what a confirmation refers to.
  struct Request {
    std::uint32_t round = 0;
    std::vector<std::optional<core::ReceivedItem>> items;  // by position; nullopt: not a model item
  };
  struct Hold {
    std::uint32_t round;
    std::set<std::uint32_t> offered;  // request item positions still open
    TimerId expiry;
  };
  struct Help {  // sequential help: the timer that ends the help to one receiver
    std::uint32_t round;
    TimerId timer;
    Time due;
  };

  void reset();
  void mark(Moment m);
  void send(wire::Message m, std::optional<RobotId> to = std::nullopt);
  std::vector<wire::Item> request_items() const;
  double secs() const { return to_seconds(mission_time(*rt_)); }  // its figures count from the mission start
  void observe(const wire::Message& m);
  void link(RobotId provider, RobotId receiver);
  void unlink(RobotId provider, RobotId receiver);
  bool may_offer(RobotId from, const wire::ComplexRequest& m) const;
  int merged_size(const std::set<RobotId>& robots) const;  // with self
  bool within_coalition_cap(const std::set<RobotId>& with) const;
  void check_cap();
  bool fits_cap(const std::set<RobotId>& joined, RobotId helper) const;

  // Step 1: make request (requester side).
  void begin();
  void make_simple_request();
  void after_simple_replies();
  void make_complex_request();
  void repeat_or_fail(const std::function<void()>& again);
  void collect_pn(RobotId from, const wire::SimpleReply& m);
  void collect_offer(RobotId from, const wire::ComplexReply& m);

  // Step 2: serve request and submit help (helper side).
  bool settled() const { return phase_ == Phase::kSolved || phase_ == Phase::kFailed; }
  bool serving() const { return settled() || options_.serve_while_negotiating; }
  void send_addressed(wire::Message m, RobotId to);
  // The robots `from` helps directly or indirectly, in the helps graph as heard (view_, which
  // holds this robot's own edges too).
  std::set<RobotId> downstream_of(RobotId from) const;
  bool upstream(RobotId r) const;
  bool relies_on(RobotId r) const;  // its own solution takes information from r (or upstream(r))  // r helps this robot, directly or not
                                    // (serving while negotiating)
  bool has_capacity_for(RobotId r) const;
  int item_index(const wire::Item& it) const;
  const std::optional<core::Service>& service(int item) const;
  bool fresh_request(RobotId from, std::uint32_t round);
  void serve_simple_request(RobotId from, const wire::SimpleRequest& m);
  void serve_complex_request(RobotId from, const wire::ComplexRequest& m);
  void on_confirmation(RobotId from, const wire::Confirmation& m);
  std::optional<core::ReceivedItem> requested_item(RobotId from, std::uint32_t round, std::uint32_t position) const;
  void commit(RobotId r, std::uint32_t round, std::uint32_t position, const core::ReceivedItem& item);
  void release(RobotId r);
  void expire(RobotId r);
  void stop_helping(RobotId r);
  void finish_helping(RobotId r);

  // Step 3: rank and confirm help (requester side).
  void rank_and_confirm();
  std::optional<Candidate> rank() const;
  std::optional<Candidate> rank_solution(int solution) const;
  const Offer* best_offer(int item, const std::set<RobotId>& joined) const;
  static bool better_offer(const Offer& o, const Offer& top);
  static bool better_candidate(const Candidate& c, const Candidate& best);
  std::uint32_t position_of(int item) const;
  void settle_solved(int k, std::vector<RobotId> prov);
  void settle_failed();

  // Withdrawals.
  void on_cancellation(RobotId from, const wire::Cancellation& m);
  void on_help_ended(RobotId from, const wire::HelpEnded& m);
  void lose_solution();
  void renegotiate();

  // Execution phase.
  bool executing() const { return options_.execution.enabled && !mission_over_; }
  void emit_stream(RobotId receiver);
  void on_stream(RobotId from, const wire::Stream& m);
  void on_silent(RobotId provider);
  std::uint64_t positions_from(RobotId provider) const;
  void end_mission();
  void become_confirmed();
  void end_confirmation();
  void after_settle_solved();
  bool can_provide(const core::ReceivedItem& item) const;
  void withdraw_unservable();
  void compute_wanted();

  static constexpr core::RobotIdx kMe = 0;  // this robot in model_
  RobotKnowledge knowledge_;                // what it is programmed with (a sensor failure edits its own type)
  std::unique_ptr<core::Problem> model_;    // own_problem(knowledge_): its parameters are the library's
  AsymtreDOptions options_;
  Time reply_, window_, confirmation_, pn_wait_, execution_, backoff_;
  RobotId self_;
  Time start_delay_;
  AgentStats& stats_;
  Runtime* rt_ = nullptr;
  std::vector<int> wanted_;

  Phase phase_ = Phase::kIdle;
  int own_ = -1;
  bool completed_ = false;    // sequential help: its helpers have finished
  RobotId last_helped_ = -1;  // sequential help: the receiver whose help ended last (where it is)
  std::vector<RobotId> providers_;
  std::map<RobotId, std::set<core::ReceivedItem>> receivers_;  // confirmed: what it provides to whom
  std::map<RobotId, std::uint32_t> serving_round_;             // the receiver's round those items were confirmed in
  std::map<RobotId, std::uint64_t> serving_items_;             // their request positions in that round (bit i: position i)
  std::map<RobotId, Request> requests_;
  std::map<RobotId, std::uint32_t> voided_;  // requester -> last round offered before it re-negotiated
  // Newest round heard per requester (by id; kNoRound: none), kept across reset(). A vector, as
  // every robot hears every request on the shared medium (a map was n^2 nodes at scale).
  static constexpr std::int64_t kNoRound = -1;
  std::vector<std::int64_t> last_request_;
  std::map<RobotId, Hold> holds_;
  std::map<RobotId, Help> helping_;
  std::vector<Offer> offers_;
  std::set<RobotId> responders_;
  // provider -> receivers heard of, indexed by the provider's id (every robot hears every
  // confirmation on the shared medium, so a hash map per robot was n^2 nodes at scale).
  std::vector<std::vector<RobotId>> view_;
  int view_edges_from_ = 0;                                             // providers with at least one receiver heard of
  const std::vector<RobotId>* heard_receivers(RobotId provider) const;  // nullptr when none heard
  std::uint32_t round_ = 0, next_round_ = 1;
  std::uint64_t arrivals_ = 0;
  Time window_end_ = 0;
  TimerId timer_ = kNoTimer;
  mutable std::vector<RobotId> scratch_;  // upstream()'s visit list

  StreamSender streams_;
  StreamMonitor monitor_;
  std::map<RobotId, Retransmitter> confirm_tx_;  // per provider, under options_.confirmations
  std::set<RobotId> unheard_;                    // providers not heard yet since it settled (kExecuting)
  std::set<RobotId> probed_;                     // silent providers sent the confirmation again, once
  TimerId alone_timer_ = kNoTimer;               // a solved robot nobody confirmed starts executing alone
  bool mission_over_ = false;
  // Confirmed at the end (as central/replicated, paper/MODEL.md "Plans confirmed at the end"):
  // from the mission end (the freeze: nothing is negotiated any more) streams run two more
  // detection timeouts with kStreamConfirmed once the helper is confirmed; a robot is confirmed
  // when every provider streamed confirmed since the freeze (one with no provider at once);
  // unconfirmed at the end it reports failure.
  bool confirmed_ = false;
  std::set<RobotId> confirmed_by_;  // providers heard streaming confirmed since the freeze
  bool departed_ = false;
};

}  // namespace asymtre::distributed
