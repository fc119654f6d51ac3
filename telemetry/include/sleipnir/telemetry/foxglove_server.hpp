#pragma once
// The live view: a Foxglove WebSocket server (protocol foxglove.websocket.v1,
// https://github.com/foxglove/ws-protocol/blob/main/docs/spec.md) on Boost.Beast, so that Foxglove
// ("Open connection" -> "Foxglove WebSocket" -> ws://HOST:PORT) shows the stack's topics as they
// happen. A viewer is sent the server's info and the channels; it gets a channel's messages only
// once it subscribes (nothing else is sent, and nobody pays for a topic nobody watches).
//
// The stack never waits for a viewer: write() queues each message for each subscriber (the
// network runs on the server's own thread) and drops it, counted, when that viewer's queue is
// full (a slow link, a viewer that stopped reading). A viewer that sends what the protocol does
// not allow (not JSON, an unknown operation, a message larger than max_message_kib, more than
// max_messages_per_s) is told why in a status message and disconnected; the others go on.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "sleipnir/core/params.hpp"
#include "sleipnir/telemetry/message_sink.hpp"

namespace sleipnir::telemetry {

struct ViewOptions {
  int max_queued_kib = 8192;
  int max_message_kib = 64;
  int max_messages_per_s = 200;
  int send_buffer_kib = 256;
  double idle_timeout_s = 30.0;

  static const core::ParamTable<ViewOptions>& params();
};

struct ViewStats {
  std::uint64_t connected = 0;     // viewers that completed the handshake, in all
  std::uint64_t viewers = 0;       // connected now
  std::uint64_t subscriptions = 0;  // theirs, now
  std::uint64_t sent = 0;          // data messages queued for a viewer
  std::uint64_t dropped = 0;       // data messages dropped for a full queue
  std::uint64_t disconnected_for_input = 0;  // viewers refused for what they sent
};

class FoxgloveServer final : public MessageSink {
 public:
  /// Listens on `address`, "HOST:PORT" ("127.0.0.1:8765"; port 0 takes a free one; "[::1]:8765"),
  /// or "PORT" alone on the loopback (127.0.0.1).
  /// Throws core::InputError naming the address when it is malformed or cannot be bound.
  explicit FoxgloveServer(const std::string& address, ViewOptions options = {}, std::string name = "sleipnir");
  ~FoxgloveServer() override;
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  std::uint32_t advertise(const ChannelSpec& channel) override;
  bool wants(std::uint32_t channel) const override;
  void write(std::uint32_t channel, std::uint64_t log_time_ns, std::string_view json) override;

  /// The address it listens on, with the port it got ("127.0.0.1:8765").
  std::string address() const;
  std::uint16_t port() const;
  ViewStats stats() const;
  /// Lines a person reads (a viewer connected, left, was refused and why), from the server's thread.
  void on_message(std::function<void(const std::string&)> sink);

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace sleipnir::telemetry
