#include "sleipnir/sim/vehicle_model.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace sleipnir::sim {
namespace {

TEST(VehicleModel, ConstantSteeringDrivesACircleOfTheBicycleRadius) {
  VehicleModelOptions o;
  VehicleState s0;
  s0.speed_mps = 3.0;
  s0.steering_angle_rad = 0.3;
  VehicleModel m(o, s0);
  control::ActuatorCommand c;
  c.steering_angle_rad = 0.3;
  c.throttle = 0.0;
  // Hold speed by hand (no drive/resistance question here): reset speed each step.
  const double R = o.wheelbase_m / std::tan(0.3);
  for (int i = 0; i < 2000; ++i) {
    m.step(c, 0.005);
    auto s = m.state();
    s.speed_mps = 3.0;
    m.set_state(s);
  }
  // Centre of the circle is R to the left of the start (start heading east at the origin).
  const double r = std::hypot(m.state().east_m, m.state().north_m - R);
  EXPECT_NEAR(r, R, 0.01);
  EXPECT_NEAR(m.state().yaw_rate_radps, 3.0 / R, 1e-3);
}

TEST(VehicleModel, SteeringRateAndAngleAreLimited) {
  VehicleModelOptions o;
  VehicleModel m(o);
  control::ActuatorCommand c;
  c.steering_angle_rad = 2.0;
  m.step(c, 0.1);
  EXPECT_NEAR(m.state().steering_angle_rad, o.steering_rate_radps * 0.1, 1e-12);
  for (int i = 0; i < 100; ++i) m.step(c, 0.1);
  EXPECT_DOUBLE_EQ(m.state().steering_angle_rad, o.max_steering_angle_rad);
}

TEST(VehicleModel, FullThrottleApproachesButNeverExceedsTopSpeedAndBrakeStops) {
  VehicleModelOptions o;
  VehicleModel m(o);
  control::ActuatorCommand c;
  c.throttle = 1.0;
  for (int i = 0; i < 20000; ++i) m.step(c, 0.01);
  EXPECT_LT(m.state().speed_mps, o.top_speed_mps);
  EXPECT_GT(m.state().speed_mps, 0.6 * o.top_speed_mps);
  c.throttle = 0.0;
  c.brake = 1.0;
  const double v0 = m.state().speed_mps;
  double t = 0;
  while (m.state().speed_mps > 0.0 && t < 60) {
    m.step(c, 0.01);
    t += 0.01;
  }
  EXPECT_DOUBLE_EQ(m.state().speed_mps, 0.0);
  EXPECT_LT(t, v0 / o.max_brake_decel_mps2 + 1.0);  // brake lag adds a little
  m.step(c, 0.01);
  EXPECT_DOUBLE_EQ(m.state().speed_mps, 0.0);  // no creeping backwards
}

TEST(VehicleModel, ThrottleLagIsFirstOrder) {
  VehicleModelOptions o;
  VehicleModel m(o);
  control::ActuatorCommand c;
  c.throttle = 1.0;
  double t = 0;
  while (t < o.throttle_time_constant_s - 1e-9) {
    m.step(c, 0.001);
    t += 0.001;
  }
  EXPECT_NEAR(m.state().throttle, 1.0 - std::exp(-1.0), 0.01);
}

}  // namespace
}  // namespace sleipnir::sim
