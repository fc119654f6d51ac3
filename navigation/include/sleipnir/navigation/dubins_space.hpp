#pragma once
// OMPL's Dubins state space with the shortest-path words solved in double precision.
//
// OMPL 1.5 (Debian 12) takes one square root of the LSR and RSL words in float (sqrtf) and then
// asserts that the path closes to 2e-6 turning radii. Across a planning window of several
// turning radii the float's rounding exceeds that, and the assertion aborts the process (seen
// under RRT* in the site-visit loop; OMPL 1.6 fixed it). This subclass solves the six words
// itself (Shkel and Lumelsky 2001, the same notation as OMPL) in double and hands the result to
// OMPL's own interpolation, so planners, validity checking and path types stay OMPL's.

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
