#include "asymtre/distributed/asymtre_d_agent.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace asymtre::distributed {

namespace {
using core::RobotIdx;
constexpr double kTie = 1e-9;  // utilities closer than this are equal (ties go FCFS)
std::size_t kind_index(wire::MessageKind k) { return static_cast<std::size_t>(k) - 1; }
}  // namespace

std::string AsymtreDOptions::validate() const {
  auto positive = [](const std::optional<double>& v) { return !v || (std::isfinite(*v) && *v > 0); };
  if (!positive(reply_timeout)) return "reply_timeout: must be a positive number of seconds";
  if (!positive(request_window)) return "request_window: must be a positive number of seconds";
  if (!positive(confirmation_timeout)) return "confirmation_timeout: must be a positive number of seconds";
  if (!std::isfinite(pn_wait) || pn_wait < 0) return "pn_wait: must be >= 0 seconds";
  if (!std::isfinite(execution_time) || execution_time <= 0) return "execution_time: must be > 0 seconds";
  return {};
}

AsymtreDAgent::AsymtreDAgent(const core::Problem& problem, const AsymtreDOptions& options, core::RobotIdx self,
                             Time start_delay, AgentStats& stats)
    : p_(problem), options_(options), self_(self), start_delay_(start_delay), stats_(stats) {
  const core::Timeouts& t = problem.scenario().parameters.timeouts;
  reply_ = seconds(options.reply_timeout.value_or(t.reply));
  window_ = seconds(options.request_window.value_or(t.request_window));
  confirmation_ = seconds(options.confirmation_timeout.value_or(t.confirmation));
  pn_wait_ = seconds(options.pn_wait);
  execution_ = seconds(options.execution_time);
  // Items this robot could ever ask for: the union over its potential solutions.
  std::set<int> items;
  for (const auto& sol : p_.potential(self_)) items.insert(sol.receive.begin(), sol.receive.end());
  wanted_.assign(items.begin(), items.end());
}

// Every robot keeps the helps graph it has heard about: confirmations and cancellations are
// broadcast, so on the shared medium all views agree up to messages in flight or lost.
void AsymtreDAgent::observe(const wire::Message& m) {
  if (const auto* c = std::get_if<wire::Confirmation>(&m)) {
    view_.insert({c->to, c->from});  // provider, receiver
  } else if (const auto* a = std::get_if<wire::Cancellation>(&m)) {
    view_.erase({a->from, a->to});
    view_.erase({a->to, a->from});
  }
}

// Size of the coalition this robot and `robots` would form together (one weakly connected
// component of the helps graph as this robot knows it).
int AsymtreDAgent::merged_size(const std::set<core::RobotIdx>& robots) const {
  std::set<core::RobotIdx> seen(robots.begin(), robots.end());
  seen.insert(self_);
  std::vector<core::RobotIdx> stack(seen.begin(), seen.end());
  while (!stack.empty()) {
    const core::RobotIdx x = stack.back();
    stack.pop_back();
    for (const auto& [a, b] : view_) {
      const core::RobotIdx y = a == x ? b : (b == x ? a : -1);
      if (y >= 0 && seen.insert(y).second) stack.push_back(y);
    }
  }
  return static_cast<int>(seen.size());
}

const std::optional<core::Service>& AsymtreDAgent::service(int item) const { return p_.service(self_, completed_ ? -1 : own_, item); }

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

void AsymtreDAgent::on_message(RobotId from, std::span<const std::uint8_t> bytes) {
  ++stats_.received;
  if (phase_ == Phase::Requesting) ++stats_.rank_messages;
  // Most traffic is broadcast replies meant for other robots; handle() ignores those, so they
  // need no decoding (counted above all the same).
  if (const auto to = wire::peek_reply_addressee(bytes); to && *to != self_) return;
  const wire::DecodeResult r = wire::decode(bytes);
  const wire::Message* m = wire::message_if(r);
  if (!m) return;  // malformed bytes from the network are ignored, never trusted
  if (std::visit([&](const auto& msg) { return msg.from == from; }, *m)) observe(*m);
  std::visit([&](const auto& msg) { handle(from, msg); }, *m);
}

