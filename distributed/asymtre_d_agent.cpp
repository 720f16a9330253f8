#include "asymtre/distributed/asymtre_d_agent.hpp"

#include "asymtre/core/coalition.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace asymtre::distributed {

namespace {
constexpr double kTie = 1e-9;  // utilities closer than this are equal (ties go FCFS)
std::size_t kind_index(wire::MessageKind k) { return static_cast<std::size_t>(k) - 1; }
// Streams run two detection timeouts past the mission end: the confirmation (end_confirmation).
ExecutionOptions confirming(ExecutionOptions e) {
  e.duration += 2 * e.detection_timeout;
  return e;
}
// Robot `id`'s entry of a per-robot table, nullptr when `id` is negative or beyond the table.
template <class Table>
auto* entry(Table& table, RobotId id) {
  return id < 0 || static_cast<std::size_t>(id) >= table.size() ? nullptr : &table[static_cast<std::size_t>(id)];
}
// Robot `id`'s entry (id >= 0), the table grown first to at least the team size if needed.
template <class T>
T& grown_entry(std::vector<T>& table, RobotId id, int team_size, const T& fill) {
  const auto at = static_cast<std::size_t>(id);
  if (at >= table.size()) table.resize(std::max(at + 1, static_cast<std::size_t>(team_size)), fill);
  return table[at];
}
}  // namespace

std::string AsymtreDOptions::validate() const {
  auto positive = [](const std::optional<double>& v) { return !v || (std::isfinite(*v) && *v > 0); };
  if (!positive(reply_timeout)) return "reply_timeout: must be a positive number of seconds";
  if (!positive(request_window)) return "request_window: must be a positive number of seconds";
  if (!positive(confirmation_timeout)) return "confirmation_timeout: must be a positive number of seconds";
  if (!std::isfinite(pn_wait) || pn_wait < 0) return "pn_wait: must be >= 0 seconds";
  if (!std::isfinite(execution_time) || execution_time <= 0) return "execution_time: must be > 0 seconds";
  if (!std::isfinite(reply_backoff) || reply_backoff < 0) return "reply_backoff: must be >= 0 seconds";
  if (reply_backoff > 0 && reply_timeout && reply_backoff >= *reply_timeout)
    return "reply_backoff: must be shorter than reply_timeout (replies would miss every round)";
  if (confirmations)
    if (std::string e = confirmations->validate("confirmations"); !e.empty()) return e;
  if (execution.enabled) return execution.validate();
  return {};
}

AsymtreDOptions AsymtreDOptions::at_scale() {
  AsymtreDOptions o;
  o.broadcast_replies = false;
  o.reply_backoff = 0.2;
  o.serve_while_negotiating = true;
  return o;
}

AsymtreDAgent::AsymtreDAgent(const RobotKnowledge& knowledge, const AsymtreDOptions& options, Time start_delay, AgentStats& stats)
    : knowledge_(knowledge),
      model_(std::make_unique<core::Problem>(own_problem(knowledge))),
      options_(options),
      self_(knowledge.self),
      start_delay_(start_delay),
      stats_(stats),
      streams_(confirming(options.execution), [this](RobotId r) { emit_stream(r); }),
      monitor_(options.execution, [this](RobotId p) { on_silent(p); }) {
  if (const std::string e = knowledge.validate(); !e.empty()) throw std::invalid_argument("knowledge." + e);
  if (options.execution.enabled)
    if (const std::string e = options.execution.validate(); !e.empty()) throw std::invalid_argument(e);
  const core::Timeouts& t = model_->scenario().parameters.timeouts;
  reply_ = seconds(options.reply_timeout.value_or(t.reply));
  window_ = seconds(options.request_window.value_or(t.request_window));
  confirmation_ = seconds(options.confirmation_timeout.value_or(t.confirmation));
  pn_wait_ = seconds(options.pn_wait);
  execution_ = seconds(options.execution_time);
  backoff_ = seconds(options.reply_backoff);
  if (backoff_ >= reply_) throw std::invalid_argument("reply_backoff: must be shorter than the reply timeout");
  compute_wanted();
}

// Items this robot could ever ask for: the union over its potential solutions.
void AsymtreDAgent::compute_wanted() {
  std::set<int> items;
  for (const auto& sol : model_->potential(kMe)) items.insert(sol.receive.begin(), sol.receive.end());
  wanted_.assign(items.begin(), items.end());
}

Belief AsymtreDAgent::belief() const {
  Belief b;
  if (departed_) return b;
  b.waiting = !settled();
  // While the confirmation runs (after the mission end) it still believes its solution; one
  // still unconfirmed at its end reports failure (end_confirmation), so no final belief is
  // unconfirmed.
  if (own_ >= 0) b.own = core::make_assignment(*model_, kMe, own_, providers_);  // providers_: team ids
  for (const auto& [r, items] : receivers_)
    for (const core::ReceivedItem& it : items) b.provides.push_back({r, it});
  return b;
}

// Every robot keeps the helps graph it has heard about: confirmations and cancellations are
// broadcast, so on the shared medium all views agree up to messages in flight or lost.
void AsymtreDAgent::observe(const wire::Message& m) {
  // Only the coalition-size cap and serving while negotiating read the view.
  if (!model_->scenario().parameters.max_coalition_size && !options_.serve_while_negotiating) return;
  if (const auto* c = std::get_if<wire::Confirmation>(&m)) {
    link(c->to, c->from);  // provider, receiver
  } else if (const auto* a = std::get_if<wire::Cancellation>(&m)) {
    unlink(a->from, a->to);
    unlink(a->to, a->from);
  } else if (const auto* e = std::get_if<wire::HelpEnded>(&m)) {
    unlink(e->from, e->to);
    unlink(e->to, e->from);
  } else if (const auto* st = std::get_if<wire::Stream>(&m)) {
    link(st->from, st->to);  // an edge whose confirmation this robot missed (or forgot, dead)
  }
}

