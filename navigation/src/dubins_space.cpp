#include "sleipnir/navigation/dubins_space.hpp"

#include <cmath>
#include <limits>

namespace sleipnir::navigation {

namespace ob = ompl::base;

namespace {

using Path = ob::DubinsStateSpace::DubinsPath;
constexpr double kTwoPi = 2.0 * M_PI;
// A squared straight length this far below zero is a rounding of zero (a path with no straight part).
constexpr double kZero = -1e-7;

double mod2pi(double x) {
  double v = std::fmod(x, kTwoPi);
  if (v < 0.0) v += kTwoPi;
  // A value a rounding below a multiple of 2 pi is zero: a full circle is never part of a shortest path,
  // and a subpath (a segment of length 0) must not turn into one.
  if (v >= kTwoPi - 1e-8) v = 0.0;
  return v;
}

struct Word {
  bool ok = false;
  double t = 0.0, p = 0.0, q = 0.0;
};

// The six words for a start at the origin heading alpha and a goal at (d, 0) heading beta (all in
// turning radii). The indices follow OMPL's dubinsPathType table: LSL, RSR, RSL, LSR, RLR, LRL.
Word word(int k, double d, double alpha, double beta) {
  const double ca = std::cos(alpha), sa = std::sin(alpha), cb = std::cos(beta), sb = std::sin(beta);
  const double cab = ca * cb + sa * sb;  // cos(alpha - beta)
  Word w;
  switch (k) {
    case 0: {  // LSL
      const double tmp = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb);
      if (tmp < kZero) return w;
      const double theta = std::atan2(cb - ca, d + sa - sb);
      w = {true, mod2pi(theta - alpha), std::sqrt(std::max(0.0, tmp)), mod2pi(beta - theta)};
      break;
    }
    case 1: {  // RSR
      const double tmp = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa);
      if (tmp < kZero) return w;
      const double theta = std::atan2(ca - cb, d - sa + sb);
      w = {true, mod2pi(alpha - theta), std::sqrt(std::max(0.0, tmp)), mod2pi(theta - beta)};
      break;
    }
    case 2: {  // RSL
      const double tmp = d * d - 2.0 + 2.0 * cab - 2.0 * d * (sa + sb);
      if (tmp < kZero) return w;
      const double p = std::sqrt(std::max(0.0, tmp));
      const double theta = std::atan2(ca + cb, d - sa - sb) - std::atan2(2.0, p);
      w = {true, mod2pi(alpha - theta), p, mod2pi(beta - theta)};
      break;
    }
    case 3: {  // LSR
      const double tmp = d * d - 2.0 + 2.0 * cab + 2.0 * d * (sa + sb);
      if (tmp < kZero) return w;
      const double p = std::sqrt(std::max(0.0, tmp));
      const double theta = std::atan2(-ca - cb, d + sa + sb) - std::atan2(-2.0, p);
      w = {true, mod2pi(theta - alpha), p, mod2pi(theta - beta)};
      break;
    }
    case 4: {  // RLR
      const double tmp = 0.125 * (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb));
      if (std::abs(tmp) >= 1.0) return w;
      const double p = kTwoPi - std::acos(tmp);
      const double theta = std::atan2(ca - cb, d - sa + sb);
      const double t = mod2pi(alpha - theta + 0.5 * p);
      w = {true, t, p, mod2pi(alpha - beta - t + p)};
      break;
    }
    case 5: {  // LRL
      const double tmp = 0.125 * (6.0 - d * d + 2.0 * cab + 2.0 * d * (sb - sa));
      if (std::abs(tmp) >= 1.0) return w;
      const double p = kTwoPi - std::acos(tmp);
      const double theta = std::atan2(cb - ca, d + sa - sb);
      const double t = mod2pi(theta - alpha + 0.5 * p);
      w = {true, t, p, mod2pi(beta - alpha - t + p)};
      break;
    }
  }
  return w;
}

}  // namespace

ob::DubinsStateSpace::DubinsPath ExactDubinsStateSpace::shortest(const ob::State* a, const ob::State* b) const {
  const auto* s1 = a->as<StateType>();
  const auto* s2 = b->as<StateType>();
  const double dx = s2->getX() - s1->getX(), dy = s2->getY() - s1->getY();
  const double d = std::hypot(dx, dy) / rho_;
  const double th = std::atan2(dy, dx);
  const double alpha = mod2pi(s1->getYaw() - th), beta = mod2pi(s2->getYaw() - th);
  if (d < 1e-9 && std::min(mod2pi(alpha - beta), mod2pi(beta - alpha)) < 1e-9) return Path(dubinsPathType[0], 0.0, 0.0, 0.0);
  Path best(dubinsPathType[0], 0.0, std::numeric_limits<double>::max(), 0.0);
  double best_length = std::numeric_limits<double>::max();
  for (int k = 0; k < 6; ++k) {
    const Word w = word(k, d, alpha, beta);
    if (!w.ok) continue;
    const double length = w.t + w.p + w.q;
    if (length < best_length) {
      best_length = length;
      best = Path(dubinsPathType[k], w.t, w.p, w.q);
    }
  }
  return best;
}

double ExactDubinsStateSpace::distance(const ob::State* a, const ob::State* b) const {
  return rho_ * shortest(a, b).length();
}

void ExactDubinsStateSpace::interpolate(const ob::State* from, const ob::State* to, double t, ob::State* state) const {
  bool first = true;
  DubinsPath path;
  interpolate(from, to, t, first, path, state);
}

void ExactDubinsStateSpace::interpolate(const ob::State* from, const ob::State* to, double t, bool& first_time,
                                        DubinsPath& path, ob::State* state) const {
  if (first_time) {
    if (t >= 1.0) {
      if (to != state) copyState(state, to);
      return;
    }
    if (t <= 0.0) {
      if (from != state) copyState(state, from);
      return;
    }
    path = shortest(from, to);
    first_time = false;
  }
  DubinsStateSpace::interpolate(from, path, t, state);
}

}  // namespace sleipnir::navigation
