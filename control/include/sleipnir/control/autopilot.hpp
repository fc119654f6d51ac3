#pragma once
// The stack on the vehicle, one object: the GPS receiver on its byte stream and the localization
// filter, the ATV's CAN protocol (commands out with counters and checksums, feedback and wheel
// speed in as odometry, the e-stop state), stereo perception into the contour map, obstacle
// avoidance fused with the corridor (VFH+, OMPL when blocked), and the route follower. It sees
// only bytes, frames and images and the clock it is given, so the vehicle, the simulator and
// replay run exactly this code (DESIGN.md: the boundary to a world is its wire formats).

#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "sleipnir/control/route_follower.hpp"
#include "sleipnir/control/stereo_front_end.hpp"
#include "sleipnir/control/supervisor.hpp"
#include "sleipnir/core/clock.hpp"
#include "sleipnir/drivers/atv_link.hpp"
#include "sleipnir/drivers/atv_protocol.hpp"
#include "sleipnir/drivers/byte_stream.hpp"
#include "sleipnir/drivers/can_bus.hpp"
#include "sleipnir/drivers/gps_receiver.hpp"
#include "sleipnir/navigation/corridor_view.hpp"
#include "sleipnir/navigation/gps_localization.hpp"
#include "sleipnir/navigation/heading_selector.hpp"
#include "sleipnir/perception/contour_map.hpp"
#include "sleipnir/perception/cutting_surface.hpp"
#include "sleipnir/perception/ground_plane.hpp"

namespace sleipnir::control {

struct AutopilotOptions {
  Perception perception = Perception::kDense;
  double heading_unknown_speed_mps = 1.5;
  drivers::GpsDecoderOptions gps_decoder;     // the receiver's protocol and framing limits (section gps.decoder)
  RouteFollowerOptions follower;
  SupervisorOptions supervisor;  // its camera watchdog runs only when perception is not "none"
  navigation::HeadingSelectorOptions avoidance;
  navigation::CorridorViewOptions corridor_view;
  navigation::GpsLocalizationOptions localization;
  perception::CuttingSurfaceOptions contour;
  perception::GroundFollowOptions ground;  // the ground ahead fitted per frame (perception.ground_follow)
  perception::StereoOptions stereo;  // the matcher's: perception.dense_stereo, sparse_stereo, fovea

  /// The scalars above (section control.autopilot); the nested modules read their own sections.
  static const core::ParamTable<AutopilotOptions>& params();
};

/// What the autopilot knows after a cycle, for logs, the supervisor and pictures.
struct AutopilotStatus {
  std::optional<navigation::Pose2D> pose;
  navigation::LocalizationStatus localization;
  RouteFollowerStatus follower;
  std::optional<navigation::SteeringDecision> decision;  // empty without perception
  drivers::EstopState estop = drivers::EstopState::kPause;
  std::optional<drivers::ActuatorFeedback> feedback;
  double wheel_speed_mps = 0.0;
  std::uint64_t gps_fixes = 0, control_cycles_sent = 0, send_failures = 0;
  std::uint64_t can_error_frames = 0;  // error frames the bus delivered (slcan status flags, SocketCAN's controller)
  bool can_bus_off = false;            // the bus's controller is bus-off
  bool heading_known = false;
  SupervisorDecision supervisor;   // the safety supervisor's state, cause and limits this cycle
  std::string supervisor_reason;   // the reason of its last state change
};

/// One control cycle as logs and reports keep it: the command sent, the pose the stack believed,
/// and what steered it: "no pose", "crawl" (no heading yet), "route" (no obstacle pipeline) or the
/// avoidance decision's mode ("vfh", "ompl_path", "stop") with its reason.
struct CycleRecord {
  ActuatorCommand command;
  std::optional<navigation::Pose2D> pose;
  std::string mode, reason;
};

/// The options for a lock-step run (a trial, a replay): the simulated clock does not move while
/// the planner thinks, so its wall-clock budget is lifted and its iteration cap alone decides,
/// which makes every run the same.
AutopilotOptions lock_step(AutopilotOptions options);

class Autopilot {
 public:
  /// Everything passed by reference must outlive the autopilot. `origin` is the route's first
  /// waypoint (the ENU frame of the corridor).
  Autopilot(const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
            const drivers::AtvProtocol& protocol, drivers::CanBus& can, drivers::ByteStream& gps,
            const core::Clock& clock, const CameraRig& rig, AutopilotOptions options = {});
  ~Autopilot();

