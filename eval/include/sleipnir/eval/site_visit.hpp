#pragma once
// The DARPA site-visit trial in simulation: a route corridor, trash cans at seeded random
// positions the vehicle does not know, and the whole stack in the loop, lock-step on a simulated
// clock. The stack (control::Autopilot) sees only what it would on the vehicle: the emulated
// receiver's bytes (NCT or NMEA) on an in-memory stream, the emulated actuator ECU's CAN frames
// on an in-memory bus, and rendered stereo pairs.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "sleipnir/control/autopilot.hpp"
#include "sleipnir/control/stack_observer.hpp"
#include "sleipnir/eval/course.hpp"
#include "sleipnir/eval/raw_frame.hpp"
#include "sleipnir/eval/route_trial.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/speed_profile.hpp"
#include "sleipnir/record/log.hpp"
#include "sleipnir/sim/actuator_ecu.hpp"
#include "sleipnir/sim/fault_response.hpp"
#include "sleipnir/sim/faults.hpp"
#include "sleipnir/sim/gps_emulator.hpp"
#include "sleipnir/sim/stereo_renderer.hpp"
#include "sleipnir/sim/vehicle_model.hpp"
#include "sleipnir/sim/world.hpp"

namespace sleipnir::eval {

/// Where the scenario puts its cans.
struct ObstaclePlacementOptions {
  int cans = 2;
  double first_station_m = 40.0;
  double last_margin_m = 30.0;
  double min_separation_m = 30.0;
  double edge_margin_m = 0.3;
  double min_gap_m = 2.2;

  static const core::ParamTable<ObstaclePlacementOptions>& params();
};

/// Cans at random stations and lateral offsets inside the corridor, passable (the wider side of
/// each leaves min_gap_m). Deterministic for a seed. Throws core::InputError when the route is
/// too short or narrow for the request.
std::vector<sim::Obstacle> place_cans(const navigation::Corridor& corridor, const ObstaclePlacementOptions& options,
                                 std::uint32_t seed);

/// The vehicle's plan-view footprint for collisions and clearance (body frame, origin at the rear axle).
struct FootprintOptions {
  double rear_m = 0.35;
  double front_m = 1.65;
  double half_width_m = 0.6;

  static const core::ParamTable<FootprintOptions>& params();
};

/// Distance from the footprint at `pose` to an obstacle's footprint circle (negative: overlap).
double footprint_clearance_m(const FootprintOptions& f, double east_m, double north_m, double yaw_rad,
                             const sim::Obstacle& obstacle);

struct SiteVisitOptions {
  // own parameters
  double physics_dt_s = 0.005;
  double control_rate_hz = 20.0;
  double camera_rate_hz = 10.0;
  double time_limit_s = 0.0;
  double stand_limit_s = 0.0;  // a stand this long with no fault in force ends the trial (0: only the time limit)
  double antenna_height_m = 1.6;
  double camera_scale = 0.5;
  ObstaclePlacementOptions obstacles;
  FootprintOptions footprint;
  CourseOptions course;  // what the course holds beyond the cans (course.hpp)
  RawFrameOptions raw_frame;  // the stack gets the raw mirror-box frame through a calibrated rig (raw_frame.hpp); on
  sim::VehicleModelOptions vehicle;
  sim::GpsEmulatorOptions gps;
  sim::ActuatorEcuOptions ecu;
  sim::StereoCameraOptions camera;
  sim::WorldOptions world;
  control::AutopilotOptions autopilot;
  sim::FaultSchedule faults;  // injected faults (faults.hpp; `sim.faults` in the configuration, --faults)

