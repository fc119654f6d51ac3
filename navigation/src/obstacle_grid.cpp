#include "sleipnir/navigation/obstacle_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace sleipnir::navigation {

namespace {

// The part of a sight line below the obstacle height, from a to a + along (x, y in the grid's frame).
struct SightSegment {
  Eigen::Vector2d a, along;
  double length2, cell_m;

  // A cell counts as crossed only when the line passes through its core, within a quarter cell of
  // its centre: a line that clips a cell's edge says nothing about the rest of the cell, where an
  // obstacle's side may stand (the partial volume at a can's silhouette).
  bool through_core(std::int64_t i, std::int64_t j) const {
    const Eigen::Vector2d centre((double(i) + 0.5) * cell_m, (double(j) + 0.5) * cell_m);
    const double t = length2 > 0.0 ? std::clamp((centre - a).dot(along) / length2, 0.0, 1.0) : 0.0;
    return (a + t * along - centre).norm() <= 0.25 * cell_m;
  }
};

// Calls visit(i, j, segment) for every cell (i, j) of side cell_m that the sight line from camera_m
// to ground_m passes through below obstacle_height_m, in order from the camera, up to but without
// the cell the ground point lies in (Amanatides and Woo's walk: each cell once, one step a cell).
template <class Visit>
void walk_sight_line_below(const Eigen::Vector3d& camera_m, const Eigen::Vector3d& ground_m, double obstacle_height_m,
                           double cell_m, Visit&& visit) {
  const double drop = camera_m.z() - ground_m.z();
  if (!(drop > 0.0) || !(ground_m.z() < obstacle_height_m)) return;
  // The sight line camera + t (ground - camera) is below the obstacle height for t >= t0.
  const double t0 = std::clamp((camera_m.z() - obstacle_height_m) / drop, 0.0, 1.0);
  const Eigen::Vector2d c = camera_m.head<2>(), g = ground_m.head<2>();
  const Eigen::Vector2d a = c + t0 * (g - c);
  const SightSegment segment{a, g - a, (g - a).squaredNorm(), cell_m};
  const double ax = a.x() / cell_m, ay = a.y() / cell_m;
  const double dx = segment.along.x() / cell_m, dy = segment.along.y() / cell_m;
  std::int64_t i = std::int64_t(std::floor(ax)), j = std::int64_t(std::floor(ay));
  const std::int64_t last_i = std::int64_t(std::floor(g.x() / cell_m)), last_j = std::int64_t(std::floor(g.y() / cell_m));
  constexpr double kNever = std::numeric_limits<double>::infinity();
  const std::int64_t step_i = dx > 0.0 ? 1 : -1, step_j = dy > 0.0 ? 1 : -1;
  // The line parameter (0 at a, 1 at the ground point) at the next cell boundary in x and in y.
  double next_x = dx > 0.0 ? (double(i) + 1.0 - ax) / dx : dx < 0.0 ? (ax - double(i)) / -dx : kNever;
  double next_y = dy > 0.0 ? (double(j) + 1.0 - ay) / dy : dy < 0.0 ? (ay - double(j)) / -dy : kNever;
  const double per_x = dx != 0.0 ? 1.0 / std::abs(dx) : kNever, per_y = dy != 0.0 ? 1.0 / std::abs(dy) : kNever;
  while (i != last_i || j != last_j) {
    visit(i, j, segment);
    if (next_x < next_y) {
      if (next_x > 1.0) break;  // rounding left the ground point's cell unreached: the line has ended
      i += step_i;
      next_x += per_x;
    } else {
      if (next_y > 1.0) break;
      j += step_j;
      next_y += per_y;
    }
  }
}

}  // namespace

