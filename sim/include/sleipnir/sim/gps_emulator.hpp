#pragma once
// The simulator's GPS receiver: it turns the simulated truth into the bytes a real receiver
// would send, NCT 0xB1 PVT frames (Navcom) or NMEA GGA + RMC + VTG, at 5 to 20 Hz, with
// configurable errors (a wandering position bias, jitter, multipath jumps; gps_receiver_preset gives
// the classes trials use) and faults (dropped epochs, no-fix spells, corrupted bytes). The stack reads
// those bytes through its ordinary driver, so the simulator exercises the same decoding path
// as the vehicle. Call step() once per simulation step and push what it returns into the
// stream the driver reads (a MemoryStream in lock-step, a PseudoTerminal in real time):
//
//   sim::GpsEmulator gps(origin, config.section<sim::GpsEmulatorOptions>("sim.gps_emulator"));
//   drivers::MemoryStream wire;
//   drivers::GpsReceiver receiver(wire, clock, config.section<drivers::GpsDecoderOptions>("gps.decoder"));
//   navigation::GpsLocalization localization(origin, config.section<...>("navigation.gps_localization"));
//   each step at time t:
//     gps.receive_from_host(wire.take_written());               // the driver's data requests
//     wire.push(gps.step(t, sim::GpsTruth::planar(x, y, yaw, v)));
//     receiver.poll(0.0, fixes);
//     for (const auto& f : fixes) localization.add_fix(f.fix, f.received_s);
//     localization.add_odometry(t, wheel_speed_mps, steering_angle_rad);

#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "sleipnir/core/params.hpp"
#include "sleipnir/drivers/navcom.hpp"
#include "sleipnir/navigation/corridor.hpp"

namespace sleipnir::sim {

struct GpsEmulatorOptions {
  std::string protocol = "navcom";
  double rate_hz = 10.0;
  double position_noise_m = 0.0;
  double position_noise_correlation_s = 0.0;
  double position_jitter_m = 0.0;
  double height_noise_m = 0.0;
  double velocity_noise_mps = 0.0;
  double multipath_probability_per_s = 0.0;
  double multipath_jump_m = 0.0;
  double multipath_duration_s = 3.0;
  double dropout_probability = 0.0;
  double no_fix_probability_per_s = 0.0;
  double no_fix_duration_s = 2.0;
  double corrupt_byte_probability = 0.0;
  double start_utc_s = 1750000000.0;
  double geoid_separation_m = -30.0;
  double hdop = 0.9;
  int satellites = 10;
  bool differential = true;
  int seed = 1;
  drivers::NavcomOptions navcom;

  static const core::ParamTable<GpsEmulatorOptions>& params() {
    using O = GpsEmulatorOptions;
    static const auto t =
        core::ParamTable<O>()
            .add(SLEIPNIR_PARAM(protocol), "what the emulated receiver speaks", {"navcom", "nmea"})
            .add(SLEIPNIR_PARAM(rate_hz), "Hz", 5.0, 20.0, "epochs per second")
            .add(SLEIPNIR_PARAM(position_noise_m), "m", 0.0, 100.0,
                 "1-sigma horizontal position error per axis (a wandering bias when position_noise_correlation_s > 0)")
            .add(SLEIPNIR_PARAM(position_noise_correlation_s), "s", 0.0, 3600.0,
                 "time constant of the position error (first-order Gauss-Markov); 0: independent per epoch")
            .add(SLEIPNIR_PARAM(position_jitter_m), "m", 0.0, 100.0, "1-sigma independent per-epoch noise per axis, on top")
            .add(SLEIPNIR_PARAM(height_noise_m), "m", 0.0, 100.0, "1-sigma vertical noise")
            .add(SLEIPNIR_PARAM(velocity_noise_mps), "m/s", 0.0, 10.0, "1-sigma noise per velocity component")
            .add(SLEIPNIR_PARAM(multipath_probability_per_s), "1/s", 0.0, 10.0,
                 "rate at which multipath jumps begin (a reflected signal pulls the solution aside)")
            .add(SLEIPNIR_PARAM(multipath_jump_m), "m", 0.0, 100.0,
                 "size of a multipath jump, in a random horizontal direction (uniform in 0.5 to 1 times this)")
            .add(SLEIPNIR_PARAM(multipath_duration_s), "s", 0.0, 600.0, "how long a multipath jump lasts")
            .add(SLEIPNIR_PARAM(dropout_probability), "", 0.0, 1.0, "probability an epoch is not sent")
            .add(SLEIPNIR_PARAM(no_fix_probability_per_s), "1/s", 0.0, 10.0,
                 "rate at which no-fix spells begin")
            .add(SLEIPNIR_PARAM(no_fix_duration_s), "s", 0.0, 600.0, "length of a no-fix spell")
            .add(SLEIPNIR_PARAM(corrupt_byte_probability), "", 0.0, 1.0,
                 "probability that a byte sent has one bit flipped")
            .add(SLEIPNIR_PARAM(start_utc_s), "s", 315964800.0, 4102444800.0, "UTC (Unix seconds) at simulation time 0")
            .add(SLEIPNIR_PARAM(geoid_separation_m), "m", -120.0, 120.0, "ellipsoid height minus MSL altitude")
            .add(SLEIPNIR_PARAM(hdop), "", 0.5, 50.0, "horizontal dilution of precision reported")
            .add(SLEIPNIR_PARAM(satellites), "", 0, 64, "satellites used, reported")
            .add(SLEIPNIR_PARAM(differential), "report a DGPS solution")
            .add(SLEIPNIR_PARAM(seed), "", 0, 2147483647, "random seed for noise and faults")
            .nest(SLEIPNIR_PARAM(navcom));
    return t;
  }
};

/// The receiver classes trials use (`sleipnir sim --gps PRESET`): the noise, multipath and lost
/// epochs of `base` replaced by the class's, everything else kept.
///  - "starfire": a dual-frequency receiver on a StarFire-class correction service (the 2005
///    vehicles' Navcom SF-2050): 0.1 to 0.3 m horizontal error, a 0.12 m per axis bias wandering over
///    a minute, 3 cm jitter, a 0.5 m multipath jump every few minutes, one epoch in 200 lost;
///  - "plain": an uncorrected single-frequency receiver: 1 to 3 m, a 1.2 m per axis bias wandering
///    over two minutes, 0.3 m jitter, 3 m multipath jumps about once a minute, one epoch in 50 lost;
///  - "ideal": the truth, every epoch (no noise, no multipath, none lost).
/// Throws core::InputError naming `source` for another word.
GpsEmulatorOptions gps_receiver_preset(const std::string& name, GpsEmulatorOptions base, const std::string& source);
/// The words gps_receiver_preset accepts.
const std::vector<std::string>& gps_receiver_presets();

/// The simulated truth at one instant, in the route's ENU frame.
struct GpsTruth {
  double east_m = 0.0, north_m = 0.0, up_m = 0.0;  // antenna position relative to the ENU origin
  double velocity_east_mps = 0.0, velocity_north_mps = 0.0, velocity_up_mps = 0.0;

