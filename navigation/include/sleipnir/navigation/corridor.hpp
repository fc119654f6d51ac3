#pragma once
// The route corridor in local ENU metres (GeographicLib LocalCartesian at waypoint 1).
// Segment i runs from waypoint i to i+1 with half-width offset_i; the corridor is the union of
// each segment's band and a disc of that half-width at each of its two end waypoints.

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "sleipnir/navigation/rddf.hpp"

namespace sleipnir::navigation {

struct GeodeticPoint {
  double latitude_deg = 0.0, longitude_deg = 0.0, height_m = 0.0;
};

/// Where a point lies relative to the corridor.
struct CorridorQuery {
  std::size_t segment = 0;         // index of the nearest segment (0 = waypoints 1 to 2)
  double station_m = 0.0;          // along-track distance of the nearest centerline point from waypoint 1
  double lateral_offset_m = 0.0;   // signed distance from the centerline, positive left of travel
  double boundary_distance_m = 0;  // distance to the nearest boundary: positive inside, negative outside
  bool inside = false;
  Eigen::Vector2d nearest_centerline_point = Eigen::Vector2d::Zero();
};

class Corridor {
 public:
  explicit Corridor(Route route);
  ~Corridor();
  Corridor(Corridor&&) noexcept;
  Corridor& operator=(Corridor&&) noexcept;

  const Route& route() const { return route_; }
  std::size_t segment_count() const { return route_.waypoints.size() - 1; }

  // Frames: WGS84 <-> local ENU (origin at waypoint 1, height 0).
  Eigen::Vector2d to_enu(double latitude_deg, double longitude_deg) const;
  GeodeticPoint to_geodetic(const Eigen::Vector2d& enu_m) const;

  /// Waypoint i in ENU metres.
  const Eigen::Vector2d& waypoint_enu(std::size_t i) const { return points_[i]; }
  /// Along-track station of waypoint i (metres from waypoint 1 along the centerline).
  double waypoint_station_m(std::size_t i) const { return stations_[i]; }
  double length_m() const { return stations_.back(); }
  double half_width_m(std::size_t segment) const { return route_.waypoints[segment].lateral_boundary_offset_m; }
  double segment_speed_limit_mps(std::size_t segment) const { return route_.waypoints[segment].speed_limit_mps; }

  /// Nearest segment (through a spatial index), station, signed lateral offset, boundary distance.
  CorridorQuery query(const Eigen::Vector2d& p_enu_m) const;
  /// The same, but only among segments whose stations overlap [min_station_m, max_station_m];
  /// a vehicle that knows roughly where it is along the route uses this so that a route crossing
  /// itself does not confuse it.
  CorridorQuery query_near_station(const Eigen::Vector2d& p_enu_m, double min_station_m, double max_station_m) const;
  /// Inside or not, without the rest of the query (stops at the first band that holds the point).
  bool contains(const Eigen::Vector2d& p_enu_m) const;

  /// The centerline point at station s (clamped to [0, length]).
  Eigen::Vector2d point_at_station(double station_m) const;
  /// Direction of travel (ENU yaw, rad) of the centerline at station s.
  double heading_at_station_rad(double station_m) const;
  /// The segment holding station s.
  std::size_t segment_at_station(double station_m) const;
  /// The RDDF speed limit at station s.
  double speed_limit_at_station_mps(double station_m) const { return segment_speed_limit_mps(segment_at_station(station_m)); }

  /// The corridor's outline as one polygon per segment (band plus end discs), ENU, for exports and pictures.
  /// Segment i's outline alone (the same polygon as segment_outlines()[i]).
  std::vector<Eigen::Vector2d> segment_outline(std::size_t i, int points_per_semicircle = 8) const;
  std::vector<std::vector<Eigen::Vector2d>> segment_outlines(int points_per_semicircle = 8) const;

 private:
  struct Index;
  Route route_;
  std::vector<Eigen::Vector2d> points_;
  std::vector<double> stations_;
  std::unique_ptr<Index> index_;
  struct Geo;
  std::unique_ptr<Geo> geo_;
};

}  // namespace sleipnir::navigation
