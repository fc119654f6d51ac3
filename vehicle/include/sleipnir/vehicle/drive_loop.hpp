#pragma once
// The vehicle's control loop as a library class, stepped by the clock it is given (Autoware's
// split of a node's *_core from the node): each cycle takes the newest matched camera frame, runs
// the autopilot (control::Autopilot and its safety supervisor) and applies the rules that end a
// run. `sleipnir drive` steps it in real time on the steady clock (run_in_real_time); the tests
// step it on a simulated clock with in-memory devices.
//
// How a run ends:
//  - the route is done and the vehicle stands: completed;
//  - after request_stop (Ctrl-C, SIGTERM, --duration) the supervisor brings the vehicle to a
//    controlled stop for good; the run ends once it stands, or stop_timeout_s after the request;
//  - after e-stop DISABLE the run ends once the vehicle has stood stood_for_good_s;
//  - abort (a second Ctrl-C) ends it at once: the ECU's command timeout then brakes.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sleipnir/control/autopilot.hpp"
#include "sleipnir/control/stack_observer.hpp"
#include "sleipnir/core/clock.hpp"
#include "sleipnir/drivers/atv_protocol.hpp"
#include "sleipnir/drivers/byte_stream.hpp"
#include "sleipnir/drivers/can_bus.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/speed_profile.hpp"
#include "sleipnir/record/log.hpp"
#include "sleipnir/vehicle/camera_worker.hpp"
#include "sleipnir/vehicle/drive_options.hpp"

namespace sleipnir::vehicle {

class DriveLoop {
 public:
  /// The links (CAN, GPS) are tapped for `log` when one is given. `camera`: the camera thread's
  /// mailbox (null without a camera). `observer` (the live view, an MCAP file) hears of every
  /// frame, CAN frame and cycle. Everything passed by reference must outlive the loop.
  DriveLoop(const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
            const drivers::AtvProtocol& protocol, drivers::CanBus& can, drivers::ByteStream& gps, const core::Clock& clock,
            const control::CameraRig& rig, const control::AutopilotOptions& options, const DriveOptions& drive,
            FrameMailbox* camera = nullptr, record::LogWriter* log = nullptr, control::StackObserver* observer = nullptr);

  /// Lines a person reads (the status line every drive.status_period_s, the camera stopping, a
  /// stop requested); `sleipnir drive` prints them on stderr.
  void on_message(std::function<void(const std::string&)> sink) { message_ = std::move(sink); }

  /// The operator ends the run: a controlled stop for good, `why` in the log and the summary.
  void request_stop(const std::string& why);
  /// A controlled stop once the clock reaches `t_s` (--duration); 0: never.
  void stop_at(double t_s) { stop_at_s_ = t_s; }
  /// Ends the run at once without waiting for the stop (a second Ctrl-C).
  void abort(const std::string& why);
  /// The real-time runner's count of cycles that started late.
  void count_late_cycle() { ++late_cycles_; }

  /// One control cycle at the clock's time. False once the run is over.
  bool step();

  bool running() const { return !ended_; }
  bool completed() const { return completed_; }
  const std::string& end_reason() const { return end_reason_; }
  const control::Autopilot& autopilot() const { return autopilot_; }
  /// Every cycle's record (for the report's estimated track), unless keep_cycles(false): a run of
  /// hours then holds none, and its memory stays flat.
  const std::vector<control::CycleRecord>& cycles() const { return cycles_; }
  void keep_cycles(bool keep) { keep_cycles_ = keep; }
  std::uint64_t cycle_count() const { return cycle_count_; }
  std::uint64_t late_cycles() const { return late_cycles_; }
  std::uint64_t frames_used() const { return frames_used_; }

  /// What the status line says now: time, station, speed, the command, GPS fixes, camera rate,
  /// e-stop and the supervisor's state (with its reason, or the resume countdown).
  std::string status_line() const;
  /// The run's figures for summary.json: completed, end_reason, time, station, cycles and late
  /// cycles, fixes, CAN counts (error frames, bus-off), frames used and dropped, the camera's end,
  /// the supervisor's log.
  nlohmann::json summary() const;

 private:
  void end(std::string why, bool completed = false);
  void message(const std::string& line) const {
    if (message_) message_(line);
  }

  const navigation::Corridor& corridor_;
  const core::Clock& clock_;
  DriveOptions drive_;
  drivers::CanBus& can_;
  FrameMailbox* camera_;
  record::LogWriter* log_;
  control::StackObserver* observer_;
  std::unique_ptr<control::ObservedCanBus> observed_can_;  // before autopilot_, which is built on it
  control::Autopilot autopilot_;
  std::function<void(const std::string&)> message_;

  std::vector<control::CycleRecord> cycles_;
  bool keep_cycles_ = true;
  std::uint64_t cycle_count_ = 0;
  control::ActuatorCommand command_;
  std::string end_reason_, camera_ended_;
  bool ended_ = false, completed_ = false;
  double stop_at_s_ = 0.0, stop_requested_s_ = -1.0, standing_since_s_ = -1.0;
  double next_status_s_ = 0.0, last_status_s_ = 0.0, camera_fps_ = 0.0;
  std::uint64_t late_cycles_ = 0, frames_used_ = 0, frames_at_last_status_ = 0;
  double frame_age_sum_s_ = 0.0, frame_age_max_s_ = 0.0;  // capture to the cycle that used the frame
};

/// Steps `loop` at `rate_hz` on the steady clock until it ends. A cycle that starts late is
/// counted and not caught up. Before each cycle `operator_input` may ask for a stop or abort.
void run_in_real_time(DriveLoop& loop, double rate_hz, const std::function<void(DriveLoop&)>& operator_input);

}  // namespace sleipnir::vehicle
