#pragma once
// `sleipnir drive`'s own settings (section `drive` of config/vehicle.yaml): the control loop's
// rate, the status line, and how a run ends.

#include <string>

#include "sleipnir/core/params.hpp"

namespace sleipnir::vehicle {

struct DriveOptions {
  std::string route = "routes/site_visit.rddf";
  double control_rate_hz = 20.0;
  double status_period_s = 1.0;
  double stop_timeout_s = 15.0;
  double standing_speed_mps = 0.05;
  double stood_for_good_s = 2.0;

  static const core::ParamTable<DriveOptions>& params() {
    using O = DriveOptions;
    static const auto t = core::ParamTable<O>()
        .add(SLEIPNIR_PARAM(route), "RDDF route driven, relative to the project (--route overrides)")
        .add(SLEIPNIR_PARAM(control_rate_hz), "Hz", 5.0, 100.0, "the autopilot's control cycle")
        .add(SLEIPNIR_PARAM(status_period_s), "s", 0.0, 60.0, "a status line on stderr this often (0: none)")
        .add(SLEIPNIR_PARAM(stop_timeout_s), "s", 1.0, 120.0, "after Ctrl-C, exit once stopped or this long after")
        .add(SLEIPNIR_PARAM(standing_speed_mps), "m/s", 0.0, 1.0, "wheel speed at which the vehicle stands")
        .add(SLEIPNIR_PARAM(stood_for_good_s), "s", 0.0, 60.0,
             "stopped for good (e-stop DISABLE) and standing this long ends the run");
    return t;
  }
};

}  // namespace sleipnir::vehicle