void AsymtreDAgent::link(RobotId provider, RobotId receiver) {
  if (provider < 0 || receiver < 0) return;
  std::vector<RobotId>& rs = grown_entry(view_, provider, knowledge_.team_size, {});
  if (std::find(rs.begin(), rs.end(), receiver) != rs.end()) return;
  if (rs.empty()) ++view_edges_from_;
  rs.push_back(receiver);
}

const std::vector<RobotId>* AsymtreDAgent::heard_receivers(RobotId provider) const { return entry(view_, provider); }

void AsymtreDAgent::unlink(RobotId provider, RobotId receiver) {
  std::vector<RobotId>* rs = entry(view_, provider);
  if (!rs || rs->empty()) return;
  std::erase(*rs, receiver);
  if (rs->empty()) --view_edges_from_;
}

// Size of the coalition this robot and `robots` would form together (one weakly connected
// component of the helps graph as this robot knows it).
int AsymtreDAgent::merged_size(const std::set<RobotId>& robots) const {
  std::set<std::pair<RobotId, RobotId>> edges;
  for (std::size_t p = 0; p < view_.size(); ++p)
    for (RobotId r : view_[p]) edges.insert({static_cast<RobotId>(p), r});
  return core::merged_coalition_size(edges, robots, self_);
}

bool AsymtreDAgent::within_coalition_cap(const std::set<RobotId>& with) const {
  const auto& cap = model_->scenario().parameters.max_coalition_size;
  return !cap || merged_size(with) <= *cap;
}

// Whether adding `helper` to the helpers `joined` so far keeps the coalition within the cap.
bool AsymtreDAgent::fits_cap(const std::set<RobotId>& joined, RobotId helper) const {
  if (!model_->scenario().parameters.max_coalition_size || joined.count(helper)) return true;
  std::set<RobotId> with = joined;
  with.insert(helper);
  return within_coalition_cap(with);
}

const std::optional<core::Service>& AsymtreDAgent::service(int item) const { return model_->service(kMe, completed_ ? -1 : own_, item); }

void AsymtreDAgent::start(Runtime& rt) {
  rt_ = &rt;
  reset();
  timer_ = rt_->schedule(start_delay_, [this] { begin(); });
}

void AsymtreDAgent::on_revive(Runtime& rt) {
  // A revived robot has lost its commitments (its partners were told nothing): start over.
  rt_ = &rt;
  reset();
  begin();
}

void AsymtreDAgent::mark(Moment m) {
  if (m == Moment::kExecuting && !stats_.executing_at) stats_.executing_at = secs();
  rt_->mark(m);
}

void AsymtreDAgent::on_message(RobotId from, std::span<const std::uint8_t> bytes) {
  if (departed_) return;
  ++stats_.received;
  if (phase_ == Phase::kComplexRequesting) ++stats_.rank_messages;
  // Most traffic is broadcast replies meant for other robots; the handlers ignore those, so they
  // need no decoding (counted above all the same).
  if (const auto to = wire::peek_reply_addressee(bytes); to && *to != self_) return;
  const wire::DecodeResult r = wire::decode(bytes);
  const wire::Message* m = wire::message_if(r);
  if (!m) {  // malformed bytes from the network are rejected, never trusted
    rt_->reject(Rejection::kMalformed);
    return;
  }
  if (std::visit([&](const auto& msg) { return msg.from == from; }, *m)) observe(*m);
  std::visit(
      [&](const auto& msg) {
        using T = std::decay_t<decltype(msg)>;
        if constexpr (std::is_same_v<T, wire::SimpleRequest>) {
          if (fresh_request(from, msg.request_id)) serve_simple_request(from, msg);
        } else if constexpr (std::is_same_v<T, wire::ComplexRequest>) {
          if (!fresh_request(from, msg.request_id)) return;
          if (backoff_ > 0) {
            if (!may_offer(from, msg)) return;
            // First come first served on this helper's own randomised clock (option).
            const auto delay = static_cast<Time>(rt_->rng().below(static_cast<std::uint64_t>(backoff_) + 1));
            rt_->schedule(delay, [this, from, msg] { serve_complex_request(from, msg); });
          } else {
            serve_complex_request(from, msg);
          }
        } else if constexpr (std::is_same_v<T, wire::SimpleReply>) collect_pn(from, msg);
        else if constexpr (std::is_same_v<T, wire::ComplexReply>) collect_offer(from, msg);
        else if constexpr (std::is_same_v<T, wire::Confirmation>) on_confirmation(from, msg);
        else if constexpr (std::is_same_v<T, wire::Cancellation>) on_cancellation(from, msg);
        else if constexpr (std::is_same_v<T, wire::HelpEnded>) on_help_ended(from, msg);
        else if constexpr (std::is_same_v<T, wire::Stream>) on_stream(from, msg);
        else static_assert(sizeof(T) == 0, "message kind without a handler");
      },
      *m);
  if (std::holds_alternative<wire::Confirmation>(*m) || std::holds_alternative<wire::Stream>(*m)) check_cap();
}

// Under a coalition cap two requesters that rank at once, each within the cap as far as it has
// heard, can confirm helpers that merge their coalitions beyond it (soak seed 11 trial 2296: r7
// took r2 and r6, r8 took r2, at the same instant; r2 heard r8 before it heard r7's
// confirmation of r6). Once this robot's view (confirmations and streams, which under a cap go
// to everyone) shows its coalition over the cap, the coalition's highest-id receiver gives its
// solution up and negotiates again, seeing the others' edges.
void AsymtreDAgent::check_cap() {
  const auto& cap = model_->scenario().parameters.max_coalition_size;
  if (!cap || !options_.execution.enabled || phase_ != Phase::kSolved || providers_.empty()) return;
  std::vector<RobotId> members{self_};
  RobotId top_receiver = -1;
  for (std::size_t i = 0; i < members.size(); ++i) {
    const RobotId r = members[i];
    for (std::size_t p = 0; p < view_.size(); ++p)
      for (RobotId q : view_[p]) {
        const auto provider = static_cast<RobotId>(p);
        if (provider != r && q != r) continue;
        top_receiver = std::max(top_receiver, q);
        for (RobotId x : {provider, q})
          if (std::find(members.begin(), members.end(), x) == members.end()) members.push_back(x);
      }
  }
  if (static_cast<int>(members.size()) <= *cap || top_receiver != self_) return;
  ++stats_.cap_withdrawals;
  lose_solution();
}

