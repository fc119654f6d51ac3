#include "sleipnir/eval/site_visit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include <fmt/format.h>

#include "sleipnir/core/clock.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/drivers/memory_can_bus.hpp"
#include "sleipnir/perception/rig_input.hpp"
#include "sleipnir/record/log.hpp"
#include "sleipnir/sim/fault_injection.hpp"
#include "sleipnir/sim/vehicle_world.hpp"

namespace sleipnir::eval {

const core::ParamTable<ObstaclePlacementOptions>& ObstaclePlacementOptions::params() {
  using O = ObstaclePlacementOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(cans), "", 0, 20, "trash cans placed at seeded random positions")
      .add(SLEIPNIR_PARAM(first_station_m), "m", 0.0, 1.0e6, "no can before this station")
      .add(SLEIPNIR_PARAM(last_margin_m), "m", 0.0, 1.0e6, "no can within this distance of the finish")
      .add(SLEIPNIR_PARAM(min_separation_m), "m", 0.0, 1.0e4, "along-route distance between cans")
      .add(SLEIPNIR_PARAM(edge_margin_m), "m", 0.0, 10.0, "a can stands at least this far inside the corridor")
      .add(SLEIPNIR_PARAM(min_gap_m), "m", 0.5, 20.0, "corridor left on the wider side of each can");
  return t;
}

const core::ParamTable<FootprintOptions>& FootprintOptions::params() {
  using O = FootprintOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(rear_m), "m", 0.0, 5.0, "footprint behind the rear axle")
      .add(SLEIPNIR_PARAM(front_m), "m", 0.1, 10.0, "footprint ahead of the rear axle")
      .add(SLEIPNIR_PARAM(half_width_m), "m", 0.1, 3.0, "half the vehicle's width");
  return t;
}

const core::ParamTable<SiteVisitOptions>& SiteVisitOptions::params() {
  using O = SiteVisitOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(physics_dt_s), "s", 0.0005, 0.02, "integration step of the plant and the ECU")
      .add(SLEIPNIR_PARAM(control_rate_hz), "Hz", 1.0, 200.0, "the autopilot's cycle")
      .add(SLEIPNIR_PARAM(camera_rate_hz), "Hz", 0.5, 60.0, "stereo frames rendered per second")
      .add(SLEIPNIR_PARAM(time_limit_s), "s", 0.0, 1.0e6, "0: three times the profile's time plus 60 s")
      .add(SLEIPNIR_PARAM(stand_limit_s), "s", 0.0, 1.0e6,
           "a trial whose vehicle has stood this long, with no injected fault in force, ends there (0: it runs to the time limit)")
      .add(SLEIPNIR_PARAM(antenna_height_m), "m", 0.0, 5.0, "GPS antenna above the ground")
      .add(SLEIPNIR_PARAM(camera_scale), "", 0.1, 1.0,
           "trials render sim.camera at this fraction of its resolution and focal length (quick trials)")
      .nest(SLEIPNIR_PARAM(obstacles))
      .nest(SLEIPNIR_PARAM(footprint))
      .nest(SLEIPNIR_PARAM(course))
      .nest(SLEIPNIR_PARAM(raw_frame));
  return t;
}

