// The ASyMTRe-D negotiation agent (paper Sec. III.B) as a state machine over the Runtime
// interface: make request (simple requests to count potential helpers pn, a wait proportional
// to pn, complex requests), serve request and submit help (first come first served, capacity
// max_to_help held until confirmed, released or timed out), rank and confirm help (best utility,
// ties first come first served; broadcast confirmations release the other helpers).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "asymtre/core/problem.hpp"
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

  std::string validate() const;  // empty when valid, else "field: problem"
};

inline constexpr std::size_t kMessageKinds = 6;
// Cancellation item marking "my help has ended" (sequential help), as opposed to a release.
inline constexpr std::uint32_t kHelpEnded = 0xffff;

// Per-robot figures.
struct AgentStats {
  std::array<std::uint64_t, kMessageKinds> sent{};   // by wire::MessageKind - 1
  std::array<std::uint64_t, kMessageKinds> bytes{};  // bytes sent by kind
  std::map<std::size_t, std::uint64_t> sizes;        // encoded size -> messages sent
  std::uint64_t received = 0;
  std::uint64_t rank_messages = 0;  // messages received while waiting to rank (Eq. 3's e)
  std::uint64_t replies = 0;        // complex replies addressed to it
  std::uint64_t operations = 0;     // utility evaluations and comparisons
  std::uint64_t rounds = 0;         // complex-request rounds
  std::optional<double> solved_at;  // virtual seconds when it last obtained a solution
  std::optional<double> failed_at;  // virtual seconds when it reported failure
  std::optional<double> completed_at;  // sequential help: when its helpers finished
};

class AsymtreDAgent final : public Agent {
 public:
  // Reads only robot `self`'s rows of the model. Starts negotiating `start_delay` after start.
  AsymtreDAgent(const core::Problem& problem, const AsymtreDOptions& options, core::RobotIdx self,
                Time start_delay, AgentStats& stats);

  void start(Runtime& rt) override;
  void on_revive(Runtime& rt) override;
  void on_message(RobotId from, std::span<const std::uint8_t> bytes) override;

  // Final state.
  int own() const { return own_; }  // potential-solution index, -1 = none
  const std::vector<core::RobotIdx>& providers() const { return providers_; }  // per item
  bool serves(core::RobotIdx r) const { return receivers_.count(r) != 0; }
  bool failed() const { return phase_ == Phase::Failed; }
  // Items this robot asks for, in request order (wire item positions index this list).
  const std::vector<int>& wanted() const { return wanted_; }

 private:
  enum class Phase { Idle, Probing, PnWait, Requesting, Solved, Failed };
  struct Offer {
    core::RobotIdx from;
    int item;  // scenario item index
    double utility;
    std::uint64_t arrival;  // FCFS order
  };
  struct Hold {
    std::uint32_t round;
    std::set<std::uint32_t> offered;  // request item positions still open
    TimerId expiry;
  };

  void reset();
  void send(wire::Message m, std::optional<RobotId> to = std::nullopt);
  std::vector<wire::Item> request_items() const;
  double secs() const { return to_seconds(rt_->now()); }

  // requester side
  void begin();
  void probe();
  void after_probe();
  void request();
  void retry_or_fail(const std::function<void()>& again);
  void rank();
  std::uint32_t position_of(int item) const;
  void settle_solved(int k, std::vector<core::RobotIdx> prov);
  void settle_failed();
  void lose_solution();

  void observe(const wire::Message& m);
  int merged_size(const std::set<core::RobotIdx>& robots) const;  // with self

  // helper side
  bool serving() const { return phase_ == Phase::Solved || phase_ == Phase::Failed; }
  bool has_capacity_for(core::RobotIdx r) const;
  int item_index(const wire::Item& it) const;
  const std::optional<core::Service>& service(int item) const;
  void release(core::RobotIdx r);
  void expire(core::RobotIdx r);
  void finish_helping(core::RobotIdx r);

  void handle(RobotId from, const wire::SimpleRequest& m);
  void handle(RobotId from, const wire::ComplexRequest& m);
  void handle(RobotId from, const wire::SimpleReply& m);
  void handle(RobotId from, const wire::ComplexReply& m);
  void handle(RobotId from, const wire::Confirmation& m);
  void handle(RobotId from, const wire::Cancellation& m);

  const core::Problem& p_;
  AsymtreDOptions options_;
  Time reply_, window_, confirmation_, pn_wait_, execution_;
  core::RobotIdx self_;
  Time start_delay_;
  AgentStats& stats_;
  Runtime* rt_ = nullptr;
  std::vector<int> wanted_;

  Phase phase_ = Phase::Idle;
  int own_ = -1;
  bool completed_ = false;  // sequential help: its helpers have finished
  std::vector<core::RobotIdx> providers_;
  std::map<core::RobotIdx, std::set<std::uint32_t>> receivers_;
  std::map<core::RobotIdx, Hold> holds_;
  std::vector<Offer> offers_;
  std::set<core::RobotIdx> responders_;
  std::set<std::pair<core::RobotIdx, core::RobotIdx>> view_;  // (provider, receiver) heard of
  std::uint32_t round_ = 0, next_round_ = 1;
  std::uint64_t arrivals_ = 0;
  Time window_end_ = 0;
  TimerId timer_ = kNoTimer;
};

}  // namespace asymtre::distributed
