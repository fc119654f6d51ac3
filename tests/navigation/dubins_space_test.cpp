#include "sleipnir/navigation/dubins_space.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <ompl/base/ScopedState.h>

#include "sleipnir/core/units.hpp"

namespace sleipnir::navigation {
namespace {

namespace ob = ompl::base;

struct Pair {
  ob::ScopedState<ob::SE2StateSpace> a, b;
  explicit Pair(const ob::StateSpacePtr& space) : a(space), b(space) {}
};

// Random start and goal poses in a square of the given half-side (metres).
void draw(std::mt19937& rng, double half_side, Pair& p) {
  std::uniform_real_distribution<double> xy(-half_side, half_side), yaw(-M_PI, M_PI);
  p.a->setXY(xy(rng), xy(rng));
  p.a->setYaw(yaw(rng));
  p.b->setXY(xy(rng), xy(rng));
  p.b->setYaw(yaw(rng));
}

TEST(ExactDubins, AgreesWithOmplWhereOmplIsSafe) {
  // Within a few turning radii OMPL's snapped angles (see dubins_space.hpp) stay within its own
  // assertion: there the two must find the same shortest length.
  auto exact = std::make_shared<ExactDubinsStateSpace>(4.0);
  auto ompl = std::make_shared<ob::DubinsStateSpace>(4.0);
  std::mt19937 rng(7);
  Pair p(exact);
  for (int i = 0; i < 2000; ++i) {
    draw(rng, 4.0, p);
    EXPECT_NEAR(exact->distance(p.a.get(), p.b.get()), ompl->distance(p.a.get(), p.b.get()), 1e-6) << i;
  }
}

TEST(ExactDubins, PathsCloseOnTheGoalAcrossAWideWindow) {
  // Up to 25 turning radii apart, where OMPL 1.5's own space can abort (8 radii are enough, see the
  // death test below): the interpolated end is the
  // goal pose, the midpoint splits the length, and no path is shorter than the straight line.
  auto space = std::make_shared<ExactDubinsStateSpace>(2.0);
  std::mt19937 rng(11);
  Pair p(space);
  ob::ScopedState<ob::SE2StateSpace> end(space), mid(space);
  for (int i = 0; i < 5000; ++i) {
    draw(rng, 35.0, p);
    const auto path = space->shortest(p.a.get(), p.b.get());
    ASSERT_LT(path.length(), 1e6) << "no word found, pair " << i;
    space->along(p.a.get(), path, 1.0, end.get());
    ASSERT_NEAR(end->getX(), p.b->getX(), 1e-6) << i;
    ASSERT_NEAR(end->getY(), p.b->getY(), 1e-6) << i;
    ASSERT_NEAR(core::wrap_angle_rad(end->getYaw() - p.b->getYaw()), 0.0, 1e-6) << i;
    const double straight = std::hypot(p.b->getX() - p.a->getX(), p.b->getY() - p.a->getY());
    const double length = space->distance(p.a.get(), p.b.get());
    ASSERT_GE(length, straight - 1e-9) << i;
    space->interpolate(p.a.get(), p.b.get(), 0.5, mid.get());
    EXPECT_NEAR(space->distance(p.a.get(), mid.get()), 0.5 * length, 1e-5 * length + 1e-9) << i;
  }
}

TEST(ExactDubinsDeathTest, OmplAbortsWhereAnAngleJustBelowTwoPiIsSnappedOursCloses) {
  // The planner's defaults: a 4 m turning radius in a 32 m window. From one edge of the window to
  // the other (8 turning radii), leaving 0.129 rad right of the line to the goal: the shortest
  // path's first arc is a left turn of 3e-7 rad. OMPL 1.5.2's RSL word wraps that to 2 pi - 3e-7,
  // snaps it to 0, and its assertion that the path closes to 2e-6 turning radii fails (the
  // straight part, 6.9 radii, times the snapped 3e-7 rad). Found by bisecting the heading at the
  // goal for a word angle of -3e-7 rad; the bits are in the test.
  const double radius_m = 4.0;
  auto exact = std::make_shared<ExactDubinsStateSpace>(radius_m);
  auto library = std::make_shared<ob::DubinsStateSpace>(radius_m);
  Pair p(exact);
  p.a->setXY(-16.0, 0.0);
  p.a->setYaw(6.1540344195676573);
  p.b->setXY(16.0, 0.0);
  p.b->setYaw(1.4719852014562416);
  EXPECT_DEATH(library->distance(p.a.get(), p.b.get()), "DUBINS_EPS")
      << "OMPL's own space no longer aborts here: dubins_space.hpp's reason is out of date";

  // Ours: the exact word (LSL with a first arc of 3e-7 rad), closing on the goal to rounding.
  const auto path = exact->shortest(p.a.get(), p.b.get());
  EXPECT_EQ(path.type_, ob::DubinsStateSpace::dubinsPathType[0]) << "LSL";
  EXPECT_NEAR(path.length_[0], 3e-7, 1e-9);
  ob::ScopedState<ob::SE2StateSpace> end(exact);
  exact->along(p.a.get(), path, 1.0, end.get());
  EXPECT_NEAR(end->getX(), 16.0, 1e-9);
  EXPECT_NEAR(end->getY(), 0.0, 1e-9);
  EXPECT_NEAR(core::wrap_angle_rad(end->getYaw() - p.b->getYaw()), 0.0, 1e-9);
  EXPECT_NEAR(exact->distance(p.a.get(), p.b.get()), radius_m * path.length(), 1e-12);
}

TEST(ExactDubins, StraightAheadIsTheStraightLine) {
  auto space = std::make_shared<ExactDubinsStateSpace>(3.0);
  ob::ScopedState<ob::SE2StateSpace> a(space), b(space);
  a->setXY(1.0, 2.0);
  a->setYaw(0.3);
  b->setXY(1.0 + 50.0 * std::cos(0.3), 2.0 + 50.0 * std::sin(0.3));
  b->setYaw(0.3);
  EXPECT_NEAR(space->distance(a.get(), b.get()), 50.0, 1e-9);
  EXPECT_NEAR(space->distance(a.get(), a.get()), 0.0, 1e-12);
}

}  // namespace
}  // namespace sleipnir::navigation
