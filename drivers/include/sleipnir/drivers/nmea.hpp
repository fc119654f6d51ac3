#pragma once
// NMEA 0183: sentence framing with checksum verification, and the decoding of one epoch's
// sentences (GGA, RMC, VTG, GSA, GST, GLL, ZDA, HDT from any talker: GP, GN, GL, GA, GB, BD,
// IN, ...) into one GpsFix.
//
// Framing follows the standard's "$" ... "*hh" CR LF. A "$" or "!" inside a sentence starts the
// next one (two sentences glued on one line): the interrupted one is counted truncated and the
// new one is still read. A sentence that ends without "*hh" is refused and counted truncated
// unless `accept_missing_checksum` is set.

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sleipnir/core/params.hpp"
#include "sleipnir/drivers/gps_fix.hpp"

namespace sleipnir::drivers {

struct NmeaOptions {
  bool accept_missing_checksum = false;
  int max_sentence_chars = 120;

  static const core::ParamTable<NmeaOptions>& params() {
    using O = NmeaOptions;
    static const auto t = core::ParamTable<O>()
                              .add(SLEIPNIR_PARAM(accept_missing_checksum),
                                   "accept sentences that carry no *hh checksum (otherwise counted truncated)")
                              .add(SLEIPNIR_PARAM(max_sentence_chars), "chars", 82, 1024,
                                   "longest sentence accepted, from $ to the checksum");
    return t;
  }
};

enum class NmeaFrameStatus {
  kOk,               // checksum verified (or absent and accepted)
  kBadChecksum,      // "*hh" present and wrong
  kTruncated,        // ended without a checksum, or cut off by the next "$", a control byte or the length limit
};

/// XOR of the bytes between "$" and "*".
std::uint8_t nmea_checksum(std::string_view body);
/// "$" + body + "*hh\r\n".
std::string nmea_sentence(std::string_view body);

/// Splits a byte stream into sentences. `on_sentence(text, status, offset)` gets the sentence
/// from "$" up to (not including) the line end, and the stream offset of its "$".
class NmeaFramer {
 public:
  using Callback = std::function<void(std::string_view sentence, NmeaFrameStatus status, std::uint64_t offset)>;
  explicit NmeaFramer(NmeaOptions options = {}) : options_(options) { buffer_.reserve(128); }
  void push(std::span<const std::uint8_t> bytes, const Callback& on_sentence);
  /// End of stream: a sentence still open is truncated.
  void flush(const Callback& on_sentence);
  std::uint64_t garbage_bytes() const { return garbage_; }

 private:
  void finish(const Callback& cb, bool at_line_end);
  NmeaOptions options_;
  std::string buffer_;
  bool in_sentence_ = false;
  std::uint64_t start_ = 0, offset_ = 0, garbage_ = 0;
};

/// One checked sentence split into its comma-separated fields (field 0 is the address, "GPGGA").
struct NmeaSentence {
  std::string_view talker;  // "GP", "GN", "IN", ...; "P" for proprietary sentences
  std::string_view type;    // "GGA", "RMC", ...; the rest of the address for proprietary ones
  std::vector<std::string_view> fields;
};
/// Splits a sentence ("$GPGGA,...*hh") into talker, type and fields; false when the address is malformed.
bool split_nmea(std::string_view sentence, NmeaSentence& out);

/// Counters for the summary of a decode run.
struct NmeaStats {
  std::uint64_t sentences = 0;        // checked and accepted
  std::uint64_t bad_checksum = 0;
  std::uint64_t truncated = 0;
  std::uint64_t missing_checksum_accepted = 0;
  std::uint64_t unsupported = 0;      // accepted but not decoded (GSV, TXT, proprietary, ...)
  std::uint64_t malformed = 0;        // good checksum, but a field that does not parse or is impossible (dropped)
  std::uint64_t epochs = 0;
  std::uint64_t garbage_bytes = 0;
};

/// A problem found in the stream, for messages ("source:byte 1234: bad checksum ...").
struct StreamProblem {
  std::uint64_t offset = 0;
  std::string reason;
};

namespace detail {
/// The epoch being assembled from its sentences.
struct NmeaEpoch {
  bool open = false;
  GpsFix fix;
  std::vector<std::string> types;  // decoded sentence types seen in this epoch
  std::optional<int> gga_quality, gsa_fix_type;
  std::optional<char> rmc_status, gll_status, rmc_mode;
  std::optional<int> gga_satellites;
  int gsa_satellites = 0;
  bool has_gsa = false, has_date = false;
  bool reopened = false;  // emitted early once already; its second emission is not a new epoch
  int year = 0, month = 0, day = 0;
};
}  // namespace detail

/// Frames, checks and decodes NMEA; groups the sentences of one receiver epoch (same UTC time,
/// or, for sentences without time, the same cycle) into one GpsFix.
class NmeaDecoder {
 public:
  explicit NmeaDecoder(NmeaOptions options = {});
  /// Decodes bytes; completed epochs are appended to `fixes`. Never throws.
  void push(std::span<const std::uint8_t> bytes, std::vector<GpsFix>& fixes);
  /// End of stream: emits the epoch still being assembled.
  void flush(std::vector<GpsFix>& fixes);
  /// Sets the UTC date for epochs before the first RMC or ZDA (gpsd's capture "Date:" header).
  void set_assumed_date(int year, int month, int day);

  const NmeaStats& stats() const { return stats_; }
  /// The first problems seen (at most 64), for messages, and how many more there were.
  const std::vector<StreamProblem>& problems() const { return problems_; }
  std::uint64_t problems_unlisted() const { return problems_unlisted_; }
  /// Sentences accepted so far, verbatim, when recording is on (tests compare them with gpsd's echo).
  void record_sentences(bool on) { record_ = on; }
  const std::vector<std::string>& recorded() const { return recorded_; }

 private:
  void on_sentence(std::string_view s, NmeaFrameStatus status, std::uint64_t offset, std::vector<GpsFix>& fixes);
  void decode(const NmeaSentence& s, std::uint64_t offset, std::vector<GpsFix>& fixes);
  void emit(std::vector<GpsFix>& fixes);
  void problem(std::uint64_t offset, std::string reason);

  NmeaOptions options_;
  NmeaFramer framer_;
  NmeaStats stats_;
  std::vector<StreamProblem> problems_;
  std::uint64_t problems_unlisted_ = 0;
  std::vector<std::string> recorded_;
  bool record_ = false;
  detail::NmeaEpoch epoch_;
  std::optional<double> closed_time_of_day_s_;  // the epoch just emitted early, until a new one starts
  // Date carried between epochs (RMC and ZDA give it; most sentences do not).
  int year_ = 0, month_ = 0, day_ = 0;
  double last_time_of_day_s_ = -1.0;
  // The sentence type that closed the previous cycle: when it arrives again, the epoch is complete.
  std::string cycle_end_type_;
  bool early_close_ = true;
  // The previous epoch with a position: its mode is kept by RMC-only epochs, its position gives a speed.
  FixMode last_mode_ = FixMode::kUnknown;
  double last_fix_time_of_day_s_ = -1.0, last_latitude_deg_ = 0.0, last_longitude_deg_ = 0.0;
  std::string last_type_;
};

}  // namespace sleipnir::drivers