void AsymtreDAgent::reset() {
  phase_ = Phase::Idle;
  own_ = -1;
  completed_ = false;
  providers_.clear();
  receivers_.clear();
  view_.clear();
  holds_.clear();
  offers_.clear();
  responders_.clear();
  timer_ = kNoTimer;
}

void AsymtreDAgent::send(wire::Message m, std::optional<RobotId> to) {
  observe(m);
  Bytes b = wire::encode(m);
  const std::size_t k = kind_index(wire::kind_of(m));
  ++stats_.sent[k];
  stats_.bytes[k] += b.size();
  ++stats_.sizes[b.size()];
  if (to)
    rt_->send(*to, std::move(b));
  else
    rt_->broadcast(std::move(b));
}

std::vector<wire::Item> AsymtreDAgent::request_items() const {
  std::vector<wire::Item> out;
  for (int i : wanted_) {
    const core::ReceivedItem& it = p_.items()[static_cast<std::size_t>(i)];
    out.push_back({static_cast<std::uint32_t>(it.info), static_cast<std::uint32_t>(it.sent),
                   static_cast<std::uint32_t>(it.via)});
  }
  return out;
}

void AsymtreDAgent::begin() {
  timer_ = kNoTimer;
  if (p_.self_sufficient(self_)) {
    // Non-super-additive setting: a robot that can do the task alone asks for nothing.
    ++stats_.operations;
    settle_solved(p_.best_local(self_), {});
    return;
  }
  if (wanted_.empty()) {  // no potential solution at all
    settle_failed();
    return;
  }
  window_end_ = rt_->now() + window_;
  if (options_.simple_requests)
    probe();
  else
    request();
}

void AsymtreDAgent::probe() {
  phase_ = Phase::Probing;
  responders_.clear();
  round_ = next_round_++;
  send(wire::SimpleRequest{self_, round_, request_items()});
  timer_ = rt_->schedule(reply_, [this] { after_probe(); });
}

void AsymtreDAgent::after_probe() {
  timer_ = kNoTimer;
  const auto pn = static_cast<Time>(responders_.size());
  if (pn == 0) {
    retry_or_fail([this] { probe(); });
    return;
  }
  // Robots with fewer potential helpers ask first: they have fewer chances.
  phase_ = Phase::PnWait;
  timer_ = rt_->schedule(pn * pn_wait_, [this] {
    timer_ = kNoTimer;
    // The request window (Table III: repeat requests, then report failure) counts from the
    // first complex request, so a long priority wait in a large team does not use it up.
    window_end_ = rt_->now() + window_;
    request();
  });
}

void AsymtreDAgent::request() {
  phase_ = Phase::Requesting;
  offers_.clear();
  round_ = next_round_++;
  ++stats_.rounds;
  send(wire::ComplexRequest{self_, round_, request_items()});
  timer_ = rt_->schedule(reply_, [this] { rank(); });
}

void AsymtreDAgent::retry_or_fail(const std::function<void()>& again) {
  if (rt_->now() + reply_ > window_end_) {
    settle_failed();
    return;
  }
  again();
}

