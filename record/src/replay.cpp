#include "sleipnir/record/replay.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <span>

#include <opencv2/imgcodecs.hpp>

#include "sleipnir/core/clock.hpp"
#include "sleipnir/core/error.hpp"
#include "sleipnir/drivers/memory_can_bus.hpp"
#include "sleipnir/perception/mirror_box.hpp"
#include "sleipnir/perception/rig_input.hpp"

namespace sleipnir::record {

namespace fs = std::filesystem;

ReplayResult replay_log(const Log& log, const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
                        const control::AutopilotOptions& options, control::StackObserver* observer) {
  core::SimClock clock;
  drivers::MemoryCanNetwork bus(clock);
  auto computer = bus.attach("computer");
  auto recorded_side = bus.attach("log");  // sends what the stack received; takes what it sends
  drivers::MemoryStream gps("replay-gps");
  const auto protocol = drivers::AtvProtocol::load();
  control::Autopilot autopilot(corridor, profile, protocol, *computer, gps, clock, log.manifest.rig, control::lock_step(options));
  // Raw frames the run rectified through a calibrated rig are rectified through the logged rig
  // file (the same remap); without one, the ideal split.
  std::optional<perception::RigInput> rig;
  if (!log.manifest.rig_file.empty()) {
    perception::RigOptions ro;
    ro.file = fs::absolute(log.dir / log.manifest.rig_file).string();
    rig = perception::RigInput::load(ro);
    if (!(rig->geometry() == log.manifest.rig.geometry)) {
      throw core::InputError(ro.file, "", "its rectified geometry is not the manifest's rig (manifest.json and the rig file disagree)");
    }
  }

  ReplayResult result;
  std::size_t rx = 0, reads = 0, frame = 0, byte = 0;
  const bool live = log.manifest.clock == "system";
  for (std::size_t k = 0; k < log.cycles.size(); ++k) {
    const auto& cycle = log.cycles[k];
    const double t = cycle.command.t_s;
    // The stack reads the GPS and the bus inside its cycle, so every GPS read logged before the
    // next cycle began was this cycle's (in lock-step it carries the cycle's own time; on the
    // vehicle a little more, the clock running while the cycle does). A CAN frame carries its
    // receive stamp: in lock-step the bus's arrival time, at or before the cycle that read it; on
    // the vehicle (slcan, SocketCAN) the time the driver read it, inside that cycle.
    const double next_t = k + 1 < log.cycles.size() ? log.cycles[k + 1].command.t_s : std::numeric_limits<double>::infinity();
    auto read_by_this_cycle = [&](double rx_s) { return live ? rx_s < next_t : rx_s <= t; };
    while (rx < log.can_rx.size() && read_by_this_cycle(log.can_rx[rx].time_s)) {
      clock.set(log.can_rx[rx].time_s);
      recorded_side->send(log.can_rx[rx].frame);
      if (observer) observer->on_can_frame(log.can_rx[rx].frame, false);
      ++rx;
    }
    while (frame < log.frames.size() && log.frames[frame].t_s <= t) {
      const auto& f = log.frames[frame];
      const fs::path left = log.dir / "frames" / f.left;
      const cv::Mat a = cv::imread(left.string(), cv::IMREAD_UNCHANGED);
      if (a.empty()) throw core::InputError(left.string(), "", "cannot read the frame");
      clock.set(f.t_s);
      if (f.right.empty() && rig) {
        cv::Mat reference, other;
        rig->rectify(a, cv::Mat(), reference, other, left.string());
        autopilot.on_stereo_pair(reference, other, f.t_s);
        if (observer) observer->on_camera_frame(f.t_s, a, cv::Mat(), autopilot);
      } else if (f.right.empty()) {
        const auto pair = perception::split_mirror_frame(a, left.string());
        autopilot.on_stereo_pair(pair.reference, pair.other, f.t_s);
        if (observer) observer->on_camera_frame(f.t_s, a, cv::Mat(), autopilot);
      } else {
        const fs::path right = log.dir / "frames" / f.right;
        const cv::Mat b = cv::imread(right.string(), cv::IMREAD_UNCHANGED);
        if (b.empty()) throw core::InputError(right.string(), "", "cannot read the frame");
        autopilot.on_stereo_pair(a, b, f.t_s);
        if (observer) observer->on_camera_frame(f.t_s, a, b, autopilot);
      }
      ++frame;
      ++result.frames;
    }
    while (reads < log.gps_reads.size() && log.gps_reads[reads].first < next_t) {
      const std::size_t n = log.gps_reads[reads].second;
      gps.push(std::span<const std::uint8_t>(log.gps_bytes.data() + byte, n));
      byte += n;
      ++reads;
    }
    clock.set(t);
    auto c = autopilot.cycle_record(autopilot.step());
    const bool same = c.command.steering_angle_rad == cycle.command.steering_angle_rad &&
                      c.command.throttle == cycle.command.throttle && c.command.brake == cycle.command.brake;
    result.max_steering_difference_rad =
        std::max(result.max_steering_difference_rad, std::abs(c.command.steering_angle_rad - cycle.command.steering_angle_rad));
    result.max_throttle_difference = std::max(result.max_throttle_difference, std::abs(c.command.throttle - cycle.command.throttle));
    result.max_brake_difference = std::max(result.max_brake_difference, std::abs(c.command.brake - cycle.command.brake));
    if (!same) {
      ++result.command_mismatches;
      if (result.first_mismatch_cycle < 0) result.first_mismatch_cycle = std::int64_t(result.cycles.size());
    }
    // What the stack sent this cycle.
    drivers::CanFrame out;
    while (recorded_side->receive(out, 0.0) == drivers::CanStatus::kOk) {
      if (observer) observer->on_can_frame(out, true);
      result.sent.push_back(out);
    }
    if (observer) observer->on_cycle(autopilot, c);
    result.cycles.push_back(std::move(c));
  }
  result.sent_count_matches = result.sent.size() == log.can_tx.size();
  for (std::size_t i = 0; i < std::min(result.sent.size(), log.can_tx.size()); ++i) {
    const auto& a = result.sent[i];
    const auto& b = log.can_tx[i].frame;
    if (!(a == b) || log_time_s(a.timestamp_s) != b.timestamp_s) ++result.sent_mismatches;
  }
  return result;
}

}  // namespace sleipnir::record
