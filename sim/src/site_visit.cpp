#include "sleipnir/sim/site_visit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include <fmt/format.h>

#include "sleipnir/core/clock.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/drivers/memory_can_bus.hpp"
#include "sleipnir/sim/fault_injection.hpp"
#include "sleipnir/sim/trial_log.hpp"

namespace sleipnir::sim {

const core::ParamTable<ObstaclePlacementOptions>& ObstaclePlacementOptions::params() {
  using O = ObstaclePlacementOptions;
  static const auto t = core::ParamTable<O>()
      .add("cans", &O::cans, "", 0, 20, "trash cans placed at seeded random positions")
      .add("first_station_m", &O::first_station_m, "m", 0.0, 1.0e6, "no can before this station")
      .add("last_margin_m", &O::last_margin_m, "m", 0.0, 1.0e6, "no can within this distance of the finish")
      .add("min_separation_m", &O::min_separation_m, "m", 0.0, 1.0e4, "along-route distance between cans")
      .add("edge_margin_m", &O::edge_margin_m, "m", 0.0, 10.0, "a can stands at least this far inside the corridor")
      .add("min_gap_m", &O::min_gap_m, "m", 0.5, 20.0, "corridor left on the wider side of each can");
  return t;
}

const core::ParamTable<FootprintOptions>& FootprintOptions::params() {
  using O = FootprintOptions;
  static const auto t = core::ParamTable<O>()
      .add("rear_m", &O::rear_m, "m", 0.0, 5.0, "footprint behind the rear axle")
      .add("front_m", &O::front_m, "m", 0.1, 10.0, "footprint ahead of the rear axle")
      .add("half_width_m", &O::half_width_m, "m", 0.1, 3.0, "half the vehicle's width");
  return t;
}

const core::ParamTable<SiteVisitOptions>& SiteVisitOptions::params() {
  using O = SiteVisitOptions;
  static const auto t = core::ParamTable<O>()
      .add("physics_dt_s", &O::physics_dt_s, "s", 0.0005, 0.02, "integration step of the plant and the ECU")
      .add("control_rate_hz", &O::control_rate_hz, "Hz", 1.0, 200.0, "the autopilot's cycle")
      .add("camera_rate_hz", &O::camera_rate_hz, "Hz", 0.5, 60.0, "stereo frames rendered per second")
      .add("time_limit_s", &O::time_limit_s, "s", 0.0, 1.0e6, "0: three times the profile's time plus 60 s")
      .add("antenna_height_m", &O::antenna_height_m, "m", 0.0, 5.0, "GPS antenna above the ground")
      .add("camera_scale", &O::camera_scale, "", 0.1, 1.0,
           "trials render sim.camera at this fraction of its resolution and focal length (quick trials)")
      .nest("obstacles", &O::obstacles)
      .nest("footprint", &O::footprint);
  return t;
}

std::vector<Obstacle> place_cans(const navigation::Corridor& corridor, const ObstaclePlacementOptions& o,
                                 std::uint32_t seed) {
  std::vector<Obstacle> cans;
  if (o.cans == 0) return cans;
  const double s0 = o.first_station_m, s1 = corridor.length_m() - o.last_margin_m;
  if (s1 - s0 < (o.cans - 1) * o.min_separation_m) {
    throw core::InputError(corridor.route().source, "",
                           fmt::format("{:.0f} m of route between stations {:.0f} and {:.0f} m cannot hold {} cans {:.0f} m apart",
                                       std::max(0.0, s1 - s0), s0, s1, o.cans, o.min_separation_m));
  }
  std::mt19937 rng(seed);
  const double can_radius = trash_can(0, 0).radius_m;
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
    cans.push_back(trash_can(p.x(), p.y()));
  }
  return cans;
}

