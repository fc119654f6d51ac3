#include "sleipnir/telemetry/log_export.hpp"

namespace sleipnir::telemetry {

LogExport export_log_mcap(const record::Log& log, const navigation::Corridor& corridor, const navigation::SpeedProfile& profile,
                          const control::AutopilotOptions& options, const drivers::Dbc& dbc,
                          const std::filesystem::path& out, const TelemetryOptions& telemetry) {
  McapWriter writer(out, telemetry.mcap);
  LogExport r;
  {
    StackPublisher publisher(corridor, dbc, {&writer}, telemetry, false);
    r.replay = record::replay_log(log, corridor, profile, options, &publisher);
  }
  r.topics = writer.topic_counts();
  r.messages = writer.message_count();
  writer.close();
  r.bytes = std::filesystem::file_size(out);
  return r;
}

}  // namespace sleipnir::telemetry
