#include "sleipnir/navigation/ompl_planner.hpp"

#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/core/units.hpp"

namespace sleipnir::navigation {
namespace {

std::vector<Eigen::Vector2d> wall(double east, double from, double to) {
  std::vector<Eigen::Vector2d> w;
  for (double y = from; y <= to; y += 0.2) w.push_back({east, y});
  return w;
}

TEST(OmplPlanner, PathAroundAWallKeepsClearanceAndTurningRadius) {
  // The iteration cap decides, not the clock (as in lock-step simulation): the same path on a
  // quiet or a busy machine, so no retry is needed.
  OmplPlannerOptions o;
  o.time_budget_s = 10.0;
  o.max_iterations = 400;
  const auto obstacles = wall(6.0, -3.0, 3.0);
  Pose2D start;
  const LocalPlan plan = plan_local_path(start, {12.0, 0.0}, obstacles, {}, o);
  ASSERT_EQ(plan.status, PlanStatus::kSolved) << plan.reason;
  ASSERT_GE(plan.path.size(), 2u);
  EXPECT_NEAR(plan.path.front().east_m, 0.0, 1e-9);
  EXPECT_LT(std::hypot(plan.path.back().east_m - 12.0, plan.path.back().north_m), o.goal_tolerance_m + 1e-6);
  EXPECT_GT(plan.length_m, 12.0);
  for (std::size_t i = 0; i < plan.path.size(); ++i) {
    const auto& p = plan.path[i];
    for (const auto& c : obstacles) {
      // The raster has 0.25 m cells: allow one cell diagonal of slack.
      EXPECT_GT(std::hypot(p.east_m - c.x(), p.north_m - c.y()), o.clearance_m - 0.36);
    }
    if (i + 2 < plan.path.size()) {
      // Heading change over the arc length: curvature at most 1 / turning radius (with slack).
      const auto& q = plan.path[i + 1];
      const double ds = std::hypot(q.east_m - p.east_m, q.north_m - p.north_m);
      if (ds > 1e-3) {
        EXPECT_LT(std::abs(core::wrap_angle_rad(q.yaw_rad - p.yaw_rad)) / ds, 1.05 / o.turning_radius_m);
      }
    }
  }
}

// The least distance of the body's axis (rear axle to body_front_m ahead) to the obstacles over a path.
double closest_body_approach(const LocalPlan& plan, const std::vector<Eigen::Vector2d>& obstacles, double front_m) {
  double best = INFINITY;
  for (const auto& p : plan.path)
    for (double a = 0.0; a <= front_m + 1e-9; a += 0.05)
      for (const auto& c : obstacles)
        best = std::min(best, std::hypot(p.east_m + a * std::cos(p.yaw_rad) - c.x(), p.north_m + a * std::sin(p.yaw_rad) - c.y()));
  return best;
}

TEST(OmplPlanner, TheNoseKeepsTheClearanceToo) {
  // A post just past the goal, as a gate's post is past the gap: a path checked at the rear axle
  // alone arrives heading straight at it, its nose 0.4 m from the post; the whole body must not.
  OmplPlannerOptions o;
  o.time_budget_s = 10.0;
  o.max_iterations = 400;
  o.goal_tolerance_m = 0.3;
  const std::vector<Eigen::Vector2d> post{{7.3, 0.2}};
  const Pose2D start;
  const Eigen::Vector2d goal(6.0, 0.0);
  const LocalPlan body = plan_local_path(start, goal, post, {}, o);
  ASSERT_EQ(body.status, PlanStatus::kSolved) << body.reason;
  // The raster has 0.25 m cells: one cell diagonal of slack, as above.
  EXPECT_GT(closest_body_approach(body, post, o.body_front_m), o.clearance_m - 0.36);
  o.body_front_m = 0.0;
  const LocalPlan axle = plan_local_path(start, goal, post, {}, o);
  ASSERT_EQ(axle.status, PlanStatus::kSolved) << axle.reason;
  EXPECT_LT(closest_body_approach(axle, post, 1.65), o.clearance_m - 0.36);
}

TEST(OmplPlanner, SameProblemSamePath) {
  // Seeded sampling and an iteration cap: a replay or a rerun of a trial plans the very same path.
  OmplPlannerOptions o;
  o.time_budget_s = 10.0;  // the cap decides, as in lock-step simulation
  o.max_iterations = 400;
  const auto obstacles = wall(6.0, -3.0, 3.0);
  Pose2D start;
  start.yaw_rad = 0.1;
  const LocalPlan a = plan_local_path(start, {12.0, 0.0}, obstacles, {}, o);
  const LocalPlan b = plan_local_path(start, {12.0, 0.0}, obstacles, {}, o);
  ASSERT_EQ(a.status, PlanStatus::kSolved) << a.reason;
  EXPECT_EQ(a.iterations, 400);

  ASSERT_EQ(a.path.size(), b.path.size());
  for (std::size_t i = 0; i < a.path.size(); ++i) {
    EXPECT_EQ(a.path[i].east_m, b.path[i].east_m) << i;
    EXPECT_EQ(a.path[i].north_m, b.path[i].north_m) << i;
  }
  // Another start, another seed: a different path.
  start.north_m = 0.2;
  const LocalPlan c = plan_local_path(start, {12.0, 0.0}, obstacles, {}, o);
  ASSERT_EQ(c.status, PlanStatus::kSolved) << c.reason;
  EXPECT_NE(c.length_m, a.length_m);
}

TEST(OmplPlanner, RefusesBlockedStartAndGoalAndStaysInside) {
  OmplPlannerOptions o;
  o.time_budget_s = 0.05;
  Pose2D start;
  auto plan = plan_local_path(start, {10.0, 0.0}, {{0.3, 0.0}}, {}, o);
  EXPECT_EQ(plan.status, PlanStatus::kStartInvalid);
  plan = plan_local_path(start, {10.0, 0.0}, {{10.0, 0.2}}, {}, o);
  EXPECT_EQ(plan.status, PlanStatus::kGoalInvalid);
  // A corridor 2 m wide with a wall across: no way inside it.
  auto inside = [](const Eigen::Vector2d& p) { return std::abs(p.y()) < 2.0; };
  plan = plan_local_path(start, {10.0, 0.0}, wall(5.0, -2.0, 2.0), inside, o);
  EXPECT_EQ(plan.status, PlanStatus::kNoSolution);
  EXPECT_FALSE(plan.reason.empty());
}

// BIT* with Dubins curves, the combination once refused: on our Dubins space (dubins_space.hpp)
// and with a single goal state (ompl_planner.cpp's PointGoal) it neither aborts nor crashes. Many
// problems across the window and the turning radii, as the heading selector would pose them.
TEST(OmplPlanner, BitStarWithDubinsPlansAroundAWallAndNeverCrashes) {
  OmplPlannerOptions o;
  o.planner = PlannerKind::kBitStar;
  EXPECT_NO_THROW(o.validate());
  // BIT* is anytime and runs to its budget (its informed sampler is not ours to seed). Half a
  // second of wall time is at least 0.1 s of CPU on a machine four times oversubscribed, the
  // vehicle's budget, in which it solved 77 % of these problems under load.
  o.time_budget_s = 0.5;
  const auto obstacles = wall(6.0, -3.0, 3.0);
  int solved = 0, problems = 0;
  std::uint32_t state = 12345;
  auto uniform = [&state] {  // a small LCG: the same problems on every machine
    state = state * 1664525u + 1013904223u;
    return double(state >> 8) / double(1u << 24);
  };
  for (double radius : {2.0, 4.0}) {
    o.turning_radius_m = radius;
    for (int k = 0; k < 6; ++k, ++problems) {
      Pose2D start;
      start.north_m = 4.0 * (uniform() - 0.5);
      start.yaw_rad = 1.2 * (uniform() - 0.5);
      const LocalPlan plan = plan_local_path(start, {12.0, 4.0 * (uniform() - 0.5)}, obstacles, {}, o);
      if (plan.status != PlanStatus::kSolved) continue;
      ++solved;
      for (std::size_t i = 0; i + 1 < plan.path.size(); ++i) {
        const auto& p = plan.path[i];
        const auto& q = plan.path[i + 1];
        const double ds = std::hypot(q.east_m - p.east_m, q.north_m - p.north_m);
        if (ds > 1e-3) {
          EXPECT_LT(std::abs(core::wrap_angle_rad(q.yaw_rad - p.yaw_rad)) / ds, 1.05 / radius);
        }
      }
    }
  }
  // Around the wall within the budget: at least half of them (all 12 on a quiet machine).
  EXPECT_GE(solved, problems / 2) << solved << " of " << problems;
}

}  // namespace
}  // namespace sleipnir::navigation
