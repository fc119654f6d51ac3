#pragma once
// The simulated world the renderer looks at: terrain, obstacles standing on it, and the sun.
//
// Frames and units: ENU metres (x east, y north, z up; origin where the scenario puts it), yaw
// counter-clockwise from east. The terrain is a height field z(x, y): a plane with an optional
// constant grade plus optional gentle undulation, textured at several scales (millimetre grit to
// metre-sized patches) so that a stereo matcher has detail from 2 m to 40 m. Obstacles stand
// on the ground (trash cans, rocks, boxes, posts, bushes, and patches of tall grass the vehicle
// drives through), each with the ENU position of its footprint centre, a footprint radius and a height,
// so a trial can check collisions and clearance without knowing the shapes. The sun is a directional light: Lambertian shading, a
// sky-light ambient term, and cast shadows of obstacles onto the ground and onto each other.
//
// Everything that depends only on the scene (textures, ground shadow maps) is computed once when
// the World is built; a World is immutable and may be shared by threads.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sleipnir/core/params.hpp"

namespace sleipnir::sim {

enum class ObstacleKind { kTrashCan, kRock, kBox, kPost, kGrass, kBush };

/// The word a scene file uses for `kind` ("trash_can", "rock", "box", "post", "grass", "bush").
std::string to_string(ObstacleKind kind);

/// One obstacle standing on the ground.
struct Obstacle {
  ObstacleKind kind = ObstacleKind::kTrashCan;
  double east_m = 0.0;    // footprint centre, ENU
  double north_m = 0.0;
  double radius_m = 0.3;  // footprint (plan-view) radius that bounds the solid: collisions, clearance
  double height_m = 1.0;  // top above the ground at the footprint centre
  double yaw_rad = 0.0;   // boxes and grass: direction of the length side, CCW from east
  double length_m = 0.0;  // boxes and grass: side lengths (radius_m is their half diagonal)
  double width_m = 0.0;
  double albedo = 0.12;   // diffuse reflectance of the body (the can's lid is lighter)
  // The vehicle drives over or through it (a flat rock under its ground clearance, tall grass): it
  // is seen and shades as any obstacle, but trials count no collision or clearance with it.
  bool traversable = false;
};

/// A trash can as DARPA's site visit used: 0.6 m across, 1 m tall, a dark body and a lighter lid.
Obstacle trash_can(double east_m, double north_m);
/// A half-buried rock: an ellipsoid cap `radius_m` across in plan and `height_m` tall.
Obstacle rock(double east_m, double north_m, double radius_m = 0.4, double height_m = 0.35);
/// A cardboard-like box; `yaw_rad` is the direction of its length side.
Obstacle box(double east_m, double north_m, double length_m = 0.8, double width_m = 0.6, double height_m = 0.6,
             double yaw_rad = 0.0);
/// A thin post (a fence post or a pole).
Obstacle post(double east_m, double north_m, double radius_m = 0.05, double height_m = 1.5);
/// A patch of tall grass on a `length_m` x `width_m` rectangle (length along `yaw_rad`): blades
/// 1.2 cm across, one in 85 % of the cells of a 5 cm jittered lattice, 55 to 100 % of `height_m`
/// tall, leaning 14 degrees along the length side, darker towards their roots. Traversable: the
/// vehicle drives through it. The blades are solid to the cameras and to the sun (the patch shades
/// the ground and itself). `height_m` at most 5 m.
Obstacle grass(double east_m, double north_m, double length_m = 3.0, double width_m = 2.0, double height_m = 0.5,
               double yaw_rad = 0.0);
/// A bush: upright stems as grass's blades, one in every cell, on a disc `radius_m` across in plan,
/// as tall as a dome `height_m` high (70 to 100 % of it). Not traversable: to be steered around.
Obstacle bush(double east_m, double north_m, double radius_m = 0.5, double height_m = 0.8);

/// One blade of grass or stem of a bush: a cylinder whose axis runs through the root (east, north,
/// at the stand's base height) and climbs along (lean_east, lean_north) per metre up.
struct Blade {
  double east_m = 0.0, north_m = 0.0;  // where the axis is at the patch's base height
  double radius_m = 0.0;
  double bottom_m = 0.0, top_m = 0.0;  // heights (ENU up) of its ends
  double lean_east = 0.0, lean_north = 0.0;
};

/// The ground: z(x, y) = z0 + grade_east * x + grade_north * y + undulation(x, y).
struct TerrainOptions {
  double base_height_m = 0.0;
  double grade_east = 0.0;
  double grade_north = 0.0;
  double undulation_m = 0.0;
  double undulation_wavelength_m = 40.0;
  double albedo = 0.30;
  double texture_contrast = 0.3;
  int texture_seed = 7;

  static const core::ParamTable<TerrainOptions>& params();
};

struct WorldOptions {
  TerrainOptions terrain;
  double sun_azimuth_rad = 2.4;
  double sun_elevation_rad = 0.75;
  double ambient = 0.3;
  double sky_radiance = 0.55;
  double visibility_m = 400.0;

