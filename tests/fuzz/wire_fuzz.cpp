// libFuzzer target for the wire codec (distributed/wire.hpp). Properties checked:
//  1. decode() never crashes, and every DecodeError has a reason and an offset inside the input;
//  2. accepted inputs are canonical: encode(decode(b)) == b, and decoding that again is equal;
//  3. round trip from the message side: decode(encode(m)) == m for a message built from the
//     input bytes (FuzzedDataProvider), covering encoder paths random bytes rarely reach.
#include <fuzzer/FuzzedDataProvider.h>

#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "asymtre/distributed/wire.hpp"

namespace wire = asymtre::distributed::wire;

namespace {

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "wire_fuzz property violated: %s\n", what);
  std::abort();
}

std::vector<wire::Item> items(FuzzedDataProvider& in) {
  std::vector<wire::Item> out(in.ConsumeIntegralInRange<std::size_t>(1, wire::kMaxItems));
  for (auto& it : out) {
    it.info = in.ConsumeIntegral<std::uint32_t>();
    it.sent = in.ConsumeIntegral<std::uint32_t>();
    it.cs = in.ConsumeIntegral<std::uint32_t>();
  }
  return out;
}

wire::Message build(FuzzedDataProvider& in) {
  const int from = in.ConsumeIntegralInRange<int>(0, INT_MAX);
  const int to = in.ConsumeIntegralInRange<int>(0, INT_MAX);
  const auto request = in.ConsumeIntegral<std::uint32_t>();
  const auto item = in.ConsumeIntegral<std::uint32_t>();
  switch (in.ConsumeIntegralInRange<int>(0, 6)) {
    case 0:
      return wire::SimpleRequest{from, request, items(in)};
    case 1:
      return wire::ComplexRequest{from, request, items(in)};
    case 2:
      return wire::SimpleReply{from, to, request, item};
    case 3: {
      float u = std::fabs(in.ConsumeFloatingPoint<float>());
      if (!std::isfinite(u)) u = 0.0F;
      return wire::ComplexReply{from, to, request, item, u};
    }
    case 4:
      return wire::Confirmation{from, to, request, item};
    case 5:
      return wire::Cancellation{from, to, request, item};
    default:
      return wire::HelpEnded{from, to, request};
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  const wire::DecodeResult r = wire::decode(input);
  if (const wire::Message* m = wire::message_if(r)) {
    const asymtre::distributed::Bytes again = wire::encode(*m);
    if (!std::equal(again.begin(), again.end(), input.begin(), input.end())) fail("accepted input is not canonical");
    const wire::DecodeResult r2 = wire::decode(again);
    const wire::Message* m2 = wire::message_if(r2);
    if (m2 == nullptr || !(*m2 == *m)) fail("re-decode differs");
  } else {
    const wire::DecodeError& e = *wire::error_if(r);
    if (e.reason.empty()) fail("empty error reason");
    if (e.offset > size) fail("error offset past the input");
  }

  FuzzedDataProvider in(data, size);
  const wire::Message m = build(in);
  const wire::DecodeResult back = wire::decode(wire::encode(m));
  const wire::Message* decoded = wire::message_if(back);
  if (decoded == nullptr) {
    std::fprintf(stderr, "%s -> %s\n", wire::describe(m).c_str(), wire::error_if(back)->reason.c_str());
    fail("encoded message rejected");
  }
  if (!(*decoded == m)) fail("decode(encode(m)) != m");
  return 0;
}
