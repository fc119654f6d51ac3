#include "sleipnir/navigation/ompl_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <opencv2/imgproc.hpp>

#include "sleipnir/navigation/dubins_space.hpp"

namespace sleipnir::navigation {

namespace ob = ompl::base;
namespace og = ompl::geometric;

const core::ParamTable<OmplPlannerOptions>& OmplPlannerOptions::params() {
  using O = OmplPlannerOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(state_space), "car-like curves: dubins (forward only) or reeds_shepp (may reverse)",
               {{"dubins", CarCurves::kDubins}, {"reeds_shepp", CarCurves::kReedsShepp}})
          .add(SLEIPNIR_PARAM(planner), "asymptotically optimal planner",
               {{"rrtstar", PlannerKind::kRrtStar}, {"bitstar", PlannerKind::kBitStar}})
          .add(SLEIPNIR_PARAM(time_budget_s), "s", 0.005, 10.0, "planning time per call")
          .add(SLEIPNIR_PARAM(turning_radius_m), "m", 0.5, 50.0, "turning radius of the curves (above the vehicle's tightest, for tracking headroom)")
          .add(SLEIPNIR_PARAM(planning_radius_m), "m", 2.0, 100.0, "half-side of the planning window around the vehicle")
          .add(SLEIPNIR_PARAM(goal_tolerance_m), "m", 0.1, 20.0, "a path ends within this distance of the goal")
          .add(SLEIPNIR_PARAM(clearance_m), "m", 0.0, 10.0, "least distance from the path to an occupied cell")
          .add(SLEIPNIR_PARAM(body_front_m), "m", 0.0, 10.0,
               "the clearance is kept along the body axis from the rear axle to this far ahead (the vehicle's front; 0: the rear axle alone)")
          .add(SLEIPNIR_PARAM(raster_cell_m), "m", 0.05, 2.0, "resolution of the validity raster")
          .add(SLEIPNIR_PARAM(max_edge_m), "m", 0.5, 200.0,
               "RRT*'s longest tree edge (long edges find a narrow gap sooner in a 100 ms budget)")
          .add(SLEIPNIR_PARAM(max_iterations), "", 10, 1000000,
               "planner iterations per call (reproducible; the time budget bounds them on a slow computer)")
          .add(SLEIPNIR_PARAM(goal_bias), "", 0.0, 1.0, "share of the samples drawn at the goal point")
          .add(SLEIPNIR_PARAM(path_step_m), "m", 0.05, 5.0, "spacing of the returned path's poses");
  return t;
}

void OmplPlannerOptions::validate(const std::string& source) const { params().validate(*this, source); }

const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kSolved: return "solved";
    case PlanStatus::kNoSolution: return "no_solution";
    case PlanStatus::kStartInvalid: return "start_invalid";
    case PlanStatus::kGoalInvalid: return "goal_invalid";
  }
  return "?";
}

namespace {

// Validity raster: distance (m) from each window cell to the nearest occupied or out-of-corridor cell.
struct ClearanceRaster {
  double x0 = 0, y0 = 0, cell = 0.25;
  cv::Mat distance_m;  // CV_32F
  float at(double x, double y) const {
    const int i = int(std::floor((x - x0) / cell)), j = int(std::floor((y - y0) / cell));
    if (i < 0 || j < 0 || i >= distance_m.cols || j >= distance_m.rows) return -1.0f;
    return distance_m.at<float>(j, i);
  }
};

ClearanceRaster rasterise(const Pose2D& start, const std::vector<Eigen::Vector2d>& obstacles,
                          const std::function<bool(const Eigen::Vector2d&)>& inside, const OmplPlannerOptions& o) {
  ClearanceRaster r;
  r.cell = o.raster_cell_m;
  r.x0 = start.east_m - o.planning_radius_m;
  r.y0 = start.north_m - o.planning_radius_m;
  const int n = int(std::ceil(2.0 * o.planning_radius_m / r.cell));
  cv::Mat free(n, n, CV_8U, cv::Scalar(255));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d p(r.x0 + (i + 0.5) * r.cell, r.y0 + (j + 0.5) * r.cell);
      if (inside && !inside(p)) free.at<unsigned char>(j, i) = 0;
    }
  for (const auto& p : obstacles) {
    const int i = int(std::floor((p.x() - r.x0) / r.cell)), j = int(std::floor((p.y() - r.y0) / r.cell));
    if (i >= 0 && j >= 0 && i < n && j < n) free.at<unsigned char>(j, i) = 0;
  }
  cv::Mat dist;
  cv::distanceTransform(free, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  r.distance_m = dist * r.cell;
  return r;
}

// The goal point with any heading. A planner that draws goal states (BIT*) gets one: the goal
// point heading along the line from the start. OMPL 1.5.2's BIT* adds every goal state it may
// draw before it plans (up to maxSampleCount, outside the time budget), and with more than one
// it can prune the goal vertex of its best path and then crash reading that path
// (ompl/ompl#949, fixed in 2023 by ompl/ompl#1070, after 1.6).
class PointGoal : public ob::GoalSampleableRegion {
 public:
  PointGoal(const ob::SpaceInformationPtr& si, double x, double y, double tolerance, unsigned max_samples, double yaw)
      : ob::GoalSampleableRegion(si), x_(x), y_(y), max_samples_(max_samples), yaw_(yaw) {
    setThreshold(tolerance);
  }
  double distanceGoal(const ob::State* s) const override {
    const auto* se = s->as<ob::SE2StateSpace::StateType>();
    return std::hypot(se->getX() - x_, se->getY() - y_);
  }
  void sampleGoal(ob::State* s) const override {
    auto* se = s->as<ob::SE2StateSpace::StateType>();
    se->setXY(x_, y_);
    se->setYaw(max_samples_ == 1 ? yaw_ : rng_.uniformReal(-M_PI, M_PI));
  }
  unsigned int maxSampleCount() const override { return max_samples_; }

