#pragma once
// `--mcap FILE` and `--view HOST:PORT` on sim, drive and replay: the stack's topics
// (telemetry/stack_publisher.hpp) into an MCAP file and/or the live Foxglove view.

#include <chrono>
#include <iostream>
#include <thread>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "sleipnir/telemetry/foxglove_server.hpp"
#include "sleipnir/telemetry/mcap_writer.hpp"
#include "sleipnir/telemetry/stack_publisher.hpp"

namespace sleipnir::apps {

class TelemetryOutputs {
 public:
  /// Neither path nor address: no publisher. `real_time`: the vehicle's loop (images encoded off it).
  TelemetryOutputs(const std::string& mcap_path, const std::string& view_address, const telemetry::TelemetryOptions& options,
                   const navigation::Corridor& corridor, const drivers::Dbc& dbc, bool real_time) {
    std::vector<telemetry::MessageSink*> sinks;
    if (!mcap_path.empty()) {
      mcap_.emplace(mcap_path, options.mcap);
      sinks.push_back(&*mcap_);
    }
    if (!view_address.empty()) {
      view_.emplace(view_address, options.view);
      view_->on_message([](const std::string& line) { std::cerr << line << "\n"; });
      std::cerr << fmt::format("view: Foxglove WebSocket on ws://{} (Foxglove: Open connection, Foxglove WebSocket)\n",
                               view_->address());
      sinks.push_back(&*view_);
    }
    if (!sinks.empty()) publisher_ = std::make_unique<telemetry::StackPublisher>(corridor, dbc, sinks, options, real_time);
  }

  control::StackObserver* observer() { return publisher_.get(); }

  /// Before a lock-step run: waits up to `seconds` for a viewer to subscribe (so that it sees the start).
  void wait_for_viewer(double seconds) {
    if (!view_ || seconds <= 0.0) return;
    std::cerr << fmt::format("view: waiting up to {:.0f} s for a viewer to subscribe\n", seconds);
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (view_->stats().subscriptions == 0 && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }

  /// After the run: completes the MCAP file; what each output did, for the summary.
  nlohmann::json finish() {
    nlohmann::json j = nlohmann::json::object();
    if (!publisher_) return j;
    publisher_->flush();
    const auto dropped_images = publisher_->images_dropped();
    if (mcap_) {
      const auto messages = mcap_->message_count();
      mcap_->close();
      j["mcap"] = {{"path", mcap_->path().string()}, {"messages", messages}, {"bytes", mcap_->bytes_written()}};
    }
    if (view_) {
      const auto s = view_->stats();
      j["view"] = {{"address", view_->address()}, {"viewers_connected", s.connected}, {"messages_sent", s.sent},
                   {"messages_dropped", s.dropped}, {"viewers_disconnected_for_input", s.disconnected_for_input}};
    }
    j["images_dropped"] = dropped_images;
    publisher_.reset();
    return j;
  }

 private:
  std::optional<telemetry::McapWriter> mcap_;
  std::optional<telemetry::FoxgloveServer> view_;
  std::unique_ptr<telemetry::StackPublisher> publisher_;
};

}  // namespace sleipnir::apps
