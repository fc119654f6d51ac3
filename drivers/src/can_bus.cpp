#include "sleipnir/drivers/can_bus.hpp"

#include <cstdio>
#include <stdexcept>

#include "sleipnir/core/error.hpp"
#include "sleipnir/drivers/slcan.hpp"
#include "sleipnir/drivers/socketcan.hpp"

namespace sleipnir::drivers {

CanFrame make_can_frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes, bool extended) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  for (std::uint8_t b : bytes) {
    if (f.dlc == 8) break;
    f.data[f.dlc++] = b;
  }
  return f;
}

std::string to_string(const CanFrame& f) {
  char buf[64];
  int n = std::snprintf(buf, sizeof buf, f.extended || f.error ? "%08X#" : "%03X#", unsigned(f.id));
  std::string s(buf, std::size_t(n));
  if (f.remote) return s + "R" + (f.dlc > 0 && f.dlc <= 8 ? std::string(1, char('0' + f.dlc)) : "");
  static const char* hex = "0123456789ABCDEF";
  for (int i = 0; i < f.dlc && i < 8; ++i) {
    s += hex[f.data[std::size_t(i)] >> 4];
    s += hex[f.data[std::size_t(i)] & 0xF];
  }
  return s;
}

bool is_valid(const CanFrame& f) {
  if (f.dlc > 8) return false;
  return f.extended || f.error ? f.id <= kCanExtendedIdMax : f.id <= kCanStandardIdMax;
}

const char* to_string(CanStatus s) {
  switch (s) {
    case CanStatus::kOk: return "ok";
    case CanStatus::kTimeout: return "timeout";
    case CanStatus::kBusOff: return "bus off";
    case CanStatus::kInvalid: return "invalid frame";
    case CanStatus::kIoError: return "i/o error";
    case CanStatus::kClosed: return "closed";
  }
  return "?";
}

bool passes_filters(const std::vector<CanFilter>& filters, const CanFrame& f) {
  if (filters.empty() || f.error) return true;
  for (const auto& flt : filters) {
    if (flt.matches(f)) return true;
  }
  return false;
}

std::unique_ptr<CanBus> open_can_bus(const std::string& spec, const core::Clock& clock, double slcan_status_period_s) {
  const auto colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::string rest = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (colon == std::string::npos || rest.empty()) {
    throw core::InputError(spec, "", "bus must be 'socketcan:IFACE' or 'slcan:DEVICE@BITRATE'");
  }
  if (kind == "socketcan") return std::make_unique<SocketCanBus>(rest, clock);
  if (kind == "slcan") {
    const auto at = rest.rfind('@');
    if (at == std::string::npos || at == 0) {
      throw core::InputError(spec, "", "slcan bus needs a bitrate: 'slcan:DEVICE@BITRATE', e.g. slcan:/dev/ttyACM0@500000");
    }
    SlcanOptions opts;
    opts.device = rest.substr(0, at);
    const std::string rate = rest.substr(at + 1);
    std::size_t used = 0;
    long long v = -1;
    try {
      v = std::stoll(rate, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != rate.size() || v <= 0) throw core::InputError(spec, "", "bitrate '" + rate + "' is not a whole number of bit/s");
    opts.bitrate_bps = int(v);
    opts.status_period_s = slcan_status_period_s;
    if (!slcan_bitrate_command(opts.bitrate_bps)) {
      throw core::InputError(spec, "", "slcan has no bitrate " + rate + " bit/s; use one of " + slcan_bitrates_text());
    }
    return std::make_unique<SlcanBus>(opts, clock);
  }
  throw core::InputError(spec, "", "unknown bus kind '" + kind + "'; use socketcan:IFACE or slcan:DEVICE@BITRATE");
}

}  // namespace sleipnir::drivers
