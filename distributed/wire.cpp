#include "distributed/wire.hpp"

#include <bit>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <optional>
#include <type_traits>

namespace asymtre::distributed::wire {

namespace {

template <class>
[[maybe_unused]] inline constexpr bool kAlwaysFalse = false;

constexpr std::uint64_t kMaxRobotId = 0x7fffffff;  // RobotId is int
constexpr std::uint64_t kMaxU32 = 0xffffffff;

void put_varint(Bytes& out, std::uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<std::uint8_t>(v | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<std::uint8_t>(v));
}

void put_robot(Bytes& out, RobotId id) {
  assert(id >= 0 && "robot ids on the wire are >= 0");
  put_varint(out, static_cast<std::uint64_t>(id < 0 ? 0 : id));
}

void put_f32(Bytes& out, float f) {
  const auto bits = std::bit_cast<std::uint32_t>(f);
  for (int shift = 0; shift < 32; shift += 8) out.push_back(static_cast<std::uint8_t>(bits >> shift));
}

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

// Bounds-checked cursor; the first failure is recorded and every later read fails too.
class Reader {
 public:
  // Positions are absolute within `bytes`, so error offsets match what a hex dump shows.
  Reader(std::span<const std::uint8_t> bytes, std::size_t start) : bytes_(bytes), pos_(start) {}

  bool failed() const { return error_.has_value(); }
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return bytes_.size() - pos_; }
  DecodeError take_error() { return std::move(*error_); }

  void fail(std::size_t at, std::string reason) {
    if (!error_) error_ = DecodeError{std::move(reason), at};
  }

  // Canonical LEB128 varint no larger than `max`.
  std::uint64_t varint(std::string_view field, std::uint64_t max) {
    if (failed()) return 0;
    const std::size_t start = pos_;
    std::uint64_t value = 0;
    for (int shift = 0;; shift += 7) {
      if (pos_ >= bytes_.size()) {
        fail(start, "truncated varint at byte " + std::to_string(start) + " (" + std::string(field) + ")");
        return 0;
      }
      const std::uint8_t b = bytes_[pos_++];
      // 10 bytes carry 64 bits; the 10th may only contribute its lowest bit.
      if (shift == 63 && b > 1) {
        fail(start, "varint too long at byte " + std::to_string(start) + " (" + std::string(field) + ")");
        return 0;
      }
      value |= std::uint64_t{b & 0x7fU} << shift;
      if ((b & 0x80) == 0) {
        if (b == 0 && shift > 0) {
          fail(start, "non-canonical varint at byte " + std::to_string(start) + " (" + std::string(field) + ")");
          return 0;
        }
        break;
      }
    }
    if (value > max) {
      fail(start, std::string(field) + " " + std::to_string(value) + " exceeds limit " +
                      std::to_string(max) + " at byte " + std::to_string(start));
      return 0;
    }
    return value;
  }

  RobotId robot(std::string_view field) { return static_cast<RobotId>(varint(field, kMaxRobotId)); }
  std::uint32_t u32(std::string_view field) { return static_cast<std::uint32_t>(varint(field, kMaxU32)); }

  float f32(std::string_view field) {
    if (failed()) return 0.0F;
    if (remaining() < 4) {
      fail(pos_, "truncated " + std::string(field) + " at byte " + std::to_string(pos_) +
                     ": need 4 bytes, have " + std::to_string(remaining()));
      return 0.0F;
    }
    std::uint32_t bits = 0;
    for (int i = 0; i < 4; ++i) bits |= std::uint32_t{bytes_[pos_ + static_cast<std::size_t>(i)]} << (8 * i);
    pos_ += 4;
    return std::bit_cast<float>(bits);
  }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
  std::optional<DecodeError> error_;
};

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
        if constexpr (std::is_same_v<T, SimpleRequest>) return MessageKind::SimpleRequest;
        else if constexpr (std::is_same_v<T, ComplexRequest>) return MessageKind::ComplexRequest;
        else if constexpr (std::is_same_v<T, SimpleReply>) return MessageKind::SimpleReply;
        else if constexpr (std::is_same_v<T, ComplexReply>) return MessageKind::ComplexReply;
        else if constexpr (std::is_same_v<T, Confirmation>) return MessageKind::Confirmation;
        else if constexpr (std::is_same_v<T, Cancellation>) return MessageKind::Cancellation;
        else static_assert(kAlwaysFalse<T>, "message kind without a number");
      },
      message);
}

std::string_view kind_name(MessageKind kind) {
  switch (kind) {
    case MessageKind::SimpleRequest: return "SimpleRequest";
    case MessageKind::ComplexRequest: return "ComplexRequest";
    case MessageKind::SimpleReply: return "SimpleReply";
    case MessageKind::ComplexReply: return "ComplexReply";
    case MessageKind::Confirmation: return "Confirmation";
    case MessageKind::Cancellation: return "Cancellation";
  }
  return "unknown";
}

std::string_view paper_tag(MessageKind kind) {
  switch (kind) {
    case MessageKind::SimpleRequest: return "F1";
    case MessageKind::ComplexRequest: return "F2";
    case MessageKind::SimpleReply: return "H1";
    case MessageKind::ComplexReply: return "H2";
    case MessageKind::Confirmation: return "C";
    case MessageKind::Cancellation: return "A";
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
        } else {
          put_reply(out, m);
          if constexpr (std::is_same_v<T, ComplexReply>) {
            assert(std::isfinite(m.utility) && m.utility >= 0.0F);
            put_f32(out, m.utility);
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
    case MessageKind::SimpleRequest: message = get_request<SimpleRequest>(in); break;
    case MessageKind::ComplexRequest: message = get_request<ComplexRequest>(in); break;
    case MessageKind::SimpleReply: message = get_reply<SimpleReply>(in); break;
    case MessageKind::ComplexReply: {
      auto m = get_reply<ComplexReply>(in);
      const std::size_t at = in.pos();
      m.utility = in.f32("utility");
      if (!in.failed() && !std::isfinite(m.utility)) in.fail(at, "utility is not finite");
      if (!in.failed() && m.utility < 0.0F) in.fail(at, "utility " + fmt_float(m.utility) + " is negative");
      message = std::move(m);
      break;
    }
    case MessageKind::Confirmation: message = get_reply<Confirmation>(in); break;
    case MessageKind::Cancellation: message = get_reply<Cancellation>(in); break;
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
  if (kind != MessageKind::SimpleReply && kind != MessageKind::ComplexReply) return std::nullopt;
  Reader in(bytes, 2);
  in.robot("from");
  const RobotId to = in.robot("to");
  if (in.failed()) return std::nullopt;
  return to;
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
            s += "(" + std::to_string(m.items[i].info) + "," + std::to_string(m.items[i].sent) + "," +
                 std::to_string(m.items[i].cs) + ")";
          }
          s += "]";
        } else {
          s += ",to=" + std::to_string(m.to) + ",request=" + std::to_string(m.request_id) +
               ",item=" + std::to_string(m.item);
          if constexpr (std::is_same_v<T, ComplexReply>) s += ",utility=" + fmt_float(m.utility);
        }
        return s + "}";
      },
      message);
}

}  // namespace asymtre::distributed::wire