// A requester numbers its rounds upwards over its whole life (they survive its death), so a
// round heard from it before is a replay: rejected before it can renew a hold or draw replies.
bool AsymtreDAgent::fresh_request(RobotId from, std::uint32_t round) {
  if (from < 0) return false;  // the runtime screens senders; never an index
  std::int64_t& last = grown_entry(last_request_, from, knowledge_.team_size, kNoRound);
  if (last != kNoRound && round <= last) {
    rt_->reject(Rejection::kDuplicate);
    return false;
  }
  last = round;
  return true;
}

void AsymtreDAgent::reset() {
  phase_ = Phase::kIdle;
  own_ = -1;
  completed_ = false;
  providers_.clear();
  receivers_.clear();
  requests_.clear();
  voided_.clear();
  view_.clear();
  view_edges_from_ = 0;
  holds_.clear();
  helping_.clear();  // the runtime dropped their timers with the robot
  offers_.clear();
  responders_.clear();
  timer_ = kNoTimer;
  serving_round_.clear();
  serving_items_.clear();
  unheard_.clear();
  probed_.clear();
  alone_timer_ = kNoTimer;
  mission_over_ = false;
  confirmed_ = false;
  confirmed_by_.clear();
  if (!options_.execution.enabled) return;
  streams_.attach(*rt_);
  monitor_.attach(*rt_);
  const Time end = options_.execution.end_on(*rt_), last = confirming(options_.execution).end_on(*rt_);
  if (rt_->now() < end) rt_->schedule(end - rt_->now(), [this] { end_mission(); });
  else mission_over_ = true;
  if (rt_->now() < last) rt_->schedule(last - rt_->now(), [this] { end_confirmation(); });
}

void AsymtreDAgent::send(wire::Message m, std::optional<RobotId> to) {
  observe(m);
  Bytes b = wire::encode(m);
  const wire::MessageKind kind = wire::kind_of(m);
  const std::size_t k = kind_index(kind);
  ++stats_.sent[k];
  stats_.bytes[k] += b.size();
  ++stats_.sizes[b.size()];
  if (to) rt_->send(*to, std::move(b));
  else rt_->broadcast(std::move(b));
  if (kind == wire::MessageKind::kSimpleReply || kind == wire::MessageKind::kComplexReply) mark(Moment::kFirstReply);
  else if (kind == wire::MessageKind::kConfirmation) mark(Moment::kConfirmed);
  else if (kind == wire::MessageKind::kStream) mark(Moment::kExecuting);
}

// Replies, and cancellations that only release an offer (no helps edge to withdraw): to
// everyone (the paper), or addressed when broadcast_replies is false.
void AsymtreDAgent::send_addressed(wire::Message m, RobotId to) {
  if (options_.broadcast_replies) send(std::move(m));
  else send(std::move(m), to);
}

std::set<RobotId> AsymtreDAgent::downstream_of(RobotId from) const {
  std::set<RobotId> seen;
  std::vector<RobotId> stack{from};
  while (!stack.empty()) {
    const RobotId r = stack.back();
    stack.pop_back();
    if (const std::vector<RobotId>* rs = heard_receivers(r))
      for (RobotId q : *rs)
        if (seen.insert(q).second) stack.push_back(q);
  }
  return seen;
}

std::vector<wire::Item> AsymtreDAgent::request_items() const {
  std::vector<wire::Item> out;
  for (int i : wanted_) {
    const core::ReceivedItem& it = model_->items()[static_cast<std::size_t>(i)];
    out.push_back({static_cast<std::uint32_t>(it.info), static_cast<std::uint32_t>(it.sent), static_cast<std::uint32_t>(it.via)});
  }
  return out;
}

// ---- Step 1: make request ---------------------------------------------------------------------

void AsymtreDAgent::begin() {
  timer_ = kNoTimer;
  if (model_->self_sufficient(kMe)) {
    // Non-super-additive setting: a robot that can do the task alone asks for nothing.
    ++stats_.operations;
    settle_solved(model_->best_local(kMe), {});
    return;
  }
  if (wanted_.empty() || (options_.execution.enabled && mission_over_)) {  // no potential solution, or no time left
    settle_failed();
    return;
  }
  window_end_ = rt_->now() + window_;
  if (options_.simple_requests) make_simple_request();
  else make_complex_request();
}

void AsymtreDAgent::make_simple_request() {
  phase_ = Phase::kSimpleRequesting;
  responders_.clear();
  round_ = next_round_++;
  send(wire::SimpleRequest{self_, round_, request_items()});
  timer_ = rt_->schedule(reply_, [this] { after_simple_replies(); });
}

void AsymtreDAgent::collect_pn(RobotId from, const wire::SimpleReply& m) {
  if (m.to != self_ || m.from != from) return;
  if (phase_ != Phase::kSimpleRequesting || m.request_id != round_) rt_->reject(Rejection::kUnsolicited);
  else if (!responders_.insert(from).second) rt_->reject(Rejection::kDuplicate);
}

void AsymtreDAgent::after_simple_replies() {
  timer_ = kNoTimer;
  const auto pn = static_cast<Time>(responders_.size());
  if (pn == 0) {
    repeat_or_fail([this] { make_simple_request(); });
    return;
  }
  // Robots with fewer potential helpers ask first: they have fewer chances.
  phase_ = Phase::kPriorityWait;
  timer_ = rt_->schedule(pn * pn_wait_, [this] {
    timer_ = kNoTimer;
    // The request window (Table III: repeat requests, then report failure) counts from the
    // first complex request, so a long priority wait in a large team does not use it up.
    window_end_ = rt_->now() + window_;
    make_complex_request();
  });
}