const core::ParamTable<ObstacleGridOptions>& ObstacleGridOptions::params() {
  using O = ObstacleGridOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(cell_m), "m", 0.05, 2.0, "grid cell side")
          .add(SLEIPNIR_PARAM(size_m), "m", 5.0, 500.0, "side of the square the grid covers around the vehicle")
          .add(SLEIPNIR_PARAM(decay_time_s), "s", 0.1, 600.0, "certainty falls by 1/e every this many seconds")
          .add(SLEIPNIR_PARAM(hit_increment), "", 0.0, 1.0, "certainty added to a cell holding obstacle cells in a frame")
          .add(SLEIPNIR_PARAM(miss_decrement), "", 0.0, 1.0, "certainty a frame removes from a cell that its ground pixels' sight lines cross (once, however many cross it)")
          .add(SLEIPNIR_PARAM(hit_guard_cells), "cells", 0, 4,
               "cells this close (Chebyshev distance) to a cell hit in a frame are not cleared by that frame")
          .add(SLEIPNIR_PARAM(ground_stride_px), "px", 1, 64, "ground pixels are sampled every this many pixels")
          .add(SLEIPNIR_PARAM(min_pixels_per_hit), "px", 1, 10000,
               "obstacle pixels a cell must receive in one frame to count as hit (isolated mismatches do not)")
          .add(SLEIPNIR_PARAM(max_range_m), "m", 1.0, 200.0, "obstacle cells farther than this are not entered")
          .add(SLEIPNIR_PARAM(active_radius_m), "m", 1.0, 100.0, "cells within this distance make the polar histogram")
          .add(SLEIPNIR_PARAM(min_certainty), "", 0.0, 1.0, "cells below this certainty are not obstacles");
  return t;
}

double cell_magnitude(double certainty, double distance_m, double active_radius_m) {
  return certainty * certainty * std::max(0.0, 1.0 + active_radius_m - distance_m);
}

ObstacleGrid::ObstacleGrid(ObstacleGridOptions options) : options_(std::move(options)) {
  n_ = std::max(4, int(std::ceil(options_.size_m / options_.cell_m)));
  cells_.assign(std::size_t(n_) * std::size_t(n_), Cell{});
}

std::int64_t ObstacleGrid::key_of(std::int64_t i, std::int64_t j) const {
  return (i << 32) ^ (j & 0xffffffffLL);
}

std::int64_t ObstacleGrid::index_of(double c) const { return std::int64_t(std::floor(c / options_.cell_m)); }

ObstacleGrid::Cell& ObstacleGrid::cell(std::int64_t i, std::int64_t j) {
  const std::int64_t a = ((i % n_) + n_) % n_, b = ((j % n_) + n_) % n_;
  Cell& c = cells_[std::size_t(a * n_ + b)];
  const std::int64_t k = key_of(i, j);
  if (c.key != k) c = Cell{k, 0.0f};
  return c;
}

const ObstacleGrid::Cell* ObstacleGrid::find(std::int64_t i, std::int64_t j) const {
  const std::int64_t a = ((i % n_) + n_) % n_, b = ((j % n_) + n_) % n_;
  const Cell& c = cells_[std::size_t(a * n_ + b)];
  return c.key == key_of(i, j) ? &c : nullptr;
}

ObstacleGrid::Cell* ObstacleGrid::find(std::int64_t i, std::int64_t j) {
  return const_cast<Cell*>(std::as_const(*this).find(i, j));
}

void ObstacleGrid::decay_to(double t_s) {
  if (!started_) {
    started_ = true;
    t_s_ = t_s;
    return;
  }
  if (t_s <= t_s_) return;
  const float f = float(std::exp(-(t_s - t_s_) / options_.decay_time_s));
  for (auto& c : cells_) c.certainty *= f;
  t_s_ = t_s;
}

