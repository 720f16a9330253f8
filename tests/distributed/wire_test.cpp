#include "asymtre/distributed/wire.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>

namespace asymtre::distributed::wire {
namespace {

Bytes roundtrip_ok(const Message& m) {
  const Bytes b = encode(m);
  const DecodeResult r = decode(b);
  const Message* back = message_if(r);
  EXPECT_NE(back, nullptr) << (error_if(r) ? error_if(r)->reason : "");
  if (back) {
    EXPECT_EQ(*back, m) << describe(m);
  }
  return b;
}

TEST(Wire, EveryKindRoundTripsWithExpectedSize) {
  const std::vector<Item> one{{1, 2, 6}};
  const std::vector<Item> two{{1, 2, 6}, {2, 1, 6}};
  EXPECT_EQ(roundtrip_ok(SimpleRequest{.from = 3, .request_id = 7, .items = one}).size(), 8u);
  EXPECT_EQ(roundtrip_ok(SimpleRequest{.from = 3, .request_id = 7, .items = two}).size(), 11u);
  EXPECT_EQ(roundtrip_ok(ComplexRequest{.from = 3, .request_id = 8, .items = one}).size(), 8u);
  EXPECT_EQ(roundtrip_ok(ComplexRequest{.from = 3, .request_id = 8, .items = two}).size(), 11u);
  EXPECT_EQ(roundtrip_ok(SimpleReply{.from = 1, .to = 3, .request_id = 7, .item = 1}).size(), 6u);
  EXPECT_EQ(roundtrip_ok(ComplexReply{.from = 1, .to = 3, .request_id = 8, .item = 0, .utility = 0.85F}).size(), 10u);
  EXPECT_EQ(roundtrip_ok(Confirmation{.from = 3, .to = 1, .request_id = 8, .item = 0}).size(), 6u);
  EXPECT_EQ(roundtrip_ok(Cancellation{.from = 1, .to = 3, .request_id = 8, .item = 0}).size(), 6u);
  EXPECT_EQ(roundtrip_ok(HelpEnded{.from = 1, .to = 3, .request_id = 8}).size(), 5u);
}

// Not a Table II message: its own kind byte after the paper's six, so a cancellation never
// needs a sentinel item to mean "help ended".
TEST(Wire, HelpEndedIsItsOwnKind) {
  const HelpEnded m{.from = 4, .to = 2, .request_id = 300};
  EXPECT_EQ(kind_of(m), MessageKind::kHelpEnded);
  EXPECT_EQ(static_cast<int>(MessageKind::kHelpEnded), 0x07);
  EXPECT_EQ(kind_name(MessageKind::kHelpEnded), "HelpEnded");
  EXPECT_EQ(paper_tag(MessageKind::kHelpEnded), "E");
  EXPECT_EQ(encode(m), (Bytes{0x02, 0x07, 0x04, 0x02, 0xac, 0x02}));
  EXPECT_EQ(roundtrip_ok(m).size(), 6u);
  EXPECT_EQ(describe(m), "HelpEnded{from=4,to=2,request=300}");
  EXPECT_FALSE(peek_reply_addressee(encode(m)));
  const DecodeResult cut = decode(Bytes{0x02, 0x07, 0x04, 0x02});
  ASSERT_NE(error_if(cut), nullptr);
  EXPECT_EQ(error_if(cut)->reason, "truncated varint at byte 4 (request_id)");
  const DecodeResult item = decode(Bytes{0x02, 0x07, 0x04, 0x02, 0x08, 0x00});  // a cancellation's item field
  ASSERT_NE(error_if(item), nullptr);
  EXPECT_EQ(error_if(item)->reason, "1 trailing bytes at byte 5");
}

TEST(Wire, ExtremeValuesRoundTrip) {
  constexpr auto kMaxU32 = std::numeric_limits<std::uint32_t>::max();
  constexpr auto kMaxRobot = std::numeric_limits<RobotId>::max();
  std::vector<Item> many(kMaxItems, Item{kMaxU32, 0, 127});
  EXPECT_EQ(roundtrip_ok(ComplexRequest{.from = kMaxRobot, .request_id = kMaxU32, .items = many}).size(),
            2u + 5 + 5 + 1 + kMaxItems * (5 + 1 + 1));
  roundtrip_ok(
      ComplexReply{.from = kMaxRobot, .to = 0, .request_id = kMaxU32, .item = kMaxU32, .utility = std::numeric_limits<float>::max()});
  roundtrip_ok(ComplexReply{.from = 0, .to = 1, .request_id = 0, .item = 0, .utility = 0.0F});
  roundtrip_ok(ComplexReply{.from = 0, .to = 1, .request_id = 0, .item = 0, .utility = std::numeric_limits<float>::denorm_min()});
}

TEST(Wire, ExactBytesAreStable) {
  // Pinned: a layout change must bump kWireVersion.
  EXPECT_EQ(encode(Confirmation{.from = 3, .to = 1, .request_id = 7, .item = 0}), (Bytes{0x02, 0x05, 0x03, 0x01, 0x07, 0x00}));
  EXPECT_EQ(encode(ComplexReply{.from = 1, .to = 3, .request_id = 300, .item = 2, .utility = 1.0F}),
            (Bytes{0x02, 0x04, 0x01, 0x03, 0xac, 0x02, 0x02, 0x00, 0x00, 0x80, 0x3f}));
  EXPECT_EQ(encode(SimpleRequest{.from = 4, .request_id = 1, .items = {{1, 2, 6}}}),
            (Bytes{0x02, 0x01, 0x04, 0x01, 0x01, 0x01, 0x02, 0x06}));
}

TEST(Wire, KindNamesKeepPaperTagsApartFromInformationTypes) {
  EXPECT_EQ(kind_name(kind_of(SimpleRequest{})), "SimpleRequest");
  EXPECT_EQ(paper_tag(MessageKind::kSimpleRequest), "F1");
  EXPECT_EQ(paper_tag(MessageKind::kComplexRequest), "F2");
  EXPECT_EQ(paper_tag(MessageKind::kSimpleReply), "H1");
  EXPECT_EQ(paper_tag(MessageKind::kComplexReply), "H2");
  EXPECT_EQ(paper_tag(MessageKind::kConfirmation), "C");
  EXPECT_EQ(paper_tag(MessageKind::kCancellation), "A");
  EXPECT_EQ(paper_tag(MessageKind::kHelpEnded), "E");  // not in the paper
  EXPECT_EQ(describe(ComplexReply{.from = 3, .to = 1, .request_id = 7, .item = 0, .utility = 0.85F}),
            "ComplexReply{from=3,to=1,request=7,item=0,utility=0.85}");
  EXPECT_EQ(describe(ComplexRequest{.from = 2, .request_id = 5, .items = {{1, 2, 6}, {3, 3, 6}}}),
            "ComplexRequest{from=2,request=5,items=[(1,2,6),(3,3,6)]}");
}

struct Malformed {
  const char* name;
  Bytes bytes;
  const char* reason;
  std::size_t offset;
};

TEST(Wire, MalformedInputsAreRejectedWithExactReasons) {
  const std::vector<Malformed> cases = {
      {"empty", {}, "empty message", 0},
      {"bad version", {0x03, 0x05}, "unsupported version 3", 0},
      {"version 0", {0x00}, "unsupported version 0", 0},
      {"no kind", {0x02}, "truncated header: missing kind byte", 1},
      // Version 1 had no incarnation in the capability codec's heartbeat: refused as a whole.
      {"version 1", {0x01, 0x05, 0x03, 0x01, 0x07, 0x00}, "unsupported version 1", 0},
      {"unknown kind", {0x02, 0x09}, "unknown message kind 0x09", 1},
      {"kind zero", {0x02, 0x00}, "unknown message kind 0x00", 1},
      {"reserved base-station kind", {0x02, 0x10, 0x00}, "unknown message kind 0x10", 1},
      {"missing item", {0x02, 0x05, 0x03, 0x01, 0x07}, "truncated varint at byte 5 (item)", 5},
      {"cut varint", {0x02, 0x05, 0x03, 0x01, 0x87}, "truncated varint at byte 4 (request_id)", 4},
      {"trailing", {0x02, 0x05, 0x03, 0x01, 0x07, 0x00, 0x00, 0x00}, "2 trailing bytes at byte 6", 6},
      {"too many items", {0x02, 0x01, 0x02, 0x05, 0xac, 0x02}, "item count 300 exceeds limit 64", 4},
      {"no items", {0x02, 0x02, 0x02, 0x05, 0x00}, "item count 0: a request needs at least 1 item", 4},
      {"cut item", {0x02, 0x02, 0x02, 0x05, 0x02, 0x01, 0x02, 0x06, 0x01}, "truncated varint at byte 9 (items[1].sent)", 9},
      {"nan utility", {0x02, 0x04, 0x03, 0x01, 0x07, 0x00, 0x00, 0x00, 0xc0, 0x7f}, "utility is not finite", 6},
      {"inf utility", {0x02, 0x04, 0x03, 0x01, 0x07, 0x00, 0x00, 0x00, 0x80, 0x7f}, "utility is not finite", 6},
      {"negative utility", {0x02, 0x04, 0x03, 0x01, 0x07, 0x00, 0x00, 0x00, 0x80, 0xbf}, "utility -1 is negative", 6},
      {"cut utility", {0x02, 0x04, 0x03, 0x01, 0x07, 0x00, 0x00, 0x00}, "truncated utility at byte 6: need 4 bytes, have 2", 6},
      {"overlong varint", {0x02, 0x05, 0x83, 0x00, 0x01, 0x07, 0x00}, "non-canonical varint at byte 2 (from)", 2},
      {"robot id > int",
       {0x02, 0x05, 0x80, 0x80, 0x80, 0x80, 0x08, 0x01, 0x07, 0x00},
       "from 2147483648 exceeds limit 2147483647 at byte 2",
       2},
      {"request id > u32",
       {0x02, 0x05, 0x03, 0x01, 0x80, 0x80, 0x80, 0x80, 0x10, 0x00},
       "request_id 4294967296 exceeds limit 4294967295 at byte 4",
       4},
      {"varint > 64 bits", {0x02, 0x05, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x7f}, "varint too long at byte 2 (from)", 2},
  };
  for (const Malformed& c : cases) {
    const DecodeResult r = decode(c.bytes);
    const DecodeError* e = error_if(r);
    ASSERT_NE(e, nullptr) << c.name << " was accepted";
    EXPECT_EQ(e->reason, c.reason) << c.name;
    EXPECT_EQ(e->offset, c.offset) << c.name;
  }
}

TEST(Wire, RandomBytesNeverCrashAndAcceptedInputsAreCanonical) {
  std::mt19937_64 gen(12345);
  int accepted = 0;
  for (int i = 0; i < 200000; ++i) {
    Bytes b(gen() % 24);
    for (auto& x : b) x = static_cast<std::uint8_t>(gen() % 4 == 0 ? gen() : gen() % 8);
    if (!b.empty() && gen() % 2) b[0] = kWireVersion;
    const DecodeResult r = decode(b);
    if (const Message* m = message_if(r)) {
      ++accepted;
      ASSERT_EQ(encode(*m), b);
    }
  }
  EXPECT_GT(accepted, 100);
}

// The peek agrees with decode() on every accepted reply, and says nothing about other kinds.
TEST(Wire, PeekReplyAddresseeAgreesWithDecode) {
  EXPECT_EQ(peek_reply_addressee(encode(SimpleReply{3, 200, 7, 1})), 200);
  EXPECT_EQ(peek_reply_addressee(encode(ComplexReply{3, 5, 7, 1, 0.5F})), 5);
  EXPECT_FALSE(peek_reply_addressee(encode(Confirmation{3, 5, 7, 1})));
  EXPECT_FALSE(peek_reply_addressee(encode(SimpleRequest{3, 7, {{1, 2, 6}}})));
  EXPECT_FALSE(peek_reply_addressee(Bytes{kWireVersion, 0x03, 0x03}));  // truncated before `to`
  EXPECT_FALSE(peek_reply_addressee(Bytes{}));
  std::mt19937_64 gen(777);
  int replies = 0;
  for (int i = 0; i < 200000; ++i) {
    Bytes b(gen() % 14);
    for (auto& x : b) x = static_cast<std::uint8_t>(gen() % 4 == 0 ? gen() : gen() % 8);
    if (b.size() > 1 && gen() % 2) b[0] = kWireVersion;
    const DecodeResult r = decode(b);
    const Message* m = message_if(r);
    if (!m) continue;
    const auto to = peek_reply_addressee(b);
    if (const auto* sr = std::get_if<SimpleReply>(m)) {
      ++replies;
      ASSERT_EQ(to, sr->to);
    } else if (const auto* cr = std::get_if<ComplexReply>(m)) {
      ++replies;
      ASSERT_EQ(to, cr->to);
    } else {
      ASSERT_FALSE(to);
    }
  }
  EXPECT_GT(replies, 10);
}

}  // namespace
}  // namespace asymtre::distributed::wire
