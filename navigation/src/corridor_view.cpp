#include "sleipnir/navigation/corridor_view.hpp"

#include <algorithm>

namespace sleipnir::navigation {

const core::ParamTable<CorridorViewOptions>& CorridorViewOptions::params() {
  using O = CorridorViewOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(lookahead_m), "m", 1.0, 100.0, "target point this far ahead along the centerline")
          .add(SLEIPNIR_PARAM(station_window_back_m), "m", 0.0, 500.0,
               "corridor segments this far behind the vehicle's station count for inside")
          .add(SLEIPNIR_PARAM(station_window_ahead_m), "m", 1.0, 1000.0,
               "corridor segments this far ahead of the vehicle's station count for inside");
  return t;
}

CorridorView make_corridor_view(const Corridor& corridor, const Pose2D& pose, double station_m,
                                const CorridorViewOptions& o) {
  (void)pose;
  CorridorView v;
  const double lo = std::max(0.0, station_m - o.station_window_back_m);
  const double hi = std::min(corridor.length_m(), station_m + o.station_window_ahead_m);
  v.inside = [&corridor, lo, hi](const Eigen::Vector2d& p) { return corridor.query_near_station(p, lo, hi).inside; };
  v.target_enu_m = corridor.point_at_station(std::min(corridor.length_m(), station_m + o.lookahead_m));
  return v;
}

}  // namespace sleipnir::navigation