void ObstacleGrid::add_contour_map(const perception::DisparityImage& disparity, const perception::ContourMap& map,
                                   const perception::CuttingSurfaceTables& tables, const Pose2D& pose) {
  decay_to(map.t_s);
  if (map.classes.size() != disparity.disparity.size() || disparity.disparity.type() != CV_32FC1 ||
      map.classes.cols != tables.width() || map.classes.rows != tables.height()) {
    return;  // not from these tables: nothing to enter
  }
  const double cy = std::cos(pose.yaw_rad), sy = std::sin(pose.yaw_rad);
  const double max_r2 = options_.max_range_m * options_.max_range_m;
  auto cell_of = [&](int u, int v, float d, std::int64_t& i, std::int64_t& j) {
    const Eigen::Vector2d b = tables.ground_point_m(u, v, d);
    if (b.squaredNorm() > max_r2) return false;
    i = index_of(pose.east_m + cy * b.x() - sy * b.y());
    j = index_of(pose.north_m + sy * b.x() + cy * b.y());
    return true;
  };
  using perception::ContourClass;
  thread_local std::vector<std::int64_t> hits;  // cells hit by this frame, reused between calls
  hits.clear();
  for (int v = 0; v < map.classes.rows; ++v) {
    const std::uint8_t* c = map.classes.ptr<std::uint8_t>(v);
    const float* d = disparity.disparity.ptr<float>(v);
    for (int u = 0; u < map.classes.cols; ++u) {
      if (c[u] != std::uint8_t(ContourClass::kObstacle)) continue;
      std::int64_t i, j;
      if (cell_of(u, v, d[u], i, j)) hits.push_back(key_of(i, j));
    }
  }
  std::sort(hits.begin(), hits.end());
  // Keep the cells that received at least min_pixels_per_hit obstacle pixels (a run of equal keys).
  std::size_t kept = 0;
  for (std::size_t a = 0; a < hits.size();) {
    std::size_t b = a;
    while (b < hits.size() && hits[b] == hits[a]) ++b;
    if (int(b - a) >= options_.min_pixels_per_hit) hits[kept++] = hits[a];
    a = b;
  }
  hits.resize(kept);
  for (const std::int64_t k : hits) {
    const std::int64_t i = k >> 32, j = std::int64_t(std::int32_t(k & 0xffffffffLL));
    Cell& cl = cell(i, j);
    cl.certainty = std::min(1.0f, cl.certainty + float(options_.hit_increment));
  }
  // Ground seen this frame clears cells that were not hit: the cells its line of sight crossed below
  // the obstacle height, where an obstacle would have hidden it (see free_space_cells). Not the
  // cell the ground point lies in: a cell also holds the ground at the foot of an obstacle standing
  // in it, and that ground is no evidence against the obstacle (a dark, bland can whose face gives
  // no disparity at close range would be erased by the ground just before it).
  // A frame is one observation: a cell crossed by many sight lines is cleared once (the lines of
  // one frame are not independent evidence, and at close range dozens graze a can's few cells),
  // and not at all within hit_guard_cells of a cell hit in this frame (an obstacle's matched edges
  // fall into neighbouring cells from frame to frame; the lines beside them clip the cells it
  // stands in).
  const auto to_enu = [&](const Eigen::Vector3d& b) {
    return Eigen::Vector3d(pose.east_m + cy * b.x() - sy * b.y(), pose.north_m + sy * b.x() + cy * b.y(), b.z());
  };
  // Heights above the ground the frame's surfaces were cut along (the vehicle's plane, or the
  // plane fitted ahead on rolling ground): a sight line is below the obstacle height above it.
  const auto above_ground = [&](Eigen::Vector3d b) {
    b.z() = tables.height_above_ground_m(b);
    return b;
  };
  const Eigen::Vector3d camera =
      to_enu(above_ground(Eigen::Vector3d(tables.mount().x_m, tables.mount().y_m, tables.mount().height_m)));
  const double obstacle_height = tables.options().obstacle_height_m;
  const int stride = options_.ground_stride_px;
  const int guard = options_.hit_guard_cells;
  const auto guarded = [&](std::int64_t i, std::int64_t j) {
    for (std::int64_t di = -guard; di <= guard; ++di)
      for (std::int64_t dj = -guard; dj <= guard; ++dj)
        if (std::binary_search(hits.begin(), hits.end(), key_of(i + di, j + dj))) return true;
    return false;
  };
  // Most cells a sight line crosses hold nothing; only an occupied one not yet cleared this frame
  // costs the core test and the guard search.
  if (++frames_ == 0) ++frames_;  // 0 is a fresh cell's
  const std::uint32_t frame = frames_;
  for (int v = 0; v < map.classes.rows; v += stride) {
    const std::uint8_t* c = map.classes.ptr<std::uint8_t>(v);
    const float* d = disparity.disparity.ptr<float>(v);
    for (int u = 0; u < map.classes.cols; u += stride) {
      if (c[u] != std::uint8_t(ContourClass::kGround)) continue;
      const Eigen::Vector3d g = above_ground(tables.body_point_m(u, v, d[u]));
      if (g.head<2>().squaredNorm() > max_r2) continue;
      const Eigen::Vector3d ground = to_enu(g);
      walk_sight_line_below(camera, ground, obstacle_height, options_.cell_m,
                            [&](std::int64_t i, std::int64_t j, const SightSegment& s) {
                              Cell* cl = find(i, j);
                              if (!cl || cl->certainty <= 0.0f || cl->cleared_in_frame == frame) return;
                              if (!s.through_core(i, j) || guarded(i, j)) return;
                              cl->cleared_in_frame = frame;
                              cl->certainty = std::max(0.0f, cl->certainty - float(options_.miss_decrement));
                            });
    }
  }
}

