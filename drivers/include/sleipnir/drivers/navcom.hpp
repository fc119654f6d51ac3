#pragma once
// Navcom NCT binary protocol (Navcom SF-2040G and relatives), as described in
// ../shared/data/gps/README.md from gpsd's driver_navcom.c, in Navcom's Technical Reference
// Manual Rev. N (the 0x20 data request's page: its rate codes and trailing fields; reprinted in
// the LAND-PAK Rev. N user manual) and checked against navcom.log:
//   0x02 0x99 0x66 | id | length L (u16 LE) | payload (L - 4) | XOR(id .. payload) | 0x03
// Blocks decoded: 0xB1 PVT, 0x86 channel status, 0xAE identification, 0x06 ACK / 0x15 NAK.
// Host commands encoded: 0x20 data request (which blocks the receiver outputs, and how often).

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sleipnir/core/params.hpp"
#include "sleipnir/drivers/gps_fix.hpp"
#include "sleipnir/drivers/nmea.hpp"  // StreamProblem

namespace sleipnir::drivers {

inline constexpr std::uint8_t kNctStx = 0x02, kNctSync1 = 0x99, kNctSync2 = 0x66, kNctEtx = 0x03;

namespace nct {
inline constexpr std::uint8_t kAck = 0x06, kNak = 0x15, kDataRequest = 0x20, kChannelStatus = 0x86,
                              kIdentification = 0xAE, kPvt = 0xB1;
}  // namespace nct

struct NavcomOptions {
  // The unit of the PVT block's s24 velocities is not settled (README): gpsd has used 0.1 m/s
  // since 2019 (and its .chk files reflect that), 2^-10 m/s before. Both decoder and emulator use this.
  double velocity_lsb_mps = 0.1;
  int max_frame_bytes = 2048;
  double output_interval_s = 0.0;

  static const core::ParamTable<NavcomOptions>& params() {
    using O = NavcomOptions;
    static const auto t = core::ParamTable<O>()
                              .add(SLEIPNIR_PARAM(velocity_lsb_mps), "m/s", 1e-4, 1.0,
                                   "velocity scale of the 0xB1 PVT block (gpsd: 0.1; before 2019: 2^-10)")
                              .add(SLEIPNIR_PARAM(max_frame_bytes), "bytes", 16, 65539,
                                   "longest NCT frame accepted; a longer length field is garbage")
                              .add(SLEIPNIR_PARAM(output_interval_s), "s", 0.0, 819.0,
                                   "PVT and channel-status interval requested at start-up: 0 (on every new "
                                   "solution), 0.02, 0.04, 0.1, 0.2, 0.5 (the receiver's 50 to 2 Hz) or 1 to 819 in tenths");
    return t;
  }
};

/// One checked frame.
struct NctFrame {
  std::uint8_t id = 0;
  std::vector<std::uint8_t> payload;
  std::uint64_t offset = 0;  // stream offset of its STX
};

/// Frame layout helpers (also used by the emulator and the tests).
std::uint8_t nct_checksum(std::uint8_t id, std::span<const std::uint8_t> payload);
std::vector<std::uint8_t> encode_nct_frame(std::uint8_t id, std::span<const std::uint8_t> payload);

struct NctStats {
  std::uint64_t frames = 0;        // checksum and ETX verified
  std::uint64_t bad_checksum = 0;
  std::uint64_t bad_end = 0;       // no ETX where the length says the frame ends
  std::uint64_t bad_length = 0;    // length field below 4, above max_frame_bytes, or running past a checked frame
  std::uint64_t truncated = 0;     // the stream ended inside a frame
  std::uint64_t garbage_bytes = 0;
  std::uint64_t epochs = 0;        // PVT blocks decoded into fixes
  std::uint64_t acks = 0, naks = 0;
  std::uint64_t unsupported = 0;   // valid frames of blocks not decoded (0xB0, 0x81, 0x44, ...)
};

/// Finds frames in a byte stream. A frame whose end (ETX) or checksum fails, or whose claimed
/// length runs past a whole, checked frame (a corrupt length: the next plausible header), is
/// dropped and the search resumes at the byte after its STX; so a false start in garbage or a
/// lying length never hides the real frames behind or inside it.
class NctFramer {
 public:
  explicit NctFramer(NavcomOptions options = {}) : options_(options) {}
  /// Appends the frames completed by `bytes` to `frames`.
  void push(std::span<const std::uint8_t> bytes, std::vector<NctFrame>& frames);
  /// End of stream: a frame still incomplete is counted truncated, and the frames inside its
  /// claimed length are still found (appended to `frames`).
  void flush(std::vector<NctFrame>& frames);
  const NctStats& stats() const { return stats_; }
  NctStats& stats() { return stats_; }
  /// The first problems (at most 64), and how many more there were.
  const std::vector<StreamProblem>& problems() const { return problems_; }
  std::uint64_t problems_unlisted() const { return problems_unlisted_; }

