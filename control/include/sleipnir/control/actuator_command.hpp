#pragma once
// What control asks of the ATV's actuators each cycle (sent over CAN per config/atv.dbc).

namespace sleipnir::control {

struct ActuatorCommand {
  double t_s = 0.0;
  double steering_angle_rad = 0.0;  // front wheel angle, positive turns left
  double throttle = 0.0;            // 0 (closed) to 1 (full)
  double brake = 0.0;               // 0 (released) to 1 (full)
};

}  // namespace sleipnir::control