void free_space_cells(const Eigen::Vector3d& camera_m, const Eigen::Vector3d& ground_m, double obstacle_height_m,
                      double cell_m, std::vector<Eigen::Vector2d>& crossed) {
  crossed.clear();
  walk_sight_line_below(camera_m, ground_m, obstacle_height_m, cell_m,
                        [&](std::int64_t i, std::int64_t j, const SightSegment& s) {
                          if (s.through_core(i, j))
                            crossed.emplace_back((double(i) + 0.5) * cell_m, (double(j) + 0.5) * cell_m);
                        });
}

void ObstacleGrid::mark(const Eigen::Vector2d& p, double certainty) {
  Cell& c = cell(index_of(p.x()), index_of(p.y()));
  c.certainty = std::max(c.certainty, float(std::clamp(certainty, 0.0, 1.0)));
}

double ObstacleGrid::certainty(const Eigen::Vector2d& p) const {
  const Cell* c = find(index_of(p.x()), index_of(p.y()));
  return c ? c->certainty : 0.0;
}

std::vector<PolarObstacle> ObstacleGrid::polar_obstacles(const Eigen::Vector2d& centre, double radius_m) const {
  std::vector<PolarObstacle> out;
  const std::int64_t ci = index_of(centre.x()), cj = index_of(centre.y());
  const std::int64_t span = std::int64_t(std::ceil(radius_m / options_.cell_m));
  for (std::int64_t i = ci - span; i <= ci + span; ++i)
    for (std::int64_t j = cj - span; j <= cj + span; ++j) {
      const Cell* c = find(i, j);
      if (!c || c->certainty < options_.min_certainty) continue;
      const double dx = (double(i) + 0.5) * options_.cell_m - centre.x();
      const double dy = (double(j) + 0.5) * options_.cell_m - centre.y();
      const double d = std::hypot(dx, dy);
      if (d > radius_m) continue;
      out.push_back({std::atan2(dy, dx), d, cell_magnitude(c->certainty, d, radius_m)});
    }
  return out;
}

std::vector<Eigen::Vector2d> ObstacleGrid::occupied_cells(const Eigen::Vector2d& centre, double radius_m) const {
  std::vector<Eigen::Vector2d> out;
  const std::int64_t ci = index_of(centre.x()), cj = index_of(centre.y());
  const std::int64_t span = std::int64_t(std::ceil(radius_m / options_.cell_m));
  for (std::int64_t i = ci - span; i <= ci + span; ++i)
    for (std::int64_t j = cj - span; j <= cj + span; ++j) {
      const Cell* c = find(i, j);
      if (!c || c->certainty < options_.min_certainty) continue;
      const Eigen::Vector2d p((double(i) + 0.5) * options_.cell_m, (double(j) + 0.5) * options_.cell_m);
      if ((p - centre).norm() <= radius_m) out.push_back(p);
    }
  return out;
}

}  // namespace sleipnir::navigation
