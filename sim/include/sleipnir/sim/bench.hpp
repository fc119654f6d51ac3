#pragma once
// The emulated vehicle on a bench, in real time: what `sleipnir drive` talks to before it is
// trusted with the ATV. Two pseudo-terminals stand in for the vehicle's wires:
//   - the GPS receiver's serial line: sim::GpsEmulator writes its epochs to the pty and takes
//     the driver's data requests from it (drive opens gps_device(), section gps.serial);
//   - a USB-CAN adapter speaking slcan (sim::SlcanAdapterEmulator) on the vehicle's bus, an
//     in-memory CAN bus with the actuator ECU (sim::ActuatorEcu) and the e-stop receiver
//     (drive opens can_spec(), section can.bus).
// The ECU's measured actuator positions drive sim::VehicleModel; the truth is related to the
// route's corridor as the vehicle goes. The same fault hooks as the lock-step site visit
// (sim/faults.hpp) make drills: an e-stop PAUSE, a GPS dropout, lost CAN frames, an ECU fault.
//
//   core::SteadyClock clock;
//   sim::Bench bench(corridor, clock, config.section<sim::BenchOptions>("sim.bench") + nested);
//   // drive --config with gps.serial.device = bench.gps_device(), can.bus = bench.can_spec()
//   while (!bench.finished()) { bench.step(); sleep 1 ms; }
//
// step() advances the world to the clock's now in physics_dt_s substeps; it never blocks.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sleipnir/core/clock.hpp"
#include "sleipnir/core/params.hpp"
#include "sleipnir/drivers/atv_protocol.hpp"
#include "sleipnir/drivers/memory_can_bus.hpp"
#include "sleipnir/drivers/pseudo_terminal.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/sim/actuator_ecu.hpp"
#include "sleipnir/sim/faults.hpp"
#include "sleipnir/sim/gps_emulator.hpp"
#include "sleipnir/sim/slcan_adapter.hpp"
#include "sleipnir/sim/track_sample.hpp"
#include "sleipnir/sim/vehicle_model.hpp"
#include "sleipnir/sim/vehicle_world.hpp"

namespace sleipnir::sim {

struct BenchOptions {
  // own parameters (section sim.bench)
  double physics_dt_s = 0.005;
  double estop_period_s = 0.1;
  int gps_baud = 115200;
  int can_bitrate_bps = 500000;
  double max_lag_s = 0.5;
  double end_tolerance_m = 3.0;
  double standing_speed_mps = 0.05;
  double track_period_s = 0.1;
  // from their own sections / the command line
  double antenna_height_m = 1.6;   // sim.site_visit.antenna_height_m
  VehicleModelOptions vehicle;     // sim.vehicle
  GpsEmulatorOptions gps;          // sim.gps_emulator
  ActuatorEcuOptions ecu;          // sim.actuator_ecu
  FaultSchedule faults;            // sim.faults or --faults; times from the bench's start

  static const core::ParamTable<BenchOptions>& params();
};

struct BenchCounters {
  std::uint64_t substeps = 0;
  std::uint64_t lag_skips = 0;          // times the world skipped ahead of a stalled loop
  std::uint64_t gps_bytes_sent = 0;
  std::uint64_t gps_bytes_unread = 0;   // dropped: nobody read the GPS line and the pty was full
  std::uint64_t gps_host_bytes = 0;     // bytes the driver wrote to the receiver
  // The longest time between two step() calls: how long a frame the ECU sent can have waited in
  // the emulated adapter before it went out on the pty (the bench's share of the CAN latency).
  double max_step_gap_s = 0.0;
};

class Bench {
 public:
  /// Starts at waypoint 0 facing along the first segment, at rest, at the clock's now.
  /// Throws std::runtime_error when no pty can be had, core::InputError for bad options.
  Bench(const navigation::Corridor& corridor, const core::Clock& clock, BenchOptions options = {});
  ~Bench();
  Bench(const Bench&) = delete;
  Bench& operator=(const Bench&) = delete;

  /// Pumps both lines and advances the world to the clock's now. Never blocks or throws.
  void step();

  /// The GPS receiver's serial device, for drive's gps.serial.device ("/dev/pts/5").
  const std::string& gps_device() const;
  /// The CAN bus string for drive's can.bus ("slcan:/dev/pts/6@500000").
  std::string can_spec() const;
  /// The YAML configuration that points `sleipnir drive` at this bench.
  std::string drive_config_yaml() const;

  /// Seconds of world time since the bench started.
  double time_s() const { return world_s_ - start_s_; }
  /// The clock's time when the bench started (its faults' time 0).
  double start_s() const { return start_s_; }
  const VehicleState& state() const { return world_.state(); }
  double distance_m() const { return distance_m_; }
  /// The truth's relation to the corridor (searched near the last station).
  const navigation::CorridorQuery& corridor_query() const { return query_; }
  drivers::EcuMode ecu_mode() const { return world_.ecu().mode(); }
  const ActuatorEcu& ecu() const { return world_.ecu(); }
  const SlcanAdapterEmulator& adapter() const { return adapter_; }
  const GpsEmulator& receiver() const { return world_.receiver(); }
  const BenchCounters& counters() const { return counters_; }
  /// The truth every track_period_s, unless keep_track(false) (a long soak keeps none).
  const std::vector<TrackSample>& track() const { return track_; }
  void keep_track(bool keep) { keep_track_ = keep; }
  const navigation::Corridor& corridor() const { return corridor_; }

  /// Within end_tolerance_m of the route's end and standing.
  bool at_end() const;
  /// How long the vehicle has stood at the end (0 when it is not there).
  double standing_at_end_s() const;

  /// distance_m, time_s, station_m, route_length_m, reached_end, corridor relation, ECU mode
  /// and faults, GPS epochs, CAN frames each way, faults injected with the true speed at each
  /// onset, the longest gap between steps.
  nlohmann::json summary() const;

 private:
  void substep(double t_s, double dt_s);
  void pump_gps_host();

  const navigation::Corridor& corridor_;
  const core::Clock& clock_;
  BenchOptions o_;
  drivers::AtvProtocol protocol_;
  drivers::PseudoTerminal gps_pty_, can_pty_;
  drivers::MemoryCanNetwork bus_;
  std::unique_ptr<drivers::MemoryCanNode> adapter_node_;
  SlcanAdapterEmulator adapter_;
  VehicleWorld world_;

  double start_s_ = 0.0, world_s_ = 0.0, last_step_s_ = -1.0;
  std::vector<double> speed_at_fault_mps_;  // the truth's speed at each scheduled fault's onset (NaN: not yet)
  double next_estop_s_ = 0.0, next_track_s_ = 0.0;
  double distance_m_ = 0.0;
  navigation::CorridorQuery query_;
  double max_abs_lateral_offset_m_ = 0.0;
  double min_boundary_distance_m_;
  int corridor_exits_ = 0;
  bool was_inside_ = true;
  double standing_at_end_since_s_ = -1.0;
  BenchCounters counters_;
  std::vector<TrackSample> track_;
  bool keep_track_ = true;
};

}  // namespace sleipnir::sim
