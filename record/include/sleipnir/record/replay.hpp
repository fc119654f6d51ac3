#pragma once
// Replay: the stack (a fresh control::Autopilot) run on a recorded log (log.hpp). The recorded
// GPS bytes, CAN frames and camera images reach it at their recorded times, lock-step on a
// simulated clock, and a control cycle runs at each recorded cycle's time. A simulation's log
// must replay to the very same CAN frames; a vehicle's replays close, its differences reported.

#include <cstdint>
#include <vector>

#include "sleipnir/control/autopilot.hpp"
#include "sleipnir/control/stack_observer.hpp"
#include "sleipnir/drivers/can_frame.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/speed_profile.hpp"
#include "sleipnir/record/log.hpp"

namespace sleipnir::record {

struct ReplayResult {
  std::vector<control::CycleRecord> cycles;  // what the replayed stack did, cycle by cycle
  std::vector<drivers::CanFrame> sent;       // every frame the replayed stack sent, with its time
  std::uint64_t frames = 0;
  // Against the log: frames sent that differ from the recorded ones (id, data or time), and
  // control cycles whose command differs at all.
  std::uint64_t sent_mismatches = 0, command_mismatches = 0;
  std::int64_t first_mismatch_cycle = -1;
  // The largest differences of a cycle's command from the log's (steering in rad, throttle and
  // brake as fractions): zero for a simulation's log; small for a vehicle's, whose clock read a
  // little later inside each cycle than the cycle's logged time.
  double max_steering_difference_rad = 0.0, max_throttle_difference = 0.0, max_brake_difference = 0.0;
  bool sent_count_matches = true;
  bool identical() const { return sent_mismatches == 0 && command_mismatches == 0 && sent_count_matches; }
};

/// Runs the stack with `options` on `log` (control::lock_step is applied). `observer` hears of
/// each frame, CAN frame and cycle as the replay reaches it (an MCAP export, the live view).
ReplayResult replay_log(const Log& log, const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
                        const control::AutopilotOptions& options, control::StackObserver* observer = nullptr);

}  // namespace sleipnir::record
