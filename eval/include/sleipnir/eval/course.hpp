#pragma once
// Harder site-visit courses (issue 14): what a course may hold beyond the paper's trash cans, and
// what is drawn for each trial. The default (CourseOptions{}) is the paper's course: the cans on
// flat, evenly textured ground under the configuration's sun, nothing else.
//
// Obstacles the stack must avoid: rocks, posts and bushes inside the corridor (each passable as the cans
// are: the corridor beside it leaves sim.site_visit.obstacles.min_gap_m), a gate across the route
// (two posts `gate_gap_m` apart in a fence line of posts closer than the vehicle is wide, from the
// gate to a metre past the corridor's edges, so the vehicle must pass between the gate posts).
// Things it must not stop for: flat rocks lower than the vehicle's ground clearance (traversable:
// trials count no collision or clearance with them, sim::Obstacle::traversable) and the shadows of
// tall poles standing outside the corridor on the sun's side, cast across the route, and bands of
// tall grass across the whole corridor (sim::grass(): the vehicle drives through them). Per trial:
// the sun's azimuth (any) and elevation, the ground's albedo and texture contrast (gravel, dust),
// the cans' albedo (cans of other colours). Rolling terrain is sim.world.terrain.undulation_m.
//
// Every draw comes from the trial's seed through its own generator, not the cans' (place_cans),
// so a seed's cans stand where they stand on the paper's course.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sleipnir/core/params.hpp"
#include "sleipnir/sim/world.hpp"

namespace sleipnir::eval {

/// sim.site_visit.course: what a course holds beyond the cans (see the file comment).
struct CourseOptions {
  int rocks = 0;               // rocks to steer around, 0.25 to 0.45 m in radius, 0.25 to 0.5 m tall
  int posts = 0;               // lone posts (fence posts, poles), 0.12 m across, 1.2 to 1.6 m tall
  bool gate = false;           // a gate in a fence line across the route
  double gate_gap_m = 3.0;     // between the gate posts' surfaces
  double fence_post_spacing_m = 1.0;  // centre to centre along the fence
  int flat_rocks = 0;          // traversable flat rocks
  double flat_rock_height_m = 0.08;  // their height above the ground (under the ATV's clearance)
  int shade_poles = 0;         // tall poles outside the corridor whose shadows cross the route
  int grass_bands = 0;         // bands of tall grass across the corridor, a metre past each edge
  double grass_depth_min_m = 2.0;   // a band's extent along the route, drawn per band
  double grass_depth_max_m = 4.0;
  double grass_height_min_m = 0.3;  // its height, drawn per band
  double grass_height_max_m = 0.6;
  int bushes = 0;              // bushes to steer around, 0.3 to 0.6 m in radius, 0.6 to 1.2 m tall
  double spacing_m = 12.0;     // along-route distance between the cans, rocks, posts and the gate
  bool draw_sun = false;       // sun azimuth (any) and elevation drawn per trial
  double sun_elevation_min_rad = 0.15;
  double sun_elevation_max_rad = 1.2;
  bool draw_ground = false;    // ground albedo and texture contrast drawn per trial
  double ground_albedo_min = 0.2;
  double ground_albedo_max = 0.45;
  double ground_contrast_min = 0.08;
  double ground_contrast_max = 0.3;
  bool draw_can_albedo = false;  // each can's body albedo drawn per trial
  double can_albedo_min = 0.05;
  double can_albedo_max = 0.6;

  /// Nothing beyond the paper's course: no extra obstacle and nothing drawn.
  bool is_paper() const;

  static const core::ParamTable<CourseOptions>& params();
};

/// The words `--course` takes, in order: "paper" (CourseOptions{}: the paper's two cans), "hard"
/// and "vegetation" (the paper's course with two bands of tall grass across the route and two bushes).
const std::vector<std::string>& course_presets();

}  // namespace sleipnir::eval
