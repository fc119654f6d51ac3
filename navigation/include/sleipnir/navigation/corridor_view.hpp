#pragma once
// The RDDF corridor as the heading selector sees it: "inside" from Corridor::query_near_station
// (so that a route crossing itself does not confuse it) and the target direction's lookahead
// point on the centerline ahead of the vehicle's station.

#include "sleipnir/core/params.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/heading_selector.hpp"
#include "sleipnir/navigation/localization.hpp"

namespace sleipnir::navigation {

struct CorridorViewOptions {
  double lookahead_m = 10.0;
  double station_window_back_m = 15.0;
  double station_window_ahead_m = 40.0;

  static const core::ParamTable<CorridorViewOptions>& params();
};

/// The view for the vehicle at `pose`; `station_m` is its along-track station (from the route
/// follower, or Corridor::query). The view refers to `corridor`, which must outlive it.
CorridorView make_corridor_view(const Corridor& corridor, const Pose2D& pose, double station_m,
                                const CorridorViewOptions& options = {});

}  // namespace sleipnir::navigation
