#pragma once
// The device side of a USB-CAN adapter speaking slcan (Lawicel CAN232/CANUSB ASCII, slcan.hpp),
// for the bench: the host (drivers::SlcanBus, `sleipnir drive`) opens the slave path of a
// pseudo-terminal whose master end this emulator serves, and the adapter bridges it to a node
// of an in-memory CAN bus where the emulated ECU and e-stop receiver sit.
//
// It answers as a Lawicel adapter does: CR accepts a command, BEL (alone) refuses it.
//   Sn (n = 0..8)   bitrate; only while closed
//   O / L           open the channel (L: listen only, nothing is transmitted); needs a bitrate
//   C               close; refused when already closed
//   V / N           "V1013" / "NSLEI": hardware+software version and serial number
//   F               status flags "Fxx" (00, or 09: lines to the host were lost), then cleared; only while open
//   Z0 / Z1         millisecond timestamps off/on on received frames; only while closed
//   t/T/r/R frame   transmit, answered "z" (standard) or "Z" (extended) as with auto-poll;
//                   refused while closed, listen-only, malformed, or when the bus refuses it
// An empty line (a host flushing the line with CRs) and NUL bytes (line noise) are ignored. Every frame the bus delivers
// while open is written to the host as an slcan line. step() never blocks: call it often. On a
// pseudo-terminal, what the host does not read (a host that died with the channel open) is
// dropped once the pty is full, counted, and reported in the status flags, as an adapter's
// receive FIFO overflows.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sleipnir/drivers/byte_stream.hpp"
#include "sleipnir/drivers/can_bus.hpp"
#include "sleipnir/drivers/pseudo_terminal.hpp"
#include "sleipnir/drivers/slcan.hpp"

namespace sleipnir::sim {

struct SlcanAdapterCounters {
  std::uint64_t frames_to_bus = 0;   // host frames transmitted onto the bus
  std::uint64_t frames_to_host = 0;  // bus frames written to the host
  std::uint64_t commands = 0;        // host lines answered (commands and frames)
  std::uint64_t refused = 0;         // lines answered with BEL
  std::uint64_t malformed = 0;       // of those, frames that did not parse (also refused)
  std::uint64_t bus_dropped = 0;     // bus frames discarded while the channel was closed
  std::uint64_t host_write_errors = 0;
  std::uint64_t host_bytes_dropped = 0;  // not written: the host did not read them
};

class SlcanAdapterEmulator {
 public:
  /// `host` is the adapter's USB line (the master of a pty), `bus` its node on the CAN bus;
  /// both must outlive the emulator.
  SlcanAdapterEmulator(drivers::ByteStream& host, drivers::CanBus& bus);
  /// On the master of a pty: writes never wait for the host (what does not fit is dropped).
  SlcanAdapterEmulator(drivers::PseudoTerminal& host, drivers::CanBus& bus);

  /// Answers what the host wrote and forwards the bus's frames; never waits.
  void step();

  bool is_open() const { return open_; }
  bool listen_only() const { return listen_only_; }
  /// The bitrate the host selected with "Sn", if any.
  std::optional<int> bitrate_bps() const { return bitrate_bps_; }
  const SlcanAdapterCounters& counters() const { return counters_; }

 private:
  void answer(const std::string& line);
  void transmit(const std::string& line);
  void reply(const char* text);
  void forward_bus_frames();

  drivers::ByteStream& host_;
  drivers::PseudoTerminal* pty_ = nullptr;  // set when host_ is a pty: writes never wait
  std::uint8_t status_flags_ = 0;           // slcan_status bits since the last "F"
  drivers::CanBus& bus_;
  drivers::SlcanLineSplitter splitter_;
  std::vector<std::string> lines_;
  std::string out_;  // answers of this step, written at once
  bool open_ = false;
  bool listen_only_ = false;
  bool timestamps_ = false;
  std::optional<int> bitrate_bps_;
  SlcanAdapterCounters counters_;
};

}  // namespace sleipnir::sim
