#include "sleipnir/sim/actuator_ecu.hpp"

#include <algorithm>
#include <cmath>

namespace sleipnir::sim {

using drivers::EcuMode;
using drivers::EstopState;

const core::ParamTable<ActuatorEcuOptions>& ActuatorEcuOptions::params() {
  using O = ActuatorEcuOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(command_timeout_s), "s", 0.01, 5.0, "a steering/throttle/brake command older than this is stale")
          .add(SLEIPNIR_PARAM(heartbeat_timeout_s), "s", 0.01, 5.0, "longest gap between the computer's heartbeats")
          .add(SLEIPNIR_PARAM(estop_timeout_s), "s", 0.05, 10.0, "longest gap between e-stop receiver reports")
          .add(SLEIPNIR_PARAM(feedback_period_s), "s", 0.001, 1.0, "ActuatorFeedback and WheelSpeed period")
          .add(SLEIPNIR_PARAM(fault_brake), "fraction", 0.0, 1.0, "brake applied on a fault or DISABLE")
          .add(SLEIPNIR_PARAM(hold_brake), "fraction", 0.0, 1.0, "brake held in standby and PAUSE")
          .add(SLEIPNIR_PARAM(steering_limit_rad), "rad", 0.05, 1.0, "mechanical steering stop")
          .add(SLEIPNIR_PARAM(steering_time_constant_s), "s", 0.001, 2.0, "steering actuator time constant")
          .add(SLEIPNIR_PARAM(steering_rate_max_radps), "rad/s", 0.01, 20.0, "steering actuator speed limit")
          .add(SLEIPNIR_PARAM(throttle_time_constant_s), "s", 0.001, 2.0, "throttle servo time constant")
          .add(SLEIPNIR_PARAM(throttle_rate_max_per_s), "1/s", 0.01, 100.0, "throttle servo speed limit, travel per second")
          .add(SLEIPNIR_PARAM(brake_time_constant_s), "s", 0.001, 2.0, "brake actuator time constant")
          .add(SLEIPNIR_PARAM(brake_rate_max_per_s), "1/s", 0.01, 100.0, "brake actuator speed limit, force fraction per second")
          .add(SLEIPNIR_PARAM(steering_delay_s), "s", 0.0, 1.0,
               "dead time from a steering command's arrival to the actuator's response (the ECU's loop and the motor drive)")
          .add(SLEIPNIR_PARAM(steering_backlash_rad), "rad", 0.0, 0.2,
               "play in the linkage between the steering actuator and the wheels (total, both ways)")
          .add(SLEIPNIR_PARAM(wheel_speed_noise_mps), "m/s", 0.0, 5.0, "1-sigma noise of each wheel-speed report")
          .add(SLEIPNIR_PARAM(wheel_speed_resolution_mps), "m/s", 0.0, 5.0,
               "wheel-speed sensor resolution: reports are whole multiples of it (0: continuous)")
          .add(SLEIPNIR_PARAM(wheel_slip_at_full_throttle), "fraction", 0.0, 1.0,
               "wheels turn this much faster than the ground goes at full throttle (proportional below)")
          .add(SLEIPNIR_PARAM(wheel_slip_at_full_brake), "fraction", 0.0, 1.0,
               "wheels turn this much slower than the ground goes at full brake (proportional below)")
          .add(SLEIPNIR_PARAM(seed), "", 0, 2147483647, "random seed of the wheel-speed noise");
  return t;
}

double first_order_rate_limited(double position, double target, double dt_s, double tau_s, double max_rate_per_s) {
  if (dt_s <= 0.0) return position;
  const double exact = target + (position - target) * std::exp(-dt_s / tau_s);
  const double max_step = max_rate_per_s * dt_s;
  return position + std::clamp(exact - position, -max_step, max_step);
}

namespace {
// SplitMix64: the wheel-speed noise is counter-based (seed, report, wheel), so it depends on nothing else.
std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
// A standard normal deviate from two 32-bit halves of a hash (Box-Muller).
double gaussian(std::uint64_t h) {
  const double u1 = (double(h >> 32) + 1.0) / 4294967297.0, u2 = double(h & 0xFFFFFFFFu) / 4294967296.0;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}
}  // namespace

ActuatorEcu::ActuatorEcu(const drivers::AtvProtocol& protocol, drivers::CanBus& bus, ActuatorEcuOptions options)
    : protocol_(protocol), bus_(bus), options_(options), encoder_(protocol) {
  ActuatorEcuOptions::params().validate(options_, "ActuatorEcuOptions");
  measured_.brake = options_.hold_brake;  // powered up holding the vehicle
}

void ActuatorEcu::step(double now_s) {
  drivers::CanFrame f;
  while (bus_.receive(f, 0.0) == drivers::CanStatus::kOk) handle(f, now_s);
  check_deadlines(now_s);
  update_mode(now_s);
  move_actuators(now_s);
  send_feedback(now_s);
}

