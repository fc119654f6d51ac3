#pragma once
// A part of a long route as a route of its own: the waypoints between two stations, with the
// first and last segments cut at those stations (their offsets and speed limits kept).

#include "sleipnir/navigation/corridor.hpp"

namespace sleipnir::navigation {

/// The section [from_station_m, from_station_m + distance_m] of `corridor`'s route (clamped to the route).
/// Throws core::InputError when the section is empty.
Route route_section(const Corridor& corridor, double from_station_m, double distance_m);

}  // namespace sleipnir::navigation
