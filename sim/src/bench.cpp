#include "sleipnir/sim/bench.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/sim/fault_injection.hpp"

namespace sleipnir::sim {

const core::ParamTable<BenchOptions>& BenchOptions::params() {
  using O = BenchOptions;
  static const auto t =
      core::ParamTable<O>()
          .add(SLEIPNIR_PARAM(physics_dt_s), "s", 0.0005, 0.05, "plant, ECU and receiver substep")
          .add(SLEIPNIR_PARAM(estop_period_s), "s", 0.01, 1.0, "period of the e-stop receiver's EstopStatus")
          .add(SLEIPNIR_PARAM(gps_baud), "bit/s", 4800, 115200, "GPS baud written into drive's gps.serial (a pty has none)")
          .add(SLEIPNIR_PARAM(can_bitrate_bps), "bit/s", 10000, 1000000, "CAN bitrate written into drive's can.bus")
          .add(SLEIPNIR_PARAM(max_lag_s), "s", 0.01, 10.0, "a world further behind the clock skips ahead instead of catching up")
          .add(SLEIPNIR_PARAM(end_tolerance_m), "m", 0.1, 50.0, "reached the end: this close to the route's last station")
          .add(SLEIPNIR_PARAM(standing_speed_mps), "m/s", 0.0, 1.0, "standing: slower than this")
          .add(SLEIPNIR_PARAM(track_period_s), "s", 0.01, 10.0, "period of the truth samples in track.csv");
  return t;
}

namespace {

VehicleWorldOptions world_options(const BenchOptions& o) {
  VehicleWorldOptions w;
  w.antenna_height_m = o.antenna_height_m;
  w.vehicle = o.vehicle;
  w.gps = o.gps;
  w.ecu = o.ecu;
  w.faults = o.faults;
  return w;
}

nlohmann::json faults_json(const drivers::EcuFaults& f) {
  return {{"command_timeout", f.command_timeout}, {"heartbeat_timeout", f.heartbeat_timeout}, {"counter", f.counter},
          {"checksum", f.checksum},               {"estop_timeout", f.estop_timeout},         {"command_range", f.command_range}};
}

}  // namespace

Bench::Bench(const navigation::Corridor& corridor, const core::Clock& clock, BenchOptions options)
    : corridor_(corridor),
      clock_(clock),
      o_(std::move(options)),
      protocol_(drivers::AtvProtocol::load()),
      bus_(clock),
      adapter_node_(bus_.attach("adapter")),
      adapter_(can_pty_, *adapter_node_),
      world_(corridor, bus_, protocol_, world_options(o_)),
      min_boundary_distance_m_(std::numeric_limits<double>::infinity()) {
  if (!drivers::slcan_bitrate_command(o_.can_bitrate_bps)) {
    throw core::InputError("sim.bench", "can_bitrate_bps",
                           fmt::format("slcan has no bitrate {}; use one of {}", o_.can_bitrate_bps, drivers::slcan_bitrates_text()));
  }
  start_s_ = world_s_ = next_estop_s_ = next_track_s_ = clock_.now_s();
  query_ = corridor_.query_near_station({world_.state().east_m, world_.state().north_m}, 0.0, 40.0);
  track_.reserve(4096);
}

Bench::~Bench() = default;

const std::string& Bench::gps_device() const { return gps_pty_.slave_path(); }

std::string Bench::can_spec() const { return fmt::format("slcan:{}@{}", can_pty_.slave_path(), o_.can_bitrate_bps); }

std::string Bench::drive_config_yaml() const {
  return fmt::format(
      "# written by `sleipnir sim bench`: drive against the emulated receiver and ECU\n"
      "gps:\n"
      "  serial:\n"
      "    device: \"{}\"\n"
      "    baud: {}\n"
      "can:\n"
      "  bus: \"{}\"\n"
      "camera:\n"
      "  source: \"none\"\n"
      "control:\n"
      "  autopilot:\n"
      "    perception: \"none\"\n",
      gps_device(), o_.gps_baud, can_spec());
}

void Bench::step() {
  adapter_.step();  // the host's commands onto the bus before the ECU reads it
  pump_gps_host();
  const double now = clock_.now_s();
  if (last_step_s_ >= 0.0) counters_.max_step_gap_s = std::max(counters_.max_step_gap_s, now - last_step_s_);
  last_step_s_ = now;
  if (now - world_s_ > o_.max_lag_s) {  // the loop stalled: do not run seconds of physics at once
    world_s_ = now - o_.physics_dt_s;
    ++counters_.lag_skips;
  }
  while (world_s_ + o_.physics_dt_s <= now) {
    substep(world_s_, o_.physics_dt_s);
    world_s_ += o_.physics_dt_s;
  }
  adapter_.step();  // the ECU's and e-stop's frames to the host
}

void Bench::pump_gps_host() {
  std::array<std::uint8_t, 512> buf{};
  for (;;) {
    const auto r = gps_pty_.read(buf, 0.0);
    if (r.status != drivers::StreamStatus::kOk || r.bytes == 0) return;
    world_.receive_from_host({buf.data(), r.bytes});
    counters_.gps_host_bytes += r.bytes;
    if (r.bytes < buf.size()) return;
  }
}

void Bench::substep(double t_s, double dt_s) {
  ++counters_.substeps;
  const bool estop_due = t_s >= next_estop_s_;
  if (estop_due) {
    next_estop_s_ += o_.estop_period_s;
    if (next_estop_s_ < t_s) next_estop_s_ = t_s + o_.estop_period_s;
  }
  // The fault schedule's time counts from the bench's start.
  const auto bytes = world_.step_inputs(t_s, t_s - start_s_, estop_due);
  if (!bytes.empty()) {
    const auto r = gps_pty_.try_write(bytes);  // a receiver nobody reads drops its bytes, never stalls
    counters_.gps_bytes_sent += r.bytes;
    counters_.gps_bytes_unread += bytes.size() - r.bytes;
  }
  distance_m_ += world_.step_plant(dt_s);
  const auto& y = world_.state();
  const auto& schedule = o_.faults.faults();
  if (speed_at_fault_mps_.size() != schedule.size()) {
    speed_at_fault_mps_.assign(schedule.size(), std::numeric_limits<double>::quiet_NaN());
  }
  for (std::size_t i = 0; i < schedule.size(); ++i) {
    if (std::isnan(speed_at_fault_mps_[i]) && schedule[i].at_s <= t_s + dt_s - start_s_) {
      speed_at_fault_mps_[i] = std::abs(y.speed_mps);
    }
  }
  const auto& m = world_.ecu().measured();

  query_ = corridor_.query_near_station({y.east_m, y.north_m}, query_.station_m - 20.0, query_.station_m + 40.0);
  max_abs_lateral_offset_m_ = std::max(max_abs_lateral_offset_m_, std::abs(query_.lateral_offset_m));
  min_boundary_distance_m_ = std::min(min_boundary_distance_m_, query_.boundary_distance_m);
  if (was_inside_ && !query_.inside) ++corridor_exits_;
  was_inside_ = query_.inside;

  const double t_end = t_s + dt_s;
  if (at_end()) {
    if (standing_at_end_since_s_ < 0.0) standing_at_end_since_s_ = t_end;
  } else {
    standing_at_end_since_s_ = -1.0;
  }
  if (t_end >= next_track_s_) {
    if (keep_track_) track_.push_back({t_end - start_s_, y.east_m, y.north_m, y.yaw_rad, y.speed_mps, m.steering_angle_rad,
                      query_.station_m, query_.lateral_offset_m, query_.boundary_distance_m, query_.inside});
    next_track_s_ += o_.track_period_s;
    if (next_track_s_ < t_end) next_track_s_ = t_end + o_.track_period_s;
  }
}

bool Bench::at_end() const {
  return query_.station_m >= corridor_.length_m() - o_.end_tolerance_m && query_.inside &&
         std::abs(world_.state().speed_mps) < o_.standing_speed_mps;
}

double Bench::standing_at_end_s() const {
  return standing_at_end_since_s_ < 0.0 ? 0.0 : world_s_ - standing_at_end_since_s_;
}

nlohmann::json Bench::summary() const {
  const auto& x = world_.state();
  const double t = time_s();
  nlohmann::json faults = nlohmann::json::array(), onsets = nlohmann::json::array();
  int injected = 0;
  const auto& schedule = o_.faults.faults();
  for (std::size_t i = 0; i < schedule.size(); ++i) {
    faults.push_back(schedule[i].to_string());
    if (schedule[i].at_s > t) continue;
    ++injected;
    const double v = i < speed_at_fault_mps_.size() ? speed_at_fault_mps_[i] : std::numeric_limits<double>::quiet_NaN();
    onsets.push_back({{"fault", schedule[i].to_string()}, {"at_s", schedule[i].at_s},
                      {"speed_mps", std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v)}});
  }
  const auto& a = adapter_.counters();
  const auto& g = world_.receiver().counters();
  return {
      {"route", corridor_.route().source},
      {"route_length_m", corridor_.length_m()},
      {"time_s", t},
      {"distance_m", distance_m_},
      {"station_m", query_.station_m},
      {"reached_end", at_end()},
      {"standing_at_end_s", standing_at_end_s()},
      {"final", {{"east_m", x.east_m}, {"north_m", x.north_m}, {"yaw_rad", x.yaw_rad}, {"speed_mps", x.speed_mps}}},
      {"max_abs_lateral_offset_m", max_abs_lateral_offset_m_},
      {"min_boundary_distance_m", std::isfinite(min_boundary_distance_m_) ? min_boundary_distance_m_ : query_.boundary_distance_m},
      {"corridor_exits", corridor_exits_},
      {"ecu", {{"mode", drivers::to_string(world_.ecu().mode())}, {"faults", faults_json(world_.ecu().faults())}}},
      {"gps",
       {{"device", gps_device()},
        {"protocol", o_.gps.protocol},
        {"epochs_sent", g.sent},
        {"epochs_dropped", g.dropped},
        {"no_fix_epochs", g.no_fix},
        {"host_commands_acknowledged", g.acks},
        {"bytes_sent", counters_.gps_bytes_sent},
        {"bytes_unread", counters_.gps_bytes_unread}}},
      {"can",
       {{"spec", can_spec()},
        {"adapter_open", adapter_.is_open()},
        {"frames_to_bus", a.frames_to_bus},
        {"frames_to_host", a.frames_to_host},
        {"refused", a.refused},
        {"estop_frames", world_.estop_frames()},
        {"impaired_drops", bus_.impaired_drops()}}},
      {"faults", faults},
      {"faults_injected", injected},
      {"fault_onsets", onsets},
      {"lag_skips", counters_.lag_skips},
      {"max_step_gap_s", counters_.max_step_gap_s},
  };
}

}  // namespace sleipnir::sim
