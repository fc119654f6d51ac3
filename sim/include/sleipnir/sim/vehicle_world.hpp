#pragma once
// The world side of the vehicle, stepped by whoever owns the clock: the plant (VehicleModel), its
// actuator ECU and the e-stop receiver on the vehicle's CAN bus, and the GPS receiver, each with
// the fault schedule's hooks. The site-visit trial steps it lock-step, the bench in real time, the
// drive loop's tests on a simulated clock; the stack meets it only through the bus's frames and
// the receiver's bytes, as it meets the vehicle.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "sleipnir/drivers/atv_protocol.hpp"
#include "sleipnir/drivers/memory_can_bus.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/sim/actuator_ecu.hpp"
#include "sleipnir/sim/faults.hpp"
#include "sleipnir/sim/gps_emulator.hpp"
#include "sleipnir/sim/vehicle_model.hpp"

namespace sleipnir::sim {

struct VehicleWorldOptions {
  double antenna_height_m = 1.6;  // the GPS antenna above the ground
  VehicleModelOptions vehicle;
  GpsEmulatorOptions gps;
  ActuatorEcuOptions ecu;
  FaultSchedule faults;  // its times on the clock given to step_inputs
};

/// The vehicle at the route's first waypoint, facing along the first segment, at rest.
VehicleState route_start(const navigation::Corridor& corridor);

class VehicleWorld {
 public:
  /// The ECU and the e-stop receiver attach to `bus`; the receiver's datum is the route's origin.
  VehicleWorld(const navigation::Corridor& corridor, drivers::MemoryCanNetwork& bus, const drivers::AtvProtocol& protocol,
               VehicleWorldOptions options);

  /// The inputs at bus time `t_s` (`fault_t_s` on the fault schedule's clock): the e-stop status
  /// when `estop_due`, the receiver's epoch and the ECU's cycle. Returns the bytes the receiver
  /// puts on its serial line now (none during a dropout).
  std::vector<std::uint8_t> step_inputs(double t_s, double fault_t_s, bool estop_due);
  /// Bytes the host wrote to the receiver (the driver's data requests).
  void receive_from_host(std::span<const std::uint8_t> bytes) { receiver_.receive_from_host(bytes); }
  /// The plant moves dt_s on what the actuators do; returns the distance driven (m).
  double step_plant(double dt_s);

  const VehicleState& state() const { return plant_.state(); }
  const ActuatorEcu& ecu() const { return ecu_; }
  const GpsEmulator& receiver() const { return receiver_; }
  const VehicleWorldOptions& options() const { return o_; }
  std::uint64_t estop_frames() const { return estop_frames_; }

 private:
  VehicleWorldOptions o_;
  drivers::MemoryCanNetwork& bus_;
  std::unique_ptr<drivers::MemoryCanNode> ecu_node_, estop_node_;
  ActuatorEcu ecu_;
  drivers::AtvCommandEncoder estop_encoder_;
  GpsEmulator receiver_;
  VehicleModel plant_;
  std::uint64_t estop_frames_ = 0;
};

}  // namespace sleipnir::sim