void AsymtreDAgent::rank() {
  timer_ = kNoTimer;
  const auto& sols = p_.potential(self_);
  const auto& cap = p_.scenario().parameters.max_coalition_size;
  int best = -1;
  double best_u = 0.0;
  std::uint64_t best_last = 0;
  std::vector<const Offer*> best_pick;
  for (std::size_t k = 0; k < sols.size(); ++k) {
    const auto& s = sols[k];
    if (s.local()) continue;
    double u = p_.local_utility(self_, static_cast<int>(k));
    ++stats_.operations;
    std::uint64_t last = 0;
    std::vector<const Offer*> pick;
    std::set<RobotIdx> joined;  // helpers picked so far, for the coalition-size cap
    for (int item : s.receive) {
      const Offer* top = nullptr;
      for (const Offer& o : offers_) {
        if (o.item != item) continue;
        ++stats_.operations;
        if (top && o.utility <= top->utility + kTie) continue;  // earlier arrival wins ties
        if (cap && !joined.count(o.from)) {
          std::set<RobotIdx> with = joined;
          with.insert(o.from);
          if (merged_size(with) > *cap) continue;
        }
        top = &o;
      }
      if (!top) break;
      pick.push_back(top);
      joined.insert(top->from);
      u += top->utility;
      last = std::max(last, top->arrival);
    }
    if (pick.size() != s.receive.size()) continue;
    if (best < 0 || u > best_u + kTie || (u > best_u - kTie && last < best_last)) {
      best = static_cast<int>(k);
      best_u = u;
      best_last = last;
      best_pick = std::move(pick);
    }
  }
  std::set<RobotIdx> repliers;
  for (const Offer& o : offers_) repliers.insert(o.from);
  if (best < 0) {
    for (RobotIdx h : repliers) send(wire::Cancellation{self_, h, round_, 0});
    offers_.clear();
    retry_or_fail([this] { request(); });
    return;
  }
  std::vector<RobotIdx> prov;
  std::set<RobotIdx> chosen;
  for (const Offer* o : best_pick) {
    prov.push_back(o->from);
    chosen.insert(o->from);
    send(wire::Confirmation{self_, o->from, round_, position_of(o->item)});
  }
  // Releases the others at once; the broadcast confirmations release them too (Sec. III.B).
  for (RobotIdx h : repliers)
    if (!chosen.count(h)) send(wire::Cancellation{self_, h, round_, 0});
  offers_.clear();
  settle_solved(best, std::move(prov));
}

std::uint32_t AsymtreDAgent::position_of(int item) const {
  return static_cast<std::uint32_t>(std::find(wanted_.begin(), wanted_.end(), item) - wanted_.begin());
}

void AsymtreDAgent::settle_solved(int k, std::vector<RobotIdx> prov) {
  phase_ = Phase::Solved;
  own_ = k;
  providers_ = std::move(prov);
  stats_.solved_at = secs();
}

void AsymtreDAgent::settle_failed() {
  phase_ = Phase::Failed;
  own_ = -1;
  providers_.clear();
  stats_.failed_at = secs();
}

void AsymtreDAgent::lose_solution() {
  for (RobotIdx h : providers_) send(wire::Cancellation{self_, h, round_, 0});
  for (const auto& [r, _] : receivers_) send(wire::Cancellation{self_, r, 0, 0});
  receivers_.clear();
  for (const auto& [r, h] : holds_) {
    rt_->cancel(h.expiry);
    send(wire::Cancellation{self_, r, h.round, 0});
  }
  holds_.clear();
  own_ = -1;
  providers_.clear();
  stats_.solved_at.reset();
  window_end_ = rt_->now() + window_;
  request();
}

bool AsymtreDAgent::has_capacity_for(RobotIdx r) const {
  if (receivers_.count(r) || holds_.count(r)) return true;
  return static_cast<int>(receivers_.size() + holds_.size()) < p_.scenario().parameters.max_to_help;
}

int AsymtreDAgent::item_index(const wire::Item& it) const {
  return p_.find_item({static_cast<int>(it.info), static_cast<int>(it.sent), static_cast<int>(it.cs)});
}

void AsymtreDAgent::handle(RobotId from, const wire::SimpleRequest& m) {
  if (m.from != from || from == self_ || !serving() || !has_capacity_for(from)) return;
  for (std::uint32_t i = 0; i < m.items.size(); ++i) {
    const int item = item_index(m.items[i]);
    if (item >= 0 && service(item)) {
      send(wire::SimpleReply{self_, from, m.request_id, i});
      return;  // one reply per request: it only counts potential helpers
    }
  }
}

