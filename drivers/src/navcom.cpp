#include "sleipnir/drivers/navcom.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <fmt/format.h>

#include "sleipnir/core/error.hpp"
#include "sleipnir/drivers/gps_time.hpp"

namespace sleipnir::drivers {

namespace {
constexpr std::size_t kMaxProblems = 64;
constexpr double kArcsecPerLsb = 1.0 / 2048.0;        // 2^-11 arc-second
constexpr double kArcsecPerFractionLsb = 1.0 / 32768.0;  // 2^-15 arc-second
constexpr double kMetresPerHeightLsb = 1.0 / 1024.0;     // 2^-10 m

std::uint16_t u16(std::span<const std::uint8_t> p, std::size_t i) {
  return static_cast<std::uint16_t>(p[i] | (p[i + 1] << 8));
}
std::uint32_t u32(std::span<const std::uint8_t> p, std::size_t i) {
  return static_cast<std::uint32_t>(p[i]) | (static_cast<std::uint32_t>(p[i + 1]) << 8) |
         (static_cast<std::uint32_t>(p[i + 2]) << 16) | (static_cast<std::uint32_t>(p[i + 3]) << 24);
}
std::int32_t s32(std::span<const std::uint8_t> p, std::size_t i) { return static_cast<std::int32_t>(u32(p, i)); }
std::int32_t s24(std::span<const std::uint8_t> p, std::size_t i) {
  std::uint32_t v = static_cast<std::uint32_t>(p[i]) | (static_cast<std::uint32_t>(p[i + 1]) << 8) |
                    (static_cast<std::uint32_t>(p[i + 2]) << 16);
  if (v & 0x800000u) v |= 0xFF000000u;
  return static_cast<std::int32_t>(v);
}
std::int16_t s16(std::span<const std::uint8_t> p, std::size_t i) { return static_cast<std::int16_t>(u16(p, i)); }

void put_u16(std::vector<std::uint8_t>& p, std::size_t i, std::uint16_t v) {
  p[i] = static_cast<std::uint8_t>(v);
  p[i + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::vector<std::uint8_t>& p, std::size_t i, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) p[i + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(v >> (8 * k));
}
void put_s24(std::vector<std::uint8_t>& p, std::size_t i, std::int32_t v) {
  v = std::clamp(v, -8388608, 8388607);
  const auto u = static_cast<std::uint32_t>(v);
  for (int k = 0; k < 3; ++k) p[i + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(u >> (8 * k));
}

std::optional<double> dop(std::uint8_t raw) { return raw == 255 ? std::nullopt : std::optional<double>(raw * 0.1); }
std::uint8_t dop_raw(const std::optional<double>& d) {
  return d ? static_cast<std::uint8_t>(std::clamp(std::lround(*d * 10.0), 0L, 254L)) : 255;
}

/// Degrees to the PVT block's (2^-11 arc-second, 2^-15 fraction nibble) pair.
void angle_to_raw(double deg, std::int32_t& raw, std::uint8_t& nibble) {
  const auto q = static_cast<std::int64_t>(std::llround(deg * 3600.0 / kArcsecPerFractionLsb));
  const std::int64_t whole = q >= 0 ? q / 16 : -((-q + 15) / 16);  // floor division
  raw = static_cast<std::int32_t>(whole);
  nibble = static_cast<std::uint8_t>(q - whole * 16);
}
}  // namespace

std::uint8_t nct_checksum(std::uint8_t id, std::span<const std::uint8_t> payload) {
  const std::uint16_t length = static_cast<std::uint16_t>(payload.size() + 4);
  std::uint8_t x = id ^ static_cast<std::uint8_t>(length) ^ static_cast<std::uint8_t>(length >> 8);
  for (const std::uint8_t b : payload) x ^= b;
  return x;
}

std::vector<std::uint8_t> encode_nct_frame(std::uint8_t id, std::span<const std::uint8_t> payload) {
  const std::uint16_t length = static_cast<std::uint16_t>(payload.size() + 4);
  std::vector<std::uint8_t> f(payload.size() + 8);
  f[0] = kNctStx;
  f[1] = kNctSync1;
  f[2] = kNctSync2;
  f[3] = id;
  f[4] = static_cast<std::uint8_t>(length);
  f[5] = static_cast<std::uint8_t>(length >> 8);
  for (std::size_t i = 0; i < payload.size(); ++i) f[6 + i] = payload[i];
  f[f.size() - 2] = nct_checksum(id, payload);
  f[f.size() - 1] = kNctEtx;
  return f;
}

namespace {

enum class Check { kIncomplete, kGood, kBadLength, kBadEnd, kBadChecksum };

// The frame whose STX is at b[i] (the sync bytes already seen), checked as far as `b` goes.
Check check_frame(std::span<const std::uint8_t> b, std::size_t i, int max_frame_bytes) {
  if (b.size() - i < 6) return Check::kIncomplete;
  const std::size_t length = u16(b, i + 4);
  if (length < 4 || length + 4 > static_cast<std::size_t>(max_frame_bytes)) return Check::kBadLength;
  const std::size_t total = length + 4;
  if (b.size() - i < total) return Check::kIncomplete;
  if (b[i + total - 1] != kNctEtx) return Check::kBadEnd;
  return nct_checksum(b[i + 3], b.subspan(i + 6, length - 4)) == b[i + total - 2] ? Check::kGood : Check::kBadChecksum;
}

// The first whole, checked frame that starts after `i` and before `end` in what `b` holds: the
// proof that a frame claimed at `i` lies about its length.
std::optional<std::size_t> checked_frame_inside(std::span<const std::uint8_t> b, std::size_t i, std::size_t end,
                                                int max_frame_bytes) {
  for (std::size_t j = i + 1; j + 2 < b.size() && j < end; ++j) {
    if (b[j] == kNctStx && b[j + 1] == kNctSync1 && b[j + 2] == kNctSync2 &&
        check_frame(b, j, max_frame_bytes) == Check::kGood) {
      return j;
    }
  }
  return std::nullopt;
}

}  // namespace

void NctFramer::push(std::span<const std::uint8_t> bytes, std::vector<NctFrame>& frames) {
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
  scan(frames, false);
}

void NctFramer::scan(std::vector<NctFrame>& frames, bool at_end) {
  const std::span<const std::uint8_t> b(buf_);
  std::size_t i = 0;
  auto problem = [&](std::size_t at, const std::string& reason) { problem_at(buf_offset_ + at, reason); };
  auto skip = [&] {  // not a frame start: one byte of garbage, look again from the next byte
    ++stats_.garbage_bytes;
    ++i;
  };
  while (i < b.size()) {
    if (b[i] != kNctStx) {
      skip();
      continue;
    }
    if (i + 1 < b.size() && b[i + 1] != kNctSync1) { skip(); continue; }
    if (i + 2 < b.size() && b[i + 2] != kNctSync2) { skip(); continue; }
    if (b.size() - i < 6) break;  // wait for the header
    const std::size_t length = u16(b, i + 4);
    if (length < 4 || length + 4 > static_cast<std::size_t>(options_.max_frame_bytes)) {
      ++stats_.bad_length;
      problem(i, "NCT frame length " + std::to_string(length) + " out of range [4, " +
                     std::to_string(options_.max_frame_bytes - 4) + "]");
      skip();
      continue;
    }
    const std::size_t total = length + 4;
    if (b.size() - i < total) {
      // A length that runs past a whole, checked frame is a lie (a corrupt header): drop it now
      // and search again from the byte after its STX, so the frames inside it are kept.
      if (const auto inner = checked_frame_inside(b, i, i + total, options_.max_frame_bytes)) {
        ++stats_.bad_length;
        char buf[112];
        std::snprintf(buf, sizeof buf, "NCT frame 0x%02X claims %zu bytes, running past the frame at byte %llu: dropped",
                      b[i + 3], total, static_cast<unsigned long long>(buf_offset_ + *inner));
        problem(i, buf);
        skip();
        continue;
      }
      if (!at_end) break;  // wait for the rest
      ++stats_.truncated;
      problem(i, "stream ended inside an NCT frame (" + std::to_string(b.size() - i) + " bytes)");
      stats_.garbage_bytes += b.size() - i - 1;
      i = b.size();
      break;
    }
    const std::uint8_t id = b[i + 3];
    const auto payload = b.subspan(i + 6, length - 4);
    if (b[i + total - 1] != kNctEtx) {
      ++stats_.bad_end;
      char buf[80];
      std::snprintf(buf, sizeof buf, "NCT frame 0x%02X of %zu bytes does not end in ETX 0x03", id, total);
      problem(i, buf);
      skip();
      continue;
    }
    if (const std::uint8_t ck = nct_checksum(id, payload); ck != b[i + total - 2]) {
      ++stats_.bad_checksum;
      char buf[96];
      std::snprintf(buf, sizeof buf, "NCT frame 0x%02X: bad checksum (computed 0x%02X, frame says 0x%02X)", id, ck,
                    b[i + total - 2]);
      problem(i, buf);
      skip();
      continue;
    }
    frames.push_back({id, std::vector<std::uint8_t>(payload.begin(), payload.end()), buf_offset_ + i});
    ++stats_.frames;
    i += total;
  }
  buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(i));
  buf_offset_ += i;
}

void NctFramer::flush(std::vector<NctFrame>& frames) {
  scan(frames, true);
  if (!buf_.empty()) {  // a header cut short
    if (buf_[0] == kNctStx) {
      ++stats_.truncated;
      problem_at(buf_offset_, "stream ended inside an NCT frame (" + std::to_string(buf_.size()) + " bytes)");
      stats_.garbage_bytes += buf_.size() - 1;
    } else {
      stats_.garbage_bytes += buf_.size();
    }
    buf_offset_ += buf_.size();
    buf_.clear();
  }
}

void NctFramer::problem_at(std::uint64_t offset, std::string reason) {
  if (problems_.size() < kMaxProblems) {
    problems_.push_back({offset, std::move(reason)});
  } else {
    ++problems_unlisted_;
  }
}

std::optional<NavcomPvt> decode_pvt(std::span<const std::uint8_t> p, const NavcomOptions& options) {
  if (p.size() < 80) return std::nullopt;
  NavcomPvt v;
  v.gps_week = u16(p, 0);
  v.time_of_week_ms = u32(p, 2);
  const std::uint8_t extra = p[18];
  v.latitude_deg = (s32(p, 10) * kArcsecPerLsb + (extra >> 4) * kArcsecPerFractionLsb) / 3600.0;
  v.longitude_deg = (s32(p, 14) * kArcsecPerLsb + (extra & 0x0F) * kArcsecPerFractionLsb) / 3600.0;
  v.navigation_mode = p[19];
  const double adjust_m = s16(p, 48) * 1e-3 + s32(p, 76) * 1e-3;  // antenna height adjustment + set delta up
  v.ellipsoid_height_m = s32(p, 20) * kMetresPerHeightLsb + adjust_m;
  v.msl_altitude_m = s32(p, 24) * kMetresPerHeightLsb + adjust_m;
  v.velocity_north_mps = s24(p, 28) * options.velocity_lsb_mps;
  v.velocity_east_mps = s24(p, 31) * options.velocity_lsb_mps;
  v.velocity_up_mps = s24(p, 34) * options.velocity_lsb_mps;
  v.gdop = dop(p[38]);
  v.pdop = dop(p[39]);
  v.hdop = dop(p[40]);
  v.vdop = dop(p[41]);
  v.tdop = dop(p[42]);
  return v;
}

std::vector<std::uint8_t> encode_pvt(const NavcomPvt& v, const NavcomOptions& options) {
  std::vector<std::uint8_t> p(82, 0);
  put_u16(p, 0, static_cast<std::uint16_t>(v.gps_week));
  put_u32(p, 2, v.time_of_week_ms);
  std::int32_t lat = 0, lon = 0;
  std::uint8_t lat_f = 0, lon_f = 0;
  angle_to_raw(v.latitude_deg, lat, lat_f);
  angle_to_raw(v.longitude_deg, lon, lon_f);
  put_u32(p, 10, static_cast<std::uint32_t>(lat));
  put_u32(p, 14, static_cast<std::uint32_t>(lon));
  p[18] = static_cast<std::uint8_t>((lat_f << 4) | lon_f);
  p[19] = v.navigation_mode;
  put_u32(p, 20, static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(v.ellipsoid_height_m / kMetresPerHeightLsb))));
  put_u32(p, 24, static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(v.msl_altitude_m / kMetresPerHeightLsb))));
  put_s24(p, 28, static_cast<std::int32_t>(std::lround(v.velocity_north_mps / options.velocity_lsb_mps)));
  put_s24(p, 31, static_cast<std::int32_t>(std::lround(v.velocity_east_mps / options.velocity_lsb_mps)));
  put_s24(p, 34, static_cast<std::int32_t>(std::lround(v.velocity_up_mps / options.velocity_lsb_mps)));
  p[38] = dop_raw(v.gdop);
  p[39] = dop_raw(v.pdop);
  p[40] = dop_raw(v.hdop);
  p[41] = dop_raw(v.vdop);
  p[42] = dop_raw(v.tdop);
  p[43] = v.tdop ? static_cast<std::uint8_t>(std::clamp(std::lround(*v.tdop * 100.0), 0L, 254L)) : 255;
  return p;
}

