// The heading selector in closed loop with a simple vehicle: obstacle memory, corridor boundaries,
// the OMPL fallback and the controlled stop.
#include "sleipnir/navigation/heading_selector.hpp"

#include "route_fixtures.hpp"
#include "sleipnir/navigation/corridor_view.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <gtest/gtest.h>

#include "sleipnir/core/units.hpp"
#include "sleipnir/perception/contour_scene.hpp"

namespace sleipnir::navigation {
namespace {

// A unicycle that follows the commanded heading and speed within its turning radius.
struct Vehicle {
  Pose2D pose;
  double min_turn_radius_m = 3.0;
  void advance(const SteeringDecision& d, double dt) {
    const double dv = std::clamp(d.speed_mps - pose.speed_mps, -2.0 * dt, 1.0 * dt);
    pose.speed_mps = std::max(0.0, pose.speed_mps + dv);
    const double max_rate = pose.speed_mps / min_turn_radius_m;
    pose.yaw_rate_radps = std::clamp(2.0 * core::wrap_angle_rad(d.heading_rad - pose.yaw_rad), -max_rate, max_rate);
    pose.yaw_rad = core::wrap_angle_rad(pose.yaw_rad + pose.yaw_rate_radps * dt);
    pose.east_m += pose.speed_mps * std::cos(pose.yaw_rad) * dt;
    pose.north_m += pose.speed_mps * std::sin(pose.yaw_rad) * dt;
    pose.t_s += dt;
  }
};

// Straight corridor along +east between north_min and north_max; the lookahead point is 10 m ahead.
// Its centreline (where the lookahead point lies) is north 0.
CorridorView straight_corridor(const Pose2D& p, double north_min, double north_max, bool bounded = true,
                              double lookahead_m = 10.0) {
  CorridorView c;
  if (bounded) c.inside = [=](const Eigen::Vector2d& q) { return q.y() > north_min && q.y() < north_max; };
  c.target_enu_m = {p.east_m + lookahead_m, 0.0};
  return c;
}

perception::RectifiedStereo small_rig() {
  perception::RectifiedStereo g;
  g.width_px = 160;
  g.height_px = 120;
  g.fx_px = g.fy_px = 115.0;  // about 70 degrees across, as the paper's camera
  g.cx_px = 79.5;
  g.cy_px = 59.5;
  g.baseline_m = 0.3;
  return g;
}

// Drives past a can seen only by the camera; returns the least distance from the vehicle's centre
// to the can's surface.
double pass_a_can(double decay_time_s) {
  HeadingSelectorOptions o;
  o.grid.decay_time_s = decay_time_s;
  HeadingSelector selector(o);
  const auto g = small_rig();
  const perception::CameraMount mount;
  const perception::CuttingSurfaceTables tables(g, mount, {});
  const perception::SceneCan can_enu{12.0, 0.0, 0.3, 1.0};
  Vehicle v;
  v.pose.speed_mps = 3.0;
  double least = 1e9;
  perception::ContourMap map;
  for (int i = 0; i < 120 && v.pose.east_m < 20.0; ++i) {
    // The camera's view of the can from the current pose.
    const double c = std::cos(v.pose.yaw_rad), s = std::sin(v.pose.yaw_rad);
    const double dx = can_enu.x_m - v.pose.east_m, dy = can_enu.y_m - v.pose.north_m;
    perception::ContourScene scene;
    scene.cans.push_back({c * dx + s * dy, -s * dx + c * dy, can_enu.radius_m, can_enu.height_m});
    auto img = perception::render_scene_disparity(scene, g, mount);
    img.t_s = v.pose.t_s;
    perception::classify_contours(img, tables, map);
    selector.observe(img, map, tables, v.pose);
    const auto d = selector.step(v.pose, straight_corridor(v.pose, -6.0, 6.0, true, 5.0), 3.0);
    if (std::getenv("VFH_DEBUG")) std::printf("%5.1f %6.2f %6.2f -> %s h %5.1f v %4.2f  %s\n", v.pose.t_s, v.pose.east_m, v.pose.north_m, to_string(d.mode), core::rad_to_deg(d.heading_rad), d.speed_mps, d.reason.c_str());
    v.advance(d, 0.1);
    least = std::min(least, std::hypot(dx, dy) - can_enu.radius_m);
  }
  EXPECT_GT(v.pose.east_m, 18.0) << "drove on past the can";
  return least;
}

TEST(HeadingSelector, ObstacleMemoryAvoidsACanThatLeftTheView) {
  const double with_memory = pass_a_can(10.0);
  const double without_memory = pass_a_can(0.1);
  // VFH+ keeps the half-width plus the safety margin from the can's surface; forgetting the can
  // once it leaves the ~70 degree view cuts back towards it and eats into that margin.
  const double enlargement = HeadingSelectorOptions{}.vfh.enlargement_m();
  RecordProperty("clearance_with_memory_m", std::to_string(with_memory));
  RecordProperty("clearance_without_memory_m", std::to_string(without_memory));
  EXPECT_GT(with_memory, enlargement) << "the safety margin is kept";
  EXPECT_LT(without_memory, enlargement) << "without memory the margin is violated";
  EXPECT_LT(without_memory, with_memory - 0.3);
}

// Marks a wall of cells (a perfect 360-degree sensor) from (east, north_from) to (east, north_to).
void mark_wall(ObstacleGrid& grid, double east, double north_from, double north_to) {
  for (double y = north_from; y <= north_to + 1e-9; y += 0.2)
    for (double x = east; x <= east + 0.4; x += 0.2) grid.mark({x, y});
}

struct DriveResult {
  double min_north = 1e9, max_north = -1e9, least_wall = 1e9;
  double least_nose_wall = 1e9;  // the front of the body, 1.65 m ahead of the pose (the planner's body_front_m)
  bool used_ompl = false, back_to_vfh = false;
  SteeringDecision last;
  Pose2D end;
};

DriveResult drive(HeadingSelector& sel, double north_min, double north_max, bool bounded,
          const std::function<void(ObstacleGrid&)>& world, const std::function<double(const Pose2D&)>& wall_distance,
          int steps) {
  Vehicle v;
  v.pose.speed_mps = 2.0;
  DriveResult r;
  for (int i = 0; i < steps && v.pose.east_m < 18.0; ++i) {
    world(sel.grid());
    r.last = sel.step(v.pose, straight_corridor(v.pose, north_min, north_max, bounded), 3.0);
    if (r.last.mode == SteeringMode::kOmplPath) r.used_ompl = true;
    if (r.used_ompl && r.last.mode == SteeringMode::kVfh) r.back_to_vfh = true;
    if (std::getenv("VFH_DEBUG")) std::printf("%5.1f %6.2f %6.2f yaw %5.1f -> %s h %5.1f v %4.2f  %s\n", v.pose.t_s, v.pose.east_m, v.pose.north_m, core::rad_to_deg(v.pose.yaw_rad), to_string(r.last.mode), core::rad_to_deg(r.last.heading_rad), r.last.speed_mps, r.last.reason.c_str());
    v.advance(r.last, 0.1);
    r.min_north = std::min(r.min_north, v.pose.north_m);
    r.max_north = std::max(r.max_north, v.pose.north_m);
    r.least_wall = std::min(r.least_wall, wall_distance(v.pose));
    Pose2D nose = v.pose;
    nose.east_m += 1.65 * std::cos(v.pose.yaw_rad);
    nose.north_m += 1.65 * std::sin(v.pose.yaw_rad);
    r.least_nose_wall = std::min(r.least_nose_wall, wall_distance(nose));
  }
  r.end = v.pose;
  return r;
}

double distance_to_wall(const Pose2D& p, double east, double north_from, double north_to) {
  const double y = std::clamp(p.north_m, north_from, north_to);
  const double x = std::clamp(p.east_m, east, east + 0.4);
  return std::hypot(p.east_m - x, p.north_m - y);
}

TEST(HeadingSelector, CorridorBoundariesAreRespected) {
  // A wall from north -2.5 to 0.8: around its left end is shorter but leaves the corridor
  // (north < 1.8); the way on the right (north -7 to -2.5) is inside. The planner keeps the whole
  // body (front 1.65 m ahead of the rear axle) clear, and the way is wide and far enough for a
  // forward-only car to curve into it from where VFH finds itself blocked: the wall 14 m ahead,
  // the way 4.5 m wide (at 10 m and 3.5 m it stopped the vehicle rather than swing its front past
  // the wall's end).
  auto world = [](ObstacleGrid& g) { mark_wall(g, 14.0, -2.5, 0.8); };
  auto wall = [](const Pose2D& p) { return distance_to_wall(p, 14.0, -2.5, 0.8); };
  HeadingSelector bounded_sel;
  const DriveResult in = drive(bounded_sel, -7.0, 1.8, true, world, wall, 250);
  EXPECT_GT(in.end.east_m, 16.0) << in.last.reason;
  EXPECT_GT(in.min_north, -7.0);
  EXPECT_LT(in.max_north, 1.8);
  EXPECT_GT(in.least_wall, 0.7);
  EXPECT_GT(in.least_nose_wall, 0.5);
  // Without the boundaries the vehicle takes the shorter way, outside the corridor.
  HeadingSelector free_sel;
  const DriveResult out = drive(free_sel, -7.0, 1.8, false, world, wall, 250);
  EXPECT_GT(out.max_north, 1.8);
}

// The same with the real RDDF corridor (GeographicLib ENU): an L-shaped route, half-width 3.5 m,
// with a wall across the first leg that leaves a way only on its right; the vehicle stays inside.
TEST(HeadingSelector, RealCorridorBoundariesAndLookahead) {
  const Corridor corridor(testing::route_from_enu({{0, 0, 3.5, 4}, {30, 0, 3.5, 4}, {30, 30, 3.5, 0}}));
  auto world = [](ObstacleGrid& g) { mark_wall(g, 12.0, 0.0, 4.0); };
  HeadingSelector sel;
  Vehicle v;
  v.pose.speed_mps = 2.0;
  double worst_boundary = 1e9, least_wall = 1e9;
  int stops = 0;
  for (int i = 0; i < 400; ++i) {
    world(sel.grid());
    const auto q = corridor.query({v.pose.east_m, v.pose.north_m});
    if (q.station_m > corridor.length_m() - 3.0) break;
    const auto d = sel.step(v.pose, make_corridor_view(corridor, v.pose, q.station_m), corridor.speed_limit_at_station_mps(q.station_m));
    if (d.mode == SteeringMode::kStop) ++stops;  // a planner miss costs a step, not the run
    v.advance(d, 0.1);
    worst_boundary = std::min(worst_boundary, corridor.query({v.pose.east_m, v.pose.north_m}).boundary_distance_m);
    least_wall = std::min(least_wall, distance_to_wall(v.pose, 12.0, 0.0, 4.0));
  }
  EXPECT_GT(worst_boundary, 0.5) << "the centre stayed inside by more than the margin";
  EXPECT_GT(least_wall, 0.7);
  EXPECT_GT(v.pose.north_m, 20.0) << "turned up the second leg";
  EXPECT_LT(stops, 20);
}

TEST(HeadingSelector, ControlledStopWhenNoWayInsideTheCorridor) {
  auto world = [](ObstacleGrid& g) { mark_wall(g, 8.0, -1.6, 1.6); };
  auto wall = [](const Pose2D& p) { return distance_to_wall(p, 8.0, -1.6, 1.6); };
  HeadingSelectorOptions o;
  o.planner.time_budget_s = 0.03;
  HeadingSelector sel(o);
  const DriveResult r = drive(sel, -2.5, 2.5, true, world, wall, 30);
  EXPECT_EQ(r.last.mode, SteeringMode::kStop) << r.last.reason;
  EXPECT_EQ(r.last.speed_mps, 0.0);
  EXPECT_NE(r.last.reason.find("OMPL"), std::string::npos) << r.last.reason;
  EXPECT_LT(r.end.speed_mps, 0.05);
  EXPECT_GT(r.least_wall, 0.7) << "stopped short of the wall";
  EXPECT_GT(r.min_north, -2.5);
  EXPECT_LT(r.max_north, 2.5);
}

TEST(HeadingSelector, OmplFindsTheOffAxisGapThatBlocksVfh) {
  // A wall across the way at 9 m with its only gap, 4 m wide, far to the left (north 8 to 12). (At
  // 5 m a forward-only car of 4 m turning radius cannot turn its front, 1.65 m ahead of the rear
  // axle, away from the wall: it would reach 5.2 m.)
  auto world = [](ObstacleGrid& g) {
    mark_wall(g, 9.0, -20.0, 8.0);
    mark_wall(g, 9.0, 12.0, 25.0);
  };
  auto wall = [](const Pose2D& p) {
    return std::min(distance_to_wall(p, 9.0, -20.0, 8.0), distance_to_wall(p, 9.0, 12.0, 25.0));
  };
  HeadingSelectorOptions o;
  // The iteration cap alone decides (as in lock-step simulation): the same path on any machine.
  o.planner.time_budget_s = 10.0;
  o.planner.max_iterations = 600;
  HeadingSelector sel(o);
  const DriveResult r = drive(sel, -15.0, 15.0, true, world, wall, 400);
  EXPECT_TRUE(r.used_ompl);
  EXPECT_GT(r.end.east_m, 8.0) << "through the gap: " << r.last.reason;
  EXPECT_GT(r.least_wall, 0.7);
  EXPECT_GT(r.least_nose_wall, 0.5);
  EXPECT_TRUE(r.back_to_vfh) << "VFH resumes once the way is clear";
}

}  // namespace
}  // namespace sleipnir::navigation
