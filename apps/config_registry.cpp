#include "config_registry.hpp"

#include "drive_options.hpp"
#include "sleipnir/drivers/camera.hpp"
#include "sleipnir/drivers/can_options.hpp"
#include "sleipnir/drivers/gps_decoder.hpp"
#include "sleipnir/drivers/serial_port.hpp"
#include "sleipnir/navigation/corridor_view.hpp"
#include "sleipnir/navigation/heading_selector.hpp"
#include "sleipnir/navigation/image_histogram.hpp"
#include "sleipnir/perception/cutting_surface.hpp"
#include "sleipnir/perception/dense_stereo.hpp"
#include "sleipnir/perception/rig_input.hpp"
#include "sleipnir/perception/sparse_stereo.hpp"
#include "sleipnir/sim/bench.hpp"
#include "sleipnir/sim/stereo_renderer.hpp"
#include "sleipnir/sim/table2.hpp"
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
  append<drivers::GpsDecoderOptions>(out, "gps.decoder");
  append<drivers::SerialPortOptions>(out, "gps.serial");
  append<drivers::CanOptions>(out, "can");
  append<drivers::CameraOptions>(out, "camera");
  append<perception::RigOptions>(out, "perception.rig");
  append<perception::SparseStereoOptions>(out, "perception.sparse_stereo");
  append<perception::DenseStereoOptions>(out, "perception.dense_stereo");
  append<perception::CuttingSurfaceOptions>(out, "perception.contour");
  append<navigation::SpeedProfileOptions>(out, "navigation.speed_profile");
  append<navigation::GpsLocalizationOptions>(out, "navigation.gps_localization");
  append<navigation::HeadingSelectorOptions>(out, "navigation.vfh");
  append<navigation::ImageVfhOptions>(out, "navigation.vfh_image");
  append<navigation::CorridorViewOptions>(out, "navigation.corridor_view");
  append<control::RouteFollowerOptions>(out, "control.route_follower");
  append<control::AutopilotOptions>(out, "control.autopilot");
  append<control::SupervisorOptions>(out, "control.supervisor");
  append<DriveOptions>(out, "drive");
  append<sim::VehicleModelOptions>(out, "sim.vehicle");
  append<sim::RouteTrialOptions>(out, "sim.trial");
  append<sim::SiteVisitOptions>(out, "sim.site_visit");
  append<sim::GpsEmulatorOptions>(out, "sim.gps_emulator");
  append<sim::ActuatorEcuOptions>(out, "sim.actuator_ecu");
  append<sim::StereoCameraOptions>(out, "sim.camera");
  append<sim::WorldOptions>(out, "sim.world");
  append<sim::Table2Options>(out, "sim.table2");
  append<sim::BenchOptions>(out, "sim.bench");
  return out;
}

}  // namespace sleipnir::apps
