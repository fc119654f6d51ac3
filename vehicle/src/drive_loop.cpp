#include "sleipnir/vehicle/drive_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include <fmt/format.h>

namespace sleipnir::vehicle {

DriveLoop::DriveLoop(const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
                     const drivers::AtvProtocol& protocol, drivers::CanBus& can, drivers::ByteStream& gps,
                     const core::Clock& clock, const control::CameraRig& rig, const control::AutopilotOptions& options,
                     const DriveOptions& drive, FrameMailbox* camera, record::LogWriter* log,
                     control::StackObserver* observer)
    : corridor_(corridor),
      clock_(clock),
      drive_(drive),
      can_(can),
      camera_(camera),
      log_(log),
      observer_(observer),
      observed_can_(observer ? std::make_unique<control::ObservedCanBus>(log ? log->tap_can(can, clock) : can, clock, *observer)
                             : nullptr),
      autopilot_(corridor, profile, protocol,
                 observed_can_ ? *observed_can_ : log ? log->tap_can(can, clock) : can,
                 log ? log->tap_gps(gps, clock) : gps, clock, rig, options) {}

void DriveLoop::request_stop(const std::string& why) {
  if (stop_requested_s_ >= 0.0 || ended_) return;
  autopilot_.request_stop(why);
  stop_requested_s_ = clock_.now_s();
  end_reason_ = why;
  message("drive: " + why + ": stopping");
}

void DriveLoop::abort(const std::string& why) { end(why); }

void DriveLoop::end(std::string why, bool completed) {
  ended_ = true;
  completed_ = completed;
  end_reason_ = std::move(why);
}

bool DriveLoop::step() {
  if (ended_) return false;
  const double t = clock_.now_s();

  if (camera_) {
    if (auto frame = camera_->take()) {
      autopilot_.on_frame(*frame);
      if (observer_) observer_->on_camera_frame(frame->t_s, frame->left, frame->right, autopilot_);
      ++frames_used_;
      const double age = t - frame->t_s;  // captured, matched and waiting for this cycle
      frame_age_sum_s_ += age;
      frame_age_max_s_ = std::max(frame_age_max_s_, age);
    }
    const auto counts = camera_->counts();
    if (!counts.ended.empty() && camera_ended_.empty()) {
      camera_ended_ = counts.ended;
      message("drive: camera stopped: " + camera_ended_);
    }
  }
  if (stop_at_s_ > 0.0 && t >= stop_at_s_) request_stop(fmt::format("--duration {} s reached", stop_at_s_));

  command_ = autopilot_.step();
  if (camera_) camera_->set_speed(autopilot_.status().wheel_speed_mps);  // the fovea's place on the next frame
  auto cycle = autopilot_.cycle_record(command_);
  if (log_) log_->control_cycle(command_, cycle.mode);
  if (observer_) observer_->on_cycle(autopilot_, cycle);
  ++cycle_count_;
  if (keep_cycles_) cycles_.push_back(std::move(cycle));

  if (drive_.status_period_s > 0.0 && t >= next_status_s_) {
    if (t > last_status_s_) camera_fps_ = double(frames_used_ - frames_at_last_status_) / (t - last_status_s_);
    frames_at_last_status_ = frames_used_;
    last_status_s_ = t;
    message(status_line());
    next_status_s_ = t + drive_.status_period_s;
  }

  // The rules that end a run.
  const auto& st = autopilot_.status();
  const bool standing = st.wheel_speed_mps <= drive_.standing_speed_mps && st.feedback.has_value();
  standing_since_s_ = standing ? (standing_since_s_ < 0.0 ? t : standing_since_s_) : -1.0;
  if (st.follower.finished && standing) {
    end("route complete", true);
  } else if (stop_requested_s_ >= 0.0 &&
             ((standing && st.supervisor.state == control::SupervisorState::kStopped) ||
              t - stop_requested_s_ >= drive_.stop_timeout_s)) {
    end(standing ? end_reason_
                 : end_reason_ + fmt::format("; still moving {:.0f} s after the stop request", drive_.stop_timeout_s));
  } else if (st.supervisor.state == control::SupervisorState::kDisabled && standing &&
             t - standing_since_s_ >= drive_.stood_for_good_s) {
    end("stopped for good: " + st.supervisor_reason);
  }
  return !ended_;
}

std::string DriveLoop::status_line() const {
  const auto& st = autopilot_.status();
  const auto& sup = st.supervisor;
  std::string line = fmt::format(
      "drive {:6.1f} s | station {:6.1f} / {:.1f} m | {:4.2f} m/s | steer {:+.3f} rad thr {:.2f} brk {:.2f} | gps {} fixes",
      clock_.now_s(), st.follower.station_m, corridor_.length_m(), st.wheel_speed_mps, command_.steering_angle_rad,
      command_.throttle, command_.brake, st.gps_fixes);
  if (camera_) line += fmt::format(" | cam {:.1f} fps", camera_fps_);
  if (st.can_error_frames > 0) line += fmt::format(" | can errors {}", st.can_error_frames);
  line += fmt::format(" | e-stop {} | {}", drivers::to_string(st.estop), control::to_string(sup.state));
  if (!std::isnan(sup.resume_in_s)) {
    line += fmt::format(": every input fresh, resuming in {:.1f} s", sup.resume_in_s);
  } else if (sup.state != control::SupervisorState::kRunning && !st.supervisor_reason.empty()) {
    line += ": " + st.supervisor_reason;
  }
  return line;
}

nlohmann::json DriveLoop::summary() const {
  const auto& st = autopilot_.status();
  const auto health = can_.health();
  const auto counts = camera_ ? camera_->counts() : FrameMailbox::Counts{};
  return {
      {"route_length_m", corridor_.length_m()},
      {"completed", completed_},
      {"end_reason", end_reason_},
      {"time_s", clock_.now_s()},
      {"final_station_m", st.follower.station_m},
      {"cycles", cycle_count_},
      {"cycle_overruns", late_cycles_},
      {"gps_fixes", st.gps_fixes},
      {"can_bus", can_.name()},
      {"can_frames_sent", health.tx_frames},
      {"can_frames_received", health.rx_frames},
      {"can_error_frames", st.can_error_frames},
      {"can_bus_off", st.can_bus_off},
      {"control_cycles_sent", st.control_cycles_sent},
      {"send_failures", st.send_failures},
      {"frames_used", frames_used_},
      {"frame_age_ms_mean", frames_used_ > 0 ? 1e3 * frame_age_sum_s_ / double(frames_used_) : 0.0},
      {"frame_age_ms_max", 1e3 * frame_age_max_s_},
      {"frames_dropped", counts.dropped},
      {"camera_errors", counts.errors},
      {"camera_last_error", counts.last_error},
      {"camera_stopped", counts.ended},
      {"supervisor_state", control::to_string(st.supervisor.state)},
      {"supervisor_log", control::to_json(autopilot_.supervisor().log())},
  };
}

void run_in_real_time(DriveLoop& loop, double rate_hz, const std::function<void(DriveLoop&)>& operator_input) {
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  auto next = std::chrono::steady_clock::now();
  while (loop.running()) {
    std::this_thread::sleep_until(next);
    next += period;
    if (std::chrono::steady_clock::now() > next) {  // a cycle late: do not try to catch up
      loop.count_late_cycle();
      next = std::chrono::steady_clock::now();
    }
    if (operator_input) operator_input(loop);
    if (!loop.running()) break;
    loop.step();
  }
}

}  // namespace sleipnir::vehicle
