#pragma once
// Localization from GPS fixes and wheel odometry: a small extended Kalman filter over the planar
// state [east, north, yaw, speed] in the route's ENU frame (GeographicLib LocalCartesian at the
// origin given, the route's first waypoint).
//
// Between fixes (5 to 20 Hz) and when standing still the state is carried forward by the
// kinematic bicycle model from wheel speed and steering angle (yaw rate = v tan(delta) / L).
// Fixes correct the position; the GPS track corrects the heading only above a speed threshold
// (below it the heading is held); a fix whose jump from the last accepted one implies an
// impossible speed is rejected and reported; no fix for longer than `gps_timeout_s` is "lost".

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "sleipnir/core/params.hpp"
#include "sleipnir/drivers/gps_fix.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/localization.hpp"

namespace sleipnir::navigation {

struct GpsLocalizationOptions {
  double heading_min_speed_mps = 1.0;
  double max_speed_mps = 30.0;
  double jump_margin_m = 3.0;
  int reinit_after_rejections = 5;
  double gps_timeout_s = 1.0;
  double gps_stale_s = 0.35;
  double odometry_timeout_s = 0.5;
  double wheelbase_m = 1.25;
  double uere_m = 1.5;
  double min_position_sigma_m = 0.3;
  double track_sigma_rad = 0.08;
  double gps_speed_sigma_mps = 0.3;
  double wheel_speed_sigma_mps = 0.1;
  double accel_sigma_mps2 = 2.0;
  double yaw_rate_sigma_radps = 0.2;

  static const core::ParamTable<GpsLocalizationOptions>& params() {
    using O = GpsLocalizationOptions;
    static const auto t =
        core::ParamTable<O>()
            .add(SLEIPNIR_PARAM(heading_min_speed_mps), "m/s", 0.0, 10.0,
                 "GPS track corrects the heading only above this speed; below it the heading is held")
            .add(SLEIPNIR_PARAM(max_speed_mps), "m/s", 1.0, 200.0, "a fix jump implying more is rejected")
            .add(SLEIPNIR_PARAM(jump_margin_m), "m", 0.0, 100.0, "jumps shorter than this are never rejected")
            .add(SLEIPNIR_PARAM(reinit_after_rejections), "fixes", 1, 1000,
                 "consecutive rejected fixes after which the filter restarts at the fix")
            .add(SLEIPNIR_PARAM(gps_timeout_s), "s", 0.05, 60.0, "no accepted fix for longer is GPS lost")
            .add(SLEIPNIR_PARAM(gps_stale_s), "s", 0.05, 60.0, "no accepted fix for longer is degraded")
            .add(SLEIPNIR_PARAM(odometry_timeout_s), "s", 0.01, 10.0, "older odometry is not used")
            .add(SLEIPNIR_PARAM(wheelbase_m), "m", 0.3, 10.0, "axle distance for the bicycle model")
            .add(SLEIPNIR_PARAM(uere_m), "m", 0.01, 50.0, "user equivalent range error; sigma = uere * HDOP")
            .add(SLEIPNIR_PARAM(min_position_sigma_m), "m", 0.001, 50.0, "smallest fix sigma")
            .add(SLEIPNIR_PARAM(track_sigma_rad), "rad", 0.001, 3.0, "GPS course noise")
            .add(SLEIPNIR_PARAM(gps_speed_sigma_mps), "m/s", 0.001, 10.0, "GPS speed noise")
            .add(SLEIPNIR_PARAM(wheel_speed_sigma_mps), "m/s", 0.001, 10.0, "wheel speed noise")
            .add(SLEIPNIR_PARAM(accel_sigma_mps2), "m/s^2", 0.01, 50.0, "process noise on speed")
            .add(SLEIPNIR_PARAM(yaw_rate_sigma_radps), "rad/s", 0.001, 10.0, "process noise on heading");
    return t;
  }
};

/// What became of one fix.
enum class FixVerdict {
  kInitialised,    // the first usable fix started the filter
  kAccepted,
  kNoPosition,     // no fix (mode below 2D): ignored, counts toward "lost"
  kDuplicate,      // the same epoch again (an NMEA epoch completed late): speed and track only
  kRejectedJump,   // implied an impossible speed; see last_rejection()
  kReinitialised,  // after reinit_after_rejections rejections in a row, the filter restarted here
};

class GpsLocalization final : public Localization {
 public:
  GpsLocalization(const GeodeticPoint& origin, GpsLocalizationOptions options = {});
  ~GpsLocalization() override;
  GpsLocalization(GpsLocalization&&) noexcept;
  GpsLocalization& operator=(GpsLocalization&&) noexcept;

  /// A fix received at `t_s` on the stack's clock.
  FixVerdict add_fix(const drivers::GpsFix& fix, double t_s);
  /// Wheel speed (signed, m/s) and front steering angle (rad, positive left) measured at `t_s`.
  void add_odometry(double t_s, double wheel_speed_mps, double steering_angle_rad);

  std::optional<Pose2D> pose(double t_s) const override;
  LocalizationStatus status(double t_s) const override;

  /// WGS84 to the filter's ENU frame.
  Eigen::Vector2d to_enu(double latitude_deg, double longitude_deg) const;
  std::uint64_t rejected_jumps() const { return rejected_jumps_; }
  const std::string& last_rejection() const { return last_rejection_; }
  /// Whether the heading has been observed (GPS track above the threshold speed) since start-up.
  bool heading_known() const { return heading_known_; }

 private:
  using State = Eigen::Matrix<double, 4, 1>;
  using Covariance = Eigen::Matrix<double, 4, 4>;
  void predict_to(double t_s);
  void predict(State& x, Covariance& P, double dt_s, double t_s) const;
  void update_scalar(int index, double z, double sigma, bool angle);
  void initialise(const Eigen::Vector2d& p, const drivers::GpsFix& fix, double t_s);

  struct Geo;
  std::unique_ptr<Geo> geo_;
  GpsLocalizationOptions options_;
  bool initialised_ = false;
  State x_ = State::Zero();
  Covariance P_ = Covariance::Identity();
  double t_s_ = 0.0;
  // Odometry input held between measurements.
  double odometry_t_s_ = -1e300, wheel_speed_mps_ = 0.0, steering_rad_ = 0.0;
  // The last accepted fix.
  double last_fix_t_s_ = -1e300;
  Eigen::Vector2d last_fix_enu_ = Eigen::Vector2d::Zero();
  std::optional<double> last_fix_utc_s_;
  int consecutive_rejections_ = 0;
  std::uint64_t rejected_jumps_ = 0;
  std::string last_rejection_;
  double last_rejection_t_s_ = -1e300;
  bool heading_known_ = false;
};

}  // namespace sleipnir::navigation