void AsymtreDAgent::make_complex_request() {
  phase_ = Phase::kComplexRequesting;
  offers_.clear();
  round_ = next_round_++;
  ++stats_.rounds;
  send(wire::ComplexRequest{self_, round_, request_items()});
  timer_ = rt_->schedule(reply_, [this] { rank_and_confirm(); });
}

void AsymtreDAgent::collect_offer(RobotId from, const wire::ComplexReply& m) {
  if (m.to != self_ || m.from != from) return;
  // An offer for a round that is not open, or for an item it did not ask for.
  if (phase_ != Phase::kComplexRequesting || m.request_id != round_ || m.item >= wanted_.size() || !std::isfinite(m.utility)) {
    rt_->reject(Rejection::kUnsolicited);
    return;
  }
  const int item = wanted_[m.item];
  if (std::any_of(offers_.begin(), offers_.end(), [&](const Offer& o) { return o.from == from && o.item == item; })) {
    rt_->reject(Rejection::kDuplicate);  // a helper offers an item once per round
    return;
  }
  ++stats_.replies;
  offers_.push_back({from, item, static_cast<double>(m.utility), arrivals_++});
}

void AsymtreDAgent::repeat_or_fail(const std::function<void()>& again) {
  if (rt_->now() + reply_ > window_end_) {
    settle_failed();
    return;
  }
  again();
}

// ---- Step 2: serve request and submit help ----------------------------------------------------

bool AsymtreDAgent::has_capacity_for(RobotId r) const {
  if (receivers_.count(r) || holds_.count(r)) return true;
  return static_cast<int>(receivers_.size() + holds_.size()) < model_->scenario().parameters.max_to_help;
}

int AsymtreDAgent::item_index(const wire::Item& it) const {
  return model_->find_item({static_cast<int>(it.info), static_cast<int>(it.sent), static_cast<int>(it.cs)});
}

// Serving while negotiating: a robot that (indirectly) helps this one gets no offer from it.
bool AsymtreDAgent::upstream(RobotId r) const {
  if (!options_.serve_while_negotiating || view_edges_from_ == 0) return false;
  // Depth-first from r along provider -> receiver; the helps graph is small around a robot
  // (out-degree <= k), so a vector is enough to remember what was visited.
  std::vector<RobotId>& seen = scratch_;
  seen.assign(1, r);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    const std::vector<RobotId>* const rs = heard_receivers(seen[i]);
    if (rs == nullptr) continue;
    for (RobotId q : *rs) {
      if (q == self_) return true;
      if (std::find(seen.begin(), seen.end(), q) == seen.end()) seen.push_back(q);
    }
  }
  return false;
}

// Never help a robot this one's own solution takes information from (the helps graph stays
// acyclic: a provider that re-negotiates while its withdrawal is lost would otherwise be offered
// what it itself sends), nor, serving while negotiating, one upstream of it as far as heard.
bool AsymtreDAgent::relies_on(RobotId r) const {
  if (own_ >= 0 && !completed_ && std::find(providers_.begin(), providers_.end(), r) != providers_.end()) return true;
  return upstream(r);
}

void AsymtreDAgent::serve_simple_request(RobotId from, const wire::SimpleRequest& m) {
  if (m.from != from || from == self_ || !serving() || !has_capacity_for(from) || relies_on(from)) return;
  for (std::uint32_t i = 0; i < m.items.size(); ++i) {
    const int item = item_index(m.items[i]);
    if (item >= 0 && service(item)) {
      send_addressed(wire::SimpleReply{self_, from, m.request_id, i}, from);
      return;  // one reply per request: it only counts potential helpers
    }
  }
}

// Whether this robot would offer anything for request `m` now.
bool AsymtreDAgent::may_offer(RobotId from, const wire::ComplexRequest& m) const {
  if (m.from != from || from == self_ || !serving() || !has_capacity_for(from) || relies_on(from)) return false;
  return std::any_of(m.items.begin(), m.items.end(), [this](const wire::Item& it) {
    const int item = item_index(it);
    return item >= 0 && service(item).has_value();
  });
}

void AsymtreDAgent::serve_complex_request(RobotId from, const wire::ComplexRequest& m) {
  if (m.from != from || from == self_ || !serving() || !has_capacity_for(from) || relies_on(from)) return;
  Request& req = requests_[from];
  req = {m.request_id, {}};
  Hold h{m.request_id, {}, kNoTimer};
  for (std::uint32_t i = 0; i < m.items.size(); ++i) {
    const int item = item_index(m.items[i]);
    req.items.push_back(item >= 0 ? std::optional(model_->items()[static_cast<std::size_t>(item)]) : std::nullopt);
    if (item < 0) continue;
    ++stats_.operations;  // utility of the service (Eq. 2)
    const auto& sv = service(item);
    if (!sv) continue;
    h.offered.insert(i);
    send_addressed(wire::ComplexReply{self_, from, m.request_id, i, static_cast<float>(sv->utility)}, from);
  }
  if (h.offered.empty() || receivers_.count(from)) return;
  release(from);
  h.expiry = rt_->schedule(confirmation_, [this, from] { expire(from); });
  holds_[from] = std::move(h);
}

// What position `position` of `from`'s request `round` asked for; nullopt when it does not know.
std::optional<core::ReceivedItem> AsymtreDAgent::requested_item(RobotId from, std::uint32_t round, std::uint32_t position) const {
  const auto it = requests_.find(from);
  if (it == requests_.end() || it->second.round != round || position >= it->second.items.size()) return std::nullopt;
  return it->second.items[position];
}