  /// The scalars, obstacles and footprint (section sim.site_visit); the vehicle, GPS, ECU, camera,
  /// world and autopilot options come from their own sections of the configuration.
  static const core::ParamTable<SiteVisitOptions>& params();
};

/// `--course NAME` (course_presets()): "paper" is CourseOptions{}; "hard" rocks, posts, a gate, flat
/// rocks, shade poles, the sun, ground and cans drawn per trial, and rolling terrain
/// (sim.world.terrain.undulation_m 0.3 m). Refuses another word naming `source`.
void apply_course_preset(const std::string& name, SiteVisitOptions& options, const std::string& source);

/// What the ranges cannot check: each drawn range's min <= max, a gate the vehicle fits through.
/// Throws core::InputError naming the parameter (sim.site_visit.course.KEY).
void check_course(const SiteVisitOptions& options);

/// The trial runs the raw mirror-box frame (raw_frame.hpp): raw_frame.enabled, the mirror-box layout
/// and a stack that uses its camera.
bool uses_raw_frame(const SiteVisitOptions& options);

/// One trial's scene: the cans (place_cans), then the course's obstacles, and the world with the
/// trial's sun and ground; the course's draws come from the seed through their own generator.
struct SiteVisitScene {
  std::vector<sim::Obstacle> obstacles;  // the cans first, in place_cans' order
  sim::WorldOptions world;
};
SiteVisitScene site_visit_scene(const navigation::Corridor& corridor, const SiteVisitOptions& options, std::uint32_t seed);

struct SiteVisitSample {
  sim::TrackSample truth;       // the vehicle's true state and corridor relation
  double est_east_m = 0.0, est_north_m = 0.0, est_yaw_rad = 0.0;  // what localization believed
  double clearance_m = 0.0;  // to the nearest obstacle
  std::string mode;        // avoidance mode ("vfh", "ompl_path", "stop", "route", "crawl", "no pose")
  std::string reason;      // the avoidance decision's reason (empty without one)
};

/// The frame with an obstacle nearest in full view, kept for the report's pictures.
struct ClosestApproach {
  double t_s = -1.0;
  double clearance_m = 0.0;         // the footprint's clearance to the nearest obstacle at that time
  cv::Mat left;                     // the rendered reference view (transposed for the mirror box)
  perception::DisparityImage disparity;  // the stack's disparity image (upright)
  perception::DisparityImage truth;      // the renderer's ground truth
  std::optional<navigation::SteeringDecision> decision;
  std::vector<double> histogram;  // the polar histogram's sector values at that step
  navigation::Pose2D pose;        // the stack's pose then
};

struct SiteVisitSummary {
  RouteTrialSummary route;  // the foundation's keys
  int collisions = 0;       // obstacles whose footprint the vehicle's overlapped
  double min_clearance_m = 0.0;
  std::uint32_t seed = 0;
  int frames = 0;
  double max_position_error_m = 0.0;  // localization vs truth
  double perception_ms_mean = 0.0;    // stereo + contour + grid per frame, wall clock
  std::vector<sim::Obstacle> obstacles;
  std::vector<sim::FaultResponse> faults;               // each injected fault and the stack's response
  std::vector<control::SupervisorEvent> supervisor_log;  // every state change of the safety supervisor
  bool stopped_for_good = false;  // the trial ended standing after a fault without end (DISABLE, ...)
  nlohmann::json course;  // a harder course's draws (sun, ground; course.hpp); null on the paper's course
  nlohmann::json ground_follow;  // perception.ground_follow on: frames fitted, accepted, the largest accepted departures; else null
  nlohmann::json raw_frame;  // raw_frame on: the drawn optics, the rig's calibration and the ground-plane mount; else null
  std::vector<double> hit_t_s;  // per obstacle: when the footprint first overlapped it (-1: never)
  double standing_s = 0.0;       // time the vehicle stood (< 0.05 m/s) after the first second

  /// Every fault answered as it should be (fault_response.hpp).
  bool faults_ok() const;
  /// Completed the route (or, after a fault without end, stood as it should), no collision, no
  /// corridor exit, every fault answered.
  bool succeeded() const {
    return (route.completed || stopped_for_good) && collisions == 0 && route.corridor_exits == 0 && faults_ok();
  }
  nlohmann::json to_json() const;
};

struct SiteVisitResult {
  bool interrupted = false;  // `cancelled` ended the trial before it was over: not a result
  SiteVisitSummary summary;
  std::vector<SiteVisitSample> track;
  ClosestApproach closest;
};

/// The camera a trial renders: sim.camera at camera_scale, its noise seeded by the trial's seed.
sim::StereoCameraOptions trial_camera(const SiteVisitOptions& options, std::uint32_t seed);

/// Runs one trial over `corridor` with `obstacles` (place_cans, or a scene's own). With `recorder`,
/// the stack's links are tapped and its camera frames and commands logged (record/log.hpp); the
/// caller writes the manifest with recorder->finish(). `observer` (an MCAP file, the live view)
/// hears of every frame, CAN frame and cycle and of the true pose. The clock ticks whole microseconds.
/// When `cancelled` returns true (asked each control cycle) the trial ends there, `interrupted`.
SiteVisitResult run_site_visit(const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
                               const std::vector<sim::Obstacle>& obstacles, const SiteVisitOptions& options,
                               std::uint32_t seed, const ProgressFn& progress = {}, record::LogWriter* recorder = nullptr,
                               control::StackObserver* observer = nullptr,
                               const std::function<bool()>& cancelled = {});

}  // namespace sleipnir::eval