std::vector<sim::Obstacle> place_cans(const navigation::Corridor& corridor, const ObstaclePlacementOptions& o,
                                 std::uint32_t seed) {
  std::vector<sim::Obstacle> cans;
  if (o.cans == 0) return cans;
  const double s0 = o.first_station_m, s1 = corridor.length_m() - o.last_margin_m;
  if (s1 - s0 < (o.cans - 1) * o.min_separation_m) {
    throw core::InputError(corridor.route().source, "",
                           fmt::format("{:.0f} m of route between stations {:.0f} and {:.0f} m cannot hold {} cans {:.0f} m apart",
                                       std::max(0.0, s1 - s0), s0, s1, o.cans, o.min_separation_m));
  }
  std::mt19937 rng(seed);
  const double can_radius = sim::trash_can(0, 0).radius_m;
  // Stations: uniform, then spread to the minimum separation by rejection (bounded tries).
  std::vector<double> stations;
  for (int attempt = 0; attempt < 10000 && int(stations.size()) < o.cans; ++attempt) {
    const double s = std::uniform_real_distribution<double>(s0, s1)(rng);
    bool ok = true;
    for (double t : stations) ok = ok && std::abs(t - s) >= o.min_separation_m;
    if (ok) stations.push_back(s);
  }
  std::sort(stations.begin(), stations.end());
  for (double s : stations) {
    const std::size_t seg = corridor.segment_at_station(s);
    const double w = corridor.half_width_m(seg);
    const double max_offset = w - o.edge_margin_m - can_radius;
    // The wider side (w + |off| - r) must leave min_gap_m: always true when w - r >= gap.
    if (max_offset < 0.0 || 2.0 * w - 2.0 * can_radius - o.edge_margin_m < o.min_gap_m) {
      throw core::InputError(corridor.route().source, "",
                             fmt::format("the corridor at station {:.0f} m ({:.1f} m half-width) is too narrow for a passable can",
                                         s, w));
    }
    const double off = std::uniform_real_distribution<double>(-max_offset, max_offset)(rng);
    const double yaw = corridor.heading_at_station_rad(s);
    const Eigen::Vector2d p = corridor.point_at_station(s) + off * Eigen::Vector2d(-std::sin(yaw), std::cos(yaw));
    cans.push_back(sim::trash_can(p.x(), p.y()));
  }
  return cans;
}

double footprint_clearance_m(const FootprintOptions& f, double east_m, double north_m, double yaw_rad, const sim::Obstacle& ob) {
  // The obstacle's centre in the body frame, then its distance to the footprint rectangle.
  const double dx = ob.east_m - east_m, dy = ob.north_m - north_m;
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  const double bx = c * dx + s * dy, by = -s * dx + c * dy;
  const double ex = std::max({-f.rear_m - bx, 0.0, bx - f.front_m});
  const double ey = std::max(std::abs(by) - f.half_width_m, 0.0);
  return std::hypot(ex, ey) - ob.radius_m;
}

nlohmann::json SiteVisitSummary::to_json() const {
  nlohmann::json j = route.to_json();
  j["collisions"] = collisions;
  j["min_clearance_m"] = std::isfinite(min_clearance_m) ? nlohmann::json(min_clearance_m) : nlohmann::json(nullptr);
  j["seed"] = seed;
  j["succeeded"] = succeeded();
  j["frames"] = frames;
  j["max_position_error_m"] = max_position_error_m;
  j["perception_ms_mean"] = perception_ms_mean;
  nlohmann::json obs = nlohmann::json::array();
  for (const auto& o : obstacles) {
    nlohmann::json ob = {{"kind", to_string(o.kind)}, {"east_m", o.east_m}, {"north_m", o.north_m}, {"radius_m", o.radius_m}};
    if (!course.is_null()) {  // a harder course's (the paper's summary keeps its keys)
      ob["height_m"] = o.height_m;
      ob["albedo"] = o.albedo;
      if (o.kind == sim::ObstacleKind::kGrass) {  // a band: its rectangle
        ob["length_m"] = o.length_m;
        ob["width_m"] = o.width_m;
        ob["yaw_rad"] = o.yaw_rad;
      }
    }
    if (o.traversable) ob["traversable"] = true;
    const std::size_t i = obs.size();
    if (!course.is_null() && i < hit_t_s.size() && hit_t_s[i] >= 0.0) ob["hit_t_s"] = hit_t_s[i];
    obs.push_back(ob);
  }
  j["obstacles"] = obs;
  if (!raw_frame.is_null()) j["raw_frame"] = raw_frame;
  if (!ground_follow.is_null()) j["ground_follow"] = ground_follow;
  if (!course.is_null()) {
    j["course"] = course;
    j["course"]["standing_s"] = standing_s;
  }
  // Injected faults and the safety supervisor (faults.hpp, fault_response.hpp).
  nlohmann::json faults_json = nlohmann::json::array();
  for (const auto& f : faults) faults_json.push_back(f.to_json());
  j["faults"] = faults_json;
  j["faults_ok"] = faults_ok();
  j["supervisor_log"] = control::to_json(supervisor_log);
  return j;
}

bool SiteVisitSummary::faults_ok() const {
  return std::all_of(faults.begin(), faults.end(), [](const sim::FaultResponse& f) { return f.ok(); });
}

bool uses_raw_frame(const SiteVisitOptions& o) {
  return o.raw_frame.enabled && o.camera.layout == "mirror_box" && o.autopilot.perception != control::Perception::kNone;
}

