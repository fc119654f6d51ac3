#pragma once
// Statistics a safety case can use, as pure functions: the success rate with its Wilson score
// interval, event rates per distance driven with exact Poisson bounds, and distributions as
// percentiles. Every interval is two-sided at the confidence given (95 %: 2.5 % in each tail).

#include <vector>

#include <nlohmann/json.hpp>

namespace sleipnir::eval {

struct Interval {
  double estimate = 0.0;
  double lower = 0.0, upper = 0.0;

  nlohmann::json to_json() const { return {{"estimate", estimate}, {"lower", lower}, {"upper", upper}}; }
};

/// z of the two-sided 95 % normal interval.
inline constexpr double kZ95 = 1.959963984540054;

/// The share of `successes` in `trials` with its Wilson score interval (E. B. Wilson, "Probable
/// inference, the law of succession, and statistical inference", JASA 1927): unlike the normal
/// approximation it stays inside [0, 1] and is not empty at 0 or n successes (all 300 of 300:
/// [0.9874, 1]). trials = 0: estimate 0, interval [0, 1].
Interval wilson_interval(int successes, int trials, double z = kZ95);

/// `events` over `exposure` (e.g. km driven) with the exact (Garwood 1936) Poisson interval:
/// lower = Gamma^-1(alpha/2; k), upper = Gamma^-1(1 - alpha/2; k + 1), divided by the exposure
/// (0 events: lower 0, upper -ln(alpha/2) = 3.69 at 95 %). exposure <= 0: all zero.
Interval poisson_rate_interval(int events, double exposure, double confidence = 0.95);

/// The p-th percentile (0..100) of `sorted` values (ascending), interpolated linearly between
/// order statistics (Hyndman and Fan's type 7, as numpy and R by default). Empty: NaN.
double percentile(const std::vector<double>& sorted, double p);

/// n, mean, min, max and the 1st, 5th, 10th, 50th, 90th, 95th and 99th percentiles ("p1" ...)
/// of `values` (any order); NaNs are left out. No values: {"n": 0}.
nlohmann::json distribution_json(std::vector<double> values);

}  // namespace sleipnir::eval
