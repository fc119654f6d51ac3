#include "sleipnir/navigation/gps_localization.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include <Eigen/Dense>
#include <GeographicLib/LocalCartesian.hpp>

#include "sleipnir/core/units.hpp"

namespace sleipnir::navigation {

namespace {
enum : int { kE = 0, kN = 1, kYaw = 2, kV = 3 };

std::string format(const char* fmt, double a, double b, double c, double d) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d);
  return buf;
}
}  // namespace

struct GpsLocalization::Geo {
  GeographicLib::LocalCartesian local;
};

GpsLocalization::GpsLocalization(const GeodeticPoint& origin, GpsLocalizationOptions options)
    : geo_(std::make_unique<Geo>(Geo{GeographicLib::LocalCartesian(origin.latitude_deg, origin.longitude_deg,
                                                                     origin.height_m)})),
      options_(options) {
  GpsLocalizationOptions::params().validate(options_, "navigation.gps_localization");
}

GpsLocalization::~GpsLocalization() = default;
GpsLocalization::GpsLocalization(GpsLocalization&&) noexcept = default;
GpsLocalization& GpsLocalization::operator=(GpsLocalization&&) noexcept = default;

Eigen::Vector2d GpsLocalization::to_enu(double latitude_deg, double longitude_deg) const {
  double e = 0, n = 0, u = 0;
  // Planar position: the point at the origin's height (fix heights are too noisy to matter here).
  geo_->local.Forward(latitude_deg, longitude_deg, geo_->local.HeightOrigin(), e, n, u);
  return {e, n};
}

void GpsLocalization::predict(State& x, Covariance& P, double dt, double t_s) const {
  if (dt <= 0.0) return;
  // Kinematic bicycle model; odometry, when recent, is the speed and steering input.
  const bool odometry = t_s - odometry_t_s_ <= options_.odometry_timeout_s;
  const double v = odometry ? wheel_speed_mps_ : x(kV);
  const double curvature = odometry ? std::tan(steering_rad_) / options_.wheelbase_m : 0.0;
  const double yaw = x(kYaw);
  const double c = std::cos(yaw), s = std::sin(yaw);
  Covariance F = Covariance::Identity();
  F(kE, kYaw) = -v * s * dt;
  F(kN, kYaw) = v * c * dt;
  if (!odometry) {
    F(kE, kV) = c * dt;
    F(kN, kV) = s * dt;
  }
  x(kE) += v * c * dt;
  x(kN) += v * s * dt;
  x(kYaw) = core::wrap_angle_rad(yaw + v * curvature * dt);
  if (odometry) x(kV) = v;
  Covariance Q = Covariance::Zero();
  const double a = options_.accel_sigma_mps2, w = options_.yaw_rate_sigma_radps;
  Q(kE, kE) = Q(kN, kN) = 0.25 * a * a * dt * dt * dt * dt + 1e-6 * dt;
  Q(kYaw, kYaw) = w * w * dt * dt;
  Q(kV, kV) = odometry ? options_.wheel_speed_sigma_mps * options_.wheel_speed_sigma_mps : a * a * dt * dt;
  P = F * P * F.transpose() + Q;
}

void GpsLocalization::predict_to(double t_s) {
  if (t_s > t_s_) {
    predict(x_, P_, t_s - t_s_, t_s);
    t_s_ = t_s;
  }
}

void GpsLocalization::update_scalar(int i, double z, double sigma, bool angle) {
  double innovation = z - x_(i);
  if (angle) innovation = core::wrap_angle_rad(innovation);
  const double S = P_(i, i) + sigma * sigma;
  const Eigen::Matrix<double, 4, 1> K = P_.col(i) / S;
  x_ += K * innovation;
  x_(kYaw) = core::wrap_angle_rad(x_(kYaw));
  P_ -= K * P_.row(i);
}

void GpsLocalization::initialise(const Eigen::Vector2d& p, const drivers::GpsFix& fix, double t_s) {
  initialised_ = true;
  t_s_ = t_s;
  x_ = State::Zero();
  x_(kE) = p.x();
  x_(kN) = p.y();
  P_ = Covariance::Zero();
  const double sigma = std::max(options_.min_position_sigma_m, options_.uere_m * fix.hdop.value_or(2.0));
  P_(kE, kE) = P_(kN, kN) = sigma * sigma;
  P_(kYaw, kYaw) = std::numbers::pi * std::numbers::pi;
  P_(kV, kV) = 4.0;
  heading_known_ = false;
  if (fix.speed_mps) {
    x_(kV) = *fix.speed_mps;
    P_(kV, kV) = options_.gps_speed_sigma_mps * options_.gps_speed_sigma_mps;
  }
  if (fix.track_deg && fix.speed_mps && *fix.speed_mps >= options_.heading_min_speed_mps) {
    x_(kYaw) = core::bearing_deg_to_yaw_rad(*fix.track_deg);
    P_(kYaw, kYaw) = options_.track_sigma_rad * options_.track_sigma_rad;
    heading_known_ = true;
  }
}

