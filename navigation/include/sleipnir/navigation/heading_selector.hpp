#pragma once
// Where to drive, each control step: the VFH+ direction over the local obstacle grid, fused with the
// route corridor (its lookahead point is the target direction; its boundaries enter the histogram as
// obstacles, so the vehicle never leaves the corridor to avoid something), and a speed that is the
// lowest of the speed profile, a speed for the valley's clearance and obstacle distance, and a speed
// for the turn. When VFH finds no way inside the corridor, an OMPL path through the grid is
// followed until the way is clear; with no path, a controlled stop, with the reason.
//
//   HeadingSelector selector(options);
//   selector.observe(disparity, contour_map, tables, pose_at_capture);   // each camera frame
//   const SteeringDecision d = selector.step(pose, corridor_view, profile_speed_mps);  // each control step

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sleipnir/core/params.hpp"
#include "sleipnir/navigation/localization.hpp"
#include "sleipnir/navigation/obstacle_grid.hpp"
#include "sleipnir/navigation/ompl_planner.hpp"
#include "sleipnir/navigation/vfh.hpp"
#include "sleipnir/navigation/vfh_speed.hpp"

namespace sleipnir::navigation {

struct HeadingSelectorOptions {
  VfhOptions vfh;
  ObstacleGridOptions grid;
  VfhSpeedOptions speed;
  OmplPlannerOptions planner;
  double blocked_deviation_rad = 1.0;
  double vfh_return_deviation_rad = 0.35;
                                          // target and the straight line to the target is clear
  double corridor_sample_m = 0.5;
  double corridor_margin_m = 0.2;
  double path_lookahead_m = 1.5;
  double path_max_offset_m = 2.5;

  static const core::ParamTable<HeadingSelectorOptions>& params();
};

/// The corridor as the selector sees it: what is inside, and the lookahead point to aim at.
/// (navigation/corridor_view.hpp builds one from a Corridor.)
struct CorridorView {
  std::function<bool(const Eigen::Vector2d&)> inside;  // empty: no boundary
  Eigen::Vector2d target_enu_m = Eigen::Vector2d::Zero();
};

enum class SteeringMode { kVfh, kOmplPath, kStop };
const char* to_string(SteeringMode m);

struct SteeringDecision {
  SteeringMode mode = SteeringMode::kStop;
  double heading_rad = 0.0;         // target heading, ENU yaw
  double speed_mps = 0.0;           // target speed
  std::string reason;               // why this mode, and which speed limit is active
  double target_heading_rad = 0.0;  // direction of the corridor's lookahead point
  double speed_profile_mps = 0.0;   // the three speed limits that were combined
  double speed_clearance_mps = 0.0;
  double speed_turn_mps = 0.0;
  VfhResult vfh;                    // the histogram analysis of this step
  std::vector<PathPose> path;       // the OMPL path being followed (mode kOmplPath)
  // Mode kOmplPath: heading_rad points at the path's carrot, this far away (m): the distance a pure
  // pursuit of the heading must use to steer the path's curvature (0 in the other modes).
  double pursuit_distance_m = 0.0;
};

class HeadingSelector {
 public:
  explicit HeadingSelector(HeadingSelectorOptions options = {});

  /// Enters a camera frame's contour map into the obstacle grid (pose at capture time).
  void observe(const perception::DisparityImage& disparity, const perception::ContourMap& map,
               const perception::CuttingSurfaceTables& tables, const Pose2D& pose_at_capture);
  /// One decision for the pose now; `profile_speed_mps` is the speed profile's limit at the station.
  SteeringDecision step(const Pose2D& pose, const CorridorView& corridor, double profile_speed_mps);

  ObstacleGrid& grid() { return grid_; }
  const ObstacleGrid& grid() const { return grid_; }
  const PolarHistogram& histogram() const { return histogram_; }
  /// The obstacles of the last step's histogram (grid cells and corridor-boundary samples).
  const std::vector<PolarObstacle>& last_obstacles() const { return obstacles_; }
  const HeadingSelectorOptions& options() const { return options_; }

 private:
  bool path_blocked(const Pose2D& pose) const;
  /// No occupied cell within the planner's clearance of the straight line to the target.
  bool line_of_sight(const Pose2D& pose, const Eigen::Vector2d& target) const;
  double path_heading(const Pose2D& pose, double& offset_m, double* carrot_distance_m = nullptr) const;
  std::size_t nearest_path_index(const Pose2D& pose, double& offset_m) const;

  HeadingSelectorOptions options_;
  ObstacleGrid grid_;
  VfhPlus vfh_;
  PolarHistogram histogram_;
  std::vector<PolarObstacle> obstacles_;
  SteeringMode mode_ = SteeringMode::kVfh;
  std::vector<PathPose> path_;
};

}  // namespace sleipnir::navigation
