#include "asymtre/distributed/trace.hpp"

#include <nlohmann/json.hpp>

namespace asymtre::distributed {

TraceEvent decode_trace(const TraceRecord& rec) {
  TraceEvent e;
  e.time = rec.time;
  e.event = rec.kind;
  e.from = rec.from;
  e.to = rec.to;
  e.size = rec.size;
  e.reason = rec.reason;
  if (!e.is_message_event() || rec.bytes.empty()) return e;
  if (capwire::is_capability_kind(rec.bytes)) {
    capwire::DecodeResult d = capwire::decode(rec.bytes);
    if (const capwire::Message* m = capwire::message_if(d)) {
      e.type = std::string(capwire::kind_name(capwire::kind_of(*m)));
      e.message = *m;
    }
    return e;
  }
  wire::DecodeResult d = wire::decode(rec.bytes);
  if (const wire::Message* m = wire::message_if(d)) {
    e.type = std::string(wire::paper_tag(wire::kind_of(*m)));
    e.message = *m;
  }
  return e;
}

TraceHook typed_trace(TraceEventHook hook) {
  if (!hook) return nullptr;
  return [hook = std::move(hook)](const TraceRecord& rec) { hook(decode_trace(rec)); };
}

TraceHook jsonl_trace(TraceSink& sink) {
  return [&sink](const TraceRecord& rec) { sink.lines.push_back(to_jsonl(decode_trace(rec))); };
}

std::string describe(const capwire::Message& message) {
  struct V {
    std::string operator()(const capwire::Capability& c) const {
      return "Capability{robot=" + std::to_string(c.robot) + ",epoch=" + std::to_string(c.epoch) + (c.departed ? ",departed" : "") +
             ",sensors=" + std::to_string(c.sensors.size()) + ",schemas=" + std::to_string(c.schemas.size()) +
             ",overrides=" + std::to_string(c.overrides.size()) + "}";
    }
    std::string operator()(const capwire::CapabilityAck& a) const {
      return "CapabilityAck{robot=" + std::to_string(a.robot) + ",epoch=" + std::to_string(a.epoch) + "}";
    }
    std::string operator()(const capwire::SolutionPlan& p) const {
      std::size_t assigned = 0;
      for (const auto& e : p.robots) assigned += e.assigned ? 1 : 0;
      return "SolutionPlan{plan=" + std::to_string(p.plan) + ",robots=" + std::to_string(p.robots.size()) +
             ",assigned=" + std::to_string(assigned) + "}";
    }
    std::string operator()(const capwire::SolutionAck& a) const { return "SolutionAck{plan=" + std::to_string(a.plan) + "}"; }
    std::string operator()(const capwire::Digest& d) const { return "Digest{entries=" + std::to_string(d.entries.size()) + "}"; }
    std::string operator()(const capwire::CapabilityRequest& q) const {
      return "CapabilityRequest{robots=" + std::to_string(q.robots.size()) + "}";
    }
    std::string operator()(const capwire::Heartbeat& h) const {
      return "Heartbeat{term=" + std::to_string(h.term) + ",plan=" + std::to_string(h.plan) + (h.base ? ",base" : "") +
             (h.incarnation ? ",incarnation=" + std::to_string(h.incarnation) : std::string()) + "}";
    }
  };
  return std::visit(V{}, message);
}

std::string to_jsonl(const TraceEvent& e) {
  nlohmann::json j;
  j["t"] = e.time;
  j["event"] = to_string(e.event);
  j["from"] = e.from;
  if (e.is_message_event()) {
    j["to"] = e.to;
    j["size"] = e.size;
    if (const auto* m = std::get_if<wire::Message>(&e.message)) {
      j["type"] = e.type;
      j["msg"] = wire::describe(*m);
    } else if (const auto* c = std::get_if<capwire::Message>(&e.message)) {
      j["type"] = e.type;
      j["msg"] = describe(*c);
    }
    if (e.event == TraceKind::kDrop) j["reason"] = to_string(e.reason);
  }
  return j.dump();
}

}  // namespace asymtre::distributed