 private:
  void scan(std::vector<NctFrame>& frames, bool at_end);
  void problem_at(std::uint64_t offset, std::string reason);
  NavcomOptions options_;
  std::vector<std::uint8_t> buf_;
  std::uint64_t buf_offset_ = 0;  // stream offset of buf_[0]
  NctStats stats_;
  std::vector<StreamProblem> problems_;
  std::uint64_t problems_unlisted_ = 0;
};

/// The 0xB1 PVT block.
struct NavcomPvt {
  int gps_week = 0;
  std::uint32_t time_of_week_ms = 0;
  double latitude_deg = 0.0, longitude_deg = 0.0;
  std::uint8_t navigation_mode = 0;  // bit 7 valid, bit 6 3D, bits 0-1 differential
  double ellipsoid_height_m = 0.0, msl_altitude_m = 0.0;  // antenna adjustment and delta-up applied
  double velocity_north_mps = 0.0, velocity_east_mps = 0.0, velocity_up_mps = 0.0;
  std::optional<double> gdop, pdop, hdop, vdop, tdop;
  bool valid() const { return navigation_mode & 0x80; }
  bool three_d() const { return navigation_mode & 0x40; }
  bool differential() const { return navigation_mode & 0x03; }
};
/// Decodes a PVT payload; nothing when it is shorter than the fields it must hold.
std::optional<NavcomPvt> decode_pvt(std::span<const std::uint8_t> payload, const NavcomOptions& options = {});
/// Encodes a PVT payload (82 bytes, fields gpsd does not document left zero): the emulator's side.
std::vector<std::uint8_t> encode_pvt(const NavcomPvt& pvt, const NavcomOptions& options = {});
/// The fix a PVT block describes (UTC from GPS week/TOW with the leap seconds valid at that date).
GpsFix pvt_to_fix(const NavcomPvt& pvt);

/// The 0x86 channel-status block's summary.
struct NavcomChannelStatus {
  int gps_week = 0;
  std::uint32_t time_of_week = 0;  // units unsettled (README: seconds in navcom.log, gpsd reads ms)
  std::uint16_t solution_status = 0;
  int satellites_visible = 0, satellites_tracked = 0, satellites_used = 0;
  int channels = 0;          // channel records in the block
  int channels_used = 0;     // records whose tracking status is 0xFF
};
std::optional<NavcomChannelStatus> decode_channel_status(std::span<const std::uint8_t> payload);

/// The 0xAE identification block, field by field as gpsd's handle_0xae reads it: 51 payload bytes
/// (length 0x37) without an I/O processor, 71 with one. navcom.log's: "Black Box GIS (LBM)",
/// M-ASIC, software 3.0.45, DC S/N 45716.3, RF S/N 45253.0, "DAT 060302.1151", "BootBlockV 0.040",
/// IOP 2.9.0, PIC 8, " xxx041102.0953".
struct NavcomIdentification {
  std::uint8_t engine_config = 0;  // 0x08: "Black Box GIS (LBM)" (navcom_engine_name)
  std::uint8_t asic = 0;           // 0x04: "M-ASIC"
  int software_major = 0, software_minor = 0, software_build = 0;
  std::uint16_t dc_serial = 0, rf_serial = 0;  // digital and RF cards' serial numbers ...
  std::uint8_t dc_class = 0, rf_class = 0;     // ... and classes
  std::string software_id;  // 16 characters, NULs dropped: "DAT 060302.1151"
  std::string boot_software;  // "BootBlockV 0.040"
  bool has_iop = false;       // the fields below only then
  int iop_major = 0, iop_minor = 0, iop_build = 0, pic_version = 0;
  std::string iop_software_id;
};
/// Nothing when the payload is neither 51 nor at least 71 bytes.
std::optional<NavcomIdentification> decode_identification(std::span<const std::uint8_t> payload);
/// gpsd's names for the engine configuration and the ASIC ("?" for an unknown code).
const char* navcom_engine_name(std::uint8_t engine_config);
const char* navcom_asic_name(std::uint8_t asic);

/// The 0x20 data request's rate field for an interval (Technical Reference, 0x20 Wn3): 0x4000
/// "on change" for 0, codes 0x0001 to 0x0005 for 2, 5, 10, 25 and 50 Hz, 0x000A to 0x1FFE for
/// 1 to 819 s in tenths; nothing for another interval (0x0006 to 0x0009 are reserved, 0x2000 is
/// the external trigger).
std::optional<std::uint16_t> nct_rate_code(double interval_s);
/// The interval a rate field asks for: 0 for "once" (0x0000) and "on change" (0x4000); nothing
/// for a code that is no interval (reserved, trigger, per-satellite).
std::optional<double> nct_rate_interval_s(std::uint16_t code);

/// Host command 0x20, as gpsd's navcom_cmd_0x20 sends it: action 0x00, one block, `block_id`,
/// the logical port (0x02: the control port), the rate, then the fields the reference defines
/// for the network port, 0x71 0x00 and a third-party address 0x0000 ("ignore"). `rate_code`:
/// nct_rate_code(), or 0x0000 for once.
std::vector<std::uint8_t> nct_data_request(std::uint8_t block_id, std::uint16_t rate_code, std::uint8_t logical_port = 0x02);
/// The start-up commands: PVT, channel status at the configured interval, identification once.
/// An interval the receiver has no code for (see nct_rate_code) is asked as "on change".
std::vector<std::uint8_t> navcom_startup_commands(const NavcomOptions& options);
/// Throws core::InputError naming gps.decoder.navcom.output_interval_s when the receiver has no
/// rate code for it.
void check_navcom_interval(const NavcomOptions& options);

/// Frames and decodes NCT into fixes (one per PVT block).
class NavcomDecoder {
 public:
  explicit NavcomDecoder(NavcomOptions options = {}) : options_(options), framer_(options) {}
  void push(std::span<const std::uint8_t> bytes, std::vector<GpsFix>& fixes);
  void flush(std::vector<GpsFix>& fixes);
  const NctStats& stats() const { return framer_.stats(); }
  const std::vector<StreamProblem>& problems() const { return framer_.problems(); }
  std::uint64_t problems_unlisted() const { return framer_.problems_unlisted(); }
  const std::optional<NavcomIdentification>& identification() const { return identification_; }
  const std::optional<NavcomChannelStatus>& channel_status() const { return channel_status_; }
  /// Command IDs acknowledged (0x06) and refused (0x15), in arrival order.
  const std::vector<std::uint8_t>& acknowledged() const { return acked_; }
  const std::vector<std::uint8_t>& refused() const { return naked_; }

 private:
  void handle(const NctFrame& frame, std::vector<GpsFix>& fixes);
  NavcomOptions options_;
  NctFramer framer_;
  std::vector<NctFrame> frames_;
  std::optional<NavcomIdentification> identification_;
  std::optional<NavcomChannelStatus> channel_status_;
  std::vector<std::uint8_t> acked_, naked_;
};

}  // namespace sleipnir::drivers
