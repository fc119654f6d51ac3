#include "sleipnir/vehicle/vehicle_config.hpp"

#include <filesystem>

#include "sleipnir/core/files.hpp"

#include "sleipnir/core/paths.hpp"

namespace sleipnir::vehicle {

const core::ParamTable<VehicleConfig>& VehicleConfig::params() {
  using V = VehicleConfig;
  static const auto gps_table = [] {
    using O = V::Gps;
    return core::ParamTable<O>().nest(SLEIPNIR_PARAM(decoder)).nest(SLEIPNIR_PARAM(serial));
  }();
  static const auto perception_table = [] {
    using O = V::Perception;
    return core::ParamTable<O>()
        .nest(SLEIPNIR_PARAM(rig))
        .nest(SLEIPNIR_PARAM(sparse_stereo))
        .nest(SLEIPNIR_PARAM(fovea))
        .nest(SLEIPNIR_PARAM(dense_stereo))
        .nest(SLEIPNIR_PARAM(dense_detail))
        .nest(SLEIPNIR_PARAM(contour))
        .nest(SLEIPNIR_PARAM(ground_follow));
  }();
  static const auto navigation_table = [] {
    using O = V::Navigation;
    return core::ParamTable<O>()
        .nest(SLEIPNIR_PARAM(speed_profile))
        .nest(SLEIPNIR_PARAM(gps_localization))
        .nest(SLEIPNIR_PARAM(vfh))
        .nest(SLEIPNIR_PARAM(vfh_image))
        .nest(SLEIPNIR_PARAM(corridor_view));
  }();
  static const auto control_table = [] {
    using O = V::Control;
    return core::ParamTable<O>()
        .nest(SLEIPNIR_PARAM(route_follower))
        .nest(SLEIPNIR_PARAM(autopilot))
        .nest(SLEIPNIR_PARAM(supervisor));
  }();
  using O = V;
  static const auto t = core::ParamTable<O>()
                            .nest(SLEIPNIR_PARAM(gps), &gps_table)
                            .nest(SLEIPNIR_PARAM(can))
                            .nest(SLEIPNIR_PARAM(camera))
                            .nest(SLEIPNIR_PARAM(perception), &perception_table)
                            .nest(SLEIPNIR_PARAM(navigation), &navigation_table)
                            .nest(SLEIPNIR_PARAM(control), &control_table)
                            .nest(SLEIPNIR_PARAM(drive))
                            .nest(SLEIPNIR_PARAM(telemetry))
                            .nest(SLEIPNIR_PARAM(record))
                            .nest(SLEIPNIR_PARAM(limits));
  return t;
}

control::AutopilotOptions VehicleConfig::autopilot() const {
  auto a = control.autopilot;
  a.follower = control.route_follower;
  a.supervisor = control.supervisor;
  a.gps_decoder = gps.decoder;
  a.avoidance = navigation.vfh;
  a.corridor_view = navigation.corridor_view;
  a.localization = navigation.gps_localization;
  a.contour = perception.contour;
  a.ground = perception.ground_follow;
  a.stereo.dense = perception.dense_stereo;
  a.stereo.dense_detail = perception.dense_detail;
  a.stereo.sparse = perception.sparse_stereo;
  a.stereo.fovea = perception.fovea;
  return a;
}

core::ConfigFile load_config_file(const std::string& path) {
  if (!path.empty()) return core::ConfigFile::load(path);
  const auto shipped = core::resolve_project_file(kDefaultConfig);
  return std::filesystem::exists(shipped) ? core::ConfigFile::load(shipped.string()) : core::ConfigFile();
}

std::string config_text(const std::string& path) {
  const auto p = path.empty() ? core::resolve_project_file(kDefaultConfig) : std::filesystem::path(path);
  if (path.empty() && !std::filesystem::exists(p)) return "";
  const auto limit = core::InputLimits{}.config_file().max_bytes;
  return core::read_text_file(p, limit, "limits.max_config_bytes = " + std::to_string(limit) + " bytes");
}

VehicleConfig vehicle_config(const core::ConfigFile& file) {
  return file.read(VehicleConfig::params(), {"sim"});
}

}  // namespace sleipnir::vehicle
