#include "asymtre/distributed/wire.hpp"

#include "asymtre/distributed/byte_codec.hpp"

#include <bit>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <type_traits>

namespace asymtre::distributed::wire {

namespace {

template <class>
[[maybe_unused]] inline constexpr bool kAlwaysFalse = false;

using codec::kMaxU32;
using codec::put_robot;
using codec::put_varint;
using codec::Reader;

template <class Request>
void put_request(Bytes& out, const Request& m) {
  assert(!m.items.empty() && m.items.size() <= kMaxItems);
  put_robot(out, m.from);
  put_varint(out, m.request_id);
  put_varint(out, m.items.size());
  for (const Item& it : m.items) {
    put_varint(out, it.info);
    put_varint(out, it.sent);
    put_varint(out, it.cs);
  }
}

template <class Reply>
void put_reply(Bytes& out, const Reply& m) {
  put_robot(out, m.from);
  put_robot(out, m.to);
  put_varint(out, m.request_id);
  put_varint(out, m.item);
}

template <class Request>
Request get_request(Reader& in) {
  Request m;
  m.from = in.robot("from");
  m.request_id = in.u32("request_id");
  const std::size_t count_at = in.pos();
  // Read the count unbounded first so the error can say how many were claimed.
  const std::uint64_t count = in.varint("item count", kMaxU32);
  if (in.failed()) return m;
  if (count == 0) {
    in.fail(count_at, "item count 0: a request needs at least 1 item");
    return m;
  }
  if (count > kMaxItems) {
    in.fail(count_at, "item count " + std::to_string(count) + " exceeds limit " + std::to_string(kMaxItems));
    return m;
  }
  m.items.reserve(count);
  for (std::uint64_t i = 0; i < count && !in.failed(); ++i) {
    const std::string prefix = "items[" + std::to_string(i) + "].";
    Item it;
    it.info = in.u32(prefix + "info");
    it.sent = in.u32(prefix + "sent");
    it.cs = in.u32(prefix + "cs");
    m.items.push_back(it);
  }
  return m;
}

template <class Reply>
Reply get_reply(Reader& in) {
  Reply m;
  m.from = in.robot("from");
  m.to = in.robot("to");
  m.request_id = in.u32("request_id");
  m.item = in.u32("item");
  return m;
}

template <class Session>
Session get_session(Reader& in) {
  Session m;
  m.from = in.robot("from");
  m.to = in.robot("to");
  m.request_id = in.u32("request_id");
  return m;
}

std::string fmt_float(float f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", static_cast<double>(f));
  return buf;
}

}  // namespace

MessageKind kind_of(const Message& message) {
  return std::visit(
      [](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, SimpleRequest>) return MessageKind::kSimpleRequest;
        else if constexpr (std::is_same_v<T, ComplexRequest>) return MessageKind::kComplexRequest;
        else if constexpr (std::is_same_v<T, SimpleReply>) return MessageKind::kSimpleReply;
        else if constexpr (std::is_same_v<T, ComplexReply>) return MessageKind::kComplexReply;
        else if constexpr (std::is_same_v<T, Confirmation>) return MessageKind::kConfirmation;
        else if constexpr (std::is_same_v<T, Cancellation>) return MessageKind::kCancellation;
        else if constexpr (std::is_same_v<T, HelpEnded>) return MessageKind::kHelpEnded;
        else if constexpr (std::is_same_v<T, Stream>) return MessageKind::kStream;
        else static_assert(kAlwaysFalse<T>, "message kind without a number");
      },
      message);
}

std::string_view kind_name(MessageKind kind) {
  switch (kind) {
    case MessageKind::kSimpleRequest:
      return "SimpleRequest";
    case MessageKind::kComplexRequest:
      return "ComplexRequest";
    case MessageKind::kSimpleReply:
      return "SimpleReply";
    case MessageKind::kComplexReply:
      return "ComplexReply";
    case MessageKind::kConfirmation:
      return "Confirmation";
    case MessageKind::kCancellation:
      return "Cancellation";
    case MessageKind::kHelpEnded:
      return "HelpEnded";
    case MessageKind::kStream:
      return "Stream";
  }
  return "unknown";
}

std::string_view paper_tag(MessageKind kind) {
  switch (kind) {
    case MessageKind::kSimpleRequest:
      return "F1";
    case MessageKind::kComplexRequest:
      return "F2";
    case MessageKind::kSimpleReply:
      return "H1";
    case MessageKind::kComplexReply:
      return "H2";
    case MessageKind::kConfirmation:
      return "C";
    case MessageKind::kCancellation:
      return "A";
    case MessageKind::kHelpEnded:
      return "E";
    case MessageKind::kStream:
      return "S";
  }
  return "?";
}

