#include "log_setup.hpp"

#include "sleipnir/navigation/rddf.hpp"

namespace sleipnir::apps {

LoggedStack load_logged_stack(const std::filesystem::path& dir) {
  LoggedStack s;
  s.log = record::Log::read(dir);
  const std::string manifest = (dir / "manifest.json").string();
  const auto file = s.log.manifest.config_yaml.empty() ? core::ConfigFile()
                                                       : core::ConfigFile::parse(s.log.manifest.config_yaml, manifest + ":config_yaml");
  s.config = vehicle::vehicle_config(file);
  // The route driven: route.rddf as the run read it, and the section of it the manifest names.
  s.corridor = std::make_unique<navigation::Corridor>(record::log_route(s.log, s.config.limits.max_route_waypoints));
  s.options = s.config.autopilot();
  if (s.log.manifest.overrides.contains("perception")) {
    s.options.perception = control::parse_perception(s.log.manifest.overrides["perception"].get<std::string>(),
                                                     manifest + ":overrides.perception");
  }
  s.profile = std::make_unique<navigation::SpeedProfile>(*s.corridor, s.config.navigation.speed_profile);
  return s;
}

}  // namespace sleipnir::apps
