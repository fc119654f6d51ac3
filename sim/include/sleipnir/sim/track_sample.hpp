#pragma once
// One row of a simulated vehicle's true track, at the control rate: its state and where it stood
// in the route corridor (what a trial scores and a report draws).

namespace sleipnir::sim {

struct TrackSample {
  double t_s, east_m, north_m, yaw_rad, speed_mps, steering_angle_rad;
  double station_m, lateral_offset_m, boundary_distance_m;
  bool inside;
};

}  // namespace sleipnir::sim
