#include "stack_config.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>

#include "sleipnir/core/paths.hpp"

namespace sleipnir::apps {

core::ConfigFile load_config(const std::string& path) {
  if (!path.empty()) return core::ConfigFile::load(path);
  const auto shipped = core::resolve_project_file(kDefaultConfig);
  return std::filesystem::exists(shipped) ? core::ConfigFile::load(shipped.string()) : core::ConfigFile();
}

std::string config_text(const std::string& path) {
  const auto p = path.empty() ? core::resolve_project_file(kDefaultConfig) : std::filesystem::path(path);
  std::ifstream f(p);
  return f ? std::string((std::istreambuf_iterator<char>(f)), {}) : std::string();
}

namespace {
// The `sim.faults` list (yaml-cpp: look up through const nodes, which insert nothing).
YAML::Node sim_faults(const core::ConfigFile& file) {
  const YAML::Node& root = file.root();
  if (!root.IsMap()) return {};
  const YAML::Node sim = root["sim"];
  if (!sim || !sim.IsMap()) return {};
  return sim["faults"];
}
}  // namespace

StackConfig StackConfig::from(const core::ConfigFile& file) {
  StackConfig c;
  c.speed_profile = file.section<navigation::SpeedProfileOptions>("navigation.speed_profile");
  c.follower = file.section<control::RouteFollowerOptions>("control.route_follower");
  c.vehicle = file.section<sim::VehicleModelOptions>("sim.vehicle");
  c.trial = file.section<sim::RouteTrialOptions>("sim.trial");

  auto& s = c.site_visit;
  s = file.section<sim::SiteVisitOptions>("sim.site_visit");
  s.vehicle = c.vehicle;
  s.gps = file.section<sim::GpsEmulatorOptions>("sim.gps_emulator");
  s.ecu = file.section<sim::ActuatorEcuOptions>("sim.actuator_ecu");
  s.camera = file.section<sim::StereoCameraOptions>("sim.camera");
  s.world = file.section<sim::WorldOptions>("sim.world");
  auto& a = s.autopilot;
  a = file.section<control::AutopilotOptions>("control.autopilot");
  a.follower = c.follower;
  a.supervisor = file.section<control::SupervisorOptions>("control.supervisor");
  a.gps_decoder = file.section<drivers::GpsDecoderOptions>("gps.decoder");
  s.faults = sim::FaultSchedule::from_yaml(sim_faults(file), file.source());
  a.avoidance = file.section<navigation::HeadingSelectorOptions>("navigation.vfh");
  a.corridor_view = file.section<navigation::CorridorViewOptions>("navigation.corridor_view");
  a.localization = file.section<navigation::GpsLocalizationOptions>("navigation.gps_localization");
  a.contour = file.section<perception::CuttingSurfaceOptions>("perception.contour");
  a.dense = file.section<perception::DenseStereoOptions>("perception.dense_stereo");
  a.sparse = file.section<perception::SparseStereoOptions>("perception.sparse_stereo");
  return c;
}

}  // namespace sleipnir::apps