FixVerdict GpsLocalization::add_fix(const drivers::GpsFix& fix, double t_s) {
  if (!fix.has_position()) return FixVerdict::kNoPosition;
  const Eigen::Vector2d p = to_enu(*fix.latitude_deg, *fix.longitude_deg);
  if (!initialised_) {
    initialise(p, fix, t_s);
    last_fix_t_s_ = t_s;
    last_fix_enu_ = p;
    last_fix_utc_s_ = fix.time_utc_s;
    return FixVerdict::kInitialised;
  }
  const bool duplicate = fix.time_utc_s && last_fix_utc_s_ && *fix.time_utc_s == *last_fix_utc_s_;
  FixVerdict verdict = duplicate ? FixVerdict::kDuplicate : FixVerdict::kAccepted;
  if (!duplicate) {
    // The jump from the last accepted fix, and the speed it implies.
    const double dt = std::max(t_s - last_fix_t_s_, 1e-3);
    const double jump_m = (p - last_fix_enu_).norm();
    const double implied_mps = jump_m / dt;
    if (jump_m > options_.jump_margin_m && implied_mps > options_.max_speed_mps) {
      ++rejected_jumps_;
      last_rejection_t_s_ = t_s;
      last_rejection_ = format("jump of %.1f m in %.2f s (%.0f m/s, limit %.0f m/s) rejected", jump_m, dt, implied_mps,
                               options_.max_speed_mps);
      if (++consecutive_rejections_ < options_.reinit_after_rejections) return FixVerdict::kRejectedJump;
      // The fixes agree with each other and not with us: we were wrong. Restart at the fix.
      initialise(p, fix, t_s);
      consecutive_rejections_ = 0;
      last_fix_t_s_ = t_s;
      last_fix_enu_ = p;
      last_fix_utc_s_ = fix.time_utc_s;
      return FixVerdict::kReinitialised;
    }
  }
  consecutive_rejections_ = 0;
  predict_to(t_s);
  if (!duplicate) {
    const double sigma = std::max(options_.min_position_sigma_m, options_.uere_m * fix.hdop.value_or(2.0));
    update_scalar(kE, p.x(), sigma, false);
    update_scalar(kN, p.y(), sigma, false);
    last_fix_t_s_ = t_s;
    last_fix_enu_ = p;
    last_fix_utc_s_ = fix.time_utc_s;
  }
  const bool odometry = t_s - odometry_t_s_ <= options_.odometry_timeout_s;
  const bool reversing = odometry && wheel_speed_mps_ < 0.0;
  if (fix.speed_mps && !odometry) update_scalar(kV, *fix.speed_mps, options_.gps_speed_sigma_mps, false);
  if (fix.track_deg && fix.speed_mps && *fix.speed_mps >= options_.heading_min_speed_mps) {
    double yaw = core::bearing_deg_to_yaw_rad(*fix.track_deg);
    if (reversing) yaw = core::wrap_angle_rad(yaw + std::numbers::pi);
    // Course noise falls as speed rises above the threshold.
    const double sigma = options_.track_sigma_rad * options_.heading_min_speed_mps / std::max(*fix.speed_mps, 1e-3);
    update_scalar(kYaw, yaw, std::max(sigma, 0.005), true);
    heading_known_ = true;
  }
  return verdict;
}

void GpsLocalization::add_odometry(double t_s, double wheel_speed_mps, double steering_angle_rad) {
  if (initialised_) predict_to(t_s);  // with the previous input, up to this measurement
  odometry_t_s_ = t_s;
  wheel_speed_mps_ = wheel_speed_mps;
  steering_rad_ = steering_angle_rad;
  if (initialised_) update_scalar(kV, wheel_speed_mps, options_.wheel_speed_sigma_mps, false);
}

std::optional<Pose2D> GpsLocalization::pose(double t_s) const {
  if (!initialised_) return std::nullopt;
  State x = x_;
  Covariance P = P_;
  if (t_s > t_s_) predict(x, P, t_s - t_s_, t_s);
  Pose2D p;
  p.t_s = t_s;
  p.east_m = x(kE);
  p.north_m = x(kN);
  p.yaw_rad = x(kYaw);
  p.speed_mps = x(kV);
  const bool odometry = t_s - odometry_t_s_ <= options_.odometry_timeout_s;
  p.yaw_rate_radps = odometry ? x(kV) * std::tan(steering_rad_) / options_.wheelbase_m : 0.0;
  return p;
}

LocalizationStatus GpsLocalization::status(double t_s) const {
  if (!initialised_) return {LocalizationHealth::kLost, "no GPS fix yet"};
  const double age = t_s - last_fix_t_s_;
  if (age > options_.gps_timeout_s) {
    return {LocalizationHealth::kLost, format("GPS lost: no fix for %.1f s (limit %.1f s)", age, options_.gps_timeout_s, 0, 0)};
  }
  if (last_rejection_t_s_ > last_fix_t_s_) return {LocalizationHealth::kDegraded, last_rejection_};
  if (age > options_.gps_stale_s) {
    return {LocalizationHealth::kDegraded, format("dead reckoning: no fix for %.2f s", age, 0, 0, 0)};
  }
  if (!heading_known_) return {LocalizationHealth::kDegraded, "heading not yet observed (vehicle has not moved)"};
  return {LocalizationHealth::kOk, ""};
}

}  // namespace sleipnir::navigation
