#include "config_registry.hpp"

#include "sleipnir/drivers/gps_decoder.hpp"
#include "sleipnir/drivers/serial_port.hpp"
#include "sleipnir/navigation/gps_localization.hpp"
#include "sleipnir/sim/gps_emulator.hpp"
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
  append<drivers::GpsDecoderOptions>(out, "gps.decoder");
  append<drivers::SerialPortOptions>(out, "gps.serial");
  append<navigation::GpsLocalizationOptions>(out, "navigation.gps_localization");
  append<sim::GpsEmulatorOptions>(out, "sim.gps_emulator");
  return out;
}

}  // namespace sleipnir::apps
