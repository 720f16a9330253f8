// One fixture for the protocol suites on every runtime: a TEST_P of a suite derived from
// EveryRuntime runs the same agents on the simulator and on the in-process real-time runtime
// (realtime_runtime.hpp). On the real clock only protocol outcomes are asserted (the team
// validated by core, every robot solved, no belief mismatch), never timings.
#pragma once

#include <gtest/gtest.h>

#include <ostream>
#include <string>

#include "asymtre/distributed/host.hpp"
#include "asymtre/distributed/simulator.hpp"

namespace asymtre::distributed::fixture {

enum class RuntimeKind { kSimulated, kRealtime };

// Agent seconds per real second on the real-time runtime: the paper's timeouts (0.75 s reply,
// 10 s request window) become tens of milliseconds, a 20 s mission one second, while the
// shortest timer of a test (a 0.5 s heartbeat) stays at 25 ms, far above the loop's latency.
inline constexpr double kTestClockRate = 20.0;
// A run that has not ended by then has hung: it stops with StopReason::kWallLimit (and fails).
inline constexpr double kTestWallSeconds = 30.0;

class EveryRuntime : public ::testing::TestWithParam<RuntimeKind> {
 protected:
  bool realtime() const { return GetParam() == RuntimeKind::kRealtime; }
  // `base` on the runtime under test.
  SimulatorOptions on_runtime(SimulatorOptions base = {}) const {
    if (realtime()) {
      base.realtime = RealtimeOptions{kTestClockRate};
      base.max_wall_seconds = kTestWallSeconds;
    }
    return base;
  }
};

inline void PrintTo(RuntimeKind kind, std::ostream* os) { *os << (kind == RuntimeKind::kSimulated ? "simulated" : "realtime"); }

inline std::string runtime_name(const ::testing::TestParamInfo<RuntimeKind>& info) {
  return info.param == RuntimeKind::kSimulated ? "Simulated" : "Realtime";
}

}  // namespace asymtre::distributed::fixture

// Instantiates `suite` (derived from EveryRuntime) on both runtimes.
#define ASYMTRE_ON_EVERY_RUNTIME(suite)                                                                \
  INSTANTIATE_TEST_SUITE_P(Runtimes, suite,                                                            \
                           ::testing::Values(::asymtre::distributed::fixture::RuntimeKind::kSimulated, \
                                             ::asymtre::distributed::fixture::RuntimeKind::kRealtime), \
                           ::asymtre::distributed::fixture::runtime_name)
