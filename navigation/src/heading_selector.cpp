#include "sleipnir/navigation/heading_selector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "sleipnir/core/units.hpp"

namespace sleipnir::navigation {

const core::ParamTable<HeadingSelectorOptions>& HeadingSelectorOptions::params() {
  using O = HeadingSelectorOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(blocked_deviation_rad), "rad", 0.1, 3.2,
               "VFH's best direction farther than this from the target counts as blocked (OMPL takes over)")
          .add(SLEIPNIR_PARAM(vfh_return_deviation_rad), "rad", 0.0, 3.2,
               "back from the OMPL path to VFH when VFH's direction is this close to the target")
          .add(SLEIPNIR_PARAM(corridor_sample_m), "m", 0.1, 5.0,
               "spacing of the corridor-boundary samples entered into the histogram as obstacles")
          .add(SLEIPNIR_PARAM(corridor_margin_m), "m", 0.0, 5.0,
               "corridor-boundary samples are enlarged by the vehicle's half-width plus this")
          .add(SLEIPNIR_PARAM(path_lookahead_m), "m", 0.5, 20.0, "carrot distance along the OMPL path")
          .add(SLEIPNIR_PARAM(path_max_offset_m), "m", 0.2, 20.0, "replan when farther than this from the path")
          .nest("histogram", &O::vfh)
          .nest(SLEIPNIR_PARAM(grid))
          .nest(SLEIPNIR_PARAM(speed))
          .nest(SLEIPNIR_PARAM(planner));
  return t;
}

const char* to_string(SteeringMode m) {
  switch (m) {
    case SteeringMode::kVfh: return "vfh";
    case SteeringMode::kOmplPath: return "ompl_path";
    case SteeringMode::kStop: return "stop";
  }
  return "?";
}

HeadingSelector::HeadingSelector(HeadingSelectorOptions options)
    : options_(std::move(options)), grid_(options_.grid), vfh_(options_.vfh), histogram_(options_.vfh.sectors) {
  options_.planner.validate("vfh.planner");
}

void HeadingSelector::observe(const perception::DisparityImage& disparity, const perception::ContourMap& map,
                              const perception::CuttingSurfaceTables& tables, const Pose2D& pose) {
  grid_.add_contour_map(disparity, map, tables, pose);
}

std::size_t HeadingSelector::nearest_path_index(const Pose2D& pose, double& offset_m) const {
  std::size_t nearest = 0;
  offset_m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < path_.size(); ++i) {
    const double d = std::hypot(path_[i].east_m - pose.east_m, path_[i].north_m - pose.north_m);
    if (d < offset_m) {
      offset_m = d;
      nearest = i;
    }
  }
  return nearest;
}

double HeadingSelector::path_heading(const Pose2D& pose, double& offset_m, double* carrot_distance_m) const {
  const Eigen::Vector2d p(pose.east_m, pose.north_m);
  std::size_t k = nearest_path_index(pose, offset_m);
  double along = 0.0;
  while (k + 1 < path_.size() && along < options_.path_lookahead_m) {
    along += std::hypot(path_[k + 1].east_m - path_[k].east_m, path_[k + 1].north_m - path_[k].north_m);
    ++k;
  }
  const double dx = path_[k].east_m - p.x(), dy = path_[k].north_m - p.y();
  if (carrot_distance_m) *carrot_distance_m = std::hypot(dx, dy);
  return std::hypot(dx, dy) > 1e-6 ? std::atan2(dy, dx) : path_[k].yaw_rad;
}