sim::StereoCameraOptions trial_camera(const SiteVisitOptions& o, std::uint32_t seed) {
  auto cam = o.camera;
  cam.seed = int(seed);
  cam.width_px = std::max(32, int(std::lround(cam.width_px * o.camera_scale)) / 2 * 2);
  cam.height_px = std::max(32, int(std::lround(cam.height_px * o.camera_scale)) / 2 * 2);
  cam.focal_px *= o.camera_scale;
  if (uses_raw_frame(o)) cam.optics = draw_trial_optics(o.raw_frame, seed);
  return cam;
}

namespace {

// One site-visit trial, stage by stage: each physics step the world's side (the e-stop, the
// receiver, the ECU), at the camera's rate a rendered frame, at the control rate the stack and the
// trial's scoring, and then the plant. Everything the stack sees crosses a wire format.
class SiteVisitRun {
 public:
  SiteVisitRun(const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
               const std::vector<sim::Obstacle>& obstacles, const SiteVisitOptions& o, std::uint32_t seed,
               const ProgressFn& progress, record::LogWriter* recorder, control::StackObserver* observer,
               const std::function<bool()>& cancelled)
      : corridor_(corridor),
        profile_(profile),
        obstacles_(obstacles),
        o_(o),
        progress_(progress),
        cancelled_(cancelled),
        recorder_(recorder),
        observer_(observer),
        scene_(o.world, obstacles),
        renderer_(trial_camera(o, seed)),
        raw_box_(uses_raw_frame(o) ? std::optional(trial_mirror_box(o.raw_frame, renderer_.options(), seed)) : std::nullopt),
        raw_rig_(raw_box_ ? std::optional(perception::RigInput::from_mirror_box(*raw_box_, {})) : std::nullopt),
        raw_ground_(raw_rig_ && o.raw_frame.ground_calibration
                        ? std::optional(trial_mount(o.raw_frame, renderer_.options(), *raw_rig_, o.autopilot.stereo,
                                                    o.camera.mount, seed))
                        : std::nullopt),
        protocol_(drivers::AtvProtocol::load()),
        bus_(clock_),
        computer_node_(bus_.attach("computer")),
        vehicle_(corridor, bus_, protocol_, world_options(o, seed)),
        fault_monitor_(o.faults, o.autopilot.supervisor,
                       sim::fault_timing(o.control_rate_hz, vehicle_.options().gps, o.ecu, o.autopilot)),
        gps_line_("sim-gps"),
        observed_can_(observer ? std::make_unique<control::ObservedCanBus>(
                                     recorder ? recorder->tap_can(*computer_node_, clock_) : *computer_node_, clock_, *observer)
                               : nullptr),
        autopilot_(corridor, profile, protocol_,
                   observed_can_ ? *observed_can_ : recorder ? recorder->tap_can(*computer_node_, clock_) : *computer_node_,
                   recorder ? recorder->tap_gps(gps_line_, clock_) : gps_line_, clock_,
                   stack_rig(), control::lock_step(o.autopilot)) {
    // The log keeps the rig the raw frames are rectified through, so its replay rectifies them alike.
    if (recorder_ && raw_box_) recorder_->rectified_by(stack_rig(), raw_box_->to_yaml());
    auto& s = result_.summary;
    s.seed = seed;
    s.obstacles = obstacles;
    s.hit_t_s.assign(obstacles.size(), -1.0);
    if (raw_box_) s.raw_frame = raw_frame_json();
    s.route.min_boundary_distance_m = std::numeric_limits<double>::infinity();
    s.min_clearance_m = std::numeric_limits<double>::infinity();
    if (!o.course.is_paper()) {  // what the trial's world drew (course.hpp)
      s.course = {{"sun_azimuth_rad", o.world.sun_azimuth_rad},
                  {"sun_elevation_rad", o.world.sun_elevation_rad},
                  {"ground_albedo", o.world.terrain.albedo},
                  {"ground_texture_contrast", o.world.terrain.texture_contrast},
                  {"undulation_m", o.world.terrain.undulation_m}};
    }
  }