void ActuatorEcu::handle(const drivers::CanFrame& f, double now_s) {
  const drivers::AtvDecoded d = protocol_.decode(f);
  if (d.status == drivers::AtvStatus::kUnknownMessage) return;
  // Only commands are checked; the ECU's own feedback and wheel speed are not for it.
  drivers::RollingCounterCheck* counter = nullptr;
  if (std::holds_alternative<drivers::SteeringCommand>(d.message)) counter = &steering_counter_;
  if (std::holds_alternative<drivers::ThrottleCommand>(d.message)) counter = &throttle_counter_;
  if (std::holds_alternative<drivers::BrakeCommand>(d.message)) counter = &brake_counter_;
  if (std::holds_alternative<drivers::Heartbeat>(d.message)) counter = &heartbeat_counter_;
  const bool is_estop = std::holds_alternative<drivers::EstopStatus>(d.message);
  if (!counter && !is_estop) return;

  if (d.status == drivers::AtvStatus::kWrongLength || d.status == drivers::AtvStatus::kBadChecksum) {
    if (!is_estop) faults_.checksum = true;
    return;
  }
  if (is_estop) {
    if (d.status != drivers::AtvStatus::kOk) return;  // an e-stop value we cannot read changes nothing
    estop_ = std::get<drivers::EstopStatus>(d.message).state;
    estop_heard_ = true;
    estop_rx_s_ = now_s;
    return;
  }
  if (d.counter && !counter->accept(*d.counter)) {
    faults_.counter = true;
    return;
  }
  if (d.status == drivers::AtvStatus::kOutOfRange) {
    faults_.command_range = true;
    return;
  }
  if (const auto* s = std::get_if<drivers::SteeringCommand>(&d.message)) {
    steering_target_rad_ = s->angle_rad;
    steering_rx_s_ = now_s;
    steering_queue_.emplace_back(now_s + options_.steering_delay_s, s->angle_rad);
  } else if (const auto* t = std::get_if<drivers::ThrottleCommand>(&d.message)) {
    throttle_target_ = t->throttle;
    throttle_rx_s_ = now_s;
  } else if (const auto* b = std::get_if<drivers::BrakeCommand>(&d.message)) {
    brake_target_ = b->brake;
    brake_rx_s_ = now_s;
  } else if (const auto* h = std::get_if<drivers::Heartbeat>(&d.message)) {
    heartbeat_rx_s_ = now_s;
    autonomy_request_ = h->autonomy_request;
    fault_reset_ = h->fault_reset;
  }
}

bool ActuatorEcu::inputs_fresh(double now_s) const {
  auto fresh = [&](const std::optional<double>& t, double timeout) { return t && now_s - *t <= timeout; };
  return fresh(steering_rx_s_, options_.command_timeout_s) && fresh(throttle_rx_s_, options_.command_timeout_s) &&
         fresh(brake_rx_s_, options_.command_timeout_s) && fresh(heartbeat_rx_s_, options_.heartbeat_timeout_s) &&
         fresh(estop_rx_s_, options_.estop_timeout_s);
}

namespace {
// "Older than the timeout", with a nanosecond's allowance for the rounding of sums of steps.
bool past(double age_s, double timeout_s) { return age_s > timeout_s + 1e-9; }
}  // namespace

void ActuatorEcu::check_deadlines(double now_s) {
  if (estop_heard_ && estop_rx_s_ && past(now_s - *estop_rx_s_, options_.estop_timeout_s)) {
    faults_.estop_timeout = true;
    estop_ = EstopState::kPause;
  }
  if (active_since_s_) {
    // A command not seen since driving began is as old as the drive.
    auto age = [&](const std::optional<double>& t) { return now_s - std::max(t.value_or(*active_since_s_), *active_since_s_); };
    const double oldest = std::max({age(steering_rx_s_), age(throttle_rx_s_), age(brake_rx_s_)});
    if (past(oldest, options_.command_timeout_s)) faults_.command_timeout = true;
    if (past(age(heartbeat_rx_s_), options_.heartbeat_timeout_s)) faults_.heartbeat_timeout = true;
  }
  if (fault_reset_ && (faults_.any() || internal_latched_) && !internal_fault_ && inputs_fresh(now_s) &&
      estop_ == EstopState::kRun) {
    faults_ = drivers::EcuFaults{};
    internal_latched_ = false;
    steering_counter_.reset();
    throttle_counter_.reset();
    brake_counter_.reset();
    heartbeat_counter_.reset();
  }
  fault_reset_ = false;
}

void ActuatorEcu::update_mode(double now_s) {
  if (estop_heard_ && estop_ == EstopState::kDisable) disabled_ = true;
  EcuMode next;
  if (disabled_) {
    next = EcuMode::kDisabled;
  } else if (faults_.any() || internal_latched_) {
    next = EcuMode::kFault;
  } else if (estop_ != EstopState::kRun) {
    next = EcuMode::kPaused;
  } else if (!autonomy_request_) {
    next = EcuMode::kStandby;
  } else {
    next = EcuMode::kActive;
  }
  if (next == EcuMode::kActive && mode_ != EcuMode::kActive) active_since_s_ = now_s;
  if (next == EcuMode::kStandby || next == EcuMode::kPaused) active_since_s_.reset();  // no deadlines while not driving
  const bool stopping = next == EcuMode::kFault || next == EcuMode::kPaused || next == EcuMode::kDisabled;
  if (stopping && !stop_since_s_) stop_since_s_ = now_s;
  if (!stopping) stop_since_s_.reset();
  mode_ = next;
}

