// The timing models of network.hpp: the ideal medium (default, unchanged) and the 802.11b DCF
// medium of the paper model (preamble, DIFS, back-off, SIFS + ACK, collisions).
#include <gtest/gtest.h>

#include "asymtre/distributed/network.hpp"

namespace asymtre::distributed {
namespace {

TEST(TimingModel, IdealIsTheDefaultAndPaperSwitchesBothMechanismsOn) {
  const NetworkOptions ideal = timing_model("ideal");
  EXPECT_EQ(ideal.medium, MediumModel::Ideal);
  EXPECT_FALSE(ideal.cpu.serial);
  EXPECT_EQ(ideal.processing_delay, 100);
  const NetworkOptions paper = timing_model("paper");
  EXPECT_EQ(paper.medium, MediumModel::Dcf80211b);
  EXPECT_TRUE(paper.cpu.serial);
  EXPECT_EQ(paper.processing_delay, 0);
  EXPECT_EQ(paper.bandwidth_bps, 11e6);
  EXPECT_THROW((void)timing_model("wifi"), std::invalid_argument);
}

TEST(TimingModel, DcfAirtimeCountsPreambleAndMacOverhead) {
  const NetworkOptions paper = timing_model("paper");
  EXPECT_EQ(paper.airtime(11), 192 + 35);  // (11 + 36) * 8 bits at 11 Mb/s = 34.2 us -> 35
  EXPECT_EQ(timing_model("ideal").airtime(11), 8);
}

TEST(TimingModel, IdleMediumWaitsDifsAndUnicastAddsSifsAndAck) {
  const NetworkOptions paper = timing_model("paper");
  Medium m(paper, 1);
  const auto b = m.reserve(0, 11, false);
  EXPECT_EQ(b.start, 50);
  EXPECT_EQ(b.end, 50 + 227);
  Medium u(paper, 1);
  const auto a = u.reserve(0, 11, true);
  EXPECT_EQ(a.end, 50 + 227 + 10 + 248);
}

TEST(TimingModel, BusyMediumBacksOffWithinTheContentionWindow) {
  const NetworkOptions paper = timing_model("paper");
  Medium m(paper, 7);
  const auto first = m.reserve(0, 11, false);
  for (int i = 0; i < 50; ++i) {
    const Time before = m.free_at();
    const auto tx = m.reserve(first.start, 11, false);  // handed over while the medium is busy
    if (tx.collided) continue;
    EXPECT_GE(tx.start, before + 50);
    EXPECT_LE(tx.start, before + 50 + 31 * 20);
    EXPECT_EQ((tx.start - before - 50) % 20, 0);
  }
}

TEST(TimingModel, SameSlotContendersCollideAndBroadcastsAreLost) {
  const NetworkOptions paper = timing_model("paper");
  Medium m(paper, 3);
  (void)m.reserve(0, 11, false);
  int collided = 0, destroyed_previous = 0;
  for (int i = 0; i < 2000; ++i) {
    // Everyone hands a frame over at time 1, so each contends with the frame before it.
    const auto tx = m.reserve(1, 11, false);
    collided += tx.collided ? 1 : 0;
    destroyed_previous += tx.previous_collided ? 1 : 0;
    EXPECT_EQ(tx.collided, tx.previous_collided);
  }
  EXPECT_EQ(static_cast<std::uint64_t>(collided), m.collisions());
  // One slot in 32: about 62 of 2000; far from none and far from all.
  EXPECT_GT(collided, 20);
  EXPECT_LT(collided, 150);
  EXPECT_EQ(destroyed_previous, collided);
}

TEST(TimingModel, ValidationNamesTheField) {
  NetworkOptions o = timing_model("paper");
  o.cpu.per_message = -1;
  EXPECT_EQ(o.validate(), "network.cpu.per_message: -1 must be in [0, 1e12] ticks");
  o = timing_model("paper");
  o.dcf.cw_max = 1;
  EXPECT_EQ(o.validate(), "network.dcf.cw_max: 1 must be in [cw_min, 65535] with cw_min >= 0");
}

}  // namespace
}  // namespace asymtre::distributed
