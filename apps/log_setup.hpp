#pragma once
// What replaying a log needs, read from the log itself: the route driven, the configuration the
// run had (the manifest's text and overrides), the stack's options. `replay` and `log mcap` share it.

#include <filesystem>
#include <memory>

#include "sleipnir/control/autopilot.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/speed_profile.hpp"
#include "sleipnir/record/log.hpp"
#include "sleipnir/vehicle/vehicle_config.hpp"

namespace sleipnir::apps {

struct LoggedStack {
  record::Log log;
  std::unique_ptr<navigation::Corridor> corridor;
  std::unique_ptr<navigation::SpeedProfile> profile;
  vehicle::VehicleConfig config;  // the run's configuration
  control::AutopilotOptions options;
};

/// Throws core::InputError naming the file for anything missing or malformed.
LoggedStack load_logged_stack(const std::filesystem::path& dir);

}  // namespace sleipnir::apps