bool HeadingSelector::path_blocked(const Pose2D& pose) const {
  const Eigen::Vector2d p(pose.east_m, pose.north_m);
  const auto cells = grid_.occupied_cells(p, options_.grid.active_radius_m);
  // The planner checked its clearance on a raster: allow one raster cell's half-diagonal of slack.
  const double slack_clearance = std::max(0.0, options_.planner.clearance_m - 0.71 * options_.planner.raster_cell_m);
  const double c2 = slack_clearance * slack_clearance;
  double offset = 0.0;
  const std::size_t from = nearest_path_index(pose, offset);
  for (std::size_t i = from; i < path_.size(); ++i) {
    const auto& q = path_[i];
    for (const auto& c : cells) {
      const double dx = q.east_m - c.x(), dy = q.north_m - c.y();
      if (dx * dx + dy * dy < c2) return true;
    }
  }
  return false;
}

bool HeadingSelector::line_of_sight(const Pose2D& pose, const Eigen::Vector2d& target) const {
  const Eigen::Vector2d p(pose.east_m, pose.north_m);
  const double length = (target - p).norm();
  const double clearance = options_.planner.clearance_m;
  const auto cells = grid_.occupied_cells(p, length + clearance);
  const int n = std::max(1, int(std::ceil(length / options_.grid.cell_m)));
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector2d q = p + (target - p) * (double(i) / n);
    for (const auto& c : cells)
      if ((q - c).squaredNorm() < clearance * clearance) return false;
  }
  return true;
}