  SiteVisitResult run() {
    const double time_limit = o_.time_limit_s > 0.0 ? o_.time_limit_s : 3.0 * profile_.time_s() + 60.0;
    // The clock ticks whole microseconds (exact in a log's microsecond timestamps, for replay).
    const long long dt_us = std::max(1LL, std::llround(o_.physics_dt_s * 1e6));
    const double dt = double(dt_us) / 1e6;
    const long control_every = std::max(1L, std::lround(1.0 / (o_.control_rate_hz * dt)));
    const long camera_every = std::max(1L, std::lround(1.0 / (o_.camera_rate_hz * dt)));
    const long estop_every = std::max(1L, std::lround(0.1 / dt));
    for (long step = 0;; ++step) {
      const double t = clock_.now_s();
      world_step(t, step % estop_every == 0);
      if (step % camera_every == 0 && o_.autopilot.perception != control::Perception::kNone) camera_step(t);
      if (step % control_every == 0) {
        if (cancelled_ && cancelled_()) {
          result_.interrupted = true;
          break;
        }
        if (control_step(t, time_limit)) break;
      }
      physics_step(dt);
      clock_.set(double((step + 1) * dt_us) / 1e6);
    }
    auto& s = result_.summary;
    s.route.time_s = clock_.now_s();
    s.route.mean_speed_mps = s.route.time_s > 0.0 ? s.route.distance_m / s.route.time_s : 0.0;
    s.perception_ms_mean = s.frames > 0 ? perception_ms_ / s.frames : 0.0;
    if (autopilot_.options().ground.enabled && autopilot_.options().perception != control::Perception::kNone) {
      s.ground_follow = {{"frames", ground_.frames}, {"accepted", ground_.accepted},
                         {"max_abs_height_m", ground_.max_height_m}, {"max_abs_slope_x", ground_.max_slope_x},
                         {"max_abs_slope_y", ground_.max_slope_y}};
    }
    if (!s.route.completed && !s.course.is_null()) note_what_it_stood_before(vehicle_.state());
    s.faults = fault_monitor_.responses();
    s.supervisor_log = autopilot_.supervisor().log();
    if (progress_) progress_(1.0, s.route.time_s);
    return std::move(result_);
  }

 private:
  // The rig as the stack sees it: the calibrated rig's rectified geometry, or the renderer's ideal one.
  control::CameraRig stack_rig() const {
    return {raw_rig_ ? raw_rig_->geometry() : renderer_.geometry(), raw_ground_ ? raw_ground_->mount : o_.camera.mount,
            renderer_.mirror_box()};
  }

  // What the raw-frame trial drew and calibrated: the optics, the rig's fit and the stack's mount.
  nlohmann::json raw_frame_json() const {
    const auto& m = renderer_.options().optics;
    nlohmann::json j{{"optics", {{"k1", m.k1}, {"k2", m.k2}, {"p1", m.p1}, {"p2", m.p2},
                                 {"upper_deg", {m.upper_rx_deg, m.upper_ry_deg, m.upper_rz_deg}},
                                 {"lower_deg", {m.lower_rx_deg, m.lower_ry_deg, m.lower_rz_deg}}}}};
    const auto mount = stack_rig().mount;
    j["mount"] = {{"pitch_rad", mount.pitch_rad}, {"roll_rad", mount.roll_rad}, {"height_m", mount.height_m},
                  {"calibrated", raw_ground_.has_value()}};
    if (raw_ground_) j["ground"] = {{"points", raw_ground_->points}, {"inliers", raw_ground_->inliers}, {"rms_m", raw_ground_->rms_m}};
    return j;
  }

  static sim::VehicleWorldOptions world_options(const SiteVisitOptions& o, std::uint32_t seed) {
    sim::VehicleWorldOptions w;
    w.antenna_height_m = o.antenna_height_m;
    w.vehicle = o.vehicle;
    w.gps = o.gps;
    w.gps.seed = int(seed);
    w.ecu = o.ecu;
    w.ecu.seed = int(seed);
    w.faults = o.faults;
    return w;
  }

  // The world's side (the e-stop, the receiver's bytes, the ECU, with the faults' hooks); the
  // driver's data requests go back to the receiver.
  void world_step(double t, bool estop_due) {
    const auto bytes = vehicle_.step_inputs(t, t, estop_due);
    if (!bytes.empty()) gps_line_.push(bytes);
    const auto host = gps_line_.take_written();
    if (!host.empty()) vehicle_.receive_from_host(host);
  }

