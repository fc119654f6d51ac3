#pragma once
// Where the stack's topics go: an MCAP file (mcap_writer.hpp) or the live view
// (foxglove_server.hpp). A channel is advertised once with its JSON Schema; each message is one
// JSON document stamped with the log's clock in nanoseconds.

#include <cstdint>
#include <string>
#include <string_view>

namespace sleipnir::telemetry {

/// One topic: its name, its schema's name ("foxglove.LocationFix", "sleipnir.ActuatorCommand") and
/// the schema itself (JSON Schema text). Messages are JSON.
struct ChannelSpec {
  std::string topic;
  std::string schema_name;
  std::string schema_json;
  /// The newest message is sent again to each viewer that subscribes later (the corridor, which
  /// is published once).
  bool latched = false;
};

class MessageSink {
 public:
  virtual ~MessageSink() = default;
  /// Declares a channel before any message on it; returns the sink's id for it.
  virtual std::uint32_t advertise(const ChannelSpec& channel) = 0;
  /// Whether a message on `channel` goes anywhere now (a file: always; the live view: when a
  /// viewer subscribed), so that nobody pays for an image nobody looks at.
  virtual bool wants(std::uint32_t channel) const = 0;
  /// One message. Never waits for a viewer; safe to call from two threads at once.
  virtual void write(std::uint32_t channel, std::uint64_t log_time_ns, std::string_view json) = 0;
};

/// A time on the log's clock (seconds) as MCAP and Foxglove keep it: whole nanoseconds.
inline std::uint64_t to_nanoseconds(double t_s) {
  return t_s <= 0.0 ? 0 : std::uint64_t(t_s * 1e6 + 0.5) * 1000u;  // the log's microseconds, exactly
}

}  // namespace sleipnir::telemetry
