#include "sleipnir/navigation/vfh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/units.hpp"

namespace sleipnir::navigation {

const core::ParamTable<VfhOptions>& VfhOptions::params() {
  using O = VfhOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(sectors), "", 8, 1440, "polar histogram sectors over 360 degrees")
          .add(SLEIPNIR_PARAM(threshold_low), "", 0.0, 1e6, "binary histogram hysteresis: a sector below this becomes free")
          .add(SLEIPNIR_PARAM(threshold_high), "", 0.0, 1e6, "binary histogram hysteresis: a sector above this becomes blocked")
          .add(SLEIPNIR_PARAM(vehicle_half_width_m), "m", 0.1, 5.0, "half the vehicle's width (obstacle enlargement)")
          .add(SLEIPNIR_PARAM(safety_margin_m), "m", 0.0, 5.0, "added to the half-width for the obstacle enlargement")
          .add(SLEIPNIR_PARAM(min_turn_radius_m), "m", 0.5, 50.0, "tightest turning radius (histogram masking)")
          .add(SLEIPNIR_PARAM(lateral_accel_mps2), "m/s^2", 0.1, 10.0, "turning radius at speed v: max(min radius, v^2 / this)")
          .add(SLEIPNIR_PARAM(wide_valley_rad), "rad", 0.05, 6.3, "s_max: valleys wider than this are wide")
          .add(SLEIPNIR_PARAM(mu_target), "", 0.0, 100.0, "cost weight of the deviation from the target direction (mu1)")
          .add(SLEIPNIR_PARAM(mu_heading), "", 0.0, 100.0, "cost weight of the deviation from the heading (mu2)")
          .add(SLEIPNIR_PARAM(mu_previous), "", 0.0, 100.0, "cost weight of the deviation from the previous choice (mu3)");
  return t;
}

void VfhOptions::validate(const std::string& source) const {
  params().validate(*this, source);
  if (!(mu_target > mu_heading + mu_previous)) {
    throw core::InputError(source, "mu_target", "must exceed mu_heading + mu_previous (goal-oriented VFH+), got " +
                                                    std::to_string(mu_target) + " <= " +
                                                    std::to_string(mu_heading + mu_previous));
  }
  if (threshold_low > threshold_high) {
    throw core::InputError(source, "threshold_low", "must not exceed threshold_high");
  }
}

double VfhOptions::turn_radius_m(double speed_mps) const {
  return std::max(min_turn_radius_m, speed_mps * speed_mps / lateral_accel_mps2);
}

void binary_histogram(const PolarHistogram& primary, double low, double high, std::vector<unsigned char>& binary) {
  const int n = primary.sectors();
  if (int(binary.size()) != n) binary.assign(std::size_t(n), 0);
  for (int k = 0; k < n; ++k) {
    const double v = primary.value(k);
    auto& b = binary[std::size_t(k)];
    if (!primary.known(k)) {
      b = 1;
    } else if (v > high) {
      b = 1;
    } else if (v < low) {
      b = 0;
    }  // between the thresholds: keep the previous state
  }
}

TurnLimits turning_limits(const std::vector<PolarObstacle>& obstacles, double heading, double r, double r_enl) {
  TurnLimits lim;
  lim.right_rad = -std::numbers::pi;
  lim.left_rad = std::numbers::pi;
  // Centres of the right and left turning circles relative to the vehicle.
  const double rx = r * std::sin(heading), ry = -r * std::cos(heading);
  for (const auto& o : obstacles) {
    const double e = o.enlargement_m >= 0.0 ? o.enlargement_m : r_enl;
    const double reach2 = (r + e) * (r + e);
    const double px = o.distance_m * std::cos(o.direction_rad), py = o.distance_m * std::sin(o.direction_rad);
    const double rel = core::wrap_angle_rad(o.direction_rad - heading);
    if (rel <= 0.0) {
      const double dx = px - rx, dy = py - ry;
      if (dx * dx + dy * dy < reach2) lim.right_rad = std::max(lim.right_rad, rel);
    }
    if (rel >= 0.0) {
      const double dx = px + rx, dy = py + ry;  // left centre is (-rx, -ry)
      if (dx * dx + dy * dy < reach2) lim.left_rad = std::min(lim.left_rad, rel);
    }
  }
  return lim;
}

