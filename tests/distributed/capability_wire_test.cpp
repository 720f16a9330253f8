#include "asymtre/distributed/capability_wire.hpp"

#include <gtest/gtest.h>

#include "asymtre/core/builtin_scenarios.hpp"
#include "asymtre/core/scenario_io.hpp"
#include "asymtre/distributed/knowledge_base.hpp"

namespace asymtre::distributed::capwire {
namespace {

std::vector<Message> samples() {
  Capability c{3, 2, false, {0, 1}, {0, 2, 5}, {{2, 1.5, std::nullopt}, {5, std::nullopt, 0.25}}};
  Capability gone{7, 1, true, {}, {}, {}};
  SolutionPlan plan{4, {PlanEntry{true, {1, 4}, {{0, 1, 3, 2}}}, PlanEntry{}, PlanEntry{true, {2}, {}}}};
  return {c,
          gone,
          CapabilityAck{3, 2},
          plan,
          SolutionAck{4},
          Digest{{{0, 0}, {3, 2}}, 0x0123456789abcdefULL},
          CapabilityRequest{{1, 300}},
          Heartbeat{2, 7, true, 0},
          Heartbeat{0, 0, false, 0},
          Heartbeat{1, 3, false, 300}};
}

TEST(CapabilityWire, RoundTripsEveryKind) {
  for (const Message& m : samples()) {
    const Bytes b = encode(m);
    EXPECT_TRUE(is_capability_kind(b));
    const auto r = decode(b);
    ASSERT_TRUE(message_if(r)) << error_if(r)->reason;
    EXPECT_EQ(*message_if(r), m);
    EXPECT_EQ(encode(*message_if(r)), b);
  }
}

TEST(CapabilityWire, SimpleCaseCapabilitySizes) {
  const core::Scenario s = core::parse_scenario(core::transport_simple_json());
  for (int r = 0; r < static_cast<int>(s.team.size()); ++r) {
    const Bytes b = encode(capability_of(s, r));
    EXPECT_LE(b.size(), 20U) << "robot " << r;
    EXPECT_GE(b.size(), 8U);
  }
}

TEST(CapabilityWire, EveryTruncationIsRejectedWithAReason) {
  for (const Message& m : samples()) {
    const Bytes b = encode(m);
    for (std::size_t len = 0; len < b.size(); ++len) {
      const auto r = decode(std::span(b.data(), len));
      ASSERT_TRUE(error_if(r)) << "prefix " << len << " of " << kind_name(kind_of(m));
      EXPECT_FALSE(error_if(r)->reason.empty());
    }
  }
}

TEST(CapabilityWire, RejectsMalformedFields) {
  auto reason = [](Bytes b) {
    const auto r = decode(b);
    return error_if(r) ? error_if(r)->reason : std::string("accepted");
  };
  EXPECT_EQ(reason({}), "empty message");
  EXPECT_EQ(reason({9, 0x10}), "unsupported version 9");
  EXPECT_EQ(reason({2, 0x1f}), "unknown capability message kind 0x1f");
  // Capability: robot 1, epoch 0, flags 2 (unknown bit).
  EXPECT_NE(reason({2, 0x10, 1, 0, 2, 0, 0, 0}).find("flags 2"), std::string::npos);
  // Unsorted sensor set.
  EXPECT_NE(reason({2, 0x10, 1, 0, 0, 2, 3, 1, 0, 0}).find("not above"), std::string::npos);
  // Override with an empty mask.
  EXPECT_NE(reason({2, 0x10, 1, 0, 0, 0, 0, 1, 4, 0}).find("mask 0"), std::string::npos);
  // Non-canonical varint (0x80 0x00).
  EXPECT_NE(reason({2, 0x13, 0x80, 0x00}).find("non-canonical"), std::string::npos);
  // Trailing byte.
  EXPECT_NE(reason({2, 0x13, 4, 0}).find("trailing"), std::string::npos);
  // A plan status other than 0/1.
  EXPECT_NE(reason({2, 0x12, 0, 1, 2}).find("status 2"), std::string::npos);
  // An empty capability request.
  EXPECT_NE(reason({2, 0x15, 0}).find("at least 1"), std::string::npos);
  // A heartbeat with an unknown flag bit.
  EXPECT_NE(reason({2, 0x16, 0, 0, 2, 0}).find("flags 2 has unknown bits"), std::string::npos);
  // A heartbeat without its incarnation (version 1's layout, under version 2), and one of version 1.
  EXPECT_EQ(reason({2, 0x16, 0, 0, 0}), "truncated varint at byte 5 (incarnation)");
  EXPECT_EQ(reason({1, 0x16, 0, 0, 0}), "unsupported version 1");
  // A non-canonical incarnation, and one beyond 32 bits.
  EXPECT_NE(reason({2, 0x16, 0, 0, 0, 0x81, 0x00}).find("non-canonical"), std::string::npos);
  EXPECT_NE(reason({2, 0x16, 0, 0, 0, 0x80, 0x80, 0x80, 0x80, 0x10}).find("exceeds"), std::string::npos);
  // A non-finite override cost (NaN bits).
  Bytes nan{2, 0x10, 1, 0, 0, 0, 0, 1, 4, 1, 0, 0, 0, 0, 0, 0, 0xf8, 0x7f};
  EXPECT_NE(reason(nan).find("not finite"), std::string::npos);
}

// Pinned: a layout change must bump wire::kWireVersion (version 2: the heartbeat's incarnation).
TEST(CapabilityWire, HeartbeatBytesAreStable) {
  EXPECT_EQ(encode(Heartbeat{.term = 1, .plan = 5, .base = true, .incarnation = 2}), (Bytes{0x02, 0x16, 0x01, 0x05, 0x01, 0x02}));
  EXPECT_EQ(encode(Heartbeat{.term = 0, .plan = 0, .base = false, .incarnation = 300}), (Bytes{0x02, 0x16, 0x00, 0x00, 0x00, 0xac, 0x02}));
}

TEST(CapabilityWire, RandomBytesNeverCrash) {
  core::Rng rng(42);
  for (int i = 0; i < 20000; ++i) {
    Bytes b(rng.below(24));
    for (auto& x : b) x = static_cast<std::uint8_t>(rng.below(256));
    if (b.size() >= 2) {
      b[0] = wire::kWireVersion;
      b[1] = static_cast<std::uint8_t>(0x10 + rng.below(7));
    }
    const auto r = decode(b);
    if (const auto* m = message_if(r)) EXPECT_EQ(encode(*m), b);
    else EXPECT_FALSE(error_if(r)->reason.empty());
  }
}

}  // namespace
}  // namespace asymtre::distributed::capwire
