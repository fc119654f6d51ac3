#include "sleipnir/navigation/speed_profile.hpp"

#include <algorithm>
#include <cmath>

namespace sleipnir::navigation {

const core::ParamTable<SpeedProfileOptions>& SpeedProfileOptions::params() {
  using O = SpeedProfileOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(max_speed_mps), "m/s", 0.5, 15.0, "vehicle speed limit for autonomous driving")
      .add(SLEIPNIR_PARAM(max_lateral_accel_mps2), "m/s^2", 0.2, 6.0, "lateral acceleration allowed on the centerline's curvature")
      .add(SLEIPNIR_PARAM(max_accel_mps2), "m/s^2", 0.1, 4.0, "acceleration of the forward pass")
      .add(SLEIPNIR_PARAM(max_decel_mps2), "m/s^2", 0.1, 6.0, "deceleration of the backward pass (braking ahead of lower limits)")
      .add(SLEIPNIR_PARAM(sample_spacing_m), "m", 0.05, 10.0, "along-track spacing of the profile's samples")
      .add(SLEIPNIR_PARAM(curvature_window_m), "m", 0.5, 50.0, "half-chord of the three-point circle that measures curvature")
      .add(SLEIPNIR_PARAM(start_speed_mps), "m/s", 0.0, 15.0, "speed at the first waypoint")
      .add(SLEIPNIR_PARAM(finish_speed_mps), "m/s", 0.0, 15.0, "speed at the last waypoint");
  return t;
}

double three_point_curvature(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const double ab = (b - a).norm(), bc = (c - b).norm(), ca = (a - c).norm();
  const double cross = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();  // twice the triangle's area
  const double denom = ab * bc * ca;
  return denom > 1e-12 ? 2.0 * std::abs(cross) / denom : 0.0;  // 1/R = 4 * area / (ab * bc * ca)
}

SpeedProfile::SpeedProfile(const Corridor& corridor, const SpeedProfileOptions& o) {
  const double length = corridor.length_m();
  // Samples on a uniform grid plus every waypoint's station, so that each change of limit has a sample.
  std::vector<double> stations;
  for (double s = 0.0; s < length; s += o.sample_spacing_m) stations.push_back(s);
  for (std::size_t i = 0; i < corridor.route().waypoints.size(); ++i) stations.push_back(corridor.waypoint_station_m(i));
  std::sort(stations.begin(), stations.end());
  stations.erase(std::unique(stations.begin(), stations.end(), [](double a, double b) { return std::abs(a - b) < 1e-6; }),
                 stations.end());

  samples_.reserve(stations.size());
  const double h = o.curvature_window_m;
  for (double s : stations) {
    // The RDDF limit at a waypoint is the lower of its two segments' limits.
    const std::size_t seg = corridor.segment_at_station(s);
    double rddf = corridor.segment_speed_limit_mps(seg);
    if (seg > 0 && std::abs(s - corridor.waypoint_station_m(seg)) < 1e-6) {
      rddf = std::min(rddf, corridor.segment_speed_limit_mps(seg - 1));
    }
    const double k = three_point_curvature(corridor.point_at_station(s - h), corridor.point_at_station(s),
                                           corridor.point_at_station(s + h));
    double limit = std::min(rddf, o.max_speed_mps);
    if (k > 1e-9) limit = std::min(limit, std::sqrt(o.max_lateral_accel_mps2 / k));
    samples_.push_back({s, limit, limit, k});
  }
  samples_.front().speed_mps = std::min(samples_.front().speed_mps, o.start_speed_mps);
  // The last waypoint's station ends the list (it is one of the waypoint stations).
  samples_.back().speed_mps = std::min(samples_.back().limit_mps, o.finish_speed_mps);

  // v^2 = v0^2 + 2 a ds, forward with the acceleration limit, backward with the deceleration limit.
  for (std::size_t i = 1; i < samples_.size(); ++i) {
    const double ds = samples_[i].station_m - samples_[i - 1].station_m;
    samples_[i].speed_mps = std::min(samples_[i].speed_mps,
                                     std::sqrt(samples_[i - 1].speed_mps * samples_[i - 1].speed_mps + 2.0 * o.max_accel_mps2 * ds));
  }
  for (std::size_t i = samples_.size() - 1; i-- > 0;) {
    const double ds = samples_[i + 1].station_m - samples_[i].station_m;
    samples_[i].speed_mps = std::min(samples_[i].speed_mps,
                                     std::sqrt(samples_[i + 1].speed_mps * samples_[i + 1].speed_mps + 2.0 * o.max_decel_mps2 * ds));
  }
  for (std::size_t i = 1; i < samples_.size(); ++i) {
    const double ds = samples_[i].station_m - samples_[i - 1].station_m;
    const double v = samples_[i].speed_mps + samples_[i - 1].speed_mps;
    if (ds > 0.0 && v > 1e-9) time_s_ += 2.0 * ds / v;  // constant acceleration over each interval
  }
}

std::size_t SpeedProfile::lower_sample(double s) const {
  const auto it = std::upper_bound(samples_.begin(), samples_.end(), s,
                                   [](double v, const SpeedSample& x) { return v < x.station_m; });
  const std::size_t i = std::size_t(it - samples_.begin());
  return i == 0 ? 0 : std::min(i - 1, samples_.size() - 2);
}

double SpeedProfile::speed_at(double s) const {
  s = std::clamp(s, 0.0, samples_.back().station_m);
  const std::size_t i = lower_sample(s);
  const auto& a = samples_[i];
  const auto& b = samples_[i + 1];
  const double t = b.station_m > a.station_m ? (s - a.station_m) / (b.station_m - a.station_m) : 0.0;
  return a.speed_mps + t * (b.speed_mps - a.speed_mps);
}

double SpeedProfile::limit_at(double s) const {
  s = std::clamp(s, 0.0, samples_.back().station_m);
  const std::size_t i = lower_sample(s);
  const auto& a = samples_[i];
  const auto& b = samples_[i + 1];
  const double t = b.station_m > a.station_m ? (s - a.station_m) / (b.station_m - a.station_m) : 0.0;
  return a.limit_mps + t * (b.limit_mps - a.limit_mps);
}

}  // namespace sleipnir::navigation