  // A rendered frame to the stack; the frame with an obstacle nearest in full view is kept.
  void camera_step(double t) {
    const auto& x = vehicle_.state();
    auto frame = renderer_.render(scene_, scene_.settle(x.east_m, x.north_m, x.yaw_rad), t, frame_index_++);
    const bool delivered = sim::apply_camera_fault(o_.faults.camera_at(t), frame, held_frame_);  // faults: the camera
    if (recorder_ && delivered) {
      recorder_->camera_frame(t, renderer_.mirror_box() ? frame.frame : frame.left,
                              renderer_.mirror_box() ? cv::Mat() : frame.right);
    }
    const auto t0 = std::chrono::steady_clock::now();
    if (delivered && raw_rig_) {  // the raw frame, rectified as on the vehicle
      cv::Mat reference, other;
      raw_rig_->rectify(frame.frame, cv::Mat(), reference, other, "sim camera");
      autopilot_.on_stereo_pair(reference, other, t);
    } else if (delivered) {
      autopilot_.on_stereo_pair(frame.left, frame.right, t);
    }
    perception_ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (autopilot_.ground_fits() != ground_.frames) {  // the frame was matched and its ground fitted
      ground_.frames = autopilot_.ground_fits();
      const auto& g = autopilot_.last_ground();
      if (g.accepted) {
        ++ground_.accepted;
        ground_.max_height_m = std::max(ground_.max_height_m, std::abs(g.ground.height_m));
        ground_.max_slope_x = std::max(ground_.max_slope_x, std::abs(g.ground.slope_x));
        ground_.max_slope_y = std::max(ground_.max_slope_y, std::abs(g.ground.slope_y));
      }
    }
    if (observer_ && delivered) {
      observer_->on_camera_frame(t, renderer_.mirror_box() ? frame.frame : frame.left,
                                 renderer_.mirror_box() ? cv::Mat() : frame.right, autopilot_);
    }
    ++result_.summary.frames;
    if (delivered) keep_closest(t, frame);
  }

  // The paper's Fig. 3 for the report: at least 4 m away, 100 pixels large, not cut by the edges.
  void keep_closest(double t, const sim::StereoFrame& frame) {
    const auto& x = vehicle_.state();
    double in_view_m = std::numeric_limits<double>::infinity();
    const cv::Rect inner(1, 1, frame.left.cols - 2, frame.left.rows - 2);
    for (const auto& b : frame.boxes)
      if (b.obstacle >= 0 && !obstacles_[std::size_t(b.obstacle)].traversable && b.visible_px >= 100 && b.range_m >= 4.0 &&
          (b.box_px & inner) == b.box_px)
        in_view_m = std::min(in_view_m, b.range_m);
    auto& closest = result_.closest;
    if (!std::isfinite(in_view_m) || (closest.t_s >= 0.0 && in_view_m >= closest_in_view_m_)) return;
    closest_in_view_m_ = in_view_m;
    double c = std::numeric_limits<double>::infinity();
    for (const auto& ob : obstacles_)
      if (!ob.traversable) c = std::min(c, footprint_clearance_m(o_.footprint, x.east_m, x.north_m, x.yaw_rad, ob));
    closest.t_s = t;
    closest.clearance_m = c;
    closest.left = frame.left.clone();
    closest.disparity = autopilot_.last_disparity();
    closest.truth = renderer_.mirror_box() ? control::untranspose(frame.truth) : frame.truth;
    closest.decision = autopilot_.status().decision;
    closest.histogram = autopilot_.avoidance().histogram().values();
    if (autopilot_.status().pose) closest.pose = *autopilot_.status().pose;
  }

