#include "asymtre/core/random.hpp"

#include <gtest/gtest.h>

#include <set>

namespace asymtre::core {
namespace {

TEST(Random, SameSeedSameStream) {
  Rng a(42), b(42);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next(), b.next());
}

TEST(Random, KnownFirstValueIsStableAcrossBuilds) {
  // Pinned so a change of generator (which would change every trace) is deliberate.
  // Values computed once from the xoshiro256** implementation seeded through mix64.
  Rng a(1);
  EXPECT_EQ(a.next(), 14233695028433725123ULL);
  EXPECT_EQ(a.next(), 151843346328975388ULL);
  EXPECT_EQ(Rng(2).next(), 3077351508365923923ULL);
}

TEST(Random, DerivedStreamsDiffer) {
  std::set<std::uint64_t> seeds;
  for (std::uint64_t r = 0; r < 100; ++r) seeds.insert(derive_seed(7, {1, r}));
  EXPECT_EQ(seeds.size(), 100u);
  EXPECT_NE(derive_seed(7, {1, 2}), derive_seed(7, {2, 1}));
  EXPECT_EQ(derive_seed(7, {1, 2}), derive_seed(7, {1, 2}));
}

TEST(Random, UniformInRangeAndBelowUnbiasedEnough) {
  Rng a(3);
  int counts[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i < 50000; ++i) {
    const double u = a.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    ++counts[a.below(5)];
  }
  for (int c : counts) EXPECT_NEAR(c, 10000, 500);
}

}  // namespace
}  // namespace asymtre::core