void ActuatorEcu::move_actuators(double now_s) {
  const double dt = last_step_s_ ? now_s - *last_step_s_ : 0.0;
  last_step_s_ = now_s;
  // The steering target the actuator answers now: the newest command older than the dead time.
  while (!steering_queue_.empty() && steering_queue_.front().first <= now_s + 1e-9) {
    delayed_steering_target_rad_ = steering_queue_.front().second;
    steering_queue_.pop_front();
  }
  double steer = measured_.steering_actuator_rad, throttle = 0.0, brake = options_.hold_brake;
  switch (mode_) {
    case EcuMode::kActive:
      steer = std::clamp(delayed_steering_target_rad_, -options_.steering_limit_rad, options_.steering_limit_rad);
      throttle = throttle_target_;
      brake = brake_target_;
      break;
    case EcuMode::kFault:
    case EcuMode::kDisabled:
      brake = options_.fault_brake;
      break;
    case EcuMode::kPaused:
    case EcuMode::kStandby:
      brake = options_.hold_brake;
      break;
  }
  if (override_) {  // the person drives; the actuators let go
    steer = measured_.steering_actuator_rad;
    throttle = 0.0;
    brake = 0.0;
  }
  measured_.steering_actuator_rad = first_order_rate_limited(measured_.steering_actuator_rad, steer, dt,
                                                             options_.steering_time_constant_s, options_.steering_rate_max_radps);
  // Backlash: the wheels move only once the actuator has taken up the play (a dead band of the
  // linkage's total play, centred on the actuator).
  const double half_play = 0.5 * options_.steering_backlash_rad;
  measured_.steering_angle_rad = std::clamp(measured_.steering_angle_rad, measured_.steering_actuator_rad - half_play,
                                            measured_.steering_actuator_rad + half_play);
  measured_.throttle = first_order_rate_limited(measured_.throttle, throttle, dt, options_.throttle_time_constant_s,
                                                options_.throttle_rate_max_per_s);
  measured_.brake =
      first_order_rate_limited(measured_.brake, brake, dt, options_.brake_time_constant_s, options_.brake_rate_max_per_s);
}

void ActuatorEcu::send_feedback(double now_s) {
  if (!next_feedback_s_) next_feedback_s_ = now_s;
  if (now_s + 1e-9 < *next_feedback_s_) return;
  *next_feedback_s_ += options_.feedback_period_s;
  if (*next_feedback_s_ <= now_s) *next_feedback_s_ = now_s + options_.feedback_period_s;  // fell behind: no burst

  drivers::ActuatorFeedback fb;
  fb.steering_angle_rad = measured_.steering_actuator_rad;  // the sensor sits on the actuator, before the play
  fb.throttle = std::clamp(measured_.throttle, 0.0, 1.0);
  fb.brake = std::clamp(measured_.brake, 0.0, 1.0);
  fb.faults = faults_;
  fb.driver_override = override_;
  fb.mode = mode_;
  drivers::CanFrame f;
  if (encoder_.encode(fb, f)) bus_.send(f);
  drivers::WheelSpeed w = wheels_;
  // The sensors: slip under drive and braking torque, noise, then the sensor's resolution.
  const double slip = options_.wheel_slip_at_full_throttle * std::clamp(measured_.throttle, 0.0, 1.0) -
                      options_.wheel_slip_at_full_brake * std::clamp(measured_.brake, 0.0, 1.0);
  const std::uint64_t report = wheel_reports_++;
  int wheel = 0;
  for (double* v : {&w.front_left_mps, &w.front_right_mps, &w.rear_left_mps, &w.rear_right_mps}) {
    double x = *v * (1.0 + slip);
    if (options_.wheel_speed_noise_mps > 0.0 && *v != 0.0) {
      // A turning wheel's pulses jitter; a standing one gives none (and noise never turns it backwards).
      const std::uint64_t h = mix64(mix64(std::uint64_t(options_.seed)) ^ mix64(report * 4 + std::uint64_t(wheel)));
      const double noisy = x + options_.wheel_speed_noise_mps * gaussian(h);
      x = *v > 0.0 ? std::max(0.0, noisy) : std::min(0.0, noisy);
    }
    if (options_.wheel_speed_resolution_mps > 0.0) {
      x = options_.wheel_speed_resolution_mps * std::round(x / options_.wheel_speed_resolution_mps);
    }
    *v = std::clamp(x, -30.0, 30.0);
    ++wheel;
  }
  if (encoder_.encode(w, f)) bus_.send(f);
}

}  // namespace sleipnir::sim
