#pragma once
// One simulated drive along a route corridor, lock-step on a simulated clock: the vehicle model
// integrates at the physics rate; the stack (localization -> route follower) runs at the control
// rate and sees only what it would see on the vehicle.

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sleipnir/control/route_follower.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/speed_profile.hpp"
#include "sleipnir/sim/track_sample.hpp"
#include "sleipnir/sim/vehicle_model.hpp"

namespace sleipnir::eval {

struct RouteTrialOptions {
  double physics_dt_s = 0.005;
  double control_rate_hz = 20.0;
  double time_limit_s = 0.0;
  double start_lateral_offset_m = 0.0;
  double start_heading_error_rad = 0.0;

  static const core::ParamTable<RouteTrialOptions>& params();
};

using sim::TrackSample;

struct RouteTrialSummary {
  bool completed = false;
  double time_s = 0.0;
  double distance_m = 0.0;
  double max_abs_lateral_offset_m = 0.0;
  double min_boundary_distance_m = 0.0;
  int corridor_exits = 0;
  double mean_speed_mps = 0.0;
  std::string stop_reason;  // "finished", "time limit"

  nlohmann::json to_json() const;
};

struct RouteTrialResult {
  RouteTrialSummary summary;
  std::vector<TrackSample> track;
};

/// Called now and then with the fraction of the route done (0..1) and the simulated time.
using ProgressFn = std::function<void(double fraction, double t_s)>;

RouteTrialResult run_route_trial(const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
                                 const control::RouteFollowerOptions& follower, const sim::VehicleModelOptions& vehicle,
                                 const RouteTrialOptions& options, const ProgressFn& progress = {});

}  // namespace sleipnir::eval
