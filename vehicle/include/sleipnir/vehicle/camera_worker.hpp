#pragma once
// The vehicle's camera thread: capture, rectify through the rig, check and match (a dense frame
// takes longer than a control cycle), and hand the newest matched frame to the control loop. An
// older frame the loop has not taken is dropped, so the loop always sees the freshest view.

#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "sleipnir/control/stereo_front_end.hpp"
#include "sleipnir/drivers/camera.hpp"
#include "sleipnir/perception/rig_input.hpp"
#include "sleipnir/record/log.hpp"

namespace sleipnir::vehicle {

/// The hand-over between the camera thread and the control loop. Thread-safe.
class FrameMailbox {
 public:
  struct Counts {
    std::uint64_t captured = 0;  // frames matched and handed over
    std::uint64_t dropped = 0;   // replaced before the loop took them
    std::uint64_t errors = 0;    // captures that failed (the supervisor's camera watchdog decides)
    std::string ended;           // why the camera stopped ("" while it runs)
    std::string last_error;      // the last capture that failed
  };

  /// The camera thread's side.
  void put(control::FrameResult frame);
  void capture_failed(std::string error);
  void end(std::string why);

  /// The control loop's side: the newest frame not yet taken.
  std::optional<control::FrameResult> take();
  Counts counts() const;
  /// The vehicle's speed as the control loop last measured it (the sparse matcher's fovea).
  void set_speed(double speed_mps) { speed_mps_.store(speed_mps); }
  double speed() const { return speed_mps_.load(); }

 private:
  std::atomic<double> speed_mps_{0.0};
  mutable std::mutex mutex_;
  std::optional<control::FrameResult> frame_;
  Counts counts_;
};

/// Runs the camera on its own thread from construction until stop() or destruction. The log,
/// when given, gets each pair as perception matched it (its camera_frame is called from this
/// thread only).
class CameraWorker {
 public:
  CameraWorker(drivers::CameraSource& camera, const perception::RigInput& rig, control::StereoFrontEnd front_end,
               FrameMailbox& mailbox, record::LogWriter* log = nullptr);
  ~CameraWorker();
  CameraWorker(const CameraWorker&) = delete;
  CameraWorker& operator=(const CameraWorker&) = delete;

  void stop();

 private:
  void run();

  drivers::CameraSource& camera_;
  const perception::RigInput& rig_;
  control::StereoFrontEnd front_end_;
  FrameMailbox& mailbox_;
  record::LogWriter* log_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace sleipnir::vehicle