void AsymtreDAgent::on_confirmation(RobotId from, const wire::Confirmation& m) {
  if (m.from != from) return;
  auto it = holds_.find(from);
  if (m.to != self_) {
    // Overheard: the requester took someone else for this item.
    if (it != holds_.end() && it->second.round == m.request_id) {
      it->second.offered.erase(m.item);
      if (it->second.offered.empty()) release(from);
    }
    return;
  }
  const auto req = requests_.find(from);
  if (req == requests_.end() || req->second.round != m.request_id || m.item >= req->second.items.size()) {
    // A confirmation of a request it does not hold (never made, superseded, or forgotten when
    // this robot died): rejected, no hold or help changes. A round the requester did send gets
    // the usual refusal, so a requester this robot forgot re-negotiates.
    rt_->reject(Rejection::kUnsolicited);
    const std::int64_t* last = entry(last_request_, from);
    if (last && *last != kNoRound && m.request_id <= *last) send(wire::Cancellation{self_, from, m.request_id, m.item});
    return;
  }
  mark(Moment::kConfirmed);
  const bool held = it != holds_.end() && it->second.round == m.request_id;
  const bool fits = within_coalition_cap({self_, from});
  auto item = requested_item(from, m.request_id, m.item);
  if (item && !can_provide(*item)) item.reset();  // it lost what it offered (a sensor failed)
  // Serving while negotiating: never help a robot that (indirectly) helps this one.
  const bool acyclic = !relies_on(from);
  const auto v = voided_.find(from);
  const bool void_offer = v != voided_.end() && m.request_id <= v->second;  // offered before it re-negotiated
  const bool honour = fits && acyclic && !void_offer && item && serving() && (held || has_capacity_for(from));  // before the release
  release(from);
  if (honour) commit(from, m.request_id, m.item, *item);
  else send(wire::Cancellation{self_, from, m.request_id, m.item});  // cannot honour it
}

void AsymtreDAgent::commit(RobotId r, std::uint32_t round, std::uint32_t position, const core::ReceivedItem& item) {
  // A confirmation of a newer round replaces what an older one asked (its cancellation was lost).
  auto sr = serving_round_.find(r);
  if (sr != serving_round_.end() && sr->second != round) {
    receivers_.erase(r);
    serving_items_.erase(r);
    streams_.remove(r);  // so the new round's first stream goes out at once
  }
  serving_round_[r] = round;
  const bool streaming = streams_.streams_to(r);
  receivers_[r].insert(item);
  serving_items_[r] |= std::uint64_t{1} << position;  // position < wire::kMaxItems = 64 (decoded request)
  if (executing()) {
    if (streaming) streams_.ack(r);  // confirmed again (it heard nothing): answer at once
    else streams_.add(r);            // the first stream acknowledges the confirmation
  }
  if (!options_.sequential_help) return;
  // One timer per receiver and help session: a receiver confirmed again in a new round (after
  // a release) gets a fresh execution time, not the rest of the old one.
  auto h = helping_.find(r);
  if (h != helping_.end() && h->second.round == round) return;  // another item of the same session
  if (h != helping_.end()) rt_->cancel(h->second.timer);
  Time duration = execution_;
  if (options_.help_duration)
    if (const std::optional<double> s = options_.help_duration(self_, last_helped_, r); s && std::isfinite(*s) && *s > 0.0)
      duration = seconds(*s);
  helping_[r] = {round, rt_->schedule(duration, [this, r] { finish_helping(r); }), rt_->now() + duration};
}

Time AsymtreDAgent::next_help_end() const {
  Time t = kForever;
  for (const auto& [r, h] : helping_) t = std::min(t, h.due);
  return t == kForever ? t : t - rt_->mission_start();
}

void AsymtreDAgent::release(RobotId r) {
  auto it = holds_.find(r);
  if (it == holds_.end()) return;
  rt_->cancel(it->second.expiry);
  holds_.erase(it);
}

void AsymtreDAgent::expire(RobotId r) {
  auto it = holds_.find(r);
  if (it == holds_.end()) return;
  const std::uint32_t round = it->second.round;
  holds_.erase(it);
  send_addressed(wire::Cancellation{self_, r, round, 0}, r);
}

// The receiver is no longer served (it released this helper, or this helper withdrew).
void AsymtreDAgent::stop_helping(RobotId r) {
  receivers_.erase(r);
  serving_round_.erase(r);
  serving_items_.erase(r);
  streams_.remove(r);
  if (auto h = helping_.find(r); h != helping_.end()) {
    rt_->cancel(h->second.timer);
    helping_.erase(h);
  }
}

// Sequential help: the execution time is over; failed robots may try again.
void AsymtreDAgent::finish_helping(RobotId r) {
  const auto h = helping_.find(r);
  if (h == helping_.end()) return;
  const std::uint32_t round = h->second.round;
  helping_.erase(h);
  if (!receivers_.erase(r)) return;
  serving_round_.erase(r);
  serving_items_.erase(r);
  streams_.remove(r);
  last_helped_ = r;
  send(wire::HelpEnded{self_, r, round});
}

// ---- Step 3: rank and confirm help ------------------------------------------------------------

// Higher utility wins; offers are scanned in arrival order, so a tie keeps the earlier one.
bool AsymtreDAgent::better_offer(const Offer& o, const Offer& top) { return o.utility > top.utility + kTie; }

// Higher total utility wins; a tie goes to the solution whose picks all arrived earliest.
bool AsymtreDAgent::better_candidate(const Candidate& c, const Candidate& best) {
  return c.utility > best.utility + kTie || (c.utility > best.utility - kTie && c.last_arrival < best.last_arrival);
}

// The best offer for `item` whose helper keeps the coalition within the cap, given the helpers
// `joined` so far for this solution.
const AsymtreDAgent::Offer* AsymtreDAgent::best_offer(int item, const std::set<RobotId>& joined) const {
  const Offer* top = nullptr;
  for (const Offer& o : offers_) {
    if (o.item != item) continue;
    ++stats_.operations;
    if (top && !better_offer(o, *top)) continue;
    if (!fits_cap(joined, o.from)) continue;
    top = &o;
  }
  return top;
}

