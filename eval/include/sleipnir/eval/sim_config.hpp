#pragma once
// The simulator's configuration: the vehicle's sections (vehicle/vehicle_config.hpp) and the
// `sim` section, in one root table; config/sleipnir.yaml is its defaults (`sleipnir config --yaml`).
//
//   sim.{vehicle, trial, site_visit, gps_emulator, actuator_ecu, camera, world, table2, bench, faults}

#include <string>

#include "sleipnir/core/params.hpp"
#include "sleipnir/eval/route_trial.hpp"
#include "sleipnir/eval/site_visit.hpp"
#include "sleipnir/eval/table2.hpp"
#include "sleipnir/sim/bench.hpp"
#include "sleipnir/vehicle/vehicle_config.hpp"

namespace sleipnir::eval {

/// The receiver trials run with by default: StarFire-class (sim::gps_receiver_preset("starfire")).
sim::GpsEmulatorOptions trial_receiver();
/// The ECU trials run with by default: the steering linkage's delay and backlash and the
/// wheel-speed sensors' noise, resolution and slip as on the ATV.
sim::ActuatorEcuOptions trial_ecu();

struct SimConfig {
  vehicle::VehicleConfig vehicle;  // its sections sit at the top level
  struct Sim {
    sim::VehicleModelOptions vehicle;
    RouteTrialOptions trial;
    SiteVisitOptions site_visit;
    sim::GpsEmulatorOptions gps_emulator = trial_receiver();
    sim::ActuatorEcuOptions actuator_ecu = trial_ecu();
    sim::StereoCameraOptions camera;
    sim::WorldOptions world;
    Table2Options table2;
    sim::BenchOptions bench;
    sim::FaultSchedule faults;
  } sim;

  static const core::ParamTable<SimConfig>& params();

  /// The site-visit trial's options with the vehicle model, receiver, ECU, camera, world, faults
  /// and the autopilot (lock-step is applied by the trial) in place.
  SiteVisitOptions site_visit() const;
  /// The bench's options with the vehicle model, receiver, ECU, antenna and faults in place.
  sim::BenchOptions bench() const;
};

/// The whole of `file`: the vehicle's sections and the simulator's; an unknown key or section is
/// refused with the file and line.
SimConfig sim_config(const core::ConfigFile& file);

}  // namespace sleipnir::eval
