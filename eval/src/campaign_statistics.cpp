#include "sleipnir/eval/campaign_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <boost/math/special_functions/gamma.hpp>
#include <fmt/format.h>

namespace sleipnir::eval {

Interval wilson_interval(int k, int n, double z) {
  if (n <= 0) return {0.0, 0.0, 1.0};
  const double p = double(k) / n, z2 = z * z, denom = 1.0 + z2 / n;
  const double centre = (p + z2 / (2.0 * n)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * double(n) * n)) / denom;
  return {p, std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

Interval poisson_rate_interval(int k, double exposure, double confidence) {
  if (exposure <= 0.0) return {};
  const double alpha = 1.0 - confidence;
  const double lower = k == 0 ? 0.0 : boost::math::gamma_p_inv(double(k), alpha / 2.0);
  const double upper = boost::math::gamma_p_inv(double(k) + 1.0, 1.0 - alpha / 2.0);
  return {k / exposure, lower / exposure, upper / exposure};
}

double percentile(const std::vector<double>& v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double h = (double(v.size()) - 1.0) * std::clamp(p, 0.0, 100.0) / 100.0;
  const auto lo = std::size_t(std::floor(h));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - double(lo)) * (v[hi] - v[lo]);
}

nlohmann::json distribution_json(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return {{"n", 0}};
  std::sort(v.begin(), v.end());
  nlohmann::json j = {{"n", v.size()},
                      {"mean", std::accumulate(v.begin(), v.end(), 0.0) / double(v.size())},
                      {"min", v.front()},
                      {"max", v.back()}};
  for (double p : {1.0, 5.0, 10.0, 50.0, 90.0, 95.0, 99.0}) j[fmt::format("p{}", p)] = percentile(v, p);
  return j;
}

}  // namespace sleipnir::eval
