#pragma once
// The stack reads the vehicle's pose through this interface, never the simulator's truth directly.
// Implementations: TruthLocalization (the simulator's state, for tests), and the GPS + wheel-odometry
// filter of drivers/gps.

#include <optional>
#include <string>

namespace sleipnir::navigation {

/// The vehicle's planar state in the route's ENU frame.
struct Pose2D {
  double t_s = 0.0;           // time of validity on the stack's clock
  double east_m = 0.0;
  double north_m = 0.0;
  double yaw_rad = 0.0;       // ENU, counter-clockwise from east
  double speed_mps = 0.0;     // along the body x axis
  double yaw_rate_radps = 0.0;
};

enum class LocalizationHealth { kOk, kDegraded, kLost };

struct LocalizationStatus {
  LocalizationHealth health = LocalizationHealth::kLost;
  std::string reason;  // why degraded or lost ("no fix for 1.2 s", "jump of 40 m rejected")
};

class Localization {
 public:
  virtual ~Localization() = default;
  /// The best pose estimate at time t_s, or nothing before the first fix.
  virtual std::optional<Pose2D> pose(double t_s) const = 0;
  virtual LocalizationStatus status(double t_s) const = 0;
};

/// Localization fed directly by a pose source (the simulator's truth); always healthy once set.
class TruthLocalization final : public Localization {
 public:
  void set(const Pose2D& p) { pose_ = p; }
  std::optional<Pose2D> pose(double) const override { return pose_; }
  LocalizationStatus status(double) const override {
    return pose_ ? LocalizationStatus{LocalizationHealth::kOk, ""} : LocalizationStatus{LocalizationHealth::kLost, "no pose yet"};
  }

 private:
  std::optional<Pose2D> pose_;
};

}  // namespace sleipnir::navigation