  // The stack's cycle and the trial's scoring; true when the trial is over.
  bool control_step(double t, double time_limit) {
    const auto& x = vehicle_.state();
    const auto cycle = autopilot_.cycle_record(autopilot_.step());
    const auto& st = autopilot_.status();
    const auto& fs = st.follower;
    const auto q = corridor_.query_near_station({x.east_m, x.north_m}, fs.station_m - 20.0, fs.station_m + 40.0);
    auto& s = result_.summary;
    SiteVisitSample sample;
    sample.truth = {t, x.east_m, x.north_m, x.yaw_rad, x.speed_mps, x.steering_angle_rad, q.station_m,
                    q.lateral_offset_m, q.boundary_distance_m, q.inside};
    if (cycle.pose) {
      sample.est_east_m = cycle.pose->east_m;
      sample.est_north_m = cycle.pose->north_m;
      sample.est_yaw_rad = cycle.pose->yaw_rad;
      s.max_position_error_m = std::max(s.max_position_error_m, std::hypot(cycle.pose->east_m - x.east_m, cycle.pose->north_m - x.north_m));
    }
    sample.mode = cycle.mode;
    sample.reason = cycle.reason;
    if (recorder_) recorder_->control_cycle(cycle.command, cycle.mode);
    if (observer_) {
      observer_->on_truth({t, x.east_m, x.north_m, x.yaw_rad, x.speed_mps, 0.0});
      observer_->on_cycle(autopilot_, cycle);
    }
    sample.clearance_m = score_clearance(x, t);
    if (x.speed_mps < 0.05 && t > 1.0) s.standing_s += 1.0 / o_.control_rate_hz;  // standing after the start
    s.route.max_abs_lateral_offset_m = std::max(s.route.max_abs_lateral_offset_m, std::abs(q.lateral_offset_m));
    s.route.min_boundary_distance_m = std::min(s.route.min_boundary_distance_m, q.boundary_distance_m);
    if (was_inside_ && !q.inside) ++s.route.corridor_exits;
    was_inside_ = q.inside;
    result_.track.push_back(sample);
    fault_monitor_.observe(t, x.speed_mps, s.route.distance_m, st.supervisor);  // faults: the response

    const double fraction = std::clamp(q.station_m / corridor_.length_m(), 0.0, 1.0);
    if (progress_ && fraction >= next_progress_) {
      progress_(fraction, t);
      next_progress_ = fraction + 0.01;
    }
    // Finished: the stack says so and the vehicle stands.
    if (fs.finished && x.speed_mps < 0.05) {
      s.route.completed = true;
      s.route.stop_reason = "finished";
      return true;
    }
    // After a fault without end (DISABLE, ...) the trial is over once the vehicle has stood 2 s.
    standing_since_ = x.speed_mps < 0.05 && st.supervisor.stop_commanded() ? (standing_since_ < 0.0 ? t : standing_since_) : -1.0;
    if (o_.faults.permanent_fault_by(t) && standing_since_ >= 0.0 && t - standing_since_ >= 2.0) {
      s.stopped_for_good = true;
      s.route.stop_reason = "stopped: " + st.supervisor_reason;
      return true;
    }
    // A stand with no fault in force (before an obstacle the stack takes for a wall): over at the stand limit.
    stood_since_ = x.speed_mps < 0.05 && t > 1.0 && !o_.faults.fault_in_force(t) ? (stood_since_ < 0.0 ? t : stood_since_) : -1.0;
    if (o_.stand_limit_s > 0.0 && stood_since_ >= 0.0 && t - stood_since_ >= o_.stand_limit_s) {
      s.route.stop_reason = fmt::format("stood {:.0f} s", o_.stand_limit_s);
      return true;
    }
    if (t >= time_limit) {
      s.route.stop_reason = "time limit";
      return true;
    }
    return false;
  }

  // A harder course's trial that ended standing short of the finish: the nearest obstacle ahead of
  // the footprint (within 15 m and 4 m either side), so that a failure's cause can be read from the
  // trial file ("stood 5.8 m before grass 0.52 m tall").
  void note_what_it_stood_before(const sim::VehicleState& x) {
    if (!(x.speed_mps < 0.05)) return;
    const double c = std::cos(x.yaw_rad), s = std::sin(x.yaw_rad);
    const Eigen::Vector2d nose = Eigen::Vector2d(x.east_m, x.north_m) + o_.footprint.front_m * Eigen::Vector2d(c, s);
    int best = -1;
    double best_d = 15.0;
    for (std::size_t i = 0; i < obstacles_.size(); ++i) {
      const auto& ob = obstacles_[i];
      double d;
      Eigen::Vector2d to;
      if (ob.kind == sim::ObstacleKind::kGrass) {  // from the nose to the nearest point of the band's rectangle
        const Eigen::Vector2d along(std::cos(ob.yaw_rad), std::sin(ob.yaw_rad)), across(-along.y(), along.x());
        const Eigen::Vector2d r = nose - Eigen::Vector2d(ob.east_m, ob.north_m);
        const double a = std::clamp(r.dot(along), -0.5 * ob.length_m, 0.5 * ob.length_m);
        const double b = std::clamp(r.dot(across), -0.5 * ob.width_m, 0.5 * ob.width_m);
        to = Eigen::Vector2d(ob.east_m, ob.north_m) + a * along + b * across - nose;
        d = to.norm();
      } else {
        to = Eigen::Vector2d(ob.east_m, ob.north_m) - nose;
        d = footprint_clearance_m(o_.footprint, x.east_m, x.north_m, x.yaw_rad, ob);
      }
      const double ahead = to.x() * c + to.y() * s, beside = -to.x() * s + to.y() * c;
      if (ahead >= -0.1 && std::abs(beside) <= 4.0 && d < best_d) {
        best_d = d;
        best = int(i);
      }
    }
    if (best < 0) return;
    const auto& ob = obstacles_[std::size_t(best)];
    result_.summary.course["stood_before"] = {{"obstacle", best}, {"kind", to_string(ob.kind)}, {"distance_m", std::max(best_d, 0.0)},
                                              {"height_m", ob.height_m}};
  }

