// libFuzzer target for the capability codec of central and replicated (distributed/
// capability_wire.hpp), with the properties of the negotiation codec's target (wire_fuzz.cpp):
//  1. decode() never crashes, and every DecodeError has a reason and an offset inside the input;
//  2. accepted inputs are canonical: encode(decode(b)) == b, and decoding that again is equal;
//  3. decode(encode(m)) == m for a well-formed message built from the input bytes.
#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>

#include "asymtre/distributed/capability_wire.hpp"

namespace capwire = asymtre::distributed::capwire;

namespace {

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "capwire_fuzz property violated: %s\n", what);
  std::abort();
}

// Sorted, unique, at most `max` values.
std::vector<std::uint32_t> sorted_ids(FuzzedDataProvider& in, std::size_t max) {
  std::set<std::uint32_t> s;
  const std::size_t k = in.ConsumeIntegralInRange<std::size_t>(0, max);
  for (std::size_t i = 0; i < k; ++i) s.insert(in.ConsumeIntegral<std::uint32_t>());
  return {s.begin(), s.end()};
}

double finite(FuzzedDataProvider& in) {
  const double v = in.ConsumeFloatingPoint<double>();
  return std::isfinite(v) ? v : 0.0;
}

int robot(FuzzedDataProvider& in) { return in.ConsumeIntegralInRange<int>(0, INT_MAX); }

capwire::Message build(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 6)) {
    case 0: {
      capwire::Capability c;
      c.robot = robot(in);
      c.epoch = in.ConsumeIntegral<std::uint32_t>();
      c.departed = in.ConsumeBool();
      c.sensors = sorted_ids(in, 16);
      c.schemas = sorted_ids(in, 16);
      for (std::uint32_t s : sorted_ids(in, 8)) {
        capwire::Override o;
        o.schema = s;
        if (in.ConsumeBool()) o.cost = finite(in);
        if (in.ConsumeBool() || !o.cost) o.probability = finite(in);
        c.overrides.push_back(o);
      }
      return c;
    }
    case 1:
      return capwire::CapabilityAck{robot(in), in.ConsumeIntegral<std::uint32_t>()};
    case 2: {
      capwire::SolutionPlan p;
      p.plan = in.ConsumeIntegral<std::uint32_t>();
      p.robots.resize(in.ConsumeIntegralInRange<std::size_t>(0, 8));
      for (auto& e : p.robots) {
        e.assigned = in.ConsumeBool();
        if (!e.assigned) continue;
        e.activate = sorted_ids(in, 8);
        e.receive.resize(in.ConsumeIntegralInRange<std::size_t>(0, 4));
        for (auto& r : e.receive)
          r = {in.ConsumeIntegral<std::uint32_t>(), in.ConsumeIntegral<std::uint32_t>(), in.ConsumeIntegral<std::uint32_t>(), robot(in)};
      }
      return p;
    }
    case 3:
      return capwire::SolutionAck{in.ConsumeIntegral<std::uint32_t>()};
    case 4: {
      capwire::Digest d;
      std::set<int> robots;
      const std::size_t k = in.ConsumeIntegralInRange<std::size_t>(0, 16);
      for (std::size_t i = 0; i < k; ++i) robots.insert(robot(in));
      for (int r : robots) d.entries.push_back({r, in.ConsumeIntegral<std::uint32_t>()});
      d.hash = in.ConsumeIntegral<std::uint64_t>();
      return d;
    }
    case 5: {
      capwire::CapabilityRequest q;
      q.robots.resize(in.ConsumeIntegralInRange<std::size_t>(1, 16));  // a request names at least one robot
      for (auto& r : q.robots) r = robot(in);
      return q;
    }
    default: {
      capwire::Heartbeat h;
      h.term = in.ConsumeIntegral<std::uint32_t>();
      h.plan = in.ConsumeIntegral<std::uint32_t>();
      h.base = in.ConsumeBool();
      h.incarnation = in.ConsumeIntegral<std::uint32_t>();
      return h;
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  const capwire::DecodeResult r = capwire::decode(input);
  if (const capwire::Message* m = capwire::message_if(r)) {
    const asymtre::distributed::Bytes again = capwire::encode(*m);
    if (!std::equal(again.begin(), again.end(), input.begin(), input.end())) fail("accepted input is not canonical");
    const capwire::DecodeResult r2 = capwire::decode(again);
    const capwire::Message* m2 = capwire::message_if(r2);
    if (m2 == nullptr || !(*m2 == *m)) fail("re-decode differs");
  } else {
    const capwire::DecodeError& e = *capwire::error_if(r);
    if (e.reason.empty()) fail("empty error reason");
    if (e.offset > size) fail("error offset past the input");
  }

  FuzzedDataProvider in(data, size);
  const capwire::Message m = build(in);
  const capwire::DecodeResult back = capwire::decode(capwire::encode(m));
  const capwire::Message* decoded = capwire::message_if(back);
  if (decoded == nullptr) {
    std::fprintf(stderr, "%s rejected: %s\n", std::string(capwire::kind_name(capwire::kind_of(m))).c_str(),
                 capwire::error_if(back)->reason.c_str());
    fail("encoded message rejected");
  }
  if (!(*decoded == m)) fail("decode(encode(m)) != m");
  return 0;
}
