#include "config_registry.hpp"

#include "sleipnir/perception/sparse_stereo.hpp"
#include "stack_config.hpp"
#include "sleipnir/drivers/gps_decoder.hpp"
#include "sleipnir/drivers/serial_port.hpp"
#include "sleipnir/navigation/gps_localization.hpp"
#include "sleipnir/sim/gps_emulator.hpp"
#include "sleipnir/drivers/can_options.hpp"
#include "sleipnir/sim/actuator_ecu.hpp"
#include "sleipnir/navigation/corridor_view.hpp"
#include "sleipnir/navigation/heading_selector.hpp"
#include "sleipnir/navigation/image_histogram.hpp"
#include "sleipnir/perception/cutting_surface.hpp"
#include "sleipnir/perception/dense_stereo.hpp"
#include "sleipnir/sim/stereo_renderer.hpp"
#include "sleipnir/sim/world.hpp"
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
  append<perception::DenseStereoOptions>(out, "perception.dense_stereo");
  append<perception::CuttingSurfaceOptions>(out, "perception.contour");
  append<navigation::ImageVfhOptions>(out, "navigation.vfh_image");
  append<navigation::HeadingSelectorOptions>(out, "navigation.vfh");
  append<navigation::CorridorViewOptions>(out, "navigation.corridor_view");
  append<navigation::SpeedProfileOptions>(out, "navigation.speed_profile");
  append<control::RouteFollowerOptions>(out, "control.route_follower");
  append<sim::VehicleModelOptions>(out, "sim.vehicle");
  append<sim::RouteTrialOptions>(out, "sim.trial");
  append<drivers::GpsDecoderOptions>(out, "gps.decoder");
  append<drivers::SerialPortOptions>(out, "gps.serial");
  append<navigation::GpsLocalizationOptions>(out, "navigation.gps_localization");
  append<sim::GpsEmulatorOptions>(out, "sim.gps_emulator");
  append<drivers::CanOptions>(out, "can");
  append<sim::ActuatorEcuOptions>(out, "sim.actuator_ecu");
  append<perception::SparseStereoOptions>(out, "perception.sparse_stereo");
  append<perception::DenseStereoOptions>(out, "dense_stereo");
  append<perception::CuttingSurfaceOptions>(out, "contour");
  append<navigation::ImageVfhOptions>(out, "vfh_image");
  append<navigation::HeadingSelectorOptions>(out, "vfh");
  append<sim::StereoCameraOptions>(out, "sim.camera");
  append<sim::WorldOptions>(out, "sim.world");
  append<drivers::CanOptions>(out, "can");
  append<sim::ActuatorEcuOptions>(out, "sim.actuator_ecu");
  return out;
}

}  // namespace sleipnir::apps
