#include "sleipnir/sim/vehicle_world.hpp"

#include <cmath>

#include "sleipnir/sim/fault_injection.hpp"

namespace sleipnir::sim {

VehicleState route_start(const navigation::Corridor& corridor) {
  VehicleState s;
  s.east_m = corridor.waypoint_enu(0).x();
  s.north_m = corridor.waypoint_enu(0).y();
  s.yaw_rad = corridor.heading_at_station_rad(0.0);
  return s;
}

VehicleWorld::VehicleWorld(const navigation::Corridor& corridor, drivers::MemoryCanNetwork& bus,
                           const drivers::AtvProtocol& protocol, VehicleWorldOptions options)
    : o_(std::move(options)),
      bus_(bus),
      ecu_node_(bus.attach("ecu")),
      estop_node_(bus.attach("estop")),
      ecu_(protocol, *ecu_node_, o_.ecu),
      estop_encoder_(protocol),
      receiver_(corridor.to_geodetic(Eigen::Vector2d::Zero()), o_.gps),
      plant_(o_.vehicle, route_start(corridor)) {
  schedule_receiver_faults(o_.faults, receiver_);  // faults hook: the receiver's no-fix spells
}

std::vector<std::uint8_t> VehicleWorld::step_inputs(double t_s, double fault_t_s, bool estop_due) {
  const auto& x = plant_.state();
  const double t = fault_t_s;
  if (estop_due) {
    drivers::CanFrame f;
    if (estop_encoder_.encode(drivers::EstopStatus{o_.faults.estop_at(t)}, f)) {  // faults hook: the e-stop
      estop_node_->send(f);
      ++estop_frames_;
    }
  }
  GpsTruth truth{x.east_m, x.north_m, o_.antenna_height_m, x.speed_mps * std::cos(x.yaw_rad),
                 x.speed_mps * std::sin(x.yaw_rad), 0.0};
  truth.north_m += o_.faults.gps_offset_north_m(t);  // faults hook: a position jump
  auto bytes = receiver_.step(t, truth);
  if (o_.faults.gps_dropped(t)) bytes.clear();  // faults hook: a dropout
  ecu_.set_wheel_speeds({x.speed_mps, x.speed_mps, x.speed_mps, x.speed_mps});
  bus_.impair(o_.faults.can_at(t));                    // faults hook: CAN loss or delay
  ecu_.set_internal_fault(o_.faults.ecu_fault_at(t));  // faults hook: an ECU fault
  ecu_.step(t_s);
  return bytes;
}

double VehicleWorld::step_plant(double dt_s) {
  const auto& m = ecu_.measured();
  const double east0 = plant_.state().east_m, north0 = plant_.state().north_m;
  plant_.step_applied(m.steering_angle_rad, m.throttle, m.brake, dt_s);
  return std::hypot(plant_.state().east_m - east0, plant_.state().north_m - north0);
}

}  // namespace sleipnir::sim
