#include "sleipnir/navigation/ompl_planner.hpp"

#include <cmath>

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
  OmplPlannerOptions o;
  o.time_budget_s = 0.3;
  const auto obstacles = wall(6.0, -3.0, 3.0);
  Pose2D start;
  LocalPlan plan;
  for (int attempt = 0; attempt < 3 && plan.status != PlanStatus::kSolved; ++attempt) {
    plan = plan_local_path(start, {12.0, 0.0}, obstacles, {}, o);
  }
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

TEST(OmplPlanner, BitStarWithDubinsIsRefused) {
  OmplPlannerOptions o;
  o.planner = PlannerKind::kBitStar;
  EXPECT_THROW(o.validate(), core::InputError);
  o.state_space = CarCurves::kReedsShepp;
  EXPECT_NO_THROW(o.validate());
}

}  // namespace
}  // namespace sleipnir::navigation
