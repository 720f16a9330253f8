#include "asymtre/distributed/screening.hpp"

#include <gtest/gtest.h>

#include "asymtre/distributed/capability_wire.hpp"
#include "asymtre/distributed/wire.hpp"

namespace asymtre::distributed {
namespace {

Bytes reply(RobotId from, RobotId to) { return wire::encode(wire::Message{wire::SimpleReply{from, to, 1, 0}}); }

TEST(Screen, TheLinkDecidesWhoSpeaks) {
  // Team of 3: robot 1 answers robot 2.
  EXPECT_EQ(screen(1, 2, true, 3, reply(1, 2)), std::nullopt);
  EXPECT_EQ(screen(1, 0, false, 3, reply(1, 2)), std::nullopt);  // a broadcast copy others overhear
  EXPECT_EQ(screen(7, 2, true, 3, reply(1, 2)), Rejection::kUnknownSender);
  EXPECT_EQ(screen(-1, 2, true, 3, reply(1, 2)), Rejection::kUnknownSender);
  EXPECT_EQ(screen(0, 2, true, 3, reply(1, 2)), Rejection::kSpoofedSender);
  EXPECT_EQ(screen(1, 0, true, 3, reply(1, 2)), Rejection::kMisaddressed);   // unicast to another
  EXPECT_EQ(screen(1, 0, false, 3, reply(1, 9)), Rejection::kMisaddressed);  // nobody of the team
}

TEST(Screen, WhatCarriesNoPartiesIsTheAgentsToJudge) {
  const Bytes capability = capwire::encode(capwire::Message{capwire::CapabilityAck{2, 0}});
  EXPECT_EQ(screen(1, 0, false, 3, capability), std::nullopt);
  EXPECT_EQ(screen(1, 0, false, 3, Bytes{0xff, 0x00}), std::nullopt);  // garbage: the agent rejects it as malformed
  EXPECT_EQ(screen(5, 0, false, 3, Bytes{0xff, 0x00}), Rejection::kUnknownSender);
}

}  // namespace
}  // namespace asymtre::distributed