GpsFix pvt_to_fix(const NavcomPvt& v) {
  GpsFix f;
  f.time_utc_s = gps_to_utc_s(v.gps_week, v.time_of_week_ms / 1000.0);
  f.time_of_day_s = std::fmod(*f.time_utc_s, 86400.0);
  f.mode = v.valid() ? (v.three_d() ? FixMode::k3D : FixMode::k2D) : FixMode::kNoFix;
  f.quality = v.valid() ? (v.differential() ? FixQuality::kDgps : FixQuality::kAutonomous) : FixQuality::kInvalid;
  f.latitude_deg = v.latitude_deg;
  f.longitude_deg = v.longitude_deg;
  f.altitude_hae_m = v.ellipsoid_height_m;
  f.altitude_msl_m = v.msl_altitude_m;
  f.geoid_separation_m = v.ellipsoid_height_m - v.msl_altitude_m;
  f.velocity_north_mps = v.velocity_north_mps;
  f.velocity_east_mps = v.velocity_east_mps;
  f.climb_mps = v.velocity_up_mps;
  f.speed_mps = std::hypot(v.velocity_north_mps, v.velocity_east_mps);
  double track = std::atan2(v.velocity_east_mps, v.velocity_north_mps) * 180.0 / std::numbers::pi;
  if (track < 0.0) track += 360.0;
  f.track_deg = track;
  f.gdop = v.gdop;
  f.pdop = v.pdop;
  f.hdop = v.hdop;
  f.vdop = v.vdop;
  f.tdop = v.tdop;
  return f;
}