  // The footprint's clearance to the nearest obstacle; each obstacle first overlapped is a collision.
  // The vehicle drives over a traversable one (a flat rock): neither clearance nor collision.
  double score_clearance(const sim::VehicleState& x, double t) {
    auto& s = result_.summary;
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < obstacles_.size(); ++i) {
      if (obstacles_[i].traversable) continue;
      const double c = footprint_clearance_m(o_.footprint, x.east_m, x.north_m, x.yaw_rad, obstacles_[i]);
      nearest = std::min(nearest, c);
      if (c < 0.0 && s.hit_t_s[i] < 0.0) {  // first overlap of this obstacle
        ++s.collisions;
        s.hit_t_s[i] = t;
      }
    }
    s.min_clearance_m = std::min(s.min_clearance_m, nearest);
    return nearest;
  }

  void physics_step(double dt) { result_.summary.route.distance_m += vehicle_.step_plant(dt); }

  const navigation::Corridor& corridor_;
  const navigation::SpeedProfile& profile_;
  const std::vector<sim::Obstacle>& obstacles_;
  const SiteVisitOptions& o_;
  const ProgressFn& progress_;
  const std::function<bool()>& cancelled_;
  record::LogWriter* recorder_;
  control::StackObserver* observer_;
  core::SimClock clock_;
  const sim::World scene_;
  const sim::StereoRenderer renderer_;
  // sim.site_visit.raw_frame on: the trial's calibrated mirror box and the rig made of it.
  const std::optional<perception::MirrorBox> raw_box_;
  const std::optional<perception::RigInput> raw_rig_;
  const std::optional<perception::GroundPlaneFit> raw_ground_;  // ground_calibration: the stack's mount
  const drivers::AtvProtocol protocol_;
  // The vehicle's bus: the computer, then (in the world) the actuator ECU and the e-stop receiver.
  drivers::MemoryCanNetwork bus_;
  std::unique_ptr<drivers::MemoryCanNode> computer_node_;
  sim::VehicleWorld vehicle_;
  sim::FaultResponseMonitor fault_monitor_;
  drivers::MemoryStream gps_line_;  // the receiver's serial line
  std::unique_ptr<control::ObservedCanBus> observed_can_;  // before autopilot_, which is built on it
  control::Autopilot autopilot_;
  sim::StereoFrame held_frame_;
  SiteVisitResult result_;
  bool was_inside_ = true;
  struct GroundFollowCount {
    std::uint64_t frames = 0, accepted = 0;
    double max_height_m = 0.0, max_slope_x = 0.0, max_slope_y = 0.0;
  } ground_;  // the stack's fits of the ground ahead, for the summary
  double next_progress_ = 0.0, perception_ms_ = 0.0, closest_in_view_m_ = std::numeric_limits<double>::infinity();
  double standing_since_ = -1.0;
  double stood_since_ = -1.0;  // standing with no fault in force since (-1: moving)
  std::uint64_t frame_index_ = 0;
};

}  // namespace

SiteVisitResult run_site_visit(const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
                               const std::vector<sim::Obstacle>& obstacles, const SiteVisitOptions& o, std::uint32_t seed,
                               const ProgressFn& progress, record::LogWriter* recorder,
                               control::StackObserver* observer, const std::function<bool()>& cancelled) {
  return SiteVisitRun(corridor, profile, obstacles, o, seed, progress, recorder, observer, cancelled).run();
}

}  // namespace sleipnir::eval