void AsymtreDAgent::handle(RobotId from, const wire::ComplexRequest& m) {
  if (m.from != from || from == self_ || !serving() || !has_capacity_for(from)) return;
  Hold h{m.request_id, {}, kNoTimer};
  for (std::uint32_t i = 0; i < m.items.size(); ++i) {
    const int item = item_index(m.items[i]);
    if (item < 0) continue;
    ++stats_.operations;  // utility of the service (Eq. 2)
    const auto& sv = service(item);
    if (!sv) continue;
    h.offered.insert(i);
    send(wire::ComplexReply{self_, from, m.request_id, i, static_cast<float>(sv->utility)});
  }
  if (h.offered.empty() || receivers_.count(from)) return;
  release(from);
  h.expiry = rt_->schedule(confirmation_, [this, from] { expire(from); });
  holds_[from] = std::move(h);
}

void AsymtreDAgent::handle(RobotId from, const wire::SimpleReply& m) {
  if (m.to == self_ && m.from == from && phase_ == Phase::Probing && m.request_id == round_) responders_.insert(from);
}

void AsymtreDAgent::handle(RobotId from, const wire::ComplexReply& m) {
  if (m.to != self_ || m.from != from || phase_ != Phase::Requesting || m.request_id != round_) return;
  if (m.item >= wanted_.size() || !std::isfinite(m.utility)) return;
  ++stats_.replies;
  offers_.push_back({from, wanted_[m.item], static_cast<double>(m.utility), arrivals_++});
}

void AsymtreDAgent::handle(RobotId from, const wire::Confirmation& m) {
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
  const bool held = it != holds_.end() && it->second.round == m.request_id;
  const auto& cap = p_.scenario().parameters.max_coalition_size;
  const bool fits = !cap || merged_size({self_, from}) <= *cap;
  if (fits && serving() && (held || has_capacity_for(from))) {
    release(from);
    receivers_[from].insert(m.item);
    if (options_.sequential_help)
      rt_->schedule(execution_, [this, from] { finish_helping(from); });
  } else {
    release(from);
    send(wire::Cancellation{self_, from, m.request_id, m.item});  // cannot honour it
  }
}

void AsymtreDAgent::handle(RobotId from, const wire::Cancellation& m) {
  if (m.from != from || m.to != self_) {
    // Overheard release of a helper: a robot that failed may try again (sequential help).
    if (options_.sequential_help && m.item == kHelpEnded && phase_ == Phase::Failed && receivers_.empty()) begin();
    return;
  }
  if (m.item == kHelpEnded) {  // sequential help: the task is done, nothing was withdrawn
    // What it had only through that help is gone: from now on it serves like a robot
    // without a solution of its own.
    if (phase_ == Phase::Solved && !stats_.completed_at) stats_.completed_at = secs();
    completed_ = true;
    return;
  }
  if (holds_.count(from)) release(from);
  receivers_.erase(from);
  if (phase_ == Phase::Requesting && m.request_id == round_)
    std::erase_if(offers_, [from](const Offer& o) { return o.from == from; });
  // A provider withdrew its help.
  if (phase_ == Phase::Solved && std::find(providers_.begin(), providers_.end(), from) != providers_.end())
    lose_solution();
}

void AsymtreDAgent::release(RobotIdx r) {
  auto it = holds_.find(r);
  if (it == holds_.end()) return;
  rt_->cancel(it->second.expiry);
  holds_.erase(it);
}

void AsymtreDAgent::expire(RobotIdx r) {
  auto it = holds_.find(r);
  if (it == holds_.end()) return;
  const std::uint32_t round = it->second.round;
  holds_.erase(it);
  send(wire::Cancellation{self_, r, round, 0});
}

void AsymtreDAgent::finish_helping(RobotIdx r) {
  if (!receivers_.erase(r)) return;
  send(wire::Cancellation{self_, r, 0, kHelpEnded});  // failed robots may try again
}

}  // namespace asymtre::distributed