Bytes encode(const Message& message) {
  Bytes out;
  out.reserve(16);
  out.push_back(kWireVersion);
  out.push_back(static_cast<std::uint8_t>(kind_of(message)));
  std::visit(
      [&out](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, SimpleRequest> || std::is_same_v<T, ComplexRequest>) {
          put_request(out, m);
        } else if constexpr (std::is_same_v<T, HelpEnded> || std::is_same_v<T, Stream>) {
          put_robot(out, m.from);
          put_robot(out, m.to);
          put_varint(out, m.request_id);
          if constexpr (std::is_same_v<T, Stream>) put_varint(out, m.items);
        } else {
          put_reply(out, m);
          if constexpr (std::is_same_v<T, ComplexReply>) {
            assert(std::isfinite(m.utility) && m.utility >= 0.0F);
            codec::put_f32(out, m.utility);
          }
        }
      },
      message);
  return out;
}

DecodeResult decode(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) return DecodeError{"empty message", 0};
  if (bytes[0] != kWireVersion) return DecodeError{"unsupported version " + std::to_string(bytes[0]), 0};
  if (bytes.size() < 2) return DecodeError{"truncated header: missing kind byte", 1};

  Reader in(bytes, 2);
  Message message;
  switch (static_cast<MessageKind>(bytes[1])) {
    case MessageKind::kSimpleRequest:
      message = get_request<SimpleRequest>(in);
      break;
    case MessageKind::kComplexRequest:
      message = get_request<ComplexRequest>(in);
      break;
    case MessageKind::kSimpleReply:
      message = get_reply<SimpleReply>(in);
      break;
    case MessageKind::kComplexReply: {
      auto m = get_reply<ComplexReply>(in);
      const std::size_t at = in.pos();
      m.utility = in.f32("utility");
      if (!in.failed() && !std::isfinite(m.utility)) in.fail(at, "utility is not finite");
      if (!in.failed() && m.utility < 0.0F) in.fail(at, "utility " + fmt_float(m.utility) + " is negative");
      message = m;
      break;
    }
    case MessageKind::kConfirmation:
      message = get_reply<Confirmation>(in);
      break;
    case MessageKind::kCancellation:
      message = get_reply<Cancellation>(in);
      break;
    case MessageKind::kHelpEnded:
      message = get_session<HelpEnded>(in);
      break;
    case MessageKind::kStream: {
      auto m = get_session<Stream>(in);
      m.items = in.varint("items", std::numeric_limits<std::uint64_t>::max());
      message = m;
      break;
    }
    default: {
      char buf[48];
      std::snprintf(buf, sizeof buf, "unknown message kind 0x%02x", static_cast<unsigned>(bytes[1]));
      return DecodeError{buf, 1};
    }
  }
  if (in.failed()) return in.take_error();
  if (in.remaining() != 0) {
    const std::size_t at = in.pos();
    return DecodeError{std::to_string(in.remaining()) + " trailing bytes at byte " + std::to_string(at), at};
  }
  return message;
}

std::optional<RobotId> peek_reply_addressee(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 2 || bytes[0] != kWireVersion) return std::nullopt;
  const auto kind = static_cast<MessageKind>(bytes[1]);
  if (kind != MessageKind::kSimpleReply && kind != MessageKind::kComplexReply) return std::nullopt;
  Reader in(bytes, 2);
  in.robot("from");
  const RobotId to = in.robot("to");
  if (in.failed()) return std::nullopt;
  return to;
}

std::optional<Parties> peek_parties(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 2 || bytes[0] != kWireVersion) return std::nullopt;
  const auto kind = static_cast<MessageKind>(bytes[1]);
  if (kind < MessageKind::kSimpleRequest || kind > MessageKind::kStream) return std::nullopt;
  Reader in(bytes, 2);
  Parties p;
  p.from = in.robot("from");
  if (kind != MessageKind::kSimpleRequest && kind != MessageKind::kComplexRequest) p.to = in.robot("to");
  if (in.failed()) return std::nullopt;
  return p;
}

std::string describe(const Message& message) {
  return std::visit(
      [](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        std::string s(kind_name(kind_of(Message(m))));
        s += "{from=" + std::to_string(m.from);
        if constexpr (std::is_same_v<T, SimpleRequest> || std::is_same_v<T, ComplexRequest>) {
          s += ",request=" + std::to_string(m.request_id) + ",items=[";
          for (std::size_t i = 0; i < m.items.size(); ++i) {
            if (i) s += ",";
            s += "(" + std::to_string(m.items[i].info) + "," + std::to_string(m.items[i].sent) + "," + std::to_string(m.items[i].cs) + ")";
          }
          s += "]";
        } else if constexpr (std::is_same_v<T, HelpEnded> || std::is_same_v<T, Stream>) {
          s += ",to=" + std::to_string(m.to) + ",request=" + std::to_string(m.request_id);
          if constexpr (std::is_same_v<T, Stream>) {
            char mask[24];
            std::snprintf(mask, sizeof mask, "%llx", static_cast<unsigned long long>(m.items));
            s += std::string(",items=0x") + mask;
          }
        } else {
          s += ",to=" + std::to_string(m.to) + ",request=" + std::to_string(m.request_id) + ",item=" + std::to_string(m.item);
          if constexpr (std::is_same_v<T, ComplexReply>) s += ",utility=" + fmt_float(m.utility);
        }
        return s + "}";
      },
      message);
}

}  // namespace asymtre::distributed::wire