std::optional<NavcomChannelStatus> decode_channel_status(std::span<const std::uint8_t> p) {
  if (p.size() < 14) return std::nullopt;
  NavcomChannelStatus c;
  c.gps_week = u16(p, 0);
  c.time_of_week = u32(p, 2);
  c.solution_status = u16(p, 7);
  c.satellites_visible = p[9];
  c.satellites_tracked = p[10];
  c.satellites_used = p[11];
  for (std::size_t r = 14; r + 14 <= p.size(); r += 14) {
    ++c.channels;
    if (p[r + 1] == 0xFF) ++c.channels_used;
  }
  return c;
}

std::optional<NavcomIdentification> decode_identification(std::span<const std::uint8_t> p) {
  const bool iop = p.size() >= 71;
  if (p.size() != 51 && !iop) return std::nullopt;
  auto text = [&](std::size_t at) {  // 16 characters, NUL padded
    std::string s;
    for (std::size_t i = at; i < at + 16 && p[i] != 0; ++i) s += static_cast<char>(p[i]);
    return s;
  };
  NavcomIdentification id;
  id.engine_config = p[0];
  id.asic = p[1];
  id.software_major = p[2];
  id.software_minor = p[3];
  id.dc_serial = u16(p, 4);
  id.dc_class = p[6];
  id.rf_serial = u16(p, 7);
  id.rf_class = p[9];
  id.software_id = text(10);
  id.boot_software = text(26);
  id.has_iop = iop;
  if (iop) {
    id.iop_major = p[50];
    id.iop_minor = p[51];
    id.iop_software_id = text(52);
    id.pic_version = p[68];
    id.software_build = p[69];
    id.iop_build = p[70];
  } else {
    id.software_build = p[50];
  }
  return id;
}

