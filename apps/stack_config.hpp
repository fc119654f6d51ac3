#pragma once
// The program's configuration: config/sleipnir.yaml (or --config FILE), each section read into
// its module's options struct with the defaults in code.

#include <string>

#include "sleipnir/control/route_follower.hpp"
#include "sleipnir/core/params.hpp"
#include "sleipnir/navigation/speed_profile.hpp"
#include "sleipnir/sim/route_trial.hpp"
#include "sleipnir/sim/vehicle_model.hpp"

namespace sleipnir::apps {

/// The shipped configuration file, relative to the project folder.
inline constexpr const char* kDefaultConfig = "config/sleipnir.yaml";

/// Loads `path` ("" = the shipped file if present, else the defaults in code).
core::ConfigFile load_config(const std::string& path);

struct StackConfig {
  navigation::SpeedProfileOptions speed_profile;
  control::RouteFollowerOptions follower;
  sim::VehicleModelOptions vehicle;
  sim::RouteTrialOptions trial;

  static StackConfig from(const core::ConfigFile& file);
};

}  // namespace sleipnir::apps
