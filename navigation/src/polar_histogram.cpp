#include "sleipnir/navigation/polar_histogram.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sleipnir/core/check.hpp"

namespace sleipnir::navigation {

PolarHistogram::PolarHistogram(int sectors)
    : width_rad_(2.0 * std::numbers::pi / std::max(1, sectors)),
      values_(std::size_t(std::max(1, sectors)), 0.0),
      known_(std::size_t(std::max(1, sectors)), 1) {
  SLEIPNIR_CHECK(sectors >= 4) << "a polar histogram has at least 4 sectors, got " << sectors;
}

int PolarHistogram::sector_of(double a) const {
  const double two_pi = 2.0 * std::numbers::pi;
  double x = std::fmod(a + 0.5 * width_rad_, two_pi);
  if (x < 0.0) x += two_pi;
  return std::min(sectors() - 1, int(x / width_rad_));
}

int PolarHistogram::sector_distance(int a, int b) const {
  const int n = sectors();
  const int d = std::abs(a - b) % n;
  return std::min(d, n - d);
}

double PolarHistogram::enlarged_half_angle_rad(const PolarObstacle& o, double enlargement_m) {
  const double r = o.enlargement_m >= 0.0 ? o.enlargement_m : enlargement_m;
  return o.distance_m > r ? std::asin(r / o.distance_m) : 0.5 * std::numbers::pi;
}

void PolarHistogram::add_enlarged(const PolarObstacle& o, double enlargement_m) {
  const double half = enlarged_half_angle_rad(o, enlargement_m);
  const int n = sectors();
  const int centre = sector_of(o.direction_rad);
  const int span = int(std::floor(half / width_rad_ + 0.5));
  for (int i = -span; i <= span; ++i) values_[std::size_t(((centre + i) % n + n) % n)] += o.magnitude;
}

void PolarHistogram::clear() { std::fill(values_.begin(), values_.end(), 0.0); }

void PolarHistogram::set_all_known(bool k) { std::fill(known_.begin(), known_.end(), k ? 1 : 0); }

}  // namespace sleipnir::navigation
