#pragma once
// The fallback when VFH finds no way inside the corridor: a car-like path (Dubins or Reeds-Shepp
// curves with the ATV's turning radius) planned in the local obstacle grid within the corridor by an
// asymptotically optimal planner under a time budget (OMPL: RRT*, Karaman and Frazzoli 2011; BIT*,
// Gammell, Srinivasa and Barfoot 2015). States are valid when they are inside the corridor and at
// least clearance_m from every occupied cell (a distance transform of the rasterised window).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sleipnir/core/params.hpp"
#include "sleipnir/navigation/localization.hpp"

namespace sleipnir::navigation {

/// The car-like curves: Dubins (forward only) or Reeds-Shepp (may reverse).
enum class CarCurves : std::uint8_t { kDubins, kReedsShepp };
/// The asymptotically optimal planner: RRT* or BIT*.
enum class PlannerKind : std::uint8_t { kRrtStar, kBitStar };

struct OmplPlannerOptions {
  CarCurves state_space = CarCurves::kDubins;
  PlannerKind planner = PlannerKind::kRrtStar;
  double time_budget_s = 0.1;
  double turning_radius_m = 4.0;
  double planning_radius_m = 16.0;
  double goal_tolerance_m = 1.5;
  double clearance_m = 0.9;
  double body_front_m = 1.65;  // the clearance holds along the body axis from the pose (rear axle) to this far ahead
  double raster_cell_m = 0.25;
  double max_edge_m = 20.0;
  double path_step_m = 0.5;
  int max_iterations = 300;
  double goal_bias = 0.05;

  static const core::ParamTable<OmplPlannerOptions>& params();
  /// Throws core::InputError naming the field for a value out of range.
  void validate(const std::string& source = "planner") const;
};

struct PathPose {
  double east_m = 0.0, north_m = 0.0, yaw_rad = 0.0;
};

enum class PlanStatus { kSolved, kNoSolution, kStartInvalid, kGoalInvalid };
const char* to_string(PlanStatus s);

struct LocalPlan {
  PlanStatus status = PlanStatus::kNoSolution;
  std::vector<PathPose> path;  // start to goal, path_step_m apart
  double length_m = 0.0;
  int iterations = 0;          // planner iterations used
  std::string reason;          // why there is no plan, for the operator
};

/// Plans from `start` to within goal_tolerance_m of `goal` (ENU) around `obstacles` (occupied cell
/// centres, ENU) while staying where `inside` holds (the corridor). Returns a status; never throws
/// for an unsolvable problem.
LocalPlan plan_local_path(const Pose2D& start, const Eigen::Vector2d& goal_enu_m,
                          const std::vector<Eigen::Vector2d>& obstacles,
                          const std::function<bool(const Eigen::Vector2d&)>& inside, const OmplPlannerOptions& options);

}  // namespace sleipnir::navigation