  /// A vehicle on the ground plane: position, ENU yaw (CCW from east) and speed along it.
  static GpsTruth planar(double east_m, double north_m, double yaw_rad, double speed_mps) {
    return {east_m, north_m, 0.0, speed_mps * std::cos(yaw_rad), speed_mps * std::sin(yaw_rad), 0.0};
  }
};

struct GpsEmulatorCounters {
  std::uint64_t epochs = 0;           // epochs due
  std::uint64_t sent = 0;             // epochs encoded and sent
  std::uint64_t dropped = 0;          // dropouts
  std::uint64_t no_fix = 0;           // epochs sent as "no fix"
  std::uint64_t multipath = 0;        // multipath jumps begun
  std::uint64_t corrupted_bytes = 0;
  std::uint64_t acks = 0;             // host commands acknowledged
};

class GpsEmulator {
 public:
  /// `origin` is the ENU origin (the route's first waypoint); throws core::InputError for bad options.
  GpsEmulator(const navigation::GeodeticPoint& origin, GpsEmulatorOptions options = {});
  ~GpsEmulator();
  GpsEmulator(GpsEmulator&&) noexcept;
  GpsEmulator& operator=(GpsEmulator&&) noexcept;

  /// The bytes the receiver sends up to simulation time `t_s`: one epoch for each multiple of
  /// 1/rate_hz passed since the last call (the truth is moved back to each epoch's time by its
  /// velocity), plus acknowledgements of host commands. Often empty.
  std::vector<std::uint8_t> step(double t_s, const GpsTruth& truth);
  /// Bytes the host (the driver) wrote: NCT data requests are acknowledged (0x06) and a request
  /// for 0xB1 with a rate sets the output interval. NMEA receivers ignore them.
  void receive_from_host(std::span<const std::uint8_t> bytes);
  /// Forces a no-fix spell over [from_s, to_s) of simulation time (scenario scripting).
  void force_no_fix(double from_s, double to_s);

  /// The UTC time (Unix seconds) of an epoch at simulation time t_s.
  double utc_at(double t_s) const { return options_.start_utc_s + t_s; }
  const GpsEmulatorCounters& counters() const { return counters_; }
  const GpsEmulatorOptions& options() const { return options_; }

  /// One epoch's bytes without noise or faults (for tests and benchmarks).
  std::vector<std::uint8_t> encode_epoch(double t_s, const GpsTruth& truth, bool fix_valid) const;

 private:
  struct Geo;
  std::unique_ptr<Geo> geo_;
  GpsEmulatorOptions options_;
  double interval_s_;
  double schedule_base_s_ = 0.0;  // epoch k of the current rate is at base + k * interval
  std::int64_t next_epoch_ = 0;
  double no_fix_until_s_ = -1.0;
  std::vector<std::pair<double, double>> forced_no_fix_;
  std::mt19937 rng_;
  std::mt19937 error_rng_;  // the position error and multipath (its own, so the faults' sequence is as before)
  double bias_east_m_ = 0.0, bias_north_m_ = 0.0, last_error_epoch_s_ = 0.0;
  bool bias_started_ = false;
  double multipath_until_s_ = -1.0, multipath_east_m_ = 0.0, multipath_north_m_ = 0.0;
  GpsEmulatorCounters counters_;
  drivers::NctFramer host_framer_;
  std::vector<std::uint8_t> pending_;
};

}  // namespace sleipnir::sim
