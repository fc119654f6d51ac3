#include "sleipnir/control/autopilot.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "sleipnir/control/frame_health.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/core/units.hpp"

namespace sleipnir::control {

const core::ParamTable<AutopilotOptions>& AutopilotOptions::params() {
  using O = AutopilotOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(perception), "stereo matcher of the obstacle pipeline", perception_words())
      .add(SLEIPNIR_PARAM(heading_unknown_speed_mps), "m/s", 0.3, 5.0,
           "crawl speed, straight ahead, until the GPS track gives a heading");
  return t;
}

AutopilotOptions lock_step(AutopilotOptions options) {
  options.avoidance.planner.time_budget_s = std::max(options.avoidance.planner.time_budget_s, 10.0);
  return options;
}

Autopilot::Autopilot(const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
                     const drivers::AtvProtocol& protocol, drivers::CanBus& can, drivers::ByteStream& gps,
                     const core::Clock& clock, const CameraRig& rig, AutopilotOptions options)
    : corridor_(corridor),
      profile_(profile),
      clock_(clock),
      rig_(rig),
      options_(std::move(options)),
      gps_(gps, clock, options_.gps_decoder),
      localization_(corridor.to_geodetic(Eigen::Vector2d::Zero()), options_.localization),
      follower_(corridor, profile, options_.follower),
      avoidance_(options_.avoidance),
      can_(can),
      link_(protocol, can),
      supervisor_(options_.supervisor, options_.perception != Perception::kNone),
      front_end_(rig, options_.perception, options_.stereo, options_.supervisor.black_mean_max) {
  if (options_.perception != Perception::kNone) {
    // The tables of the disparity images the front end gives (upright; coarser than the pair with
    // the dense detail).
    tables_ = perception::CuttingSurfaceTables(front_end_.output_geometry(), rig_.mount, options_.contour);
  }
  options_.ground.validate("perception.ground_follow");
}

Autopilot::~Autopilot() = default;

void Autopilot::on_stereo_pair(const cv::Mat& left, const cv::Mat& right, double t_s) {
  if (options_.perception == Perception::kNone) return;
  on_frame(front_end_.process(left, right, t_s, status_.wheel_speed_mps));
}

void Autopilot::on_frame(const FrameResult& frame) {
  if (options_.perception == Perception::kNone) return;
  supervisor_.on_camera_frame(frame.t_s, frame.health);
  if (frame.disparity) observe(*frame.disparity);
}

void Autopilot::on_disparity(const perception::DisparityImage& disparity) {
  if (options_.perception == Perception::kNone) return;
  supervisor_.on_camera_frame(disparity.t_s, FrameHealth::kGood);
  observe(disparity);
}

void Autopilot::observe(const perception::DisparityImage& disparity) {
  last_disparity_ = disparity;
  if (options_.ground.enabled) {  // the surfaces cut along the ground this frame sees (ground_plane.hpp)
    ground_ = perception::fit_local_ground(last_disparity_, tables_, options_.ground);
    ++ground_fits_;
    tables_.set_ground(ground_.ground);
  }
  if (perception::classify_contours(last_disparity_, tables_, contour_) != perception::ContourStatus::kOk) return;
  const auto pose = localization_.pose(disparity.t_s);
  if (!pose) return;
  avoidance_.observe(last_disparity_, contour_, tables_, *pose);
  have_frame_ = true;
}

void Autopilot::read_gps(double now_s) {
  fixes_.clear();
  gps_.poll(0.0, fixes_);
  // A fix read in this cycle is stamped with the cycle's time: the bytes arrived at most a cycle
  // before, whenever within the cycle the read came (later on a busy computer), and a replay,
  // which feeds each cycle the bytes that cycle read, sees the very same stamps.
  for (auto& f : fixes_) f.received_s = now_s;
  for (const auto& f : fixes_) {
    const auto verdict = localization_.add_fix(f.fix, f.received_s);
    ++status_.gps_fixes;
    GpsReport r;
    r.has_position = f.fix.has_position();
    r.rejected = verdict == navigation::FixVerdict::kRejectedJump;
    r.restarted = verdict == navigation::FixVerdict::kReinitialised;
    r.hdop = f.fix.hdop.value_or(0.0);
    r.satellites = f.fix.satellites_used.value_or(-1);
    supervisor_.on_gps(f.received_s, r);
  }
}

