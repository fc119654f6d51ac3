#pragma once
// The local obstacle grid: the original VFH's histogram grid (Borenstein and Koren 1991), a square
// of certainty values in ENU around the vehicle, fed by every frame's contour map and decaying with
// time. The camera sees about 70 degrees; the grid remembers what it saw, so that an obstacle passed
// at the edge of view is still avoided, and the full 360-degree histogram is built from it.
//
// Storage is a ring buffer indexed by global cell coordinates modulo the grid size: moving with the
// vehicle needs no copying, and a cell left behind is reset when a new position maps onto it.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sleipnir/core/params.hpp"
#include "sleipnir/navigation/localization.hpp"
#include "sleipnir/navigation/polar_histogram.hpp"
#include "sleipnir/perception/contour_map.hpp"

namespace sleipnir::navigation {

struct ObstacleGridOptions {
  double cell_m = 0.25;
  double size_m = 48.0;
  double decay_time_s = 10.0;
  double hit_increment = 0.5;
  double miss_decrement = 0.3;
  int hit_guard_cells = 1;
  int min_pixels_per_hit = 4;
  int ground_stride_px = 4;
  double max_range_m = 25.0;
  double active_radius_m = 10.0;
  double min_certainty = 0.6;

  static const core::ParamTable<ObstacleGridOptions>& params();
};

/// The free space one ground observation shows: the centres of the grid cells (side cell_m, the
/// lattice at multiples of it) that the line of sight from `camera_m` to `ground_m` (x, y in the
/// grid's frame, z up, m) crosses below `obstacle_height_m` through the cell's core (within a quarter
/// cell of its centre), in order from the camera, without the cell the ground point lies in. An
/// obstacle of that height filling a crossed cell would have hidden the ground; one in the ground
/// point's own cell need not (the ground at its foot shares the cell), nor one in a cell whose edge
/// the line only clips (the obstacle may fill the rest of it).
void free_space_cells(const Eigen::Vector3d& camera_m, const Eigen::Vector3d& ground_m, double obstacle_height_m,
                      double cell_m, std::vector<Eigen::Vector2d>& crossed);

/// Ulrich and Borenstein's cell magnitude: m = c^2 (a - b d), with b = 1/m and a - b d_max = 1.
double cell_magnitude(double certainty, double distance_m, double active_radius_m);

class ObstacleGrid {
 public:
  explicit ObstacleGrid(ObstacleGridOptions options = {});

  /// Lets certainty decay to time t_s (exponential, decay_time_s).
  void decay_to(double t_s);
  /// Enters one frame (the disparity image and its contour map): obstacle cells raise their grid
  /// cells' certainty; ground cells lower the certainty of the cells their lines of sight crossed
  /// below the obstacle height (free_space_cells), once a frame per cell, and not near this frame's hits.
  /// `pose` is the vehicle's pose when the image was taken.
  void add_contour_map(const perception::DisparityImage& disparity, const perception::ContourMap& map,
                       const perception::CuttingSurfaceTables& tables, const Pose2D& pose);
  /// Raises the certainty of the cell at p (ENU) to at least `certainty` (tests, simulated sensors).
  void mark(const Eigen::Vector2d& p_enu_m, double certainty = 1.0);

  /// Certainty in [0, 1] of the cell holding p (0 for cells never seen).
  double certainty(const Eigen::Vector2d& p_enu_m) const;
  /// Every cell at or above min_certainty within `radius_m` of `centre`, as polar obstacles around
  /// it (directions in ENU yaw) with magnitude cell_magnitude().
  std::vector<PolarObstacle> polar_obstacles(const Eigen::Vector2d& centre_enu_m, double radius_m) const;
  /// Cell centres at or above min_certainty within radius (ENU), for planning and pictures.
  std::vector<Eigen::Vector2d> occupied_cells(const Eigen::Vector2d& centre_enu_m, double radius_m) const;

  const ObstacleGridOptions& options() const { return options_; }
  double time_s() const { return t_s_; }

 private:
  struct Cell {
    std::int64_t key = -1;
    float certainty = 0.0f;
    std::uint32_t cleared_in_frame = 0;  // the frame (frames_ at the time) that last cleared it
  };
  std::int64_t key_of(std::int64_t i, std::int64_t j) const;
  Cell& cell(std::int64_t i, std::int64_t j);
  const Cell* find(std::int64_t i, std::int64_t j) const;
  Cell* find(std::int64_t i, std::int64_t j);
  std::int64_t index_of(double coordinate_m) const;

  ObstacleGridOptions options_;
  int n_;
  std::vector<Cell> cells_;
  double t_s_ = 0.0;
  bool started_ = false;
  std::uint32_t frames_ = 0;  // frames entered, so that a frame clears a cell once
};

}  // namespace sleipnir::navigation
