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
#include "sleipnir/navigation/route_import.hpp"
#include "sleipnir/navigation/speed_profile.hpp"
#include "sleipnir/vehicle/vehicle_config.hpp"

namespace sleipnir::apps {

namespace {

struct RouteArgs {
  std::string file, config, kml, geojson, gpx, qgc, to;
  navigation::RouteImportOptions import;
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
  if (a.kml.empty() && a.geojson.empty() && a.gpx.empty() && a.qgc.empty()) {
    throw core::InputError("route export", "", "name at least one of --kml, --geojson, --gpx, --qgc");
  }
  const auto cfg = vehicle::vehicle_config(vehicle::load_config_file(a.config));  // limits.max_route_waypoints
  const navigation::Corridor corridor(navigation::load_rddf(a.file, cfg.limits.max_route_waypoints));
  // Streamed to the files: a million waypoints are hundreds of MB of text. One union serves both
  // outline formats.
  std::vector<navigation::CorridorPolygon> outline;
  if (!a.kml.empty() || !a.geojson.empty()) outline = navigation::corridor_union(corridor);
  if (!a.kml.empty()) core::write_stream(a.kml, [&](std::ostream& o) { navigation::write_kml(o, corridor, outline); });
  if (!a.geojson.empty()) {
    core::write_stream(a.geojson, [&](std::ostream& o) { navigation::write_geojson(o, corridor, outline); });
  }
  if (!a.gpx.empty()) core::write_stream(a.gpx, [&](std::ostream& o) { navigation::write_gpx(o, corridor); });
  if (!a.qgc.empty()) core::write_text(a.qgc, navigation::to_qgc_wpl(corridor.route()));
}

// A route from GPX, KML, GeoJSON or a QGC WPL mission as RDDF; checked by reading it back as the
// stack would (parse_rddf and the corridor).
void route_import(const RouteArgs& a) {
  const auto r = navigation::import_route_file(a.file, a.import);
  const std::string text = navigation::format_rddf(r.route);
  const navigation::Corridor corridor(navigation::parse_rddf(text, a.to));
  core::write_text(a.to, text);
  for (const auto& note : r.notes) std::cerr << "route import: " << note << "\n";
  if (a.json) {
    std::cout << nlohmann::json{{"file", a.file},
                                {"format", navigation::to_string(r.format)},
                                {"rddf", a.to},
                                {"waypoints", r.route.waypoints.size()},
                                {"length_m", corridor.length_m()},
                                {"offsets_from_file", r.offsets_from_file},
                                {"speeds_from_file", r.speeds_from_file},
                                {"notes", r.notes}}
                     .dump()
              << "\n";
    return;
  }
  std::cout << fmt::format("{} ({}): {} waypoints, {:.1f} m -> {}\n", a.file, navigation::to_string(r.format),
                           r.route.waypoints.size(), corridor.length_m(), a.to);
}

}  // namespace

void register_route(CLI::App& app) {
  static RouteArgs args;
  auto* route = app.add_subcommand("route", "Route files (RDDF): information, exports and imports");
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
  exp->add_option("--qgc", args.qgc, "QGroundControl / Mission Planner mission (QGC WPL 110): waypoints and speed changes");
  exp->add_option("--config", args.config, "configuration file (default config/sleipnir.yaml): limits");
  exp->callback([] { route_export(args); });
  auto* imp = route->add_subcommand("import", "Read a route from GPX, KML, GeoJSON or a QGC WPL 110 mission into RDDF");
  imp->add_option("file", args.file, "GPX (track or route), KML (path or placemarks), GeoJSON (LineString or points), QGC WPL 110")
      ->required()
      ->check(CLI::ExistingFile);
  imp->add_option("--to", args.to, "RDDF file to write")->required();
  imp->add_option("--offset-m", args.import.offset_m, "lateral boundary offset (m) where the file gives none")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 1000.0));
  imp->add_option("--speed-mps", args.import.speed_mps, "speed limit (m/s) where the file gives none")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 100.0));
  imp->add_option("--min-spacing-m", args.import.min_spacing_m, "points closer than this to the one before are merged")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  imp->add_flag("--json", args.json, "one JSON object");
  imp->callback([] { route_import(args); });
}

}  // namespace sleipnir::apps
