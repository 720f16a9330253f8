// The byte-level pieces both wire codecs (wire.hpp: negotiation, capability_wire.hpp:
// base-station messages) are built from: canonical LEB128 varints, little-endian floats, and a
// bounds-checked reader whose first failure sticks and names the field and the byte.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "asymtre/distributed/wire.hpp"

namespace asymtre::distributed::codec {

inline constexpr std::uint64_t kMaxRobotId = 0x7fffffff;  // RobotId is int
inline constexpr std::uint64_t kMaxU32 = 0xffffffff;

void put_varint(Bytes& out, std::uint64_t v);
void put_robot(Bytes& out, RobotId id);  // ids on the wire are >= 0
void put_f32(Bytes& out, float f);
void put_f64(Bytes& out, double d);
void put_u64le(Bytes& out, std::uint64_t bits);

class Reader {
 public:
  // Positions are absolute within `bytes`, so error offsets match what a hex dump shows.
  Reader(std::span<const std::uint8_t> bytes, std::size_t start) : bytes_(bytes), pos_(start) {}

  bool failed() const { return error_.has_value(); }
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return bytes_.size() - pos_; }
  wire::DecodeError take_error() { return std::move(*error_); }
  void fail(std::size_t at, std::string reason) {
    if (!error_) error_ = wire::DecodeError{std::move(reason), at};
  }

  // Canonical (shortest-form) LEB128 varint no larger than `max`.
  std::uint64_t varint(std::string_view field, std::uint64_t max);
  RobotId robot(std::string_view field) { return static_cast<RobotId>(varint(field, kMaxRobotId)); }
  std::uint32_t u32(std::string_view field) { return static_cast<std::uint32_t>(varint(field, kMaxU32)); }
  std::size_t count(std::string_view field, std::size_t max) { return static_cast<std::size_t>(varint(field, max)); }
  std::uint64_t u64le(std::string_view field) { return le(field, 8); }
  float f32(std::string_view field);   // 4 bytes little-endian IEEE-754
  double f64(std::string_view field);  // 8 bytes little-endian IEEE-754, must be finite

 private:
  std::uint64_t le(std::string_view field, int bytes);

  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
  std::optional<wire::DecodeError> error_;
};

}  // namespace asymtre::distributed::codec
