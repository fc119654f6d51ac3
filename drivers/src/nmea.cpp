#include "sleipnir/drivers/nmea.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include <GeographicLib/Geodesic.hpp>
#include <fmt/format.h>

#include "sleipnir/core/units.hpp"
#include "sleipnir/drivers/gps_time.hpp"

namespace sleipnir::drivers {

namespace {
constexpr std::size_t kMaxProblems = 64;
// Longest gap over which the previous epoch's 2D/3D mode is kept and a speed is derived.
constexpr double kCarryLimitS = 5.0;

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

std::optional<double> number(std::string_view f) {
  if (f.empty()) return std::nullopt;
  if (f.front() == '+') f.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
  if (ec != std::errc() || end != f.data() + f.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<int> integer(std::string_view f) {
  if (f.empty()) return std::nullopt;
  int v = 0;
  const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
  if (ec != std::errc() || end != f.data() + f.size()) return std::nullopt;
  return v;
}

/// "hhmmss.sss" to seconds of the day.
std::optional<double> time_of_day(std::string_view f) {
  if (f.size() < 6) return std::nullopt;
  const auto hh = integer(f.substr(0, 2)), mm = integer(f.substr(2, 2));
  const auto ss = number(f.substr(4));
  if (!hh || !mm || !ss || *hh > 23 || *mm > 59 || *ss < 0.0 || *ss >= 61.0) return std::nullopt;
  return *hh * 3600.0 + *mm * 60.0 + *ss;
}

/// "ddmm.mmmm" (latitude) or "dddmm.mmmm" (longitude) with its hemisphere letter.
std::optional<double> angle(std::string_view value, std::string_view hemisphere, char negative, double limit) {
  const auto v = number(value);
  if (!v || *v < 0.0 || hemisphere.size() != 1) return std::nullopt;
  const double degrees = std::floor(*v / 100.0);
  const double minutes = *v - degrees * 100.0;
  if (minutes >= 60.0) return std::nullopt;
  double d = degrees + minutes / 60.0;
  if (hemisphere[0] == negative) {
    d = -d;
  } else if (hemisphere[0] != (negative == 'S' ? 'N' : 'E')) {
    return std::nullopt;
  }
  if (std::abs(d) > limit) return std::nullopt;
  return d;
}

std::string_view field(const NmeaSentence& s, std::size_t i) { return i < s.fields.size() ? s.fields[i] : std::string_view(); }

bool is_epoch_type(std::string_view t) {
  return t == "GGA" || t == "RMC" || t == "GLL" || t == "VTG" || t == "ZDA" || t == "GSA" || t == "GST" ||
         t == "HDT" || t == "GNS";
}
// Sentences a receiver sends once per epoch: a second one starts the next epoch.
bool once_per_epoch(std::string_view t) { return t == "GGA" || t == "RMC" || t == "GLL" || t == "VTG" || t == "ZDA"; }
}  // namespace

std::uint8_t nmea_checksum(std::string_view body) {
  std::uint8_t x = 0;
  for (const char c : body) x ^= static_cast<std::uint8_t>(c);
  return x;
}

std::string nmea_sentence(std::string_view body) {
  char tail[8];
  std::snprintf(tail, sizeof tail, "*%02X\r\n", nmea_checksum(body));
  std::string s;
  s.reserve(body.size() + 6);
  s += '$';
  s += body;
  s += tail;
  return s;
}

void NmeaFramer::push(std::span<const std::uint8_t> bytes, const Callback& cb) {
  for (const std::uint8_t b : bytes) {
    const char c = static_cast<char>(b);
    if (c == '$' || c == '!') {
      if (in_sentence_) finish(cb, false);
      in_sentence_ = true;
      start_ = offset_;
      buffer_.assign(1, c);
    } else if (!in_sentence_) {
      ++garbage_;
    } else if (c == '\r' || c == '\n') {
      finish(cb, true);
    } else if (b < 0x20 || b > 0x7E || buffer_.size() >= static_cast<std::size_t>(options_.max_sentence_chars)) {
      finish(cb, false);  // a control byte, binary data or an endless line: not a sentence
      ++garbage_;
    } else {
      buffer_ += c;
    }
    ++offset_;
  }
}

void NmeaFramer::flush(const Callback& cb) {
  if (in_sentence_) finish(cb, false);
}

void NmeaFramer::finish(const Callback& cb, bool at_line_end) {
  in_sentence_ = false;
  const std::string_view s = buffer_;
  NmeaFrameStatus status = NmeaFrameStatus::kTruncated;
  if (at_line_end) {
    const auto star = s.rfind('*');
    if (star != std::string_view::npos && star + 3 == s.size() && star >= 1) {
      const int hi = hex_value(s[star + 1]), lo = hex_value(s[star + 2]);
      if (hi >= 0 && lo >= 0) {
        status = nmea_checksum(s.substr(1, star - 1)) == static_cast<std::uint8_t>(hi * 16 + lo)
                     ? NmeaFrameStatus::kOk
                     : NmeaFrameStatus::kBadChecksum;
      }
    } else if (star == std::string_view::npos && options_.accept_missing_checksum && s.size() > 6) {
      status = NmeaFrameStatus::kOk;
    }
  }
  cb(s, status, start_);
}

bool split_nmea(std::string_view s, NmeaSentence& out) {
  out.fields.clear();
  if (s.size() < 2) return false;
  std::string_view body = s.substr(1);
  if (const auto star = body.rfind('*'); star != std::string_view::npos && star + 3 == body.size()) {
    body = body.substr(0, star);
  }
  std::size_t start = 0;
  while (true) {
    const auto comma = body.find(',', start);
    out.fields.push_back(body.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  const std::string_view address = out.fields[0];
  if (address.size() < 2) return false;
  for (const char c : address) {
    if (!((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'))) return false;
  }
  if (address[0] == 'P') {
    out.talker = address.substr(0, 1);
    out.type = address.substr(1);
  } else {
    if (address.size() != 5) return false;
    out.talker = address.substr(0, 2);
    out.type = address.substr(2);
  }
  return true;
}

NmeaDecoder::NmeaDecoder(NmeaOptions options) : options_(options), framer_(options) {}

void NmeaDecoder::set_assumed_date(int year, int month, int day) {
  year_ = year;
  month_ = month;
  day_ = day;
}

void NmeaDecoder::problem(std::uint64_t offset, std::string reason) {
  if (problems_.size() < kMaxProblems) {
    problems_.push_back({offset, std::move(reason)});
  } else {
    ++problems_unlisted_;
  }
}

void NmeaDecoder::push(std::span<const std::uint8_t> bytes, std::vector<GpsFix>& fixes) {
  framer_.push(bytes, [&](std::string_view s, NmeaFrameStatus st, std::uint64_t off) { on_sentence(s, st, off, fixes); });
  stats_.garbage_bytes = framer_.garbage_bytes();
}

void NmeaDecoder::flush(std::vector<GpsFix>& fixes) {
  framer_.flush([&](std::string_view s, NmeaFrameStatus st, std::uint64_t off) { on_sentence(s, st, off, fixes); });
  stats_.garbage_bytes = framer_.garbage_bytes();
  if (epoch_.open) emit(fixes);
}

void NmeaDecoder::on_sentence(std::string_view s, NmeaFrameStatus status, std::uint64_t offset,
                              std::vector<GpsFix>& fixes) {
  if (status == NmeaFrameStatus::kBadChecksum) {
    ++stats_.bad_checksum;
    char buf[96];
    std::snprintf(buf, sizeof buf, "bad checksum: computed %02X, sentence says %.2s", nmea_checksum(s.substr(1, s.size() - 4)),
                  s.data() + s.size() - 2);
    problem(offset, std::string(buf) + " in '" + std::string(s.substr(0, 24)) + "...'");
    return;
  }
  if (status == NmeaFrameStatus::kTruncated) {
    ++stats_.truncated;
    problem(offset, "truncated sentence (no *hh checksum before it ended or the next $ began): '" + std::string(s.substr(0, 24)) + "'");
    return;
  }
  if (s.find('*') == std::string_view::npos) ++stats_.missing_checksum_accepted;
  NmeaSentence parsed;
  if (!split_nmea(s, parsed)) {
    ++stats_.malformed;
    problem(offset, "malformed address in '" + std::string(s.substr(0, 24)) + "'");
    return;
  }
  ++stats_.sentences;
  if (record_) recorded_.emplace_back(s);
  if (parsed.talker == "P" || !is_epoch_type(parsed.type)) {
    ++stats_.unsupported;
    return;
  }
  decode(parsed, offset, fixes);
}

void NmeaDecoder::decode(const NmeaSentence& s, std::uint64_t offset, std::vector<GpsFix>& fixes) {
  const std::string_view type = s.type;
  // The UTC time this sentence is valid at, if it has one.
  std::optional<double> t;
  if (type == "GGA" || type == "RMC" || type == "ZDA" || type == "GST" || type == "GNS") t = time_of_day(field(s, 1));
  if (type == "GLL") t = time_of_day(field(s, 5));

  // A sentence of the epoch just emitted early (same time or none, a type not yet seen there):
  // the learned cycle end was wrong for this receiver. Re-open that epoch (it is emitted again,
  // complete, at its next boundary) and from now on close epochs only at boundaries.
  if (closed_time_of_day_s_ && !epoch_.open && (!t || *t == *closed_time_of_day_s_) &&
      std::find(epoch_.types.begin(), epoch_.types.end(), type) == epoch_.types.end()) {
    epoch_.open = true;
    epoch_.reopened = true;
    early_close_ = false;
    cycle_end_type_.clear();
  }
  if (epoch_.open) {
    const bool new_time = t && epoch_.fix.time_of_day_s && *t != *epoch_.fix.time_of_day_s;
    const bool repeated = once_per_epoch(type) && std::find(epoch_.types.begin(), epoch_.types.end(), type) != epoch_.types.end();
    if (new_time || repeated) {
      if (early_close_) cycle_end_type_ = last_type_;
      emit(fixes);
    }
  }
  closed_time_of_day_s_.reset();
  if (!epoch_.open) {
    epoch_ = detail::NmeaEpoch{};
    epoch_.open = true;
    epoch_.fix.byte_offset = offset;
  }
  GpsFix& f = epoch_.fix;
  if (t && !f.time_of_day_s) f.time_of_day_s = t;
  epoch_.types.emplace_back(type);
  last_type_ = std::string(type);

  auto bad = [&](const char* what) {
    ++stats_.malformed;
    problem(offset, std::string("unreadable ") + what + " in " + std::string(s.fields[0]));
  };
  // A speed below zero or a course outside [0, 360) degrees: the field is dropped, the epoch kept.
  auto speed_field = [&](std::size_t i, const char* unit) -> std::optional<double> {
    const auto v = number(field(s, i));
    if (!v) return std::nullopt;
    if (*v < 0.0) {
      ++stats_.malformed;
      problem(offset, fmt::format("{} speed {} {} is negative: the speed is dropped", s.fields[0], field(s, i), unit));
      return std::nullopt;
    }
    return v;
  };
  auto course_field = [&](std::size_t i, const char* what) -> std::optional<double> {
    const auto v = number(field(s, i));
    if (!v) return std::nullopt;
    if (!(*v >= 0.0 && *v < 360.0)) {
      ++stats_.malformed;
      problem(offset, fmt::format("{} {} {} deg is outside [0, 360): the {} is dropped", s.fields[0], what, field(s, i), what));
      return std::nullopt;
    }
    return v;
  };
  auto position = [&](std::size_t lat_i) {
    const auto lat_f = field(s, lat_i), lon_f = field(s, lat_i + 2);
    if (lat_f.empty() && lon_f.empty()) return;
    const auto lat = angle(lat_f, field(s, lat_i + 1), 'S', 90.0);
    const auto lon = angle(lon_f, field(s, lat_i + 3), 'W', 180.0);
    if (!lat || !lon) return bad("position");
    f.latitude_deg = lat;
    f.longitude_deg = lon;
  };

  if (type == "GGA") {
    position(2);
    epoch_.gga_quality = integer(field(s, 6));
    epoch_.gga_satellites = integer(field(s, 7));
    if (auto h = number(field(s, 8))) f.hdop = h;
    f.altitude_msl_m = number(field(s, 9));
    f.geoid_separation_m = number(field(s, 11));
    if (f.altitude_msl_m && f.geoid_separation_m) f.altitude_hae_m = *f.altitude_msl_m + *f.geoid_separation_m;
  } else if (type == "RMC") {
    if (!field(s, 2).empty()) epoch_.rmc_status = field(s, 2)[0];
    position(3);
    if (auto kn = speed_field(7, "kn")) f.speed_mps = core::knots_to_mps(*kn);
    if (auto tr = course_field(8, "course")) f.track_deg = tr;
    const auto date = field(s, 9);
    if (date.size() == 6) {
      const auto d = integer(date.substr(0, 2)), m = integer(date.substr(2, 2)), y = integer(date.substr(4, 2));
      if (d && m && y) {
        epoch_.has_date = true;
        epoch_.day = *d, epoch_.month = *m, epoch_.year = *y < 80 ? 2000 + *y : 1900 + *y;
      }
    }
    if (!field(s, 12).empty()) epoch_.rmc_mode = field(s, 12)[0];
  } else if (type == "GLL") {
    if (!f.latitude_deg) position(1);
    if (!field(s, 6).empty()) epoch_.gll_status = field(s, 6)[0];
  } else if (type == "VTG") {
    if (auto tr = course_field(1, "course")) f.track_deg = tr;
    // NMEA 2.3 and later: "course,T,course,M,knots,N,km/h,K,mode"; older receivers omit the unit letters.
    if (number(field(s, 5))) {
      if (auto kn = speed_field(5, "kn")) f.speed_mps = core::knots_to_mps(*kn);
    } else if (auto kmh = speed_field(7, "km/h")) {
      f.speed_mps = *kmh / 3.6;
    }
  } else if (type == "GSA") {
    epoch_.has_gsa = true;
    if (auto m = integer(field(s, 2)); m && !epoch_.gsa_fix_type) epoch_.gsa_fix_type = m;
    for (std::size_t i = 3; i < 15; ++i) {
      if (!field(s, i).empty()) ++epoch_.gsa_satellites;
    }
    if (!f.pdop) f.pdop = number(field(s, 15));
    if (auto h = number(field(s, 16))) f.hdop = h;
    if (!f.vdop) f.vdop = number(field(s, 17));
  } else if (type == "GST") {
    f.latitude_sigma_m = number(field(s, 6));
    f.longitude_sigma_m = number(field(s, 7));
    f.altitude_sigma_m = number(field(s, 8));
  } else if (type == "ZDA") {
    const auto d = integer(field(s, 2)), m = integer(field(s, 3)), y = integer(field(s, 4));
    if (d && m && y) {
      epoch_.has_date = true;
      epoch_.day = *d, epoch_.month = *m, epoch_.year = *y;
    }
  } else if (type == "HDT") {
    f.heading_deg = course_field(1, "heading");
  } else if (type == "GNS") {
    position(2);
    epoch_.gga_satellites = integer(field(s, 7));
    f.altitude_msl_m = number(field(s, 9));
    f.geoid_separation_m = number(field(s, 10));
    if (f.altitude_msl_m && f.geoid_separation_m) f.altitude_hae_m = *f.altitude_msl_m + *f.geoid_separation_m;
  }

  if (early_close_ && !cycle_end_type_.empty() && type == cycle_end_type_) {
    closed_time_of_day_s_ = f.time_of_day_s;
    emit(fixes);
    if (!closed_time_of_day_s_) closed_time_of_day_s_ = -1.0;  // untimed epoch: absorb nothing by time
  }
}

void NmeaDecoder::emit(std::vector<GpsFix>& fixes) {
  detail::NmeaEpoch& e = epoch_;
  e.open = false;
  GpsFix f = e.fix;

  // Fix mode: GSA says it outright; otherwise GGA's quality and altitude; otherwise RMC/GLL status.
  // Fix mode: GGA's quality and altitude (a GGA with an altitude is a 3D fix even where GSA still
  // says 2D, as gpsd reads it); else GSA's fix type; else RMC/GLL status, keeping the previous
  // epoch's 2D/3D (a receiver that sends GGA less often than RMC has not lost its altitude).
  const bool gga_no_fix = e.gga_quality && *e.gga_quality == 0;
  if (gga_no_fix) {
    f.mode = FixMode::kNoFix;
  } else if (e.gga_quality) {
    f.mode = f.altitude_msl_m ? FixMode::k3D : FixMode::k2D;
  } else if (e.gsa_fix_type && *e.gsa_fix_type >= 1 && *e.gsa_fix_type <= 3) {
    f.mode = static_cast<FixMode>(*e.gsa_fix_type);
  } else if (e.rmc_status || e.gll_status) {
    const char st = e.rmc_status ? *e.rmc_status : *e.gll_status;
    f.mode = st != 'A' ? FixMode::kNoFix : (last_mode_ == FixMode::k3D ? FixMode::k3D : FixMode::k2D);
  } else {
    f.mode = f.latitude_deg ? FixMode::k2D : FixMode::kNoFix;
  }
  if ((e.rmc_status && *e.rmc_status == 'V' && !e.gga_quality) || (e.rmc_mode && *e.rmc_mode == 'N')) {
    f.mode = FixMode::kNoFix;
  }
  if (f.mode >= FixMode::k2D && !(f.latitude_deg && f.longitude_deg)) f.mode = FixMode::kNoFix;

  // Quality: GGA's indicator; otherwise the RMC mode letter (NMEA 2.3).
  if (f.mode < FixMode::k2D) {
    f.quality = FixQuality::kInvalid;
  } else if (e.gga_quality) {
    static constexpr FixQuality kGga[] = {FixQuality::kInvalid,  FixQuality::kAutonomous,    FixQuality::kDgps,
                                          FixQuality::kDgps,     FixQuality::kRtkFixed,      FixQuality::kRtkFloat,
                                          FixQuality::kDeadReckoning, FixQuality::kManual,   FixQuality::kSimulated};
    f.quality = *e.gga_quality >= 0 && *e.gga_quality <= 8 ? kGga[*e.gga_quality] : FixQuality::kAutonomous;
  } else if (e.rmc_mode) {
    switch (*e.rmc_mode) {
      case 'D': f.quality = FixQuality::kDgps; break;
      case 'E': f.quality = FixQuality::kDeadReckoning; break;
      case 'F': f.quality = FixQuality::kRtkFloat; break;
      case 'R': f.quality = FixQuality::kRtkFixed; break;
      case 'S': f.quality = FixQuality::kSimulated; break;
      case 'M': f.quality = FixQuality::kManual; break;
      default: f.quality = FixQuality::kAutonomous;
    }
  } else {
    f.quality = FixQuality::kAutonomous;
  }

  if (e.gga_satellites) {
    f.satellites_used = e.gga_satellites;
  } else if (e.has_gsa) {
    f.satellites_used = e.gsa_satellites;
  }

  // Date: this epoch's RMC or ZDA, else the last one seen, rolled over at midnight.
  if (f.time_of_day_s) {
    if (e.has_date) {
      year_ = e.year, month_ = e.month, day_ = e.day;
    } else if (year_ != 0 && last_time_of_day_s_ >= 0.0 && *f.time_of_day_s + 43200.0 < last_time_of_day_s_) {
      if (auto next = utc_seconds(year_, month_, day_, 0.0)) {
        const std::string iso = iso8601_utc(*next + 86400.0);
        year_ = std::stoi(iso.substr(0, 4)), month_ = std::stoi(iso.substr(5, 2)), day_ = std::stoi(iso.substr(8, 2));
      }
    }
    if (year_ != 0) f.time_utc_s = utc_seconds(year_, month_, day_, *f.time_of_day_s);
    last_time_of_day_s_ = *f.time_of_day_s;
  }
  // Speed over ground from the distance to the previous fix, when the receiver sent none
  // (GGA- or GLL-only epochs), as gpsd derives it.
  if (f.has_position() && !f.speed_mps && f.time_of_day_s && last_fix_time_of_day_s_ >= 0.0) {
    const double dt = *f.time_of_day_s - last_fix_time_of_day_s_;
    if (dt > 0.0 && dt <= kCarryLimitS) {
      double distance_m = 0.0;
      GeographicLib::Geodesic::WGS84().Inverse(last_latitude_deg_, last_longitude_deg_, *f.latitude_deg,
                                               *f.longitude_deg, distance_m);
      f.speed_mps = distance_m / dt;
      f.speed_derived = true;
    }
  }
  last_mode_ = f.mode;
  if (f.has_position() && f.time_of_day_s) {
    last_fix_time_of_day_s_ = *f.time_of_day_s;
    last_latitude_deg_ = *f.latitude_deg;
    last_longitude_deg_ = *f.longitude_deg;
  }
  if (!e.reopened) ++stats_.epochs;
  fixes.push_back(std::move(f));
}

}  // namespace sleipnir::drivers