  static const core::ParamTable<WorldOptions>& params();
};

/// A vehicle pose in ENU. `settle` fills the height, pitch and roll from the terrain.
struct VehiclePose {
  double east_m = 0.0;   // body origin (on the ground below the rear axle centre)
  double north_m = 0.0;
  double yaw_rad = 0.0;  // body x, CCW from east
  double up_m = 0.0;     // ground height at the origin
  double pitch_rad = 0.0;  // positive nose down (rotation about body +y)
  double roll_rad = 0.0;   // positive left side up (rotation about body +x)
};

/// What a ray sees: the radiance it carries back and where it stopped.
struct RaySample {
  float radiance = 0.0f;  // relative: white, facing the sun, lit = 1 + ambient
  float t = 0.0f;         // ray parameter of the hit (infinity for the sky)
  int obstacle = kSky;    // index into World::obstacles(), kGround or kSky

  static constexpr int kGround = -1;
  static constexpr int kSky = -2;
};

/// How the texture is filtered over a pixel's footprint, which on the ground is long along the
/// view and short across it. kAlongView filters at the long axis: no aliasing along image columns,
/// which a vertical-baseline (mirror box) matcher needs, at the price of blur across. kBalanced
/// filters at the geometric mean of the axes: sharper across (what a horizontal pair matches on),
/// a little aliasing along the view, the same in both cameras of a level pair.
enum class TextureFilter { kBalanced, kAlongView };

class World {
 public:
  explicit World(WorldOptions options = {}, std::vector<Obstacle> obstacles = {});
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;

  const WorldOptions& options() const;
  const std::vector<Obstacle>& obstacles() const;

  double ground_height_m(double east_m, double north_m) const;
  /// Unit upward normal of the ground.
  Eigen::Vector3d ground_normal(double east_m, double north_m) const;
  /// Unit vector towards the sun.
  Eigen::Vector3d sun_direction() const;
  /// Height of an obstacle's base (ground at its footprint centre).
  double base_height_m(int obstacle) const;

  /// The pose with height, pitch and roll from the ground under the wheels (wheelbase and track in m).
  VehiclePose settle(double east_m, double north_m, double yaw_rad, double wheelbase_m = 1.2,
                     double track_m = 1.0) const;

  /// Fraction of direct sunlight reaching the ground at (east, north): 0 in an obstacle's shadow.
  double ground_sunlight(double east_m, double north_m) const;

  /// Horizontal distance from (east, north) to the nearest obstacle footprint (negative inside);
  /// `nearest` receives its index (-1 when there are none, distance = +inf).
  double clearance_m(double east_m, double north_m, int* nearest = nullptr) const;

  /// Traces the ray origin + t * dir (dir need not be unit) and shades what it hits. Only the
  /// obstacles listed in `candidates` are tested for the primary hit (all of them when the count is negative);
  /// `pixel_angle_rad` is the pixel's angular size (1 / focal length in px), for texture filtering.
  /// Never throws; a hot-loop call.
  RaySample trace(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double pixel_angle_rad,
                  const int* candidates = nullptr, int candidate_count = -1,
                  TextureFilter filter = TextureFilter::kBalanced) const;

  /// trace() for one image row: the rays origin + t * (row0 + u * step) for u in [0, count), with
  /// pixel u testing the obstacles in tiles[u / tile_px]; out[u] is what trace() gives for that ray,
  /// bit for bit. Faster than a call per pixel: the ground's texture is sampled many pixels at a time.
  /// On rolling ground a row can start its search for the ground where the row below it (one pixel
  /// down the image, when rows_bound_each_other() says that is safe) found it: `clear_from[u]`, the
  /// ray parameter before which ray u is known to be above the ground. `clear_to[u]` receives how
  /// far ray u was found clear (its ground hit, or where the search ended) for the row above. With
  /// either given the hits are the same surface points but not the same bits as trace()'s.
  void trace_row(const Eigen::Vector3d& origin, const Eigen::Vector3d& row0, const Eigen::Vector3d& step, int count,
                 double pixel_angle_rad, const std::vector<int>* tiles, int tile_px, TextureFilter filter,
                 RaySample* out, const double* clear_from = nullptr, double* clear_to = nullptr) const;

  /// Whether, for a camera whose image-down axis is `camera_down` (world frame), a ray is above
  /// the ground wherever the ray one pixel below it is at the same depth: the ground's steepest
  /// slope along that axis is well under its descent. False on flat ground (nothing to gain).
  bool rows_bound_each_other(const Eigen::Vector3d& camera_down) const;

  /// The blades of obstacle `obstacle` when it is grass or a bush (none for any other kind): what
  /// trace() meets, for tests and pictures.
  std::vector<Blade> blades(int obstacle) const;

  /// Ray parameter of the first obstacle hit (obstacle index in `hit`), or infinity.
  double intersect_obstacles(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, int* hit = nullptr) const;
  /// Ray parameter of the first ground hit before visibility, or infinity.
  double intersect_ground(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sleipnir::sim
