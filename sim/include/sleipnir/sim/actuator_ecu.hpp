#pragma once
// The emulated actuator ECU of the ATV: it reads the computer's command frames from a CAN bus
// (the in-memory bus in lock-step), moves the steering, throttle and brake actuators through
// first-order, rate-limited dynamics, and reports ActuatorFeedback and WheelSpeed at 50 Hz. As on
// the ATV (when configured; the defaults are ideal): the steering answers a command after a dead
// time and drives the wheels through a linkage with backlash (the feedback reports the actuator's
// angle, the plant gets the wheels'); the wheel-speed sensors slip under throttle and brake, carry
// noise and report in whole steps of their resolution.
// It fails safe as drive-by-wire modules do:
//   - a steering/throttle/brake command older than command_timeout_s, a missing heartbeat, a
//     wrong rolling counter, a wrong checksum or a command outside its DBC range latches a
//     fault: throttle to zero, brake to fault_brake, steering held where it is;
//   - e-stop PAUSE brakes to a stop and RUN resumes; DISABLE stops and stays disabled until the
//     ECU is power-cycled (a new object); an e-stop receiver gone quiet counts as PAUSE + fault;
//   - latched faults clear only when the heartbeat asks (FaultReset) and every input is fresh.
// Time is the simulated clock's, given to step(); nothing here reads a clock itself.

#include <cstdint>
#include <deque>
#include <optional>
#include <utility>

#include "sleipnir/core/params.hpp"
#include "sleipnir/drivers/atv_protocol.hpp"
#include "sleipnir/drivers/can_bus.hpp"

namespace sleipnir::sim {

struct ActuatorEcuOptions {
  double command_timeout_s = 0.2;
  double heartbeat_timeout_s = 0.2;
  double estop_timeout_s = 0.5;
  double feedback_period_s = 0.02;
  double fault_brake = 1.0;
  double hold_brake = 0.6;
  double steering_limit_rad = 0.6;
  double steering_time_constant_s = 0.08;
  double steering_rate_max_radps = 1.2;
  double throttle_time_constant_s = 0.05;
  double throttle_rate_max_per_s = 4.0;
  double brake_time_constant_s = 0.05;
  double brake_rate_max_per_s = 6.0;
  // The steering linkage and the wheel-speed sensors as they are (0: ideal, the emulator's default;
  // trials use the values in config/sleipnir.yaml).
  double steering_delay_s = 0.0;
  double steering_backlash_rad = 0.0;
  double wheel_speed_noise_mps = 0.0;
  double wheel_speed_resolution_mps = 0.0;
  double wheel_slip_at_full_throttle = 0.0;
  double wheel_slip_at_full_brake = 0.0;
  int seed = 1;

  static const core::ParamTable<ActuatorEcuOptions>& params();
};

/// What the actuators measure now, for the vehicle dynamics to consume.
struct ActuatorPositions {
  double steering_angle_rad = 0.0;  // front wheel angle, positive left (after the linkage's backlash)
  double steering_actuator_rad = 0.0;  // the steering actuator's own angle: what its sensor reports
  double throttle = 0.0;            // fraction of travel
  double brake = 0.0;               // fraction of full force
};

/// One step of a first-order actuator (time constant tau_s) whose speed is limited to
/// max_rate_per_s: the exact exponential response over dt_s, then the rate limit.
double first_order_rate_limited(double position, double target, double dt_s, double tau_s, double max_rate_per_s);

class ActuatorEcu {
 public:
  /// `bus` is the ECU's node on the vehicle bus; protocol and bus must outlive the ECU.
  ActuatorEcu(const drivers::AtvProtocol& protocol, drivers::CanBus& bus, ActuatorEcuOptions options = {});

  /// Reads every frame waiting on the bus, checks deadlines at now_s, moves the actuators to
  /// now_s and sends the feedback frames that are due. Call it at the simulation's rate.
  void step(double now_s);

  /// Wheel speeds from the vehicle dynamics (the true ground speed at each wheel), reported in the
  /// next WheelSpeed frame as the sensors measure them: with slip under throttle and brake, noise
  /// and the sensor's resolution (seeded by `seed` and the frame's number).
  void set_wheel_speeds(const drivers::WheelSpeed& w) { wheels_ = w; }
  /// A person holding the controls: commands are ignored and DriverOverride is reported.
  void set_driver_override(bool on) { override_ = on; }
  /// An internal fault (an actuator or its power, fault injection) while `on`: the ECU goes to
  /// fault mode, and the fault stays latched after it clears until a FaultReset.
  void set_internal_fault(bool on) {
    internal_fault_ = on;
    internal_latched_ = internal_latched_ || on;
  }

  const ActuatorPositions& measured() const { return measured_; }
  drivers::EcuMode mode() const { return mode_; }
  const drivers::EcuFaults& faults() const { return faults_; }
  /// When the current fault (or PAUSE/DISABLE) began, on the step clock; empty while driving.
  std::optional<double> stop_since_s() const { return stop_since_s_; }
  const ActuatorEcuOptions& options() const { return options_; }

 private:
  void handle(const drivers::CanFrame& f, double now_s);
  void check_deadlines(double now_s);
  void update_mode(double now_s);
  void move_actuators(double now_s);
  void send_feedback(double now_s);
  bool inputs_fresh(double now_s) const;

  const drivers::AtvProtocol& protocol_;
  drivers::CanBus& bus_;
  ActuatorEcuOptions options_;
  drivers::AtvCommandEncoder encoder_;

  // what the computer asked for
  double steering_target_rad_ = 0.0, throttle_target_ = 0.0, brake_target_ = 0.0;
  std::optional<double> steering_rx_s_, throttle_rx_s_, brake_rx_s_, heartbeat_rx_s_, estop_rx_s_;
  drivers::RollingCounterCheck steering_counter_, throttle_counter_, brake_counter_, heartbeat_counter_;
  bool autonomy_request_ = false;
  bool fault_reset_ = false;
  std::optional<double> active_since_s_;
  drivers::EstopState estop_ = drivers::EstopState::kPause;
  bool estop_heard_ = false;

  // what the ECU does
  drivers::EcuMode mode_ = drivers::EcuMode::kStandby;
  drivers::EcuFaults faults_;
  bool disabled_ = false;
  bool override_ = false;
  bool internal_fault_ = false, internal_latched_ = false;
  ActuatorPositions measured_;
  drivers::WheelSpeed wheels_;
  std::optional<double> last_step_s_;
  std::optional<double> next_feedback_s_;
  std::optional<double> stop_since_s_;
  std::deque<std::pair<double, double>> steering_queue_;  // (due time, target) through the steering delay
  double delayed_steering_target_rad_ = 0.0;
  std::uint64_t wheel_reports_ = 0;
};

}  // namespace sleipnir::sim