double footprint_clearance_m(const FootprintOptions& f, double east_m, double north_m, double yaw_rad, const Obstacle& ob) {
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
    obs.push_back({{"kind", to_string(o.kind)}, {"east_m", o.east_m}, {"north_m", o.north_m}, {"radius_m", o.radius_m}});
  }
  j["obstacles"] = obs;
  // Injected faults and the safety supervisor (faults.hpp, fault_response.hpp).
  nlohmann::json faults_json = nlohmann::json::array();
  for (const auto& f : faults) faults_json.push_back(f.to_json());
  j["faults"] = faults_json;
  j["faults_ok"] = faults_ok();
  nlohmann::json log = nlohmann::json::array();
  for (const auto& e : supervisor_log) {
    log.push_back({{"t_s", e.t_s}, {"from", control::to_string(e.from)}, {"to", control::to_string(e.to)},
                   {"cause", control::to_string(e.cause)}, {"reason", e.reason}});
  }
  j["supervisor_log"] = log;
  return j;
}

bool SiteVisitSummary::faults_ok() const {
  return std::all_of(faults.begin(), faults.end(), [](const FaultResponse& f) { return f.ok(); });
}

control::AutopilotOptions lock_step(control::AutopilotOptions options) {
  options.avoidance.planner.time_budget_s = std::max(options.avoidance.planner.time_budget_s, 10.0);
  return options;
}

StereoCameraOptions trial_camera(const SiteVisitOptions& o, std::uint32_t seed) {
  auto cam = o.camera;
  cam.seed = int(seed);
  cam.width_px = std::max(32, int(std::lround(cam.width_px * o.camera_scale)) / 2 * 2);
  cam.height_px = std::max(32, int(std::lround(cam.height_px * o.camera_scale)) / 2 * 2);
  cam.focal_px *= o.camera_scale;
  return cam;
}

