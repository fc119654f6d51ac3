#include "sleipnir/navigation/route_section.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "sleipnir/core/error.hpp"

namespace sleipnir::navigation {

Route route_section(const Corridor& corridor, double from_station_m, double distance_m) {
  const double s0 = std::clamp(from_station_m, 0.0, corridor.length_m());
  const double s1 = std::clamp(from_station_m + distance_m, 0.0, corridor.length_m());
  if (!(s1 > s0)) {
    throw core::InputError(corridor.route().source, "",
                           fmt::format("section from {:.1f} m over {:.1f} m is empty (route length {:.1f} m)",
                                       from_station_m, distance_m, corridor.length_m()));
  }
  const auto& src = corridor.route().waypoints;
  Route out;
  out.source = fmt::format("{} [{:.0f} m to {:.0f} m]", corridor.route().source, s0, s1);
  auto add = [&](const Eigen::Vector2d& enu, std::size_t segment) {
    const auto g = corridor.to_geodetic(enu);
    Waypoint w;
    w.number = int(out.waypoints.size()) + 1;
    w.latitude_deg = g.latitude_deg;
    w.longitude_deg = g.longitude_deg;
    w.lateral_boundary_offset_m = src[segment].lateral_boundary_offset_m;
    w.speed_limit_mps = src[segment].speed_limit_mps;
    out.waypoints.push_back(w);
  };
  const std::size_t first = corridor.segment_at_station(s0);
  const std::size_t last = corridor.segment_at_station(s1);
  add(corridor.point_at_station(s0), first);
  for (std::size_t i = first + 1; i <= last; ++i) {
    if (corridor.waypoint_station_m(i) > s0 + 1e-6 && corridor.waypoint_station_m(i) < s1 - 1e-6) {
      add(corridor.waypoint_enu(i), i);
    }
  }
  add(corridor.point_at_station(s1), last);
  out.waypoints.back().speed_limit_mps = 0.0;  // the section's finish
  return out;
}

}  // namespace sleipnir::navigation
