// `sleipnir route info|export`: what a route file holds, and exports for other tools.

#include <fstream>
#include <iostream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/core/files.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/route_export.hpp"
#include "sleipnir/navigation/speed_profile.hpp"
#include "sleipnir/vehicle/vehicle_config.hpp"

namespace sleipnir::apps {

namespace {

struct RouteArgs {
  std::string file, config, kml, geojson, gpx;
  bool json = false;
};

void route_info(const RouteArgs& a) {
  const auto cfg = vehicle::vehicle_config(vehicle::load_config_file(a.config));
  const navigation::Corridor corridor(navigation::load_rddf(a.file, cfg.limits.max_route_waypoints));
  const navigation::SpeedProfile profile(corridor, cfg.navigation.speed_profile);
  const auto& wps = corridor.route().waypoints;
  double lat0 = 90, lat1 = -90, lon0 = 180, lon1 = -180, off0 = 1e300, off1 = 0, v0 = 1e300, v1 = 0;
  for (std::size_t i = 0; i < wps.size(); ++i) {
    const auto& w = wps[i];
    lat0 = std::min(lat0, w.latitude_deg), lat1 = std::max(lat1, w.latitude_deg);
    lon0 = std::min(lon0, w.longitude_deg), lon1 = std::max(lon1, w.longitude_deg);
    if (i + 1 < wps.size()) {  // the last line governs no segment
      off0 = std::min(off0, w.lateral_boundary_offset_m), off1 = std::max(off1, w.lateral_boundary_offset_m);
      v0 = std::min(v0, w.speed_limit_mps), v1 = std::max(v1, w.speed_limit_mps);
    }
  }
  if (a.json) {
    std::cout << nlohmann::json{{"file", a.file},
                                {"waypoints", wps.size()},
                                {"length_m", corridor.length_m()},
                                {"bbox", {{"lat_min", lat0}, {"lat_max", lat1}, {"lon_min", lon0}, {"lon_max", lon1}}},
                                {"offset_min_m", off0},
                                {"offset_max_m", off1},
                                {"speed_min_mps", v0},
                                {"speed_max_mps", v1},
                                {"estimated_time_s", profile.time_s()}}
                     .dump()
              << "\n";
    return;
  }
  std::cout << fmt::format("{}\n", a.file)
            << fmt::format("  waypoints       {}\n", wps.size())
            << fmt::format("  length          {:.1f} m\n", corridor.length_m())
            << fmt::format("  latitude        {:.7f} .. {:.7f} deg\n", lat0, lat1)
            << fmt::format("  longitude       {:.7f} .. {:.7f} deg\n", lon0, lon1)
            << fmt::format("  offset          {:.2f} .. {:.2f} m\n", off0, off1)
            << fmt::format("  speed limit     {:.2f} .. {:.2f} m/s\n", v0, v1)
            << fmt::format("  estimated time  {:.1f} s (speed profile, vehicle limit {:.1f} m/s)\n", profile.time_s(),
                           cfg.navigation.speed_profile.max_speed_mps);
}

void route_export(const RouteArgs& a) {
  if (a.kml.empty() && a.geojson.empty() && a.gpx.empty()) {
    throw core::InputError("route export", "", "name at least one of --kml, --geojson, --gpx");
  }
  const auto cfg = vehicle::vehicle_config(vehicle::load_config_file(a.config));  // limits.max_route_waypoints
  const navigation::Corridor corridor(navigation::load_rddf(a.file, cfg.limits.max_route_waypoints));
  if (!a.kml.empty()) core::write_text(a.kml, navigation::to_kml(corridor));
  if (!a.geojson.empty()) core::write_text(a.geojson, navigation::to_geojson(corridor));
  if (!a.gpx.empty()) core::write_text(a.gpx, navigation::to_gpx(corridor));
}

}  // namespace

void register_route(CLI::App& app) {
  static RouteArgs args;
  auto* route = app.add_subcommand("route", "Route files (RDDF): information and exports");
  route->require_subcommand(1);
  auto* info = route->add_subcommand("info", "Waypoints, length, bounding box, offsets, speeds, estimated time");
  info->add_option("file", args.file, "RDDF file")->required()->check(input_file());
  info->add_flag("--json", args.json, "one JSON object");
  info->add_option("--config", args.config, "configuration file (default config/sleipnir.yaml)");
  info->callback([] { route_info(args); });
  auto* exp = route->add_subcommand("export", "Write the corridor as KML, GeoJSON and/or GPX");
  exp->add_option("file", args.file, "RDDF file")->required()->check(input_file());
  exp->add_option("--kml", args.kml, "KML output (corridor polygon, centerline, waypoints)");
  exp->add_option("--geojson", args.geojson, "GeoJSON output (corridor polygon, centerline, waypoints)");
  exp->add_option("--gpx", args.gpx, "GPX output (waypoints and route)");
  exp->add_option("--config", args.config, "configuration file (default config/sleipnir.yaml): limits");
  exp->callback([] { route_export(args); });
}

}  // namespace sleipnir::apps
