#include "config_registry.hpp"

#include "sleipnir/drivers/can_options.hpp"
#include "sleipnir/sim/actuator_ecu.hpp"
#include "stack_config.hpp"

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
  append<drivers::CanOptions>(out, "can");
  append<sim::ActuatorEcuOptions>(out, "sim.actuator_ecu");
  return out;
}

}  // namespace sleipnir::apps
