// The timing models of network.hpp: the ideal medium (default, unchanged) and the 802.11b DCF
// medium of the paper model (preamble, DIFS, back-off, SIFS + ACK, collisions).
#include <gtest/gtest.h>

#include <functional>
#include <utility>
#include <vector>

#include "asymtre/distributed/network.hpp"
#include "asymtre/distributed/simulator.hpp"
#include "asymtre/distributed/wire.hpp"

namespace asymtre::distributed {
namespace {

TEST(TimingModel, IdealIsTheDefaultAndPaperSwitchesBothMechanismsOn) {
  const NetworkOptions ideal = timing_model("ideal");
  EXPECT_EQ(ideal.medium, MediumModel::kIdeal);
  EXPECT_FALSE(ideal.cpu.serial);
  EXPECT_EQ(ideal.processing_delay, 100);
  const NetworkOptions paper = timing_model("paper");
  EXPECT_EQ(paper.medium, MediumModel::kDcf80211b);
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

// Records when each message is handed to it (after its receive queue) and from whom.
class Recorder : public Agent {
 public:
  std::function<void(Runtime&)> script;
  std::vector<std::pair<Time, RobotId>> received;
  Runtime* rt = nullptr;
  void start(Runtime& runtime) override {
    rt = &runtime;
    if (script) script(runtime);
  }
  void on_message(RobotId from, std::span<const std::uint8_t>) override { received.emplace_back(rt->now(), from); }
};

TEST(ReceiveQueue, EachRobotProcessesItsMessagesOneAtATimeInArrivalOrder) {
  // The ideal medium (airtime only) with the paper model's serial receive processing, so the
  // queue is the only thing between arrival and handling: 1 ms per message, 0.2 ms per utility
  // computation a complex request asks for (one per item).
  SimulatorOptions o;
  o.network.processing_delay = 0;
  o.network.cpu.serial = true;
  Simulator sim(o);
  std::vector<Recorder*> r;
  for (int i = 0; i < 3; ++i) r.push_back(&sim.emplace_agent<Recorder>());
  const Bytes request = wire::encode(wire::Message{wire::ComplexRequest{1, 1, {{0, 1, 0}, {1, 2, 0}, {2, 3, 0}}}});
  r[0]->script = [](Runtime& rt) {
    rt.broadcast(Bytes(11, 0xab));                                // not a wire message: 1 ms
    rt.schedule(5000, [&rt] { rt.broadcast(Bytes(11, 0xab)); });  // after robot 2's queue drained
  };
  r[1]->script = [request](Runtime& rt) { rt.broadcast(request); };  // 1 ms + 3 x 0.2 ms
  sim.run();
  const Time first = o.network.airtime(11), second = first + o.network.airtime(request.size());  // arrivals
  ASSERT_LT(second, first + 1000);  // the request arrives while robot 2 is still busy
  // Robot 2 hears both: the request waits for the first message to be processed.
  ASSERT_EQ(r[2]->received.size(), 3u);
  EXPECT_EQ(r[2]->received[0], (std::pair<Time, RobotId>{first + 1000, 0}));
  EXPECT_EQ(r[2]->received[1], (std::pair<Time, RobotId>{first + 1000 + 1600, 1}));
  EXPECT_EQ(r[2]->received[2], (std::pair<Time, RobotId>{5000 + first + 1000, 0})) << "an idle queue adds only the message's own cost";
  // Each robot has its own queue: robots 0 and 1 each process one message of the other at once.
  ASSERT_EQ(r[1]->received.size(), 2u);
  EXPECT_EQ(r[1]->received[0].first, first + 1000);
  ASSERT_EQ(r[0]->received.size(), 1u);
  EXPECT_EQ(r[0]->received[0], (std::pair<Time, RobotId>{second + 1600, 1}));
}

}  // namespace
}  // namespace asymtre::distributed
