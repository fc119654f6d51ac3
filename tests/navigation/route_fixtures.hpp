#pragma once
// Routes laid out in local ENU metres for tests, converted to an RDDF around a fixed origin.

#include <vector>

#include <GeographicLib/LocalCartesian.hpp>

#include "sleipnir/core/units.hpp"
#include "sleipnir/navigation/rddf.hpp"

namespace sleipnir::navigation::testing {

struct EnuWaypoint {
  double east_m, north_m, offset_m, speed_mps;
};

inline Route route_from_enu(const std::vector<EnuWaypoint>& pts, double lat0 = 35.0, double lon0 = -117.0) {
  GeographicLib::LocalCartesian local(lat0, lon0, 0.0);
  Route r;
  r.source = "enu-fixture";
  int n = 1;
  for (const auto& p : pts) {
    Waypoint w;
    w.number = n++;
    double h = 0;
    local.Reverse(p.east_m, p.north_m, 0.0, w.latitude_deg, w.longitude_deg, h);
    w.lateral_boundary_offset_m = p.offset_m;
    w.speed_limit_mps = p.speed_mps;
    r.waypoints.push_back(w);
  }
  return r;
}

}  // namespace sleipnir::navigation::testing
