// Student-t figures of compare/stats (Boost.Math) against published tables and closed forms.
#include "asymtre/compare/stats.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace asymtre::compare {
namespace {

TEST(StudentT, QuantilesMatchPublishedTables) {
  // Two-sided 95 % critical values (t_{0.975, df}).
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.706205, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 2), 4.302653, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 10), 2.228139, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 30), 2.042272, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.95, 5), 2.015048, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.995, 20), 2.845340, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.025, 10), -2.228139, 1e-6);  // symmetric
  EXPECT_EQ(student_t_quantile(0.5, 7), 0.0);
}

TEST(StudentT, ClosedForms) {
  // df = 1 is Cauchy: t_p = tan(pi (p - 1/2)); df = 2: t_p = (2p - 1) / sqrt(2 p (1 - p)).
  for (double p : {0.6, 0.9, 0.975, 0.999}) {
    EXPECT_NEAR(student_t_quantile(p, 1), std::tan(std::numbers::pi * (p - 0.5)), 1e-9 * std::tan(std::numbers::pi * (p - 0.5)));
    EXPECT_NEAR(student_t_quantile(p, 2), (2 * p - 1) / std::sqrt(2 * p * (1 - p)), 1e-12);
  }
  EXPECT_NEAR(student_t_cdf(1.0, 1), 0.75, 1e-15);
  EXPECT_NEAR(student_t_cdf(-1.0, 1), 0.25, 1e-15);
  EXPECT_EQ(student_t_cdf(0.0, 3), 0.5);
  EXPECT_NEAR(student_t_cdf(student_t_quantile(0.975, 30), 30), 0.975, 1e-14);
  EXPECT_NEAR(student_t_cdf(-2.042272456, 30), 0.025, 1e-9);
}

TEST(StudentT, RejectsBadArguments) {
  EXPECT_THROW(student_t_quantile(0.0, 4), std::invalid_argument);
  EXPECT_THROW(student_t_quantile(1.0, 4), std::invalid_argument);
  EXPECT_THROW(student_t_quantile(std::nan(""), 4), std::invalid_argument);
  EXPECT_THROW(student_t_quantile(0.5, 0), std::invalid_argument);
  EXPECT_THROW(student_t_quantile(0.5, -1), std::invalid_argument);
  EXPECT_THROW(student_t_cdf(1.0, 0), std::invalid_argument);
}

TEST(StudentT, ConfidenceIntervalOfASample) {
  // 1..10: mean 5.5, s = sqrt(55/6), half width t_{0.975, 9} s / sqrt(10) = 2.165...
  std::vector<double> v;
  for (int i = 1; i <= 10; ++i) v.push_back(i);
  const SampleSummary s = summarize(v);
  EXPECT_NEAR(s.ci95_half, 2.262157163 * std::sqrt(55.0 / 6.0) / std::sqrt(10.0), 1e-8);
}

TEST(Stats, SummaryOfAHandMadeSample) {
  const std::vector<double> v{1, 2, 3, 4, 5};
  const SampleSummary s = summarize(v);
  EXPECT_EQ(s.count, 5U);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_NEAR(s.stddev, std::sqrt(2.5), 1e-12);
  EXPECT_NEAR(s.ci95_half, 2.776445105 * std::sqrt(2.5) / std::sqrt(5.0), 1e-8);  // 1.963243
  EXPECT_EQ(summarize(std::vector<double>{7}).ci95_half, 0.0);
  EXPECT_EQ(summarize(std::vector<double>{}).count, 0U);
}

TEST(Stats, PowerLawFit) {
  std::vector<double> x{5, 10, 20, 40}, y;
  for (double v : x) y.push_back(3.0 * v * v);
  const auto fit = fit_power_law(x, y);
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->exponent, 2.0, 1e-12);
  EXPECT_NEAR(fit->coefficient, 3.0, 1e-9);
  EXPECT_NEAR(fit->r_squared, 1.0, 1e-12);
  EXPECT_FALSE(fit_power_law(std::vector<double>{1, 1}, std::vector<double>{2, 3}));
}

}  // namespace
}  // namespace asymtre::compare