void Autopilot::read_can(double now_s) {
  link_.poll();
  status_.can_error_frames = link_.counters().error_frames;
  status_.can_bus_off = can_.health().bus_off;
  supervisor_.on_can_bus(status_.can_bus_off, status_.can_bus_off ? can_.name() : std::string());
  if (const auto& fb = link_.feedback()) {
    status_.feedback = fb->value;
    if (fb->time_s != last_feedback_s_) supervisor_.on_can_feedback(fb->time_s, fb->value);
    last_feedback_s_ = fb->time_s;
  }
  if (const auto& es = link_.estop()) {
    status_.estop = es->value.state;
    if (es->time_s != last_estop_s_) supervisor_.on_estop(es->time_s, es->value.state);
    last_estop_s_ = es->time_s;
  }
  if (const auto& ws = link_.wheel_speed(); ws && ws->time_s != last_odometry_s_) {
    last_odometry_s_ = ws->time_s;
    status_.wheel_speed_mps = 0.5 * (ws->value.rear_left_mps + ws->value.rear_right_mps);
    const double steer = status_.feedback ? status_.feedback->steering_angle_rad : 0.0;
    localization_.add_odometry(ws->time_s > 0.0 ? ws->time_s : now_s, status_.wheel_speed_mps, steer);
  }
}

void Autopilot::send_commands(const ActuatorCommand& cmd, bool fault_reset) {
  const auto sent = link_.send_cycle(drivers::Heartbeat{true, fault_reset}, drivers::SteeringCommand{cmd.steering_angle_rad},
                                     drivers::ThrottleCommand{std::clamp(cmd.throttle, 0.0, 1.0)},
                                     drivers::BrakeCommand{std::clamp(cmd.brake, 0.0, 1.0)});
  if (sent) {
    ++status_.control_cycles_sent;
  } else {
    ++status_.send_failures;
  }
}

ActuatorCommand Autopilot::step() {
  const double now = clock_.now_s();
  read_gps(now);
  read_can(now);
  status_.pose = localization_.pose(now);
  status_.localization = localization_.status(now);
  status_.heading_known = localization_.heading_known();
  supervisor_.on_localization(status_.localization.health == navigation::LocalizationHealth::kDegraded,
                              status_.localization.reason);
  const SupervisorDecision safety = supervisor_.update(now, status_.wheel_speed_mps);
  status_.supervisor = safety;
  if (status_.supervisor_reason != supervisor_.reason()) status_.supervisor_reason = supervisor_.reason();
  const double cap = safety.speed_cap_mps;

  ActuatorCommand cmd;
  if (!status_.pose || status_.localization.health == navigation::LocalizationHealth::kLost) {
    // No position: a controlled stop (the follower brakes without a pose).
    navigation::TruthLocalization none;
    cmd = follower_.update(now, none);
  } else if (!status_.heading_known) {
    // Standing still or crawling, the GPS track gives no heading yet: straight ahead, slowly.
    Guidance g{status_.pose->yaw_rad, options_.heading_unknown_speed_mps, false};
    navigation::TruthLocalization straight;
    navigation::Pose2D p = *status_.pose;
    straight.set(p);
    cmd = follower_.update(now, straight, &g, cap);
    cmd.steering_angle_rad = 0.0;
  } else if (have_frame_) {
    const auto& fs = follower_.status();
    const auto q = corridor_.query_near_station({status_.pose->east_m, status_.pose->north_m}, fs.station_m - 10.0,
                                                fs.station_m + 30.0);
    const auto view = navigation::make_corridor_view(corridor_, *status_.pose, q.station_m, options_.corridor_view);
    const double profile_speed = profile_.speed_at(q.station_m + 1.0);
    status_.decision = avoidance_.step(*status_.pose, view, profile_speed);
    const auto& d = *status_.decision;
    Guidance g{d.heading_rad, d.speed_mps, d.mode == navigation::SteeringMode::kStop, d.pursuit_distance_m};
    cmd = follower_.update(now, localization_, &g, cap);
  } else {
    cmd = follower_.update(now, localization_, nullptr, cap);
  }
  if (safety.hold_brake) {  // stopped or disabled: throttle closed, brake held, commands still flowing
    cmd.throttle = 0.0;
    cmd.brake = std::max(cmd.brake, options_.supervisor.stop_brake);
  }
  status_.follower = follower_.status();
  cmd.t_s = now;
  send_commands(cmd, safety.request_fault_reset);
  return cmd;
}

CycleRecord Autopilot::cycle_record(const ActuatorCommand& command) const {
  CycleRecord c;
  c.command = command;
  c.pose = status_.pose;
  c.mode = !status_.pose           ? "no pose"
           : !status_.heading_known ? "crawl"
           : status_.decision       ? navigation::to_string(status_.decision->mode)
                                    : "route";
  if (status_.decision) c.reason = status_.decision->reason;
  return c;
}

}  // namespace sleipnir::control