// Ranking for one potential solution: the best offer per received item; nullopt when an item
// has none.
std::optional<AsymtreDAgent::Candidate> AsymtreDAgent::rank_solution(int solution) const {
  const core::PotentialSolution& s = model_->potential(kMe)[static_cast<std::size_t>(solution)];
  Candidate c{solution, model_->local_utility(kMe, solution), 0, {}};
  ++stats_.operations;
  std::set<RobotId> joined;  // helpers picked so far, for the coalition-size cap
  for (int item : s.receive) {
    const Offer* top = best_offer(item, joined);
    if (!top) return std::nullopt;
    c.picks.push_back(top);
    joined.insert(top->from);
    c.utility += top->utility;
    c.last_arrival = std::max(c.last_arrival, top->arrival);
  }
  return c;
}

std::optional<AsymtreDAgent::Candidate> AsymtreDAgent::rank() const {
  std::optional<Candidate> best;
  const auto& sols = model_->potential(kMe);
  for (std::size_t k = 0; k < sols.size(); ++k) {
    if (sols[k].local()) continue;
    std::optional<Candidate> c = rank_solution(static_cast<int>(k));
    if (c && (!best || better_candidate(*c, *best))) best = std::move(c);
  }
  return best;
}

void AsymtreDAgent::rank_and_confirm() {
  timer_ = kNoTimer;
  std::set<RobotId> repliers;
  for (const Offer& o : offers_) repliers.insert(o.from);
  if (options_.serve_while_negotiating) {
    // Serving while negotiating: no help from a robot this one (indirectly) helps.
    const std::set<RobotId> below = downstream_of(self_);
    if (!below.empty()) std::erase_if(offers_, [&below](const Offer& o) { return below.count(o.from) != 0; });
  }
  const std::optional<Candidate> best = rank();
  if (!best) {
    for (RobotId h : repliers) send_addressed(wire::Cancellation{self_, h, round_, 0}, h);
    offers_.clear();
    repeat_or_fail([this] { make_complex_request(); });
    return;
  }
  std::vector<RobotId> prov;
  std::set<RobotId> chosen;
  for (const Offer* o : best->picks) {
    prov.push_back(o->from);
    chosen.insert(o->from);
    const wire::Confirmation c{self_, o->from, round_, position_of(o->item)};
    if (!options_.confirmations) {
      send(c);
      continue;
    }
    // Resent while it still stands (same round, still solved) and, acknowledged, until the
    // provider's first stream is heard.
    const RobotId to = o->from;
    const std::uint32_t round = round_;
    confirm_tx_[to].start(
        *rt_, *options_.confirmations,
        [this, c, round](int attempt) {
          if (attempt == 0 || (round_ == round && phase_ == Phase::kSolved)) send(c);
        },
        [this, to, round] { return round_ != round || phase_ != Phase::kSolved || !unheard_.count(to); });
  }
  // Releases the others at once; the broadcast confirmations release them too (Sec. III.B).
  for (RobotId h : repliers)
    if (!chosen.count(h)) send_addressed(wire::Cancellation{self_, h, round_, 0}, h);
  offers_.clear();
  settle_solved(best->solution, std::move(prov));
}

std::uint32_t AsymtreDAgent::position_of(int item) const {
  return static_cast<std::uint32_t>(std::find(wanted_.begin(), wanted_.end(), item) - wanted_.begin());
}

void AsymtreDAgent::settle_solved(int k, std::vector<RobotId> prov) {
  phase_ = Phase::kSolved;
  own_ = k;
  providers_ = std::move(prov);
  stats_.solved_at = secs();
  if (executing()) after_settle_solved();
  else if (options_.execution.enabled && mission_over_ && providers_.empty()) become_confirmed();
}

void AsymtreDAgent::settle_failed() {
  phase_ = Phase::kFailed;
  own_ = -1;
  providers_.clear();
  stats_.failed_at = secs();
  if (options_.execution.enabled) monitor_.clear();
}

// ---- Withdrawals ------------------------------------------------------------------------------

void AsymtreDAgent::on_cancellation(RobotId from, const wire::Cancellation& m) {
  if (m.from != from || m.to != self_) return;
  if (holds_.count(from)) release(from);
  // A cancellation of an older round than the one it serves is stale (the receiver confirmed
  // it again since); 0 = withdraw everything.
  const auto sr = serving_round_.find(from);
  if (m.request_id == 0 || sr == serving_round_.end() || m.request_id >= sr->second) stop_helping(from);
  if (phase_ == Phase::kComplexRequesting && m.request_id == round_)
    std::erase_if(offers_, [from](const Offer& o) { return o.from == from; });
  // A provider withdrew its help (0), or its offer for the round it was confirmed in ended.
  if (phase_ == Phase::kSolved && (m.request_id == 0 || m.request_id == round_) &&
      std::find(providers_.begin(), providers_.end(), from) != providers_.end())
    lose_solution();
}

void AsymtreDAgent::on_help_ended(RobotId from, const wire::HelpEnded& m) {
  if (m.from != from) return;
  if (m.to != self_) {
    // Overheard: a helper is free again, so a robot that failed may try again.
    if (options_.sequential_help && phase_ == Phase::kFailed && receivers_.empty()) begin();
    return;
  }
  // The task is done, nothing was withdrawn. What it had only through that help is gone: from
  // now on it serves like a robot without a solution of its own.
  if (phase_ == Phase::kSolved && !stats_.completed_at) stats_.completed_at = secs();
  completed_ = true;
}