const char* navcom_engine_name(std::uint8_t c) {
  switch (c) {
    case 0x00: return "Unknown/Undefined";
    case 0x01: return "NCT 2000 S";
    case 0x02: return "NCT 2000 D";
    case 0x03: return "Starfire Single";
    case 0x04: return "Starfire Dual";
    case 0x05: return "Pole Mount RTK (Internal Radio)";
    case 0x06: return "Pole Mount GIS (LBM)";
    case 0x07: return "Black Box RTK (Internal Radio)";
    case 0x08: return "Black Box GIS (LBM)";
    case 0x80: return "R100";
    case 0x81: return "R200";
    case 0x82: return "R210";
    case 0x83: return "R300";
    case 0x84: return "R310";
    default: return "?";
  }
}

const char* navcom_asic_name(std::uint8_t a) {
  switch (a) {
    case 0x01: return "A-ASIC";
    case 0x02: return "B-ASIC";
    case 0x03: return "C-ASIC";
    case 0x04: return "M-ASIC";
    default: return "?";
  }
}

namespace {
struct RateCode {
  double interval_s;
  std::uint16_t code;
};
constexpr RateCode kRateCodes[] = {{0.5, 0x0001}, {0.2, 0x0002}, {0.1, 0x0003}, {0.04, 0x0004}, {0.02, 0x0005}};
constexpr std::uint16_t kOnChange = 0x4000;
}  // namespace

