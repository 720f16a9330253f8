#include "asymtre/distributed/byte_codec.hpp"

#include <bit>
#include <cassert>
#include <cmath>

namespace asymtre::distributed::codec {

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

void put_u64le(Bytes& out, std::uint64_t bits) {
  for (int shift = 0; shift < 64; shift += 8) out.push_back(static_cast<std::uint8_t>(bits >> shift));
}

void put_f64(Bytes& out, double d) {
  assert(std::isfinite(d));
  put_u64le(out, std::bit_cast<std::uint64_t>(d));
}

std::uint64_t Reader::varint(std::string_view field, std::uint64_t max) {
  if (failed()) return 0;
  const std::size_t start = pos_;
  auto at = [&](const char* what) { return std::string(what) + " at byte " + std::to_string(start) + " (" + std::string(field) + ")"; };
  std::uint64_t value = 0;
  for (int shift = 0;; shift += 7) {
    if (pos_ >= bytes_.size()) {
      fail(start, at("truncated varint"));
      return 0;
    }
    const std::uint8_t b = bytes_[pos_++];
    // 10 bytes carry 64 bits; the 10th may only contribute its lowest bit.
    if (shift == 63 && b > 1) {
      fail(start, at("varint too long"));
      return 0;
    }
    value |= std::uint64_t{b & 0x7fU} << shift;
    if ((b & 0x80) == 0) {
      if (b == 0 && shift > 0) {
        fail(start, at("non-canonical varint"));
        return 0;
      }
      break;
    }
  }
  if (value > max) {
    fail(start,
         std::string(field) + " " + std::to_string(value) + " exceeds limit " + std::to_string(max) + " at byte " + std::to_string(start));
    return 0;
  }
  return value;
}

std::uint64_t Reader::le(std::string_view field, int bytes) {
  if (failed()) return 0;
  const auto need = static_cast<std::size_t>(bytes);
  if (remaining() < need) {
    fail(pos_, "truncated " + std::string(field) + " at byte " + std::to_string(pos_) + ": need " + std::to_string(need) + " bytes, have " +
                   std::to_string(remaining()));
    return 0;
  }
  std::uint64_t bits = 0;
  for (std::size_t i = 0; i < need; ++i) bits |= std::uint64_t{bytes_[pos_ + i]} << (8 * i);
  pos_ += need;
  return bits;
}

float Reader::f32(std::string_view field) { return std::bit_cast<float>(static_cast<std::uint32_t>(le(field, 4))); }

double Reader::f64(std::string_view field) {
  const std::size_t start = pos_;
  const double d = std::bit_cast<double>(le(field, 8));
  if (!failed() && !std::isfinite(d)) fail(start, std::string(field) + " is not finite");
  return d;
}

}  // namespace asymtre::distributed::codec