void AsymtreDAgent::lose_solution() {
  ++stats_.renegotiations;
  for (RobotId h : providers_) send(wire::Cancellation{self_, h, round_, 0});
  for (const auto& [r, _] : receivers_) send(wire::Cancellation{self_, r, 0, 0});
  receivers_.clear();
  serving_round_.clear();
  serving_items_.clear();
  if (options_.execution.enabled) {
    streams_.clear();
    monitor_.clear();
    unheard_.clear();
  }
  for (const auto& [r, h] : helping_) rt_->cancel(h.timer);
  helping_.clear();
  for (const auto& [r, h] : holds_) {
    rt_->cancel(h.expiry);
    send_addressed(wire::Cancellation{self_, r, h.round, 0}, r);
  }
  holds_.clear();
  // Offers made before are void: a confirmation of one of them that comes now (a receiver that
  // missed the cancellations above re-confirms) is refused, not honoured — honouring it could
  // close a cycle of help through the providers it is about to take.
  for (const auto& [r, req] : requests_) voided_[r] = req.round;
  own_ = -1;
  providers_.clear();
  stats_.solved_at.reset();
  renegotiate();
}

// Negotiates again for itself (complex requests at once: it knows it needs help), or settles
// when its model says so; after the mission end it reports failure instead.
void AsymtreDAgent::renegotiate() {
  if (timer_ != kNoTimer) rt_->cancel(timer_);
  timer_ = kNoTimer;
  offers_.clear();
  if (options_.execution.enabled && mission_over_) {
    settle_failed();
    return;
  }
  if (model_->self_sufficient(kMe)) {
    ++stats_.operations;
    settle_solved(model_->best_local(kMe), {});
    return;
  }
  if (wanted_.empty()) {
    settle_failed();
    return;
  }
  window_end_ = rt_->now() + window_;
  make_complex_request();
}

// ---- Execution phase --------------------------------------------------------------------------

bool AsymtreDAgent::can_provide(const core::ReceivedItem& item) const {
  const int i = model_->find_item(item);
  return i >= 0 && service(i).has_value();
}

void AsymtreDAgent::emit_stream(RobotId receiver) {
  const auto sr = serving_round_.find(receiver);
  if (sr == serving_round_.end()) return;
  std::uint32_t id = sr->second;
  const auto items = receivers_.find(receiver);
  if (confirmed_ && items != receivers_.end() &&
      std::all_of(items->second.begin(), items->second.end(), [this](const core::ReceivedItem& it) { return can_provide(it); }))
    id |= wire::kStreamConfirmed;
  // Under a coalition-size cap streams go to everyone (same airtime on the shared medium): every
  // robot's helps graph, which the cap is checked against, then learns each edge whose broadcast
  // confirmation it missed within a period (soak trial 470). Else to the receiver only.
  const auto served = serving_items_.find(receiver);
  const wire::Stream st{self_, receiver, id, served == serving_items_.end() ? 0 : served->second};
  if (model_->scenario().parameters.max_coalition_size) send(st);
  else send(st, receiver);
}

// Solved: expect every provider's stream; a robot that needs nobody starts executing now, unless
// it may yet help someone (then at its first stream, or alone after a confirmation timeout).
void AsymtreDAgent::after_settle_solved() {
  monitor_.clear();
  unheard_.clear();
  probed_.clear();
  for (RobotId p : providers_) {
    monitor_.expect(p);
    unheard_.insert(p);
  }
  if (!unheard_.empty()) return;
  if (!receivers_.empty()) return;  // it streams (or will at once)
  if (alone_timer_ != kNoTimer) rt_->cancel(alone_timer_);
  alone_timer_ = rt_->schedule(confirmation_, [this] {
    alone_timer_ = kNoTimer;
    if (phase_ == Phase::kSolved) mark(Moment::kExecuting);
  });
}

void AsymtreDAgent::on_stream(RobotId from, const wire::Stream& m) {
  if (m.from != from) return;
  if (!options_.execution.enabled) {
    rt_->reject(Rejection::kUnsolicited);  // nobody streams without an execution phase
    return;
  }
  if (m.to != self_) {
    // Overheard only under a coalition cap (emit_stream; observe() took its edge); else a
    // stream is unicast and never overheard.
    if (!model_->scenario().parameters.max_coalition_size) rt_->reject(Rejection::kMisaddressed);
    return;
  }
  const std::uint32_t round = m.request_id & ~wire::kStreamConfirmed;
  const bool mine =
      phase_ == Phase::kSolved && round == round_ && std::find(providers_.begin(), providers_.end(), from) != providers_.end();
  if (!mine) {
    // A helper serving a confirmation this robot no longer holds (its cancellation was lost,
    // or this robot re-negotiated since): tell it again.
    ++stats_.stale_streams;
    rt_->reject(Rejection::kNotOurHelper);
    send_addressed(wire::Cancellation{self_, from, round, 0}, from);
    return;
  }
  // A stream that leaves out an item this robot takes from `from` (its confirmation of that item
  // was lost, or the helper could not honour it): the helper does not give it everything it
  // believes, so it is not heard. Its silence detection confirms every item again (on_silent),
  // then re-negotiates (soak: tracking teams, two items from one helper).
  if (const std::uint64_t want = positions_from(from); (m.items & want) != want) {
    ++stats_.partial_streams;
    return;
  }
  ++stats_.streams_received;
  monitor_.heard(from);
  probed_.erase(from);
  if (unheard_.erase(from) && unheard_.empty()) mark(Moment::kExecuting);  // everything it needs arrives
  if (mission_over_ && (m.request_id & wire::kStreamConfirmed) && !confirmed_) {
    confirmed_by_.insert(from);
    if (std::all_of(providers_.begin(), providers_.end(), [this](RobotId p) { return confirmed_by_.count(p) != 0; })) become_confirmed();
  }
}

// The request positions (bit i: position i of wanted_) of the items its solution takes from
// `provider`.
std::uint64_t AsymtreDAgent::positions_from(RobotId provider) const {
  std::uint64_t mask = 0;
  if (own_ < 0) return mask;
  const auto& sol = model_->potential(kMe)[static_cast<std::size_t>(own_)];
  for (std::size_t i = 0; i < providers_.size() && i < sol.receive.size(); ++i)
    if (providers_[i] == provider) mask |= std::uint64_t{1} << position_of(sol.receive[i]);
  return mask;
}

