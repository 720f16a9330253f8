// The DDS runtime: one robot per OS process, the same agents as on the simulator, over Eclipse
// Cyclone DDS (C API). Messages go out on ROS 2-style topics (types idl/asymtre_msgs.idl):
//   rt/asymtre/broadcast    every robot's broadcasts, read by every robot;
//   rt/asymtre/r<k>/inbox   the addressed sends to robot k, read by robot k only;
//   rt/asymtre/presence     one instance per robot (its life and whether it is idle).
// Negotiation traffic is best effort (the protocols have their own timeouts and retransmissions,
// as on the radio the paper assumes); presence is reliable and transient-local, and its
// writer's liveliness lease is how the runtime learns that a robot process died.
//
// Each run has a DDS domain of its own (DdsOptions::domain_id), so teams run side by side; the
// domain is configured by the code (loopback_config(): loopback only, unicast discovery, enough
// participant indices for the team), never by the environment.
//
// The sender of a frame is the robot whose presence came from the same DDS participant (the
// link level, as the simulator's link source): a frame from a participant that never announced
// a presence is an unknown sender, one naming another robot in its header is spoofed
// (screening.hpp). Without DDS Security a process can still announce itself as any robot.
//
// The run: announce presence, wait until the whole team is discovered (or discovery_timeout),
// then the mission starts (Agent::start; frames that arrived earlier follow it in order). The
// process is done when it and every robot still alive have been idle (no timer pending) and no
// frame has arrived for `linger`, or at the `deadline`.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "asymtre/distributed/runtime.hpp"
#include "asymtre/distributed/simulator.hpp"

namespace asymtre::distributed {

inline constexpr int kMaxDdsTeam = 100;    // participant indices stay inside a domain's port range
inline constexpr int kMaxDdsDomain = 232;  // Cyclone's highest domain id with the default ports

struct DdsOptions {
  int team_size = 0;
  RobotId self = 0;
  int domain_id = 0;
  // The team's DDS partition key: robots of different teams that share a domain (two runs
  // with the same id, on a shared machine) never match each other's readers and writers.
  std::uint32_t team_key = 0;
  std::uint64_t seed = 1;   // the robot's random stream and its clock offset
  double clock_rate = 1.0;  // agent seconds per real second (as RealtimeOptions)
  // Negotiation frames reliable (acknowledged, resent by DDS, keep-all) instead of best effort:
  // for the measurement of what DDS reliability changes (paper/MODEL.md "The DDS runtime").
  bool reliable = false;
  double lease = 1.0;               // real seconds: liveliness lease of the presence writer
  double discovery_timeout = 10.0;  // real seconds to wait for the team before the mission starts
  double linger = 0.5;              // real seconds the team must stay idle and quiet before the end
  double deadline = 120.0;          // real seconds from the start of run(): the process ends then

  std::string validate() const;  // empty when valid, else "field: problem"
};

// The Cyclone DDS configuration of a loopback-only team (what CYCLONEDDS_URI would hold): the
// `lo` interface, no multicast, discovery by unicast to 127.0.0.1 over participant indices up to
// 2 * team_size + 2 (the default, 9, allows ten processes per host).
std::string loopback_config(int team_size);
std::string broadcast_topic();
std::string inbox_topic(RobotId robot);
std::string presence_topic();
std::string team_partition(std::uint32_t team_key);  // "asymtre_<key>"

// A robot process whose presence writer lost its liveliness (it died or hung), on the detecting
// robot's clock: seconds after its mission start.
struct PeerLoss {
  RobotId robot = 0;
  double at = 0.0;
};

struct DdsSummary {
  std::string reason;                      // "team idle" or "deadline"
  bool team_discovered = false;            // every robot's presence seen before the mission start
  double discovery_seconds = 0.0;          // real seconds from run() to the mission start
  std::int64_t mission_start_unix_us = 0;  // system clock at the mission start
  double wall_seconds = 0.0;               // real seconds of run()
  RobotStats stats;                        // this robot's messages (payload bytes) and rejections
  std::vector<PeerLoss> losses;
};

class DdsRuntime final : public Runtime {
 public:
  // Joins the domain. Throws std::invalid_argument for invalid options and std::runtime_error
  // naming the DDS call that failed. `agent` must outlive the runtime.
  DdsRuntime(const DdsOptions& options, Agent& agent);
  ~DdsRuntime() override;
  DdsRuntime(const DdsRuntime&) = delete;
  DdsRuntime& operator=(const DdsRuntime&) = delete;

  // Runs the robot until it is done (see above), then Agent::on_stop. Once only.
  DdsSummary run();

  Time now() const override;
  Time mission_start() const override { return mission_start_; }
  RobotId self() const override { return options_.self; }
  void broadcast(Bytes bytes) override;
  void send(RobotId to, Bytes bytes) override;
  TimerId schedule(Time delay, std::function<void()> fn) override;
  bool cancel(TimerId timer) override;
  // The work ran inside the callback that calls this: its real time has passed already.
  void compute(Time /*modelled*/, std::function<void()> then) override { schedule(0, std::move(then)); }
  core::Rng& rng() override { return rng_; }
  void reject(Rejection reason) override;

 private:
  struct Dds;
  struct Timer {
    Time due;
    std::uint64_t seq;
    bool operator>(const Timer& o) const { return due != o.due ? due > o.due : seq > o.seq; }
  };
  void write_frame(RobotId to, Bytes& bytes);  // to: an addressee, or kBroadcast
  void deliver_resolved();
  void run_due_timers();
  void poll(double max_wait_seconds);
  void take_presence();
  void take_frames(bool inbox);
  void deliver(RobotId source, bool unicast, const Bytes& payload);
  void publish_presence(bool idle);
  bool discovered() const;
  bool team_idle() const;
  double real_seconds() const;

  DdsOptions options_;
  Agent& agent_;
  std::unique_ptr<Dds> dds_;
  core::Rng rng_;
  Time offset_ = 0;
  Time mission_start_ = 0;
  bool started_ = false, stopped_ = false;
  std::vector<std::pair<RobotId, std::pair<bool, Bytes>>> early_;  // frames before the mission start
  struct Pending {                                                 // a frame whose sender's presence has not arrived yet
    bool inbox = false;
    std::uint64_t publication = 0;
    std::uint32_t life = 0;
    double arrived = 0.0;  // real seconds
    Bytes bytes;
  };
  std::vector<Pending> unresolved_;
  std::vector<Timer> heap_;
  std::map<std::uint64_t, std::function<void()>> pending_;
  std::uint64_t next_seq_ = 1;
  std::chrono::steady_clock::time_point origin_;
  double last_frame_at_ = 0.0;  // real seconds
  DdsSummary summary_;
};

}  // namespace asymtre::distributed