std::optional<std::uint16_t> nct_rate_code(double interval_s) {
  if (interval_s == 0.0) return kOnChange;
  for (const auto& r : kRateCodes) {
    if (std::abs(interval_s - r.interval_s) < 1e-9) return r.code;
  }
  const double tenths = interval_s * 10.0;
  if (std::abs(tenths - std::round(tenths)) < 1e-6 && tenths >= 0x000A - 1e-6 && tenths <= 0x1FFE + 1e-6) {
    return static_cast<std::uint16_t>(std::lround(tenths));
  }
  return std::nullopt;
}

std::optional<double> nct_rate_interval_s(std::uint16_t code) {
  if (code == 0x0000 || code == kOnChange) return 0.0;
  for (const auto& r : kRateCodes) {
    if (r.code == code) return r.interval_s;
  }
  if (code >= 0x000A && code <= 0x1FFE) return code * 0.1;
  return std::nullopt;
}

std::vector<std::uint8_t> nct_data_request(std::uint8_t block_id, std::uint16_t rate_code, std::uint8_t logical_port) {
  // W1 action, W2 block count, Wn1 block ID, Wn2 logical port, Wn3 rate (u16), then Wf7 0x71,
  // Wf8 0x00 and the third-party address (u16, 0x0000: ignore), as the reference and gpsd have them.
  const std::vector<std::uint8_t> payload = {0x00, 0x01, block_id, logical_port, static_cast<std::uint8_t>(rate_code),
                                             static_cast<std::uint8_t>(rate_code >> 8), 0x71, 0x00, 0x00, 0x00};
  return encode_nct_frame(nct::kDataRequest, payload);
}

void check_navcom_interval(const NavcomOptions& options) {
  if (!nct_rate_code(options.output_interval_s)) {
    throw core::InputError("gps.decoder.navcom.output_interval_s", "",
                           fmt::format("{} s is no rate a Navcom has: use 0 (every new solution), 0.02, 0.04, 0.1, "
                                       "0.2, 0.5, or 1 to 819 s in tenths",
                                       options.output_interval_s));
  }
}

std::vector<std::uint8_t> navcom_startup_commands(const NavcomOptions& options) {
  const std::uint16_t rate = nct_rate_code(options.output_interval_s).value_or(kOnChange);
  std::vector<std::uint8_t> out;
  for (const auto& cmd : {nct_data_request(nct::kPvt, rate), nct_data_request(nct::kChannelStatus, rate),
                          nct_data_request(nct::kIdentification, 0x0000)}) {  // identification once
    out.insert(out.end(), cmd.begin(), cmd.end());
  }
  return out;
}

void NavcomDecoder::push(std::span<const std::uint8_t> bytes, std::vector<GpsFix>& fixes) {
  frames_.clear();
  framer_.push(bytes, frames_);
  for (const auto& f : frames_) handle(f, fixes);
}

void NavcomDecoder::flush(std::vector<GpsFix>& fixes) {
  frames_.clear();
  framer_.flush(frames_);
  for (const auto& f : frames_) handle(f, fixes);
}

void NavcomDecoder::handle(const NctFrame& frame, std::vector<GpsFix>& fixes) {
  NctStats& st = framer_.stats();
  switch (frame.id) {
    case nct::kPvt:
      if (auto pvt = decode_pvt(frame.payload, options_)) {
        GpsFix fix = pvt_to_fix(*pvt);
        fix.byte_offset = frame.offset;
        if (channel_status_) fix.satellites_used = channel_status_->satellites_used;
        ++st.epochs;
        fixes.push_back(std::move(fix));
      } else {
        ++st.unsupported;
      }
      break;
    case nct::kChannelStatus:
      if (auto c = decode_channel_status(frame.payload)) channel_status_ = c;
      break;
    case nct::kIdentification:
      identification_ = decode_identification(frame.payload);
      break;
    case nct::kAck:
      ++st.acks;
      if (!frame.payload.empty()) acked_.push_back(frame.payload[0]);
      break;
    case nct::kNak:
      ++st.naks;
      if (!frame.payload.empty()) naked_.push_back(frame.payload[0]);
      break;
    default:
      ++st.unsupported;
  }
}

}  // namespace sleipnir::drivers