// A provider fell silent (dead, out of range, or it never got the confirmation). First it
// confirms again what that provider gives it (a lost confirmation is repaired there, and a
// stream lost by bad luck costs no negotiation); silent once more, it negotiates again.
void AsymtreDAgent::on_silent(RobotId provider) {
  if (phase_ != Phase::kSolved || std::find(providers_.begin(), providers_.end(), provider) == providers_.end()) return;
  ++stats_.detections;
  if (probed_.insert(provider).second) {
    const auto& sol = model_->potential(kMe)[static_cast<std::size_t>(own_)];
    for (std::size_t i = 0; i < providers_.size() && i < sol.receive.size(); ++i)
      if (providers_[i] == provider) send(wire::Confirmation{self_, provider, round_, position_of(sol.receive[i])});
    monitor_.expect(provider);  // a second detection timeout
    return;
  }
  lose_solution();
}

// The mission is over (the freeze): monitors stop, nothing is negotiated any more; a robot still
// negotiating reports failure. Streams go on, now telling whether the helper is confirmed
// (end_confirmation); a robot that takes nothing from anyone is confirmed at once.
void AsymtreDAgent::end_mission() {
  mission_over_ = true;
  monitor_.clear();
  if (phase_ == Phase::kSimpleRequesting || phase_ == Phase::kPriorityWait || phase_ == Phase::kComplexRequesting) {
    if (timer_ != kNoTimer) rt_->cancel(timer_);
    timer_ = kNoTimer;
    offers_.clear();
    settle_failed();
  }
  if (providers_.empty()) become_confirmed();
}

// Confirmed: its receivers hear so at once, not a period later (confirmation climbs the chains).
void AsymtreDAgent::become_confirmed() {
  if (confirmed_) return;
  confirmed_ = true;
  for (const auto& [r, _] : receivers_) streams_.ack(r);
}

// The confirmation is over: streams stop. A solved robot some provider never confirmed to since
// the freeze (its withdrawal lost, its confirmed streams lost, or it was itself unconfirmed)
// does not know its solution works: it reports failure. No message goes out any more.
void AsymtreDAgent::end_confirmation() {
  streams_.clear();
  if (phase_ != Phase::kSolved || confirmed_) return;
  stats_.unconfirmed = true;
  receivers_.clear();  // they were not confirmed either: nothing went out confirmed from here
  serving_round_.clear();
  serving_items_.clear();
  settle_failed();
}

// The receivers it can no longer serve (its model changed) are told so and dropped.
void AsymtreDAgent::withdraw_unservable() {
  std::vector<RobotId> gone;
  for (const auto& [r, items] : receivers_)
    if (!std::all_of(items.begin(), items.end(), [this](const core::ReceivedItem& it) { return can_provide(it); })) gone.push_back(r);
  for (RobotId r : gone) {
    ++stats_.withdrawals;
    stop_helping(r);
    send(wire::Cancellation{self_, r, 0, 0});
  }
  std::vector<RobotId> unheld;
  for (const auto& entry : holds_) {
    // Named copies: clang 14 cannot capture structured bindings in a lambda.
    const RobotId r = entry.first;
    const std::uint32_t round = entry.second.round;
    const bool any = std::any_of(entry.second.offered.begin(), entry.second.offered.end(), [&](std::uint32_t pos) {
      const auto it = requested_item(r, round, pos);
      return it && can_provide(*it);
    });
    if (!any) unheld.push_back(r);
  }
  for (RobotId r : unheld) {
    const std::uint32_t round = holds_[r].round;
    release(r);
    send_addressed(wire::Cancellation{self_, r, round, 0}, r);
  }
}

void AsymtreDAgent::on_sensor_failure(int sensor) {
  if (!rt_ || departed_) return;
  core::RobotType& type = knowledge_.library.robot_types[static_cast<std::size_t>(knowledge_.robot().type)];
  const auto at = std::find(type.sensors.begin(), type.sensors.end(), sensor);
  if (at == type.sensors.end()) return;  // it has no such sensor: nothing changes
  ++stats_.sensor_failures;
  std::optional<core::Assignment> mine;
  if (own_ >= 0) mine = core::make_assignment(*model_, kMe, own_, providers_);
  type.sensors.erase(at);
  model_ = std::make_unique<core::Problem>(own_problem(knowledge_));
  compute_wanted();
  const int still = mine ? core::find_potential(*model_, kMe, *mine) : -1;
  switch (phase_) {
    case Phase::kIdle:
      return;  // it begins with what it has
    case Phase::kSolved:
      if (still >= 0) {
        own_ = still;
        withdraw_unservable();
        return;
      }
      lose_solution();  // withdraws from its receivers and providers, then negotiates again
      return;
    case Phase::kFailed:
      withdraw_unservable();
      return;
    case Phase::kSimpleRequesting:
    case Phase::kPriorityWait:
    case Phase::kComplexRequesting:
      // Its request lists items of its old model: ask again with the new one.
      withdraw_unservable();
      ++stats_.renegotiations;
      renegotiate();
      return;
  }
}

void AsymtreDAgent::leave() {
  if (!rt_ || departed_) return;
  for (RobotId h : providers_) send(wire::Cancellation{self_, h, round_, 0});
  for (const auto& [r, _] : receivers_) send(wire::Cancellation{self_, r, 0, 0});
  for (const auto& [r, h] : holds_) {
    rt_->cancel(h.expiry);
    send_addressed(wire::Cancellation{self_, r, h.round, 0}, r);
  }
  holds_.clear();
  for (const auto& [r, h] : helping_) rt_->cancel(h.timer);
  helping_.clear();
  if (timer_ != kNoTimer) rt_->cancel(timer_);
  if (alone_timer_ != kNoTimer) rt_->cancel(alone_timer_);
  if (options_.execution.enabled) {
    streams_.clear();
    monitor_.clear();
  }
  reset();
  departed_ = true;
}

}  // namespace asymtre::distributed
