#include "sleipnir/sim/gps_emulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <GeographicLib/LocalCartesian.hpp>

#include "sleipnir/core/error.hpp"
#include "sleipnir/drivers/gps_time.hpp"
#include "sleipnir/drivers/nmea.hpp"

namespace sleipnir::sim {

namespace {
constexpr double kKnotsPerMps = 3600.0 / 1852.0;

/// "ddmm.mmmmmmm,N" or "dddmm.mmmmmmm,E": 1e-7 arc-minute is 0.2 mm.
std::string nmea_angle(double deg, int degree_digits, char positive, char negative) {
  const long long q = std::llround(std::abs(deg) * 60.0 * 1e7);
  const long long whole_deg = q / 600000000LL, rem = q % 600000000LL;
  char buf[40];
  std::snprintf(buf, sizeof buf, "%0*lld%02lld.%07lld,%c", degree_digits, whole_deg, rem / 10000000LL, rem % 10000000LL,
                deg < 0 ? negative : positive);
  return buf;
}

struct UtcFields {
  std::string time;  // hhmmss.ss
  std::string date;  // ddmmyy
};
UtcFields utc_fields(double utc_s) {
  const long long cs = std::llround(utc_s * 100.0);
  const long long day = cs / 8640000LL, tod = cs % 8640000LL;
  char t[16];
  std::snprintf(t, sizeof t, "%02lld%02lld%02lld.%02lld", tod / 360000, tod / 6000 % 60, tod / 100 % 60, tod % 100);
  const std::string iso = drivers::iso8601_utc(static_cast<double>(day) * 86400.0);  // yyyy-mm-dd...
  return {t, iso.substr(8, 2) + iso.substr(5, 2) + iso.substr(2, 2)};
}
}  // namespace

const std::vector<std::string>& gps_receiver_presets() {
  static const std::vector<std::string> words{"starfire", "plain", "ideal"};
  return words;
}

GpsEmulatorOptions gps_receiver_preset(const std::string& name, GpsEmulatorOptions o, const std::string& source) {
  if (name == "starfire") {
    o.position_noise_m = 0.12;
    o.position_noise_correlation_s = 60.0;
    o.position_jitter_m = 0.03;
    o.height_noise_m = 0.2;
    o.velocity_noise_mps = 0.02;
    o.multipath_probability_per_s = 1.0 / 300.0;
    o.multipath_jump_m = 0.5;
    o.multipath_duration_s = 3.0;
    o.dropout_probability = 0.005;
    o.hdop = 0.9;
    o.differential = true;
  } else if (name == "plain") {
    o.position_noise_m = 1.2;
    o.position_noise_correlation_s = 120.0;
    o.position_jitter_m = 0.3;
    o.height_noise_m = 2.5;
    o.velocity_noise_mps = 0.1;
    o.multipath_probability_per_s = 1.0 / 60.0;
    o.multipath_jump_m = 3.0;
    o.multipath_duration_s = 5.0;
    o.dropout_probability = 0.02;
    o.hdop = 1.6;
    o.differential = false;
  } else if (name == "ideal") {
    o.position_noise_m = o.position_noise_correlation_s = o.position_jitter_m = 0.0;
    o.height_noise_m = o.velocity_noise_mps = 0.0;
    o.multipath_probability_per_s = o.multipath_jump_m = 0.0;
    o.dropout_probability = 0.0;
  } else {
    throw core::InputError(source, "", "'" + name + "' is not a receiver class: starfire, plain or ideal");
  }
  return o;
}

struct GpsEmulator::Geo {
  GeographicLib::LocalCartesian local;
};

GpsEmulator::GpsEmulator(const navigation::GeodeticPoint& origin, GpsEmulatorOptions options)
    : geo_(std::make_unique<Geo>(
          Geo{GeographicLib::LocalCartesian(origin.latitude_deg, origin.longitude_deg, origin.height_m)})),
      options_(std::move(options)),
      interval_s_(1.0 / options_.rate_hz),
      rng_(static_cast<std::mt19937::result_type>(options_.seed)),
      error_rng_(static_cast<std::mt19937::result_type>(options_.seed) ^ 0x5DEECE66Du),
      host_framer_(options_.navcom) {
  GpsEmulatorOptions::params().validate(options_, "sim.gps_emulator");
  if (options_.protocol != "navcom" && options_.protocol != "nmea") {
    throw core::InputError("sim.gps_emulator", "", "protocol '" + options_.protocol + "' is not one of: navcom, nmea");
  }
}

GpsEmulator::~GpsEmulator() = default;
GpsEmulator::GpsEmulator(GpsEmulator&&) noexcept = default;
GpsEmulator& GpsEmulator::operator=(GpsEmulator&&) noexcept = default;

void GpsEmulator::force_no_fix(double from_s, double to_s) { forced_no_fix_.emplace_back(from_s, to_s); }

std::vector<std::uint8_t> GpsEmulator::encode_epoch(double t_s, const GpsTruth& truth, bool valid) const {
  double lat = 0, lon = 0, hae = 0;
  geo_->local.Reverse(truth.east_m, truth.north_m, truth.up_m, lat, lon, hae);
  const double msl = hae - options_.geoid_separation_m;
  const double utc = utc_at(t_s);
  const double ve = truth.velocity_east_mps, vn = truth.velocity_north_mps;
  const double speed = std::hypot(ve, vn);
  double track = std::atan2(ve, vn) * 180.0 / std::numbers::pi;
  if (track < 0.0) track += 360.0;

  if (options_.protocol == "navcom") {
    drivers::NavcomPvt p;
    const auto gps = drivers::utc_to_gps(utc);
    p.gps_week = gps.week;
    p.time_of_week_ms = static_cast<std::uint32_t>(std::llround(gps.time_of_week_s * 1000.0));
    p.latitude_deg = lat;
    p.longitude_deg = lon;
    p.navigation_mode = valid ? static_cast<std::uint8_t>(0xC0 | (options_.differential ? 0x01 : 0x00)) : 0x00;
    p.ellipsoid_height_m = hae;
    p.msl_altitude_m = msl;
    p.velocity_north_mps = vn;
    p.velocity_east_mps = ve;
    p.velocity_up_mps = truth.velocity_up_mps;
    p.hdop = options_.hdop;
    p.pdop = options_.hdop * 1.6;
    p.vdop = options_.hdop * 1.3;
    return drivers::encode_nct_frame(drivers::nct::kPvt, drivers::encode_pvt(p, options_.navcom));
  }

  const UtcFields u = utc_fields(utc);
  char buf[200];
  std::string out;
  if (valid) {
    std::snprintf(buf, sizeof buf, "GPGGA,%s,%s,%s,%d,%02d,%.1f,%.3f,M,%.3f,M,,", u.time.c_str(),
                  nmea_angle(lat, 2, 'N', 'S').c_str(), nmea_angle(lon, 3, 'E', 'W').c_str(), options_.differential ? 2 : 1,
                  options_.satellites, options_.hdop, msl, options_.geoid_separation_m);
    out += drivers::nmea_sentence(buf);
    std::snprintf(buf, sizeof buf, "GPRMC,%s,A,%s,%s,%.3f,%.2f,%s,,,%c", u.time.c_str(), nmea_angle(lat, 2, 'N', 'S').c_str(),
                  nmea_angle(lon, 3, 'E', 'W').c_str(), speed * kKnotsPerMps, track, u.date.c_str(),
                  options_.differential ? 'D' : 'A');
    out += drivers::nmea_sentence(buf);
    std::snprintf(buf, sizeof buf, "GPVTG,%.2f,T,,M,%.3f,N,%.3f,K,%c", track, speed * kKnotsPerMps, speed * 3.6,
                  options_.differential ? 'D' : 'A');
    out += drivers::nmea_sentence(buf);
  } else {
    out += drivers::nmea_sentence("GPGGA," + u.time + ",,,,,0,00,99.9,,,,,,");
    out += drivers::nmea_sentence("GPRMC," + u.time + ",V,,,,,,," + u.date + ",,,N");
    out += drivers::nmea_sentence("GPVTG,,T,,M,,N,,K,N");
  }
  return std::vector<std::uint8_t>(out.begin(), out.end());
}

std::vector<std::uint8_t> GpsEmulator::step(double t_s, const GpsTruth& truth) {
  std::vector<std::uint8_t> out;
  out.swap(pending_);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  while (true) {
    const double te = schedule_base_s_ + static_cast<double>(next_epoch_) * interval_s_;
    if (te > t_s + 1e-9) break;
    ++next_epoch_;
    ++counters_.epochs;
    // Faults first, so that the random sequence does not depend on the noise settings.
    if (no_fix_until_s_ < te && uniform(rng_) < options_.no_fix_probability_per_s * interval_s_) {
      no_fix_until_s_ = te + options_.no_fix_duration_s;
    }
    const bool dropped = uniform(rng_) < options_.dropout_probability;
    bool valid = te >= no_fix_until_s_;
    for (const auto& [from, to] : forced_no_fix_) valid = valid && !(te >= from && te < to);
    GpsTruth at = truth;  // the truth moved back to the epoch's time
    const double back = t_s - te;
    at.east_m -= truth.velocity_east_mps * back;
    at.north_m -= truth.velocity_north_mps * back;
    at.up_m -= truth.velocity_up_mps * back;
    const double white_east = gauss(rng_), white_north = gauss(rng_);  // drawn either way: the faults' sequence stays
    if (options_.position_noise_correlation_s > 0.0) {
      // A first-order Gauss-Markov bias: exact discretisation over the time since the last epoch,
      // stationary at position_noise_m per axis (drawn from that at the first epoch).
      std::normal_distribution<double> g(0.0, 1.0);
      if (!bias_started_) {
        bias_east_m_ = options_.position_noise_m * g(error_rng_);
        bias_north_m_ = options_.position_noise_m * g(error_rng_);
        bias_started_ = true;
      } else {
        const double phi = std::exp(-std::max(0.0, te - last_error_epoch_s_) / options_.position_noise_correlation_s);
        const double drive = options_.position_noise_m * std::sqrt(std::max(0.0, 1.0 - phi * phi));
        bias_east_m_ = phi * bias_east_m_ + drive * g(error_rng_);
        bias_north_m_ = phi * bias_north_m_ + drive * g(error_rng_);
      }
      last_error_epoch_s_ = te;
      at.east_m += bias_east_m_;
      at.north_m += bias_north_m_;
    } else {
      at.east_m += options_.position_noise_m * white_east;
      at.north_m += options_.position_noise_m * white_north;
    }
    if (options_.position_jitter_m > 0.0 || options_.multipath_probability_per_s > 0.0) {
      std::normal_distribution<double> g(0.0, 1.0);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      at.east_m += options_.position_jitter_m * g(error_rng_);
      at.north_m += options_.position_jitter_m * g(error_rng_);
      // Multipath: a reflection pulls the solution aside for a while, then it snaps back.
      if (multipath_until_s_ <= te && u(error_rng_) < options_.multipath_probability_per_s * interval_s_) {
        const double size = options_.multipath_jump_m * (0.5 + 0.5 * u(error_rng_));
        const double dir = 2.0 * std::numbers::pi * u(error_rng_);
        multipath_east_m_ = size * std::cos(dir);
        multipath_north_m_ = size * std::sin(dir);
        multipath_until_s_ = te + options_.multipath_duration_s;
        ++counters_.multipath;
      }
      if (te < multipath_until_s_) {
        at.east_m += multipath_east_m_;
        at.north_m += multipath_north_m_;
      }
    }
    at.up_m += options_.height_noise_m * gauss(rng_);
    at.velocity_east_mps += options_.velocity_noise_mps * gauss(rng_);
    at.velocity_north_mps += options_.velocity_noise_mps * gauss(rng_);
    at.velocity_up_mps += options_.velocity_noise_mps * gauss(rng_);
    if (dropped) {
      ++counters_.dropped;
      continue;
    }
    if (!valid) ++counters_.no_fix;
    auto bytes = encode_epoch(te, at, valid);
    if (options_.corrupt_byte_probability > 0.0) {
      std::uniform_int_distribution<int> bit(0, 7);
      for (auto& b : bytes) {
        if (uniform(rng_) < options_.corrupt_byte_probability) {
          b = static_cast<std::uint8_t>(b ^ (1u << bit(rng_)));
          ++counters_.corrupted_bytes;
        }
      }
    }
    ++counters_.sent;
    out.insert(out.end(), bytes.begin(), bytes.end());
  }
  return out;
}

void GpsEmulator::receive_from_host(std::span<const std::uint8_t> bytes) {
  if (options_.protocol != "navcom") return;
  std::vector<drivers::NctFrame> frames;
  host_framer_.push(bytes, frames);
  for (const auto& f : frames) {
    if (f.id != drivers::nct::kDataRequest) continue;
    const std::vector<std::uint8_t> ack = {drivers::nct::kDataRequest, 0x00};
    const auto frame = drivers::encode_nct_frame(drivers::nct::kAck, ack);
    pending_.insert(pending_.end(), frame.begin(), frame.end());
    ++counters_.acks;
    if (f.payload.size() >= 6 && f.payload[2] == drivers::nct::kPvt) {
      const auto rate = static_cast<std::uint16_t>(f.payload[4] | (f.payload[5] << 8));
      if (const auto interval = drivers::nct_rate_interval_s(rate); interval && *interval > 0.0) {
        // Continue the schedule from the next epoch at the new interval, within 5 to 20 Hz.
        schedule_base_s_ += static_cast<double>(next_epoch_) * interval_s_;
        next_epoch_ = 0;
        interval_s_ = std::clamp(*interval, 0.05, 0.2);
      }
    }
  }
}

}  // namespace sleipnir::sim
