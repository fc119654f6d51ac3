#include "stack_config.hpp"

#include <filesystem>

#include "sleipnir/core/paths.hpp"

namespace sleipnir::apps {

core::ConfigFile load_config(const std::string& path) {
  if (!path.empty()) return core::ConfigFile::load(path);
  const auto shipped = core::resolve_project_file(kDefaultConfig);
  return std::filesystem::exists(shipped) ? core::ConfigFile::load(shipped.string()) : core::ConfigFile();
}

StackConfig StackConfig::from(const core::ConfigFile& file) {
  StackConfig c;
  c.speed_profile = file.section<navigation::SpeedProfileOptions>("navigation.speed_profile");
  c.follower = file.section<control::RouteFollowerOptions>("control.route_follower");
  c.vehicle = file.section<sim::VehicleModelOptions>("sim.vehicle");
  c.trial = file.section<sim::RouteTrialOptions>("sim.trial");
  return c;
}

}  // namespace sleipnir::apps