 private:
  double x_, y_;
  unsigned max_samples_;
  double yaw_;
  mutable ompl::RNG rng_;
};

// Uniform SE(2) samples inside the window from a seeded generator, with the goal point drawn a
// goal_bias share of the time (RRT*'s own goal bias, from an unseeded generator, is switched off):
// the same problem gives the same path, in a replay and in a campaign's threads alike.
class SeededWindowSampler : public ob::StateSampler {
 public:
  SeededWindowSampler(const ob::StateSpace* space, std::uint_fast32_t seed, double goal_x, double goal_y,
                      double goal_bias)
      : ob::StateSampler(space), gx_(goal_x), gy_(goal_y), bias_(goal_bias) {
    rng_.setLocalSeed(seed);
    const auto& b = space->as<ob::SE2StateSpace>()->getBounds();
    x0_ = b.low[0];
    x1_ = b.high[0];
    y0_ = b.low[1];
    y1_ = b.high[1];
  }
  void sampleUniform(ob::State* s) override {
    auto* se = s->as<ob::SE2StateSpace::StateType>();
    if (rng_.uniform01() < bias_) {
      se->setXY(gx_, gy_);
    } else {
      se->setXY(rng_.uniformReal(x0_, x1_), rng_.uniformReal(y0_, y1_));
    }
    se->setYaw(rng_.uniformReal(-M_PI, M_PI));
  }
  void sampleUniformNear(ob::State* s, const ob::State* near, double distance) override {
    const auto* n = near->as<ob::SE2StateSpace::StateType>();
    auto* se = s->as<ob::SE2StateSpace::StateType>();
    se->setXY(std::clamp(n->getX() + rng_.uniformReal(-distance, distance), x0_, x1_),
              std::clamp(n->getY() + rng_.uniformReal(-distance, distance), y0_, y1_));
    se->setYaw(n->getYaw() + rng_.uniformReal(-distance, distance));
    space_->enforceBounds(s);
  }
  void sampleGaussian(ob::State* s, const ob::State* mean, double sd) override {
    const auto* m = mean->as<ob::SE2StateSpace::StateType>();
    auto* se = s->as<ob::SE2StateSpace::StateType>();
    se->setXY(std::clamp(rng_.gaussian(m->getX(), sd), x0_, x1_), std::clamp(rng_.gaussian(m->getY(), sd), y0_, y1_));
    se->setYaw(rng_.gaussian(m->getYaw(), sd));
    space_->enforceBounds(s);
  }

 private:
  double gx_, gy_, bias_;
  double x0_ = 0, x1_ = 0, y0_ = 0, y1_ = 0;
};

// A seed from the problem itself (start pose and goal): deterministic, and different per problem.
std::uint_fast32_t problem_seed(const Pose2D& start, const Eigen::Vector2d& goal) {
  std::uint64_t h = 1469598103934665603ULL;
  for (double v : {start.east_m, start.north_m, start.yaw_rad, goal.x(), goal.y()}) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    h = (h ^ bits) * 1099511628211ULL;
  }
  return std::uint_fast32_t(h ^ (h >> 32));
}

}  // namespace