SiteVisitResult run_site_visit(const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
                               const std::vector<Obstacle>& obstacles, const SiteVisitOptions& o, std::uint32_t seed,
                               const ProgressFn& progress, TrialLogWriter* record) {
  core::SimClock clock;
  const World world(o.world, obstacles);
  const StereoRenderer renderer(trial_camera(o, seed));
  const auto protocol = drivers::AtvProtocol::load();

  // The vehicle's bus: the computer, the actuator ECU and the e-stop receiver.
  drivers::MemoryCanNetwork bus(clock);
  auto computer_node = bus.attach("computer");
  auto ecu_node = bus.attach("ecu");
  auto estop_node = bus.attach("estop");
  ActuatorEcu ecu(protocol, *ecu_node, o.ecu);
  drivers::AtvCommandEncoder estop_encoder(protocol);

  // The receiver's serial line.
  auto gps_options = o.gps;
  gps_options.seed = int(seed);
  GpsEmulator receiver(corridor.to_geodetic(Eigen::Vector2d::Zero()), gps_options);
  // Faults hook: the receiver's scheduled no-fix spells; the response monitor.
  schedule_receiver_faults(o.faults, receiver);
  FaultResponseMonitor fault_monitor(o.faults, o.autopilot.supervisor,
                                     fault_timing(o.control_rate_hz, gps_options, o.ecu, o.autopilot));
  StereoFrame held_frame;
  double standing_since = -1.0;
  drivers::MemoryStream gps_line("sim-gps");

  control::CameraRig rig{renderer.geometry(), o.camera.mount, renderer.mirror_box()};
  drivers::ByteStream& stack_gps = record ? record->tap_gps(gps_line, clock) : gps_line;
  drivers::CanBus& stack_can = record ? record->tap_can(*computer_node, clock) : *computer_node;
  control::Autopilot autopilot(corridor, profile, protocol, stack_can, stack_gps, clock, rig, lock_step(o.autopilot));

  VehicleState start;
  const double yaw0 = corridor.heading_at_station_rad(0.0);
  start.east_m = corridor.waypoint_enu(0).x();
  start.north_m = corridor.waypoint_enu(0).y();
  start.yaw_rad = yaw0;
  VehicleModel plant(o.vehicle, start);

  const double time_limit = o.time_limit_s > 0.0 ? o.time_limit_s : 3.0 * profile.time_s() + 60.0;
  // The clock ticks whole microseconds (exact in a log's microsecond timestamps, for replay).
  const long long dt_us = std::max(1LL, std::llround(o.physics_dt_s * 1e6));
  const double dt = double(dt_us) / 1e6;
  const long control_every = std::max(1L, std::lround(1.0 / (o.control_rate_hz * dt)));
  const long camera_every = std::max(1L, std::lround(1.0 / (o.camera_rate_hz * dt)));
  const long estop_every = std::max(1L, std::lround(0.1 / dt));

  SiteVisitResult result;
  auto& s = result.summary;
  s.seed = seed;
  s.obstacles = obstacles;
  s.route.min_boundary_distance_m = std::numeric_limits<double>::infinity();
  s.min_clearance_m = std::numeric_limits<double>::infinity();
  std::vector<bool> hit(obstacles.size(), false);
  bool was_inside = true;
  double next_progress = 0.0;
  double perception_ms = 0.0;
  std::uint64_t frame_index = 0;
  double closest_in_view_m = std::numeric_limits<double>::infinity();

  for (long step = 0;; ++step) {
    const double t = clock.now_s();
    const auto& x = plant.state();

    // The world's side: e-stop RUN, the receiver's bytes, the ECU.
    if (step % estop_every == 0) {
      drivers::CanFrame f;
      if (estop_encoder.encode(drivers::EstopStatus{o.faults.estop_at(t)}, f)) {  // faults hook: the e-stop
        estop_node->send(f);
      }
    }
    GpsTruth truth{x.east_m, x.north_m, o.antenna_height_m, x.speed_mps * std::cos(x.yaw_rad),
                   x.speed_mps * std::sin(x.yaw_rad), 0.0};
    truth.north_m += o.faults.gps_offset_north_m(t);  // faults hook: a position jump
    auto bytes = receiver.step(t, truth);
    if (o.faults.gps_dropped(t)) bytes.clear();  // faults hook: a dropout
    if (!bytes.empty()) gps_line.push(bytes);
    const auto host = gps_line.take_written();
    if (!host.empty()) receiver.receive_from_host(host);
    ecu.set_wheel_speeds({x.speed_mps, x.speed_mps, x.speed_mps, x.speed_mps});
    bus.impair(o.faults.can_at(t));            // faults hook: CAN loss or delay
    ecu.set_internal_fault(o.faults.ecu_fault_at(t));  // faults hook: an ECU fault
    ecu.step(t);

    // The camera.
    if (step % camera_every == 0 && o.autopilot.perception != "none") {
      auto frame = renderer.render(world, world.settle(x.east_m, x.north_m, x.yaw_rad), t, frame_index++);
      const bool delivered = apply_camera_fault(o.faults.camera_at(t), frame, held_frame);  // faults hook
      if (record && delivered) {
        record->camera_frame(t, renderer.mirror_box() ? frame.frame : frame.left, renderer.mirror_box() ? cv::Mat() : frame.right);
      }
      const auto t0 = std::chrono::steady_clock::now();
      if (delivered) autopilot.on_stereo_pair(frame.left, frame.right, t);
      perception_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      ++s.frames;
      // Keep the frame with an obstacle nearest in full view (the paper's Fig. 3) for the report:
      // at least 4 m away, 100 pixels large and not cut by the frame's edges.
      double in_view_m = std::numeric_limits<double>::infinity();
      const cv::Rect inner(1, 1, frame.left.cols - 2, frame.left.rows - 2);
      for (const auto& b : frame.boxes)
        if (b.visible_px >= 100 && b.range_m >= 4.0 && (b.box_px & inner) == b.box_px) in_view_m = std::min(in_view_m, b.range_m);
      if (delivered && std::isfinite(in_view_m) && (result.closest.t_s < 0.0 || in_view_m < closest_in_view_m)) {
        closest_in_view_m = in_view_m;
        double c = std::numeric_limits<double>::infinity();
        for (const auto& ob : obstacles) c = std::min(c, footprint_clearance_m(o.footprint, x.east_m, x.north_m, x.yaw_rad, ob));
        result.closest.t_s = t;
        result.closest.clearance_m = c;
        result.closest.left = frame.left.clone();
        result.closest.disparity = autopilot.last_disparity();
        result.closest.truth = renderer.mirror_box() ? control::untranspose(frame.truth) : frame.truth;
        result.closest.decision = autopilot.status().decision;
        result.closest.histogram = autopilot.avoidance().histogram().values();
        if (autopilot.status().pose) result.closest.pose = *autopilot.status().pose;
      }
    }

    // The stack.
    if (step % control_every == 0) {
      const auto command = autopilot.step();
      const auto& st = autopilot.status();
      const auto& fs = st.follower;
      const auto q = corridor.query_near_station({x.east_m, x.north_m}, fs.station_m - 20.0, fs.station_m + 40.0);
      SiteVisitSample sample;
      sample.truth = {t, x.east_m, x.north_m, x.yaw_rad, x.speed_mps, x.steering_angle_rad, q.station_m,
                      q.lateral_offset_m, q.boundary_distance_m, q.inside};
      if (st.pose) {
        sample.est_east_m = st.pose->east_m;
        sample.est_north_m = st.pose->north_m;
        sample.est_yaw_rad = st.pose->yaw_rad;
        s.max_position_error_m = std::max(s.max_position_error_m, std::hypot(st.pose->east_m - x.east_m, st.pose->north_m - x.north_m));
      }
      sample.mode = !st.pose ? "no pose" : !st.heading_known ? "crawl" : st.decision ? navigation::to_string(st.decision->mode) : "route";
      if (st.decision) sample.reason = st.decision->reason;
      if (record) record->control_cycle(command, sample.mode);
      sample.clearance_m = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < obstacles.size(); ++i) {
        const double c = footprint_clearance_m(o.footprint, x.east_m, x.north_m, x.yaw_rad, obstacles[i]);
        sample.clearance_m = std::min(sample.clearance_m, c);
        if (c < 0.0 && !hit[i]) {
          hit[i] = true;
          ++s.collisions;
        }
      }
      s.min_clearance_m = std::min(s.min_clearance_m, sample.clearance_m);
      s.route.max_abs_lateral_offset_m = std::max(s.route.max_abs_lateral_offset_m, std::abs(q.lateral_offset_m));
      s.route.min_boundary_distance_m = std::min(s.route.min_boundary_distance_m, q.boundary_distance_m);
      if (was_inside && !q.inside) ++s.route.corridor_exits;
      was_inside = q.inside;
      result.track.push_back(sample);
      fault_monitor.observe(t, x.speed_mps, s.route.distance_m, st.supervisor);  // faults hook: the response

      const double fraction = std::clamp(q.station_m / corridor.length_m(), 0.0, 1.0);
      if (progress && fraction >= next_progress) {
        progress(fraction, t);
        next_progress = fraction + 0.01;
      }
      // Finished: the stack says so and the vehicle stands.
      if (fs.finished && x.speed_mps < 0.05) {
        s.route.completed = true;
        s.route.stop_reason = "finished";
        break;
      }
      // After a fault without end (DISABLE, ...) the trial is over once the vehicle has stood 2 s.
      standing_since = x.speed_mps < 0.05 && st.supervisor.stop_commanded() ? (standing_since < 0.0 ? t : standing_since) : -1.0;
      if (o.faults.permanent_fault_by(t) && standing_since >= 0.0 && t - standing_since >= 2.0) {
        s.stopped_for_good = true;
        s.route.stop_reason = "stopped: " + autopilot.status().supervisor_reason;
        break;
      }
      if (t >= time_limit) {
        s.route.stop_reason = "time limit";
        break;
      }
    }

    const auto& m = ecu.measured();
    const auto before = plant.state();
    plant.step_applied(m.steering_angle_rad, m.throttle, m.brake, dt);
    s.route.distance_m += std::hypot(plant.state().east_m - before.east_m, plant.state().north_m - before.north_m);
    clock.set(double((step + 1) * dt_us) / 1e6);
  }
  s.route.time_s = clock.now_s();
  s.route.mean_speed_mps = s.route.time_s > 0.0 ? s.route.distance_m / s.route.time_s : 0.0;
  s.perception_ms_mean = s.frames > 0 ? perception_ms / s.frames : 0.0;
  s.faults = fault_monitor.responses();
  s.supervisor_log = autopilot.supervisor().log();
  if (progress) progress(1.0, s.route.time_s);
  return result;
}

}  // namespace sleipnir::sim
