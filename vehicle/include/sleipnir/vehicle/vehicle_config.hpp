#pragma once
// The vehicle's configuration: every section the stack on the vehicle reads, in one root
// parameter table (ArduPilot's Rover/Parameters.cpp, which includes each library's table once).
// A section's name is written once, here; each key is its field's name (core/params.hpp). The
// commands take their sections from this struct, never by name. The simulator's configuration
// (eval/sim_config.hpp) includes this one and adds the `sim` section.
//
//   gps.decoder, gps.serial, can, camera,
//   perception.{rig, sparse_stereo, fovea, dense_stereo, dense_detail, contour},
//   navigation.{speed_profile, gps_localization, vfh, vfh_image, corridor_view},
//   control.{route_follower, autopilot, supervisor}, drive, telemetry.{mcap, view}, record, limits

#include <string>

#include "sleipnir/control/autopilot.hpp"
#include "sleipnir/control/route_follower.hpp"
#include "sleipnir/control/supervisor.hpp"
#include "sleipnir/core/limits.hpp"
#include "sleipnir/core/params.hpp"
#include "sleipnir/drivers/camera.hpp"
#include "sleipnir/drivers/can_options.hpp"
#include "sleipnir/drivers/gps_decoder.hpp"
#include "sleipnir/drivers/serial_port.hpp"
#include "sleipnir/navigation/corridor_view.hpp"
#include "sleipnir/navigation/gps_localization.hpp"
#include "sleipnir/navigation/heading_selector.hpp"
#include "sleipnir/navigation/image_histogram.hpp"
#include "sleipnir/navigation/speed_profile.hpp"
#include "sleipnir/perception/cutting_surface.hpp"
#include "sleipnir/perception/dense_detail.hpp"
#include "sleipnir/perception/dense_stereo.hpp"
#include "sleipnir/perception/rig_input.hpp"
#include "sleipnir/perception/sparse_detail.hpp"
#include "sleipnir/perception/sparse_stereo.hpp"
#include "sleipnir/telemetry/stack_publisher.hpp"
#include "sleipnir/record/log.hpp"
#include "sleipnir/vehicle/drive_options.hpp"

namespace sleipnir::vehicle {

/// The shipped configuration file, relative to the project folder.
inline constexpr const char* kDefaultConfig = "config/sleipnir.yaml";

struct VehicleConfig {
  struct Gps {
    drivers::GpsDecoderOptions decoder;
    drivers::SerialPortOptions serial;
  } gps;
  drivers::CanOptions can;
  drivers::CameraOptions camera;
  struct Perception {
    perception::RigOptions rig;
    perception::SparseStereoOptions sparse_stereo;
    perception::FoveaOptions fovea;
    perception::DenseStereoOptions dense_stereo;
    perception::DenseDetailOptions dense_detail;
    perception::CuttingSurfaceOptions contour;
    perception::GroundFollowOptions ground_follow;
  } perception;
  struct Navigation {
    navigation::SpeedProfileOptions speed_profile;
    navigation::GpsLocalizationOptions gps_localization;
    navigation::HeadingSelectorOptions vfh;
    navigation::ImageVfhOptions vfh_image;
    navigation::CorridorViewOptions corridor_view;
  } navigation;
  struct Control {
    control::RouteFollowerOptions route_follower;
    control::AutopilotOptions autopilot;
    control::SupervisorOptions supervisor;
  } control;
  DriveOptions drive;
  telemetry::TelemetryOptions telemetry;  // MCAP files and the live view
  record::LogOptions record;
  core::InputLimits limits;

  static const core::ParamTable<VehicleConfig>& params();

  /// The autopilot's options with each module's section in place.
  control::AutopilotOptions autopilot() const;
};

/// `path` ("" = the shipped config/sleipnir.yaml if present, else the defaults in code), read
/// under the default limits.max_config_bytes and max_config_depth.
core::ConfigFile load_config_file(const std::string& path);
/// The text of the configuration in effect (the file given, else the shipped one, else ""), for logs.
std::string config_text(const std::string& path);

/// The vehicle's sections of `file`, the defaults overridden; an unknown key or section is
/// refused with the file and line. The simulator's `sim` section, when the file has one (the
/// shipped config/sleipnir.yaml does), is the simulator's and is not read here.
VehicleConfig vehicle_config(const core::ConfigFile& file);

}  // namespace sleipnir::vehicle
