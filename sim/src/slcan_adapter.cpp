#include "sleipnir/sim/slcan_adapter.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace sleipnir::sim {

namespace {

constexpr const char* kAccept = "\r";
constexpr const char* kRefuse = "\a";

/// The bitrate whose "Sn" command is `cmd`, from the driver's own table (slcan_bitrates_text()).
std::optional<int> bitrate_of_command(const std::string& cmd) {
  static const std::vector<int> rates = [] {
    std::vector<int> r;
    std::istringstream in(drivers::slcan_bitrates_text());
    for (std::string word; std::getline(in, word, ',');) r.push_back(std::stoi(word));
    return r;
  }();
  for (const int r : rates) {
    if (drivers::slcan_bitrate_command(r) == cmd) return r;
  }
  return std::nullopt;
}

}  // namespace

SlcanAdapterEmulator::SlcanAdapterEmulator(drivers::ByteStream& host, drivers::CanBus& bus) : host_(host), bus_(bus) {
  lines_.reserve(64);
  out_.reserve(1024);
}

SlcanAdapterEmulator::SlcanAdapterEmulator(drivers::PseudoTerminal& host, drivers::CanBus& bus)
    : SlcanAdapterEmulator(static_cast<drivers::ByteStream&>(host), bus) {
  pty_ = &host;
}

void SlcanAdapterEmulator::step() {
  std::array<std::uint8_t, 1024> buf{};
  for (;;) {
    const auto r = host_.read(buf, 0.0);
    if (r.status != drivers::StreamStatus::kOk || r.bytes == 0) break;
    // NUL bytes are line noise (a pty's slave reopened by a host shows one), never part of a command.
    const auto end = std::remove(buf.begin(), buf.begin() + std::ptrdiff_t(r.bytes), std::uint8_t{0});
    splitter_.feed(std::string_view(reinterpret_cast<const char*>(buf.data()), std::size_t(end - buf.begin())), lines_);
    if (r.bytes < buf.size()) break;
  }
  forward_bus_frames();  // what the bus delivered before these commands (a closed channel discards it)
  for (const auto& line : lines_) answer(line);
  lines_.clear();
  forward_bus_frames();
  if (!out_.empty()) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(out_.data());
    const auto r = pty_ ? pty_->try_write({p, out_.size()}) : host_.write({p, out_.size()});
    if (r.status != drivers::StreamStatus::kOk) ++counters_.host_write_errors;
    if (r.bytes < out_.size()) {
      counters_.host_bytes_dropped += out_.size() - r.bytes;
      status_flags_ |= drivers::slcan_status::kRxFifoFull | drivers::slcan_status::kDataOverrun;
    }
    out_.clear();
  }
}

void SlcanAdapterEmulator::reply(const char* text) {
  out_ += text;
  if (text[0] == '\a') ++counters_.refused;
}

void SlcanAdapterEmulator::answer(const std::string& line) {
  if (line.empty() || line == "\a") return;  // a host flushing the line
  ++counters_.commands;
  const char c = line[0];
  if (c == 't' || c == 'T' || c == 'r' || c == 'R') {
    transmit(line);
    return;
  }
  if (line.size() == 2 && c == 'S') {
    const auto rate = bitrate_of_command(line);
    if (open_ || !rate) return reply(kRefuse);
    bitrate_bps_ = rate;
    return reply(kAccept);
  }
  if (line == "O" || line == "L") {
    if (open_ || !bitrate_bps_) return reply(kRefuse);
    open_ = true;
    listen_only_ = c == 'L';
    return reply(kAccept);
  }
  if (line == "C") {
    if (!open_) return reply(kRefuse);
    open_ = false;
    listen_only_ = false;
    return reply(kAccept);
  }
  if (line == "V") return reply("V1013\r");
  if (line == "N") return reply("NSLEI\r");
  if (line == "F") {
    if (!open_) return reply(kRefuse);
    char text[8];
    std::snprintf(text, sizeof text, "F%02X\r", unsigned(status_flags_));
    status_flags_ = 0;
    return reply(text);
  }
  if (line == "Z0" || line == "Z1") {
    if (open_) return reply(kRefuse);
    timestamps_ = line == "Z1";
    return reply(kAccept);
  }
  reply(kRefuse);  // unknown, or a command this adapter does not have (s: BTR registers, ...)
}

void SlcanAdapterEmulator::transmit(const std::string& line) {
  if (!open_ || listen_only_) return reply(kRefuse);
  drivers::SlcanLine parsed;
  std::string error;
  if (!drivers::parse_slcan_line(line, parsed, error) || parsed.kind != drivers::SlcanLine::Kind::kFrame) {
    ++counters_.malformed;
    return reply(kRefuse);
  }
  if (bus_.send(parsed.frame) != drivers::CanStatus::kOk) return reply(kRefuse);
  ++counters_.frames_to_bus;
  reply(parsed.frame.extended ? "Z\r" : "z\r");
}

void SlcanAdapterEmulator::forward_bus_frames() {
  drivers::CanFrame f;
  while (bus_.receive(f, 0.0) == drivers::CanStatus::kOk) {
    if (!open_ || f.error) {
      ++counters_.bus_dropped;
      continue;
    }
    std::string line = drivers::encode_slcan_frame(f);
    if (timestamps_) {  // Lawicel: milliseconds, wrapping at 60000, before the CR
      char ts[8];
      const long ms = std::lround(std::floor(f.timestamp_s * 1000.0)) % 60000;
      std::snprintf(ts, sizeof ts, "%04lX", ms < 0 ? 0L : ms);
      line.insert(line.size() - 1, ts);
    }
    out_ += line;
    ++counters_.frames_to_host;
  }
}

}  // namespace sleipnir::sim