SteeringDecision HeadingSelector::step(const Pose2D& pose, const CorridorView& corridor, double profile_speed_mps) {
  SteeringDecision d;
  grid_.decay_to(pose.t_s);
  const Eigen::Vector2d p(pose.east_m, pose.north_m);
  const double radius = options_.grid.active_radius_m;
  obstacles_ = grid_.polar_obstacles(p, radius);
  const std::size_t grid_obstacles = obstacles_.size();
  std::string notes;

  const bool have_boundary = bool(corridor.inside);
  const bool inside = !have_boundary || corridor.inside(p);
  if (have_boundary && inside) {
    // Corridor boundaries enter the histogram as obstacles.
    const double s = options_.corridor_sample_m;
    const double magnitude = 2.0 * options_.vfh.threshold_high;
    const double enlargement = options_.vfh.vehicle_half_width_m + options_.corridor_margin_m;
    const int n = int(std::ceil(radius / s));
    for (int i = -n; i <= n; ++i)
      for (int j = -n; j <= n; ++j) {
        const Eigen::Vector2d off(i * s, j * s);
        const double dist = off.norm();
        if (dist > radius || dist == 0.0) continue;
        if (!corridor.inside(p + off)) obstacles_.push_back({std::atan2(off.y(), off.x()), dist, magnitude, enlargement});
      }
  } else if (have_boundary) {
    notes = "outside the corridor, boundaries ignored while steering back; ";
  }

  const Eigen::Vector2d to_target = corridor.target_enu_m - p;
  d.target_heading_rad = to_target.norm() > 1e-9 ? std::atan2(to_target.y(), to_target.x()) : pose.yaw_rad;
  d.vfh = vfh_.step(obstacles_, histogram_, d.target_heading_rad, pose.yaw_rad, pose.speed_mps);
  d.speed_profile_mps = std::min(profile_speed_mps, options_.speed.max_speed_mps);
  const double deviation = d.vfh.found ? std::abs(core::wrap_angle_rad(d.vfh.direction_rad - d.target_heading_rad))
                                       : std::numeric_limits<double>::infinity();
  const bool vfh_ok = d.vfh.found && deviation <= options_.blocked_deviation_rad;

  if (mode_ == SteeringMode::kOmplPath) {
    double offset = 0.0;
    path_heading(pose, offset);
    const double to_end = std::hypot(path_.back().east_m - p.x(), path_.back().north_m - p.y());
    if (vfh_ok && deviation <= options_.vfh_return_deviation_rad && line_of_sight(pose, corridor.target_enu_m)) {
      notes += "way clear, back to VFH; ";
      mode_ = SteeringMode::kVfh;
    } else if (to_end < options_.planner.goal_tolerance_m) {
      notes += "end of the OMPL path; ";
      mode_ = SteeringMode::kVfh;
    } else if (offset > options_.path_max_offset_m || path_blocked(pose)) {
      notes += offset > options_.path_max_offset_m ? "left the OMPL path, replanning; " : "OMPL path blocked, replanning; ";
      mode_ = SteeringMode::kVfh;
    }
    if (mode_ != SteeringMode::kOmplPath) path_.clear();
  }

  const auto why_blocked = [&]() -> std::string {
    if (!d.vfh.found) {
      return fmt::format("no valley in the masked histogram: {} grid cells, {} corridor-boundary samples", grid_obstacles,
                         obstacles_.size() - grid_obstacles);
    }
    return fmt::format("best valley is {:.0f} deg off the target", core::rad_to_deg(deviation));
  };

  if (mode_ != SteeringMode::kOmplPath && !vfh_ok) {
    Eigen::Vector2d goal = corridor.target_enu_m;
    const double reach = 0.9 * options_.planner.planning_radius_m;
    if (to_target.norm() > reach) goal = p + to_target.normalized() * reach;
    const auto cells = grid_.occupied_cells(p, 1.5 * options_.planner.planning_radius_m);
    std::function<bool(const Eigen::Vector2d&)> in;
    if (have_boundary && inside) in = corridor.inside;
    const LocalPlan plan = plan_local_path(pose, goal, cells, in, options_.planner);
    if (plan.status == PlanStatus::kSolved) {
      mode_ = SteeringMode::kOmplPath;
      path_ = plan.path;
      notes += fmt::format("VFH blocked ({}): following an OMPL path of {:.1f} m; ", why_blocked(), plan.length_m);
    } else {
      d.mode = SteeringMode::kStop;
      d.heading_rad = pose.yaw_rad;
      d.speed_mps = 0.0;
      d.reason = notes + fmt::format("stop: VFH blocked ({}), OMPL {}: {}", why_blocked(), to_string(plan.status),
                                     plan.reason);
      return d;
    }
  }

  if (mode_ == SteeringMode::kOmplPath) {
    double offset = 0.0;
    d.mode = SteeringMode::kOmplPath;
    double carrot = 0.0;
    d.heading_rad = path_heading(pose, offset, &carrot);
    // Pure pursuit of the carrot itself (Coulter 1992: curvature 2 sin(alpha) / L with L the distance
    // to the point aimed at); near the path's end, where the carrot comes closer, no shorter than
    // the carrot distance along the path.
    d.pursuit_distance_m = std::max(carrot, options_.path_lookahead_m);
    d.path = path_;
    d.speed_clearance_mps = options_.speed.max_speed_mps * options_.speed.narrow_valley_fraction;
  } else {
    d.mode = SteeringMode::kVfh;
    d.heading_rad = d.vfh.direction_rad;
    d.speed_clearance_mps = std::min(speed_for_obstacle_distance(d.vfh.obstacle_distance_m, options_.speed),
                                     speed_for_valley(d.vfh.valley_width_rad, options_.vfh.wide_valley_rad, options_.speed));
  }
  d.speed_turn_mps = speed_for_turn(core::wrap_angle_rad(d.heading_rad - pose.yaw_rad), options_.speed);
  d.speed_mps = std::max(0.0, std::min({d.speed_profile_mps, d.speed_clearance_mps, d.speed_turn_mps}));
  const char* limit = d.speed_mps == d.speed_profile_mps     ? "speed profile"
                      : d.speed_mps == d.speed_clearance_mps ? "clearance"
                                                             : "turn";
  if (d.mode == SteeringMode::kVfh) {
    d.reason = notes + fmt::format("vfh: valley {:.0f} deg wide, obstacle {:.1f} m ahead; speed set by {}",
                                   core::rad_to_deg(d.vfh.valley_width_rad), d.vfh.obstacle_distance_m, limit);
  } else {
    d.reason = notes + fmt::format("ompl path: {} poses; speed set by {}", path_.size(), limit);
  }
  return d;
}

}  // namespace sleipnir::navigation
