#pragma once
// The program's configuration: config/sleipnir.yaml (or --config FILE), one YAML tree whose
// sections are read into each module's options struct, the defaults in code.

#include <string>

#include "sleipnir/control/autopilot.hpp"
#include "sleipnir/control/route_follower.hpp"
#include "sleipnir/core/params.hpp"
#include "sleipnir/navigation/speed_profile.hpp"
#include "sleipnir/sim/route_trial.hpp"
#include "sleipnir/sim/site_visit.hpp"
#include "sleipnir/sim/vehicle_model.hpp"

namespace sleipnir::apps {

/// The shipped configuration file, relative to the project folder.
inline constexpr const char* kDefaultConfig = "config/sleipnir.yaml";

/// Loads `path` ("" = the shipped file if present, else the defaults in code).
core::ConfigFile load_config(const std::string& path);
/// The text of the configuration in effect (the file given, else the shipped one, else ""), for logs.
std::string config_text(const std::string& path);

struct StackConfig {
  navigation::SpeedProfileOptions speed_profile;
  control::RouteFollowerOptions follower;
  sim::VehicleModelOptions vehicle;
  sim::RouteTrialOptions trial;
  /// The whole stack in the loop (its nested options filled from their sections).
  sim::SiteVisitOptions site_visit;

  static StackConfig from(const core::ConfigFile& file);
};

}  // namespace sleipnir::apps
