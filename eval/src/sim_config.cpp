#include "sleipnir/eval/sim_config.hpp"

namespace sleipnir::eval {

sim::GpsEmulatorOptions trial_receiver() { return sim::gps_receiver_preset("starfire", {}, "trial_receiver"); }

sim::ActuatorEcuOptions trial_ecu() {
  sim::ActuatorEcuOptions o;
  o.steering_delay_s = 0.04;        // the ECU's 100 Hz loop and the motor drive
  o.steering_backlash_rad = 0.01;   // about 0.6 degree of play at the wheels
  o.wheel_speed_noise_mps = 0.03;
  o.wheel_speed_resolution_mps = 0.02;
  o.wheel_slip_at_full_throttle = 0.05;  // on dirt
  o.wheel_slip_at_full_brake = 0.10;
  return o;
}

const core::ParamTable<SimConfig>& SimConfig::params() {
  static const auto sim_table = [] {
    using O = SimConfig::Sim;
    return core::ParamTable<O>()
        .nest(SLEIPNIR_PARAM(vehicle))
        .nest(SLEIPNIR_PARAM(trial))
        .nest(SLEIPNIR_PARAM(site_visit))
        .nest(SLEIPNIR_PARAM(gps_emulator))
        .nest(SLEIPNIR_PARAM(actuator_ecu))
        .nest(SLEIPNIR_PARAM(camera))
        .nest(SLEIPNIR_PARAM(world))
        .nest(SLEIPNIR_PARAM(table2))
        .nest(SLEIPNIR_PARAM(bench))
        .add_node<sim::FaultSchedule>(SLEIPNIR_PARAM(faults),
                                      "injected faults, each TYPE@AT[+DURATION][:VALUE] (sim/faults.hpp); --faults replaces them",
                                      [](const YAML::Node& node, const std::string& source) {
                                        return sim::FaultSchedule::from_yaml(node, source);
                                      });
  }();
  using O = SimConfig;
  static const auto t = core::ParamTable<O>().include(&O::vehicle).nest(SLEIPNIR_PARAM(sim), &sim_table);
  return t;
}

SiteVisitOptions SimConfig::site_visit() const {
  auto s = sim.site_visit;
  s.vehicle = sim.vehicle;
  s.gps = sim.gps_emulator;
  s.ecu = sim.actuator_ecu;
  s.camera = sim.camera;
  s.world = sim.world;
  s.faults = sim.faults;
  s.autopilot = vehicle.autopilot();
  return s;
}

sim::BenchOptions SimConfig::bench() const {
  auto b = sim.bench;
  b.antenna_height_m = sim.site_visit.antenna_height_m;
  b.vehicle = sim.vehicle;
  b.gps = sim.gps_emulator;
  b.ecu = sim.actuator_ecu;
  b.faults = sim.faults;
  return b;
}

SimConfig sim_config(const core::ConfigFile& file) { return file.read(SimConfig::params()); }

}  // namespace sleipnir::eval
