#pragma once
// A log directory (record/log.hpp) as an MCAP file: the stack is replayed on the log
// (record::replay_log), and what it saw and did is published on the topics of
// stack_publisher.hpp, timestamped with the log's clock: the recorded camera frames, CAN frames
// and commands as they are in the log, and what the replayed stack estimated and decided (poses,
// disparity, obstacle grid, histogram, heading, supervisor) as it did on the log. A simulation's
// log replays exactly, so its MCAP holds what the trial's stack did (a live `sim --mcap` adds the
// true pose, which a log does not keep).

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

#include "sleipnir/control/autopilot.hpp"
#include "sleipnir/drivers/dbc.hpp"
#include "sleipnir/navigation/corridor.hpp"
#include "sleipnir/navigation/speed_profile.hpp"
#include "sleipnir/record/log.hpp"
#include "sleipnir/record/replay.hpp"
#include "sleipnir/telemetry/stack_publisher.hpp"

namespace sleipnir::telemetry {

struct LogExport {
  std::map<std::string, std::uint64_t> topics;  // messages per topic
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;  // the MCAP file's size
  record::ReplayResult replay;
};

/// Writes `log` to `out` (replaced only once complete). `options` are the stack's (the log's
/// configuration). Throws core::InputError naming the file for an unreadable frame or a failed write.
LogExport export_log_mcap(const record::Log& log, const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
                          const control::AutopilotOptions& options, const drivers::Dbc& dbc,
                          const std::filesystem::path& out, const TelemetryOptions& telemetry = {});

}  // namespace sleipnir::telemetry