LocalPlan plan_local_path(const Pose2D& start, const Eigen::Vector2d& goal,
                          const std::vector<Eigen::Vector2d>& obstacles,
                          const std::function<bool(const Eigen::Vector2d&)>& inside, const OmplPlannerOptions& o) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);  // status values, not console output
  LocalPlan plan;
  const ClearanceRaster raster = rasterise(start, obstacles, inside, o);
  // Distances are cell centre to cell centre: the true clearance may be up to half a cell diagonal less.
  const auto clear = [&](double x, double y) { return raster.at(x, y) >= float(o.clearance_m); };
  if (!clear(start.east_m, start.north_m)) {
    plan.status = PlanStatus::kStartInvalid;
    plan.reason = "vehicle is within " + std::to_string(o.clearance_m) + " m of an obstacle or the corridor edge";
    return plan;
  }
  if (!clear(goal.x(), goal.y())) {
    plan.status = PlanStatus::kGoalInvalid;
    plan.reason = "goal point is blocked, outside the corridor or outside the planning window";
    return plan;
  }

  std::shared_ptr<ob::SE2StateSpace> space;
  if (o.state_space == CarCurves::kReedsShepp) {
    space = std::make_shared<ob::ReedsSheppStateSpace>(o.turning_radius_m);
  } else {
    // OMPL 1.5's own Dubins space aborts on some pairs of states in the window (see dubins_space.hpp).
    space = std::make_shared<ExactDubinsStateSpace>(o.turning_radius_m);
  }
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, raster.x0);
  bounds.setHigh(0, raster.x0 + 2.0 * o.planning_radius_m);
  bounds.setLow(1, raster.y0);
  bounds.setHigh(1, raster.y0 + 2.0 * o.planning_radius_m);
  space->setBounds(bounds);

  og::SimpleSetup ss(space);
  const auto si = ss.getSpaceInformation();
  // A pose is valid when the whole body keeps the clearance: points along its axis from the rear
  // axle to the front, a raster cell apart (with clearance_m above the half-width the discs cover
  // the footprint's corners). The start pose is where the vehicle already is: its rear axle alone,
  // as checked above, so that a nose near an obstacle plans away from it instead of standing. A
  // front point beyond the planning window counts as blocked: nothing is known there.
  const int body_points = o.body_front_m > 0.0 ? int(std::ceil(o.body_front_m / o.raster_cell_m)) : 0;
  ss.setStateValidityChecker([&, body_points](const ob::State* s) {
    const auto* se = s->as<ob::SE2StateSpace::StateType>();
    const double x = se->getX(), y = se->getY(), yaw = se->getYaw();
    if (!clear(x, y)) return false;
    if (x == start.east_m && y == start.north_m) return true;
    const double c = std::cos(yaw), sn = std::sin(yaw);
    for (int k = 1; k <= body_points; ++k) {
      const double along = o.body_front_m * double(k) / double(body_points);
      if (!clear(x + along * c, y + along * sn)) return false;
    }
    return true;
  });
  si->setStateValidityCheckingResolution(0.5 * o.raster_cell_m / space->getMaximumExtent());
  if (o.state_space != CarCurves::kReedsShepp) {
    // Solves each motion's Dubins path once, not once per checked state along it.
    si->setMotionValidator(std::make_shared<ob::DubinsMotionValidator>(si));
  }
  ob::ScopedState<ob::SE2StateSpace> s0(space);
  s0->setXY(start.east_m, start.north_m);
  s0->setYaw(start.yaw_rad);
  const std::uint_fast32_t seed = problem_seed(start, goal);
  space->setStateSamplerAllocator([seed, goal, &o](const ob::StateSpace* sp) -> ob::StateSamplerPtr {
    return std::make_shared<SeededWindowSampler>(sp, seed, goal.x(), goal.y(), o.goal_bias);
  });
  ss.setStartState(s0);
  // RRT* never draws goal states (its goal bias is off); BIT* draws exactly one (see PointGoal).
  const bool one_goal_state = o.planner == PlannerKind::kBitStar;
  ss.setGoal(std::make_shared<PointGoal>(si, goal.x(), goal.y(), o.goal_tolerance_m, one_goal_state ? 1u : 1000000u,
                                         std::atan2(goal.y() - start.north_m, goal.x() - start.east_m)));
  ss.setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
  if (o.planner == PlannerKind::kBitStar) {
    ss.setPlanner(std::make_shared<og::BITstar>(si));
  } else {
    auto rrt = std::make_shared<og::RRTstar>(si);
    rrt->setRange(o.max_edge_m);
    rrt->setGoalBias(0.0);  // the seeded sampler draws the goal instead
    ss.setPlanner(rrt);
  }
  // At most max_iterations (reproducible), and never past the time budget (the vehicle's bound).
  unsigned iterations = 0;
  const ob::PlannerTerminationCondition ptc = ob::plannerOrTerminationCondition(
      ob::PlannerTerminationCondition([&iterations, &o] { return ++iterations > unsigned(o.max_iterations); }),
      ob::timedPlannerTerminationCondition(o.time_budget_s));
  const ob::PlannerStatus status = ss.solve(ptc);
  plan.iterations = int(std::min(iterations, unsigned(o.max_iterations)));
  if (status != ob::PlannerStatus::EXACT_SOLUTION || !ss.haveExactSolutionPath()) {
    plan.status = PlanStatus::kNoSolution;
    plan.reason = "no path to the goal inside the corridor in " + std::to_string(plan.iterations) + " iterations (" +
                  status.asString() + ")";
    return plan;
  }
  og::PathGeometric path = ss.getSolutionPath();
  plan.length_m = path.length();
  path.interpolate(std::max(2u, unsigned(std::ceil(plan.length_m / o.path_step_m)) + 1u));
  for (const ob::State* s : path.getStates()) {
    const auto* se = s->as<ob::SE2StateSpace::StateType>();
    plan.path.push_back({se->getX(), se->getY(), se->getYaw()});
  }
  plan.status = PlanStatus::kSolved;
  return plan;
}

}  // namespace sleipnir::navigation
