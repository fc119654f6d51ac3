#pragma once
// OMPL's Dubins state space with the shortest-path words solved without OMPL's snapping of angles.
//
// OMPL 1.5.2 (Debian 12; its DubinsStateSpace.cpp is the same in 1.6.0) computes in double, but its
// mod2pi() sets any angle less than 0.5e-6 rad below 2 pi to 0, and each word then asserts that
// its path closes on the goal to 2e-6 turning radii. When a word's first or last arc is such an
// angle (a path that leaves or arrives almost straight: the arc is a tiny turn the other way,
// -0.5e-6 to -1e-7 rad, which mod2pi first wraps to just below 2 pi), the snapped path misses the
// goal by its straight length times the snapped angle; past about 4 turning radii of straight
// line that exceeds the tolerance and the assertion aborts the process. States 8 turning radii
// apart are enough: the planner's 32 m window at the default 4 m radius spans 8 to 11
// (tests/navigation/dubins_space_test.cpp reproduces the abort in a death test). This subclass
// solves the six words itself (Shkel and Lumelsky 2001, the same notation as OMPL) with no
// assertion and a snap only within 1e-8 rad of 2 pi, where a tiny turn is the exact answer:
// the path closes on the goal to rounding. It hands the result to OMPL's own interpolation, so
// planners, validity checking and path types stay OMPL's.
#include <ompl/base/spaces/DubinsStateSpace.h>

namespace sleipnir::navigation {

class ExactDubinsStateSpace : public ompl::base::DubinsStateSpace {
 public:
  explicit ExactDubinsStateSpace(double turning_radius_m) : DubinsStateSpace(turning_radius_m, false) {}

  double distance(const ompl::base::State* a, const ompl::base::State* b) const override;
  void interpolate(const ompl::base::State* from, const ompl::base::State* to, double t,
                   ompl::base::State* state) const override;
  void interpolate(const ompl::base::State* from, const ompl::base::State* to, double t, bool& first_time,
                   DubinsPath& path, ompl::base::State* state) const override;

  /// The shortest forward path from a to b (lengths in turning radii).
  DubinsPath shortest(const ompl::base::State* a, const ompl::base::State* b) const;
  /// The pose a fraction t in [0, 1] along `path` from `from`.
  void along(const ompl::base::State* from, const DubinsPath& path, double t, ompl::base::State* state) const {
    DubinsStateSpace::interpolate(from, path, t, state);
  }
};

}  // namespace sleipnir::navigation
