#pragma once
// What a viewer sees of the stack as it runs: each camera frame, each CAN frame either way, each
// control cycle (the autopilot's state after it) and, in simulation, the vehicle's true pose. The
// worlds call it (eval's trials, vehicle::DriveLoop, record::replay_log); telemetry's publisher
// turns it into Foxglove topics for an MCAP file or the live view. Calls come from the thread
// that steps the stack; an observer must not slow it (the live view queues and drops).

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sleipnir/drivers/can_bus.hpp"
#include "sleipnir/navigation/localization.hpp"

namespace sleipnir::control {

class Autopilot;
struct CycleRecord;

class StackObserver {
 public:
  virtual ~StackObserver() = default;
  /// A camera frame captured at t_s as the stack got it (the mirror box's raw frame with `right`
  /// empty, or a pair: on the vehicle the rectified pair perception matched), after `stack` took it.
  virtual void on_camera_frame(double /*t_s*/, const cv::Mat& /*left_or_raw*/, const cv::Mat& /*right*/,
                               const Autopilot& /*stack*/) {}
  /// A CAN frame the stack received (sent = false) or sent, with its time in frame.timestamp_s.
  virtual void on_can_frame(const drivers::CanFrame& /*frame*/, bool /*sent*/) {}
  /// A control cycle the stack just ran.
  virtual void on_cycle(const Autopilot& /*stack*/, const CycleRecord& /*cycle*/) {}
  /// The simulated vehicle's true pose (simulation only; ENU of the route, as the stack's).
  virtual void on_truth(const navigation::Pose2D& /*truth*/) {}
};

/// A CAN bus that tells `observer` of every frame the stack sends and receives through it (a
/// sent frame is stamped with `clock`'s time), changing nothing the stack sees.
class ObservedCanBus final : public drivers::CanBus {
 public:
  ObservedCanBus(drivers::CanBus& inner, const core::Clock& clock, StackObserver& observer)
      : inner_(inner), clock_(clock), observer_(observer) {}
  drivers::CanStatus send(const drivers::CanFrame& frame) override {
    const auto st = inner_.send(frame);
    if (st == drivers::CanStatus::kOk) {
      drivers::CanFrame f = frame;
      f.timestamp_s = clock_.now_s();
      observer_.on_can_frame(f, true);
    }
    return st;
  }
  drivers::CanStatus receive(drivers::CanFrame& out, double timeout_s) override {
    const auto st = inner_.receive(out, timeout_s);
    if (st == drivers::CanStatus::kOk) observer_.on_can_frame(out, false);
    return st;
  }
  void set_filters(const std::vector<drivers::CanFilter>& filters) override { inner_.set_filters(filters); }
  drivers::CanBusHealth health() const override { return inner_.health(); }
  std::string name() const override { return inner_.name(); }

 private:
  drivers::CanBus& inner_;
  const core::Clock& clock_;
  StackObserver& observer_;
};

}  // namespace sleipnir::control
