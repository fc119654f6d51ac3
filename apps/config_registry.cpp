#include "config_registry.hpp"

#include "stack_config.hpp"
#include "sleipnir/sim/stereo_renderer.hpp"
#include "sleipnir/sim/world.hpp"

namespace sleipnir::apps {

namespace {
template <class Options>
void append(std::vector<core::ParamInfo>& out, const std::string& section) {
  auto info = Options::params().describe(Options{}, section);
  out.insert(out.end(), info.begin(), info.end());
}
}  // namespace

std::vector<core::ParamInfo> all_parameters() {
  std::vector<core::ParamInfo> out;
  // Sections of config/*.yaml, in the order a person reads them. Add a line per options struct.
  append<navigation::SpeedProfileOptions>(out, "navigation.speed_profile");
  append<control::RouteFollowerOptions>(out, "control.route_follower");
  append<sim::VehicleModelOptions>(out, "sim.vehicle");
  append<sim::RouteTrialOptions>(out, "sim.trial");
  append<sim::StereoCameraOptions>(out, "sim.camera");
  append<sim::WorldOptions>(out, "sim.world");
  return out;
}

}  // namespace sleipnir::apps
