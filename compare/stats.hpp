// Statistics of the comparison harness: sample mean with a 95 % Student-t confidence interval,
// and least-squares growth exponents on log-log data (Table V's complexity column).
#pragma once

#include <cstddef>
#include <optional>
#include <span>

#include <nlohmann/json.hpp>

namespace asymtre::compare {

// Quantile of Student's t distribution with `df` (> 0) degrees of freedom, p in (0, 1), and its
// CDF; both from Boost.Math (a private, header-only dependency of stats.cpp). Bad arguments
// throw std::invalid_argument.
double student_t_quantile(double p, double df);
double student_t_cdf(double t, double df);

struct SampleSummary {
  std::size_t count = 0;
  double mean = 0.0;
  double stddev = 0.0;     // sample standard deviation (n - 1); 0 when count < 2
  double ci95_half = 0.0;  // t_{0.975, n-1} * stddev / sqrt(n); 0 when count < 2
  double min = 0.0;
  double max = 0.0;
  double lo() const { return mean - ci95_half; }
  double hi() const { return mean + ci95_half; }
};
// count = 0 gives all zeros.
SampleSummary summarize(std::span<const double> values);
nlohmann::json to_json(const SampleSummary& s);

// y ~ c * x^exponent, fitted by least squares on (log x, log y). Points with x <= 0 or y <= 0
// are skipped (log undefined); nullopt when fewer than two usable distinct x remain.
struct PowerFit {
  double exponent = 0.0;
  double coefficient = 0.0;
  double r_squared = 0.0;  // of the log-log fit; 1 when the residuals vanish
  std::size_t points = 0;
};
std::optional<PowerFit> fit_power_law(std::span<const double> x, std::span<const double> y);

}  // namespace asymtre::compare
