#pragma once
// The stack as Foxglove topics. A control::StackObserver: the worlds (a trial, the vehicle's
// drive loop, a replay) tell it of every frame, CAN frame and cycle; it writes one JSON message
// per thing on these topics to its sinks (an MCAP file, the live view), stamped with the log's
// clock:
//
//   /camera/image, /camera/right  foxglove.CompressedImage  each camera frame (the mirror box's raw
//                                                           frame, or a pair's left and right)
//   /perception/disparity         foxglove.CompressedImage  each matched frame's disparity, false
//                                                           colour over [0, disparity_max_px], unknown black
//   /gps/fix                      foxglove.LocationFix      each fix with a position the receiver decoded
//   /localization/pose            foxglove.PoseInFrame      each cycle's estimate (frame "enu")
//   /tf                           foxglove.FrameTransform   enu -> base_link each cycle, enu -> truth in simulation
//   /truth/pose                   foxglove.PoseInFrame      the simulated vehicle's true pose (simulation)
//   /perception/grid              foxglove.Grid             the obstacle grid's certainty around the vehicle
//   /navigation/histogram         sleipnir.PolarHistogram   VFH+'s polar histogram, each cycle it steered
//   /navigation/decision          sleipnir.SteeringDecision the chosen heading and speed, each such cycle
//   /route/corridor               foxglove.GeoJSON          the corridor, centerline and waypoints (once)
//   /route/track                  foxglove.GeoJSON          the estimated track so far
//   /control/command              sleipnir.ActuatorCommand  each cycle's command and mode
//   /supervisor/state             sleipnir.SupervisorEvent  each state change of the safety supervisor
//   /can/<DBC message>            sleipnir.CanFrame         each CAN frame either way, decoded through
//                                                           the DBC (/can/unknown for the rest)
//
// In a lock-step run (a trial, a replay) every message is written on the caller's thread. On the
// vehicle (real_time) the images are encoded on a worker thread, and a frame that finds the
// worker busy is dropped and counted: the control loop never waits for a picture.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "sleipnir/control/autopilot.hpp"
#include "sleipnir/control/stack_observer.hpp"
#include "sleipnir/core/params.hpp"
#include "sleipnir/drivers/dbc.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/telemetry/foxglove_server.hpp"
#include "sleipnir/telemetry/mcap_writer.hpp"
#include "sleipnir/telemetry/message_sink.hpp"

namespace sleipnir::telemetry {

enum class ImageFormat { kPng, kJpeg };
const std::vector<std::pair<std::string, ImageFormat>>& image_format_words();

struct TelemetryOptions {
  ImageFormat camera_format = ImageFormat::kPng;
  int jpeg_quality = 85;
  double disparity_max_px = 64.0;
  double grid_period_s = 0.5;
  double grid_radius_m = 20.0;
  double track_period_s = 1.0;
  double track_spacing_m = 0.25;
  int image_queue = 2;
  McapWriterOptions mcap;
  ViewOptions view;

  /// Section `telemetry` (with `telemetry.mcap` and `telemetry.view`).
  static const core::ParamTable<TelemetryOptions>& params();
};

class StackPublisher final : public control::StackObserver {
 public:
  /// `corridor` is the route driven (its ENU frame is the stack's); `dbc` decodes the CAN frames.
  /// Sinks must outlive the publisher.
  StackPublisher(const navigation::Corridor& corridor, const drivers::Dbc& dbc, std::vector<MessageSink*> sinks,
                 TelemetryOptions options = {}, bool real_time = false);
  ~StackPublisher() override;

  void on_camera_frame(double t_s, const cv::Mat& left_or_raw, const cv::Mat& right, const control::Autopilot& stack) override;
  void on_can_frame(const drivers::CanFrame& frame, bool sent) override;
  void on_cycle(const control::Autopilot& stack, const control::CycleRecord& cycle) override;
  void on_truth(const navigation::Pose2D& truth) override;

  /// Waits until the worker has written every image it holds (before a file is closed).
  void flush();
  /// Frames the worker was too busy to take (real time only).
  std::uint64_t images_dropped() const;

 private:
  struct Topic {
    ChannelSpec spec;
    std::vector<std::uint32_t> ids;  // one per sink
  };
  std::size_t advertise(ChannelSpec spec);
  bool wanted(std::size_t topic) const;
  void publish(std::size_t topic, double t_s, const nlohmann::json& message);
  void publish_image(std::size_t topic, double t_s, const cv::Mat& image, ImageFormat format);
  void publish_disparity(const perception::DisparityImage& d);
  void publish_grid(const control::Autopilot& stack, const navigation::Pose2D& pose, double t_s);
  void publish_track(double t_s);
  void run_worker();
  /// Runs `job` now (lock-step) or on the worker (real time); false when the worker was full.
  bool post(std::function<void()> job);

  const navigation::Corridor& corridor_;
  const drivers::Dbc& dbc_;
  std::vector<MessageSink*> sinks_;
  TelemetryOptions options_;
  bool real_time_;

  std::vector<Topic> topics_;
  std::size_t camera_, camera_right_, disparity_, fix_, pose_, tf_, truth_ = SIZE_MAX, grid_, histogram_, decision_,
      corridor_topic_, track_topic_, command_, supervisor_, can_unknown_;
  std::map<std::string, std::size_t> can_topics_;  // by DBC message name

  bool corridor_published_ = false;
  double next_grid_s_ = 0.0, next_track_s_ = 0.0;
  std::size_t supervisor_events_ = 0;
  std::vector<Eigen::Vector2d> track_;
  std::vector<double> decoded_;

  mutable std::mutex jobs_mutex_;
  std::condition_variable jobs_changed_;
  std::deque<std::function<void()>> jobs_;
  bool busy_ = false, stop_ = false;
  std::uint64_t images_dropped_ = 0;
  std::thread worker_;
};

}  // namespace sleipnir::telemetry
