#pragma once
// One epoch of a GPS receiver's solution, whatever protocol carried it (NMEA 0183 or Navcom NCT).
// Fields the receiver did not report are empty optionals. Angles and positions keep the units of
// the GPS edge (WGS84 degrees, compass degrees) with the unit in the name; speeds are m/s.

#include <cstdint>
#include <optional>
#include <string>

namespace sleipnir::drivers {

/// gpsd's TPV "mode" numbering.
enum class FixMode : int { kUnknown = 0, kNoFix = 1, k2D = 2, k3D = 3 };

/// How the position was solved (NMEA GGA quality, Navcom navigation mode).
enum class FixQuality { kInvalid, kAutonomous, kDgps, kRtkFloat, kRtkFixed, kDeadReckoning, kManual, kSimulated };

struct GpsFix {
  std::optional<double> time_utc_s;      // Unix seconds (UTC) when the date is known
  std::optional<double> time_of_day_s;   // UTC seconds since midnight, as the receiver sent it
  FixMode mode = FixMode::kUnknown;
  FixQuality quality = FixQuality::kInvalid;

  std::optional<double> latitude_deg;        // WGS84, positive north
  std::optional<double> longitude_deg;       // WGS84, positive east
  std::optional<double> altitude_msl_m;      // above mean sea level (geoid)
  std::optional<double> altitude_hae_m;      // above the WGS84 ellipsoid
  std::optional<double> geoid_separation_m;  // ellipsoid to geoid, as the receiver reported it

  std::optional<double> speed_mps;       // speed over ground
  bool speed_derived = false;            // speed_mps is ours, from the distance to the previous fix
  std::optional<double> track_deg;       // course over ground, degrees clockwise from true north
  std::optional<double> climb_mps;       // vertical speed, positive up
  std::optional<double> velocity_north_mps, velocity_east_mps;
  std::optional<double> heading_deg;     // true heading of the antenna baseline or IMU (HDT), compass degrees

  std::optional<int> satellites_used;
  std::optional<double> hdop, pdop, vdop, gdop, tdop;

  // Error estimates (1 sigma) where the receiver gives them (NMEA GST).
  std::optional<double> latitude_sigma_m, longitude_sigma_m, altitude_sigma_m;

  std::uint64_t byte_offset = 0;  // stream offset of the first byte of the epoch's first sentence/frame

  bool has_position() const { return mode >= FixMode::k2D && latitude_deg && longitude_deg; }
};

/// gpsd's TPV status for a quality (0 when gpsd would leave "status" out).
int gpsd_status(FixQuality q);

/// One TPV object in gpsd's JSON vocabulary (class, mode, time, lat, lon, altHAE, altMSL, speed,
/// track, climb, velN/velE, eph-style errors, and sats/hdop where known), as one line of text.
std::string tpv_json(const GpsFix& fix);

}  // namespace sleipnir::drivers
