#include "sleipnir/control/speed_controller.hpp"

#include <algorithm>

#include <gtest/gtest.h>

namespace sleipnir::control {
namespace {

// A point mass with throttle and brake authority, enough to close the loop.
struct Mass {
  double v = 0.0;
  void step(const LongitudinalCommand& c, double dt) {
    v = std::max(0.0, v + (2.5 * c.throttle - 5.0 * c.brake - 0.15) * dt);
  }
};

TEST(SpeedController, TracksTargetWithinAccelerationLimits) {
  SpeedControllerOptions o;
  SpeedController ctl(o);
  Mass m;
  const double dt = 0.05;
  double prev_ref = 0.0;
  for (int i = 0; i < 400; ++i) {
    const auto c = ctl.update(5.0, m.v, dt);
    ASSERT_FALSE(c.throttle > 0.0 && c.brake > 0.0) << "throttle and brake together at step " << i;
    ASSERT_LE(c.reference_mps - prev_ref, o.max_accel_mps2 * dt + 1e-12);
    prev_ref = c.reference_mps;
    m.step(c, dt);
  }
  EXPECT_NEAR(m.v, 5.0, 0.05);
  // Then a stop: brakes, reaches zero, holds the brake.
  for (int i = 0; i < 200; ++i) m.step(ctl.update(0.0, m.v, dt), dt);
  EXPECT_DOUBLE_EQ(m.v, 0.0);
  const auto hold = ctl.update(0.0, 0.0, dt);
  EXPECT_GE(hold.brake, o.hold_brake);
  EXPECT_DOUBLE_EQ(hold.throttle, 0.0);
}

TEST(SpeedController, OvershootIsSmall) {
  SpeedController ctl;
  Mass m;
  double vmax = 0.0;
  for (int i = 0; i < 600; ++i) {
    m.step(ctl.update(8.0, m.v, 0.05), 0.05);
    vmax = std::max(vmax, m.v);
  }
  EXPECT_LT(vmax, 8.0 * 1.03);
}

}  // namespace
}  // namespace sleipnir::control