std::vector<unsigned char> masked_histogram(const PolarHistogram& h, const std::vector<unsigned char>& binary,
                                            double heading, const TurnLimits& lim) {
  std::vector<unsigned char> m(binary.size(), 1);
  for (int k = 0; k < h.sectors(); ++k) {
    const double rel = core::wrap_angle_rad(h.direction_of(k) - heading);
    m[std::size_t(k)] = binary[std::size_t(k)] || !(rel > lim.right_rad && rel < lim.left_rad);
  }
  return m;
}

std::vector<Valley> find_valleys(const std::vector<unsigned char>& masked) {
  const int n = int(masked.size());
  std::vector<Valley> out;
  int blocked = -1;
  for (int k = 0; k < n; ++k)
    if (masked[std::size_t(k)]) {
      blocked = k;
      break;
    }
  if (blocked < 0) return {Valley{0, n}};
  int run_start = -1, run = 0;
  for (int i = 1; i <= n; ++i) {
    const int k = (blocked + i) % n;
    if (!masked[std::size_t(k)]) {
      if (run == 0) run_start = k;
      ++run;
    } else if (run > 0) {
      out.push_back({run_start, run});
      run = 0;
    }
  }
  return out;
}

std::vector<int> candidate_sectors(const std::vector<Valley>& valleys, int n, int target, int s_max) {
  std::vector<int> c;
  for (const auto& v : valleys) {
    if (v.width <= s_max) {
      c.push_back((v.start + v.width / 2) % n);
    } else {
      c.push_back((v.start + s_max / 2) % n);
      c.push_back(((v.end(n) - s_max / 2) % n + n) % n);
      if (v.contains(target, n)) c.push_back(target);
    }
  }
  return c;
}

double vfh_cost(int c, int target, int heading, int previous, int n, const VfhOptions& o) {
  auto delta = [n](int a, int b) {
    const int d = std::abs(a - b) % n;
    return double(std::min(d, n - d));
  };
  return o.mu_target * delta(c, target) + o.mu_heading * delta(c, heading) + o.mu_previous * delta(c, previous);
}

VfhPlus::VfhPlus(VfhOptions options) : options_(std::move(options)) { options_.validate(); }

void VfhPlus::reset() {
  binary_.clear();
  previous_ = -1;
}

VfhResult VfhPlus::step(const std::vector<PolarObstacle>& obstacles, PolarHistogram& h, double target_rad,
                        double heading_rad, double speed_mps) {
  const int n = h.sectors();
  const double r_enl = options_.enlargement_m();
  h.clear();
  for (const auto& o : obstacles) h.add_enlarged(o, r_enl);
  if (int(binary_.size()) != n) binary_.assign(std::size_t(n), 0);
  binary_histogram(h, options_.threshold_low, options_.threshold_high, binary_);

  VfhResult r;
  r.binary = binary_;
  r.limits = turning_limits(obstacles, heading_rad, options_.turn_radius_m(speed_mps), r_enl);
  r.masked = masked_histogram(h, binary_, heading_rad, r.limits);
  r.valleys = find_valleys(r.masked);
  const int target = h.sector_of(target_rad);
  const int heading = h.sector_of(heading_rad);
  const int previous = previous_ >= 0 ? previous_ : heading;
  const int s_max = std::max(1, int(std::lround(options_.wide_valley_rad / h.sector_width_rad())));
  r.candidates = candidate_sectors(r.valleys, n, target, s_max);
  if (r.candidates.empty()) {
    r.obstacle_distance_m = 0.0;
    return r;
  }
  r.cost = std::numeric_limits<double>::infinity();
  for (int c : r.candidates) {
    const double g = vfh_cost(c, target, heading, previous, n, options_);
    if (g < r.cost) {
      r.cost = g;
      r.sector = c;
    }
  }
  r.found = true;
  r.direction_rad = core::wrap_angle_rad(h.direction_of(r.sector));
  for (const auto& v : r.valleys)
    if (v.contains(r.sector, n)) r.valley = v;
  r.valley_width_rad = r.valley.width * h.sector_width_rad();
  r.obstacle_distance_m = std::numeric_limits<double>::infinity();
  for (const auto& o : obstacles) {
    const double half = PolarHistogram::enlarged_half_angle_rad(o, r_enl);
    const int span = int(std::floor(half / h.sector_width_rad() + 0.5));
    if (h.sector_distance(h.sector_of(o.direction_rad), r.sector) <= span) {
      r.obstacle_distance_m = std::min(r.obstacle_distance_m, o.distance_m);
    }
  }
  previous_ = r.sector;
  return r;
}

}  // namespace sleipnir::navigation