  /// A rectified stereo pair captured at t_s: checked (a frozen or black frame is reported to the
  /// supervisor and not used), matched, classified into the contour map and entered into the
  /// obstacle grid at the pose of that time.
  void on_stereo_pair(const cv::Mat& left, const cv::Mat& right, double t_s);
  /// A pair already checked and matched by a StereoFrontEnd (the vehicle's camera thread): the
  /// supervisor hears of the frame, and its disparity enters the obstacle grid at the pose of t_s.
  void on_frame(const FrameResult& frame);
  /// A disparity image of the upright reference view (replay, tests), captured at its t_s.
  void on_disparity(const perception::DisparityImage& disparity);

  /// The operator ends the run (Ctrl-C on the vehicle): the supervisor brings it to a controlled stop for good.
  void request_stop(const std::string& reason) { supervisor_.request_stop(reason); }

  /// One control cycle at the clock's time: reads GPS and CAN, decides, sends the commands.
  ActuatorCommand step();
  /// The cycle step() just ran, with `command` (what it returned).
  CycleRecord cycle_record(const ActuatorCommand& command) const;

  const AutopilotStatus& status() const { return status_; }
  const navigation::GpsLocalization& localization() const { return localization_; }
  const drivers::AtvLink& can_link() const { return link_; }
  const navigation::HeadingSelector& avoidance() const { return avoidance_; }
  /// The safety supervisor (its log holds every state change with its reason).
  const Supervisor& supervisor() const { return supervisor_; }
  /// The GPS fixes the last step() read, as the receiver decoded them.
  const std::vector<drivers::ReceivedFix>& last_fixes() const { return fixes_; }
  /// The last frame's upright disparity image and contour map (for pictures).
  const perception::DisparityImage& last_disparity() const { return last_disparity_; }
  const perception::ContourMap& last_contour() const { return contour_; }
  const perception::CuttingSurfaceTables& contour_tables() const { return tables_; }
  /// The last frame's fit of the ground ahead (accepted false: classified against the vehicle's plane).
  const perception::LocalGroundFit& last_ground() const { return ground_; }
  /// Frames whose ground was fitted so far (perception.ground_follow on).
  std::uint64_t ground_fits() const { return ground_fits_; }
  const AutopilotOptions& options() const { return options_; }
  /// Stereo pairs matched so far (frozen, black and unmatched frames are not counted).
  std::uint64_t frames_matched() const { return front_end_.frames_matched(); }

 private:
  void read_gps(double now_s);
  void read_can(double now_s);
  void send_commands(const ActuatorCommand& cmd, bool fault_reset);
  void observe(const perception::DisparityImage& disparity);

  const navigation::Corridor& corridor_;
  const navigation::SpeedProfile& profile_;
  const core::Clock& clock_;
  CameraRig rig_;
  AutopilotOptions options_;

  drivers::GpsReceiver gps_;
  navigation::GpsLocalization localization_;
  RouteFollower follower_;
  navigation::HeadingSelector avoidance_;
  drivers::CanBus& can_;
  drivers::AtvLink link_;
  Supervisor supervisor_;
  double last_odometry_s_ = -1.0, last_feedback_s_ = -1.0, last_estop_s_ = -1.0;
  perception::CuttingSurfaceTables tables_;
  StereoFrontEnd front_end_;
  perception::DisparityImage last_disparity_;
  perception::ContourMap contour_;
  perception::LocalGroundFit ground_;
  std::uint64_t ground_fits_ = 0;
  bool have_frame_ = false;
  std::vector<drivers::ReceivedFix> fixes_;
  AutopilotStatus status_;
};

}  // namespace sleipnir::control
