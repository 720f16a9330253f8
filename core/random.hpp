// Seeded random streams. Every draw in the framework comes from a stream derived from the
// trial's master seed, so results do not depend on thread count or call order elsewhere.
#pragma once

#include <cstdint>
#include <initializer_list>

namespace asymtre::core {

// SplitMix64 finalizer: a bijective mix used to derive independent stream seeds.
std::uint64_t mix64(std::uint64_t x);

// Seed of the stream named by `path` under `master` (e.g. {kRobotStream, robot}).
std::uint64_t derive_seed(std::uint64_t master, std::initializer_list<std::uint64_t> path);

// xoshiro256** generator with its own distributions, identical on every platform.
class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  std::uint64_t next();
  double uniform();                      // [0, 1)
  double uniform(double lo, double hi);  // [lo, hi)
  std::uint64_t below(std::uint64_t n);  // [0, n), unbiased; n > 0
  bool bernoulli(double p);
  double normal(double mean, double stddev);  // Box-Muller
  double exponential(double mean);

  // UniformRandomBitGenerator, for std::shuffle-free code that wants it.
  using result_type = std::uint64_t;
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  result_type operator()() { return next(); }

 private:
  std::uint64_t s_[4];
};

}  // namespace asymtre::core
